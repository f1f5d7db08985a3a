"""The public solver of the three-dimensional model: a flat sheet at any heading.

:func:`solve_heading` poses the slave, finds its equilibrium in the sheet's plane
(:mod:`.search`), then the master's six unknowns, the traction margin of the worst wheel
(:mod:`.friction`) and every operating condition, and returns a
:class:`~.result.SpatialEquilibrium` (docs/model.md, "Heading and the lateral direction
(three-dimensional model)").
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..conditions import Failure
from ..statics.clearance import clearances, geometry_flags
from ..statics.result import build_equilibrium
from ..statics.tracks import flat_track
from .friction import cone_usage, most_favourable_split
from .params import SpatialParams
from .result import SpatialEquilibrium
from .search import course_stability, find_plane_equilibrium
from .system import SpatialSystem

__all__ = ["solve_heading"]

Array = NDArray[np.float64]


def solve_heading(
    params: SpatialParams, thickness: ArrayLike, theta: ArrayLike, heading: ArrayLike
) -> SpatialEquilibrium:
    """Driving straight on a flat sheet at heading ``psi`` (the three-dimensional model).

    Parameters
    ----------
    params : SpatialParams
    thickness : array, m — sheet thickness ``t``.
    theta : array, rad — the sheet's inclination (-pi/2 floor, 0 wall, pi/2 ceiling).
    heading : array, rad — direction of travel in the sheet's plane from the direction of
        steepest ascent (0 straight up, pi/2 across with the master's +z side uphill, pi
        straight down). All broadcast against each other and the design batch.

    Returns
    -------
    SpatialEquilibrium — the planar fields (pair sums, the master's summed traction, the
    traction margin of the worst wheel) and the lateral ones; ``failures`` carries the planar
    and the three-dimensional conditions.
    """
    system = SpatialSystem(params, thickness, theta, heading)
    n, shape = system.n, system.shape
    search = find_plane_equilibrium(system)
    found = search.found.copy()
    everyone = np.arange(n)
    sx = np.where(found, search.sx, 0.0)
    sz = np.where(found, search.sz, 0.0)
    state = system.slave(sx, sz, everyone)
    n0, n1, ns, side_f, f_eps, couple = state.unknowns.T
    master = system.master(state, everyone)
    r0, r1, rs, t0, t1, side_r = master.T

    stability = course_stability(system, sx, sz, everyone, ns)
    found &= stability.longitudinal < 0  # only a stable root along the track counts
    mu_r, side_r_grip = system.full("mu0r"), system.full("side_r")
    split = most_favourable_split(t0, t1, r0, r1, side_r, mu_r, side_r_grip)
    margin = 1.0 - split.usage
    traction_margin_only = 1.0 - split.traction_usage
    side_capacity = system.full("side_f") * (np.maximum(n0, 0.0) + np.maximum(n1, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        side_margin = np.where(side_capacity > 0, 1.0 - np.abs(side_f) / side_capacity, np.nan)
    torque = np.abs(t0 + t1) * system.full("radius_r")

    flags = np.zeros(n, dtype=np.int64)

    def flag(mask, what: Failure):
        nonlocal flags
        flags = flags | np.where(mask, int(what), 0)

    flag(~found, Failure.NO_SLAVE_EQUILIBRIUM)
    flag(found & ~search.converged, Failure.NOT_CONVERGED)
    slave_pair, master_pair = n0 + n1, r0 + r1
    flag(found & (slave_pair <= 0), Failure.SLAVE_WHEEL_LIFTED)
    flag(found & (slave_pair > 0) & ((n0 <= 0) | (n1 <= 0)), Failure.SLAVE_TIPS_SIDEWAYS)
    flag(found & (ns <= 0), Failure.SLAVE_SKID_LIFTED)
    flag(found & (slave_pair > 0) & (side_margin <= 0), Failure.SLAVE_SIDE_SLIP)
    flag(found & ~stability.holds_course, Failure.SLAVE_YAW_UNSTABLE)
    flag(found & (master_pair <= 0), Failure.MASTER_WHEEL_LIFTED)
    flag(found & (master_pair > 0) & ((r0 <= 0) | (r1 <= 0)), Failure.MASTER_TIPS_SIDEWAYS)
    flag(found & (rs <= 0), Failure.MASTER_SKID_LIFTED)
    both = (r0 > 0) & (r1 > 0)
    flag(found & both & (traction_margin_only <= 0), Failure.WHEEL_SLIP)
    flag(found & both & (traction_margin_only > 0) & (margin <= 0), Failure.WHEEL_SIDE_SLIP)
    limit = params.motor_torque_limit
    if limit is not None:
        flag(found & (torque > limit), Failure.MOTOR_TORQUE)

    # whether the configuration can exist, in the plane of travel (the planar core's clearances
    # at the slave's in-plane pose; docs/model.md, "Impossible geometry"): one that cannot
    # carries only those flags and no forces, as in the planar core
    pose_x, pose_y = sx.reshape(shape), state.offset[:, 1].reshape(shape)
    flat = flat_track(params.planar, np.broadcast_to(np.asarray(thickness, float), shape), 0.0, 0.0)
    clear = clearances(params.planar, flat, pose_x, pose_y, np.pi)
    impossible = np.broadcast_to(geometry_flags(clear), shape).reshape(n)
    flags = np.where(impossible != 0, impossible, flags)
    defined = found & (impossible == 0)

    def out(a) -> Array:
        return np.where(defined, a, np.nan).reshape(shape)

    def pose(a) -> Array:
        return np.where(found, a, np.nan).reshape(shape)

    inter = state.interaction
    planar = build_equilibrium(
        shape,
        flags.reshape(shape),
        (search.converged & found).reshape(shape),
        search.iterations.reshape(shape),
        slave_position=pose(sx),
        slave_offset_m=pose(sx),
        slave_x_m=pose(sx),
        slave_y_m=pose(state.offset[:, 1]),
        slave_wheel_normal_N=out(slave_pair),
        slave_skid_normal_N=out(ns),
        slave_wheel_friction_N=out(system.full("mu0f") * slave_pair),
        slave_skid_friction_N=out(system.full("mu1f") * ns),
        slave_virtual_force_N=out(f_eps),
        magnetic_force_x_N=out(-inter.force[:, 0]),
        magnetic_force_y_N=out(-inter.force[:, 1]),
        magnetic_torque_master_Nm=out(inter.master_torque[:, 2]),
        master_wheel_normal_N=out(master_pair),
        master_skid_normal_N=out(rs),
        master_skid_friction_N=out(system.full("mu1r") * rs),
        wheel_traction_N=out(t0 + t1),
        traction_margin=out(margin),
        wheel_torque_Nm=out(torque),
        magnet_clearance_m=clear.magnet,
        sheet_clearance_m=clear.sheet,
        sheet_min_thickness_m=clear.thickness,
    )
    extra = {
        "slave_lateral_offset_m": pose(sz),
        "slave_yaw_couple_Nm": out(couple),
        "slave_side_force_N": out(side_f),
        "slave_side_margin": out(side_margin),
        "slave_wheel0_normal_N": out(n0),
        "slave_wheel1_normal_N": out(n1),
        "slave_course_stiffness_N": out(stability.stiffness),
        "slave_course_growth_per_m": out(stability.growth),
        "magnetic_force_z_N": out(-inter.force[:, 2]),
        "magnetic_torque_master_x_Nm": out(inter.master_torque[:, 0]),
        "magnetic_torque_master_y_Nm": out(inter.master_torque[:, 1]),
        "master_wheel0_normal_N": out(r0),
        "master_wheel1_normal_N": out(r1),
        "master_wheel0_traction_N": out(t0),
        "master_wheel1_traction_N": out(t1),
        "master_side_force_N": out(side_r),
        "master_wheel0_side_force_N": out(split.side0),
        "master_wheel1_side_force_N": out(split.side1),
        "master_wheel0_usage": out(cone_usage(t0, split.side0, r0, mu_r, side_r_grip)),
        "master_wheel1_usage": out(cone_usage(t1, split.side1, r1, mu_r, side_r_grip)),
        "traction_only_margin": out(traction_margin_only),
    }
    return SpatialEquilibrium(planar, extra)
