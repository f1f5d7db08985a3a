"""The public solvers: driving on flat and bent sheets, parking, the master alone.

Each solve poses the slave on its track (:mod:`.tracks`), finds its stable equilibrium
(:mod:`.roots`), then the master's contact forces (Eq. 11-13) and the operating conditions
(Eq. 19-20), and builds the :class:`~.result.Equilibrium`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..conditions import Failure, traction_margin
from .balances import Balances, master_flags
from .clearance import clearances, geometry_flags, master_sheet_clearance
from .compiled_balance import OUTPUTS, contact_forces
from .compiled_bent import solve_cylinder_compiled
from .compiled_finite import finite_search
from .compiled_finite_flat import solve_flat_finite
from .compiled_flat import solve_flat_compiled
from .params import Params
from .result import Equilibrium, build_equilibrium
from .roots import find_equilibrium
from .tracks import Track, cylinder_track, flat_track

__all__ = [
    "solve_flat",
    "solve_cylinder",
    "solve_parked",
    "solve_master_alone",
    "virtual_force",
]


def where_defined(defined, value):
    """``value`` where ``defined``, NaN elsewhere (a new array either way)."""
    return np.array(value, dtype=float) if defined.all() else np.where(defined, value, np.nan)


def assemble(
    solver: Balances, q, found, converged, iterations, parked: bool, interaction=None
) -> Equilibrium:
    """Contact forces, the master's balance and the operating conditions at slave positions
    ``q`` (NaN: no equilibrium ``found``), as an :class:`~.result.Equilibrium`. A ``parked``
    slave rests against the bumper: its lifting contacts are no condition (Section 3.4).
    ``interaction``: the magnets' ``(Fx, Fy, tau_f, tau_r)`` there (the aligned pose where
    no equilibrium was found; N, N·m), if the search computed it.

    A configuration that cannot exist (:data:`~upsidedown.conditions.IMPOSSIBLE_GEOMETRY`, at
    the slave's pose, or at its aligned pose where it has no equilibrium) carries only those
    flags, and its forces are NaN."""
    p, tr = solver.p, solver.track
    q_eval = np.where(np.isfinite(q), q, tr.aligned)
    fast = contact_forces(solver, q_eval)  # the same numbers, compiled, where it applies
    if fast is not None:
        n0, n1, fmu0, fmu1, f_eps, qx, qy, fx, fy, tau_r = (fast[k] for k in OUTPUTS[:10])
        r0, r1, rmu1, rmu0, margin, torque, phi = (fast[k] for k in OUTPUTS[10:])
    else:
        (n0, n1, fmu0, fmu1, f_eps), (qx, qy, phi, fx, fy, tau_r) = solver.slave_unknowns(
            q_eval, interaction
        )
        r0, r1, rmu1, rmu0 = solver.master_unknowns(fx, fy, tau_r)
        margin = traction_margin(rmu0, r0, p.master.wheel_friction)
        torque = np.abs(rmu0) * p.master.wheel_radius
    arrays = np.broadcast_arrays(
        q, n0, n1, fmu0, fmu1, f_eps, fx, fy, tau_r, r0, r1, rmu1, rmu0, margin, torque, qx, qy
    )
    shape = arrays[0].shape

    def bc(a):  # the batch's shape, without a new view where it has it already
        a = np.asarray(a)
        return a if a.shape == shape else np.broadcast_to(a, shape)

    found, converged, iterations = bc(found), bc(converged), bc(iterations)
    flags = np.zeros(shape, dtype=np.int64)

    def flag(mask, what):
        nonlocal flags
        flags = flags | np.where(mask, int(what), 0)

    flag(~found, Failure.NO_SLAVE_EQUILIBRIUM)
    flag(found & ~converged, Failure.NOT_CONVERGED)
    if not parked:
        flag(found & (bc(n0) <= 0), Failure.SLAVE_WHEEL_LIFTED)
        flag(found & (bc(n1) <= 0), Failure.SLAVE_SKID_LIFTED)
    master = master_flags(bc(r0), bc(r1), bc(margin), bc(torque), p.motor_torque_limit)
    flags = flags | np.where(found, master, 0)
    clear = clearances(p, tr, qx, qy, phi)
    impossible = bc(geometry_flags(clear))
    flags = np.where(impossible != 0, impossible, flags)
    defined = found & (impossible == 0)

    nan_if_lost = lambda a: np.where(found, bc(a), np.nan)  # noqa: E731
    aligned = bc(tr.aligned)
    offset = (bc(q) - aligned) * bc(tr.length_per_q)
    angle = {"slave_angle_rad": bc(q).astype(float)} if tr.is_angle else {}
    # the forces exist where the slave was found and the configuration can exist
    forces = {
        "slave_wheel_normal_N": n0, "slave_skid_normal_N": n1, "slave_wheel_friction_N": fmu0,
        "slave_skid_friction_N": fmu1, "slave_virtual_force_N": f_eps,
        "magnetic_force_x_N": -bc(fx), "magnetic_force_y_N": -bc(fy),
        "magnetic_torque_master_Nm": tau_r, "master_wheel_normal_N": r0,
        "master_skid_normal_N": r1, "master_skid_friction_N": rmu1, "wheel_traction_N": rmu0,
        "traction_margin": margin, "wheel_torque_Nm": torque,
    }  # fmt: skip
    return build_equilibrium(
        shape,
        flags,
        np.array(converged),
        np.array(iterations, dtype=np.int64),
        slave_position=bc(q).astype(float),
        slave_offset_m=offset,
        **angle,
        slave_x_m=nan_if_lost(qx),
        slave_y_m=nan_if_lost(qy),
        **{name: where_defined(defined, bc(value)) for name, value in forces.items()},
        magnet_clearance_m=clear.magnet,
        sheet_clearance_m=clear.sheet,
        sheet_min_thickness_m=clear.thickness,
    )


def ride(params: Params, track: Track, theta) -> Equilibrium:
    """The slave dragged along ``track``: its stable equilibrium, then the master and conditions."""
    solver = Balances(params, track, theta)
    fast = finite_search(solver)  # finite magnets on a flat sheet, compiled, where it applies
    search, interaction = (find_equilibrium(solver), None) if fast is None else fast
    return assemble(
        solver, search.position, search.found, search.converged, search.iterations, False,
        interaction,
    )  # fmt: skip


def virtual_force(params: Params, track: Track, theta: ArrayLike, q: ArrayLike):
    """The slave's virtual force ``F_eps_f(q)``, N: the net force along its track (forward
    positive) with the slave at positions ``q`` of ``track`` (Eq. 10 on flat sheets, Eq. 15-18
    on a cylinder). The stable equilibrium is where it crosses zero downwards.

    Parameters
    ----------
    params : Params
    track : Track — from :func:`~.tracks.flat_track` or :func:`~.tracks.cylinder_track`.
    theta : array, rad — gravity orientation.
    q : array, m on flat sheets (``s``) or rad on a cylinder (``alpha``); broadcasts with
        the batch.
    """
    return Balances(params, track, theta).virtual_force(q)


def solve_flat(
    params: Params,
    thickness: ArrayLike,
    theta: ArrayLike,
    travel: ArrayLike = 0.0,
    ramp_angle: ArrayLike = 0.0,
    ramp_length: ArrayLike = np.inf,
) -> Equilibrium:
    """Driving on flat sheets (Phases A, C, D): slave equilibrium, master balance, conditions.

    The slave's balance is Eq. 4-10, the master's Eq. 11-13, the conditions Eq. 19-20
    (docs/model.md, "Slave on a flat or ramped sheet (Eq. 4–10)").

    Parameters
    ----------
    params : Params
    thickness : array, m — sheet thickness ``t`` at the ramp's start.
    theta : array, rad — gravity orientation ``theta`` (-pi/2 floor, 0 wall, pi/2 ceiling).
    travel : array, m — ramp travel ``L`` (0 off the ramp).
    ramp_angle : array, rad — ramp angle ``gamma`` (> 0: the sheets diverge forward, < 0: they
        converge).
    ramp_length : array, m — the ramp's length along the master surface; beyond it the sheet
        is flat again at ``t + ramp_length tan(gamma)`` (default: a ramp without end). It only
        decides whether the sheet's faces meet under the robot (``SHEETS_MEET``).
    """
    solved = solve_flat_compiled(params, thickness, theta, travel, ramp_angle, ramp_length)
    if solved is not None:  # the same numbers, in one compiled loop
        return solved
    solved = solve_flat_finite(params, thickness, theta, travel, ramp_angle, ramp_length)
    if solved is not None:  # finite magnets: the same numbers to rounding, in one loop
        return solved
    track = flat_track(params, thickness, travel, ramp_angle, ramp_length)
    return ride(params, track, theta)


def solve_cylinder(
    params: Params,
    thickness: ArrayLike,
    theta: ArrayLike,
    radius: ArrayLike,
    concave: bool = True,
) -> Equilibrium:
    """Driving on a sheet bent with radius ``rho`` (Phase B, Eq. 14-18).

    ``radius`` is the radius of the master's face (m); the slave rides on the other face at
    ``rho + t`` (master on the concave face) or ``rho - t`` (convex).
    """
    solved = solve_cylinder_compiled(params, thickness, theta, radius, concave)
    if solved is not None:  # the same numbers within 1e-12, in one compiled loop
        return solved
    return ride(params, cylinder_track(params, thickness, radius, concave), theta)


def solve_parked(
    params: Params, thickness: ArrayLike, theta: ArrayLike, park_offset: ArrayLike
) -> Equilibrium:
    """Parking (Phase E, Section 3.4): slave held by the bumper, master ``park_offset`` ahead
    (m; docs/model.md, "Parking and engaging (Section 3.4)").

    ``L = 0``, ``gamma = 0``, ``t = t_park``; the slave sits at ``s = -park_offset`` and the
    bumper takes ``F_eps_f`` (reported as ``slave_virtual_force_N``).
    """
    track = flat_track(params, thickness, 0.0, 0.0)
    solver = Balances(params, track, theta)
    q = -np.asarray(park_offset, dtype=float)
    shape = np.broadcast_shapes(q.shape, np.shape(thickness), np.shape(theta))
    true = np.ones(shape, dtype=bool)
    return assemble(solver, q + np.zeros(shape), true, true, np.zeros(shape, int), True)


def solve_master_alone(params: Params, theta: ArrayLike) -> Equilibrium:
    """The master on its own (Phase F, free floor driving): no slave, no magnetic force; its
    balance is Eq. 11-13 without the magnetic terms, ``theta`` in rad, forces in N."""
    track = flat_track(params, params.master.height * 0 + 1.0, 0.0, 0.0)
    solver = Balances(params, track, theta)
    m = params.master
    zero = np.zeros(np.broadcast_shapes(np.shape(theta), m.mass.shape))
    r0, r1, rmu1, rmu0 = solver.master_unknowns(zero, zero, zero)
    margin = traction_margin(rmu0, r0, m.wheel_friction)
    torque = np.abs(rmu0) * m.wheel_radius
    shape = np.broadcast_shapes(np.shape(r0), np.shape(margin))
    flags = np.zeros(shape, dtype=np.int64) | master_flags(
        r0, r1, margin, torque, params.motor_torque_limit
    )
    # its magnet must clear the surface it drives on; the slave's quantities stay NaN
    sheet_clearance = np.broadcast_to(master_sheet_clearance(params), shape)
    in_sheet = sheet_clearance <= 0
    flags = np.where(in_sheet, int(Failure.MAGNET_IN_SHEET), flags)
    defined = lambda a: np.where(in_sheet, np.nan, np.broadcast_to(a, shape))  # noqa: E731
    return build_equilibrium(  # the slave's fields stay NaN: there is none
        shape,
        flags,
        np.ones(shape, bool),
        np.zeros(shape, np.int64),
        magnetic_force_x_N=0.0,
        magnetic_force_y_N=0.0,
        magnetic_torque_master_Nm=0.0,
        master_wheel_normal_N=defined(r0),
        master_skid_normal_N=defined(r1),
        master_skid_friction_N=defined(rmu1),
        wheel_traction_N=defined(rmu0),
        traction_margin=defined(margin),
        wheel_torque_Nm=defined(torque),
        sheet_clearance_m=sheet_clearance,
    )
