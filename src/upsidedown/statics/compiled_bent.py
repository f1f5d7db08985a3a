"""A whole solve on a bent sheet with point dipoles, compiled: one loop from the inputs on.

The bent twin of :mod:`.compiled_flat`. On a cylinder the balance matrices change with the
sheet's radius and thickness (the contacts sit on its circles), so the track and the matrices'
inverses are computed by NumPy, the NumPy path's own code (:func:`.tracks.cylinder_track`,
:class:`.balances.Balances`), once per design, thickness and radius, not per point; the loop
then does, per point, the search, the contact forces, the flags and the magnet gap with the
same per-point functions as the other loops, and writes the result's arrays. The pose's cosine
and sine are computed in the loop, by :mod:`.compiled_trig` (within 1 ulp of libm's, which
the NumPy path calls), so the results agree with the NumPy path's within the search's
tolerance (1e-12 m of travel) and 1e-12 of each quantity's scale, the same flags
(``tests/consistency/test_compiled_kernel.py``; docs/model.md, "Numerical method")."""

from __future__ import annotations

import weakref

import numpy as np

from . import compiled_balance as balance
from . import compiled_flat as flat
from . import compiled_lanes as lockstep
from . import compiled_points as points
from . import compiled_trig
from .balances import Balances
from .clearance import bent_sheet_clearance
from .compiled import CONCAVE, CONVEX, compile_loop, point_function
from .compiled_lanes import COS_BETA, FALLBACK, LANES, SIN_BETA, SOURCE_ROWS
from .params import Params
from .result import Equilibrium
from .tracks import cylinder_track

__all__ = ["solve_cylinder_compiled", "bent_tables", "BENT_KEYS"]

_KERNEL = None

#: The numbers a point reads first in its row of the tables (:class:`.compiled_flat.Tables`).
BENT_KEYS = ("master_moment", "slave_moment", "slave_weight", "master_weight", "slave_com_x",
             "slave_com_y", "master_com_x", "master_com_y", "wheel_friction", "wheel_radius",
             "master_axis_x", "master_axis_y", "slave_axis_x", "slave_axis_y", "aligned",
             "half_window", "length_per_q", "sheet_clearance", "thickness")  # fmt: skip
_SEARCH_ROWS = len(BENT_KEYS)
_SLAVE_ROWS = _SEARCH_ROWS + 9
_MASTER_ROWS = _SLAVE_ROWS + 15
_BODIES = _MASTER_ROWS + 12


def _solve(
    sources, search_alts, slave_alts, strides, shape, masters, slaves, kind, mu0, torque_limit,
    patterns, offsets, order, xtol_m, maxiter, codes, counter, at, values, have, lanes, state,
    lane_values, out, flags, converged, iterations,
):  # fmt: skip
    """Per point: the search on the bend (Eq. 14-18), the contact forces (Eq. 11-13, 19),
    the flags (Eq. 20) and the clearances. ``sources``: the tables' numbers (``(rows, K)``,
    :data:`BENT_KEYS` first) and gravity ``(-cos, sin)`` of theta, each read at the point
    through its row ``strides`` (``(2, ndim)``) over the batch ``shape``; ``counter``, ``at``,
    ``values``, ``have`` scratch, zeroed, and the lanes' (:func:`.compiled_lanes.search_lanes`:
    the searches of :data:`.compiled_lanes.LANES` points at a time side by side)."""
    n = out.shape[1]
    k_force0 = 3 * mu0 / (4 * np.pi)
    k_field0 = mu0 / (4 * np.pi)
    for start in range(0, n, LANES):
        count = min(LANES, n - start)
        for l in range(count):  # the points' inputs into the lanes, their rows kept
            state[SOURCE_ROWS + l], state[SOURCE_ROWS + LANES + l] = at[0], at[1]
            dn = sources[0][at[0]]
            p = _INPUTS(dn, sources[1][at[1], 0], sources[1][at[1], 1])
            _FILL(lanes, state, l, p, at[0], dn[_SEARCH_ROWS:_SLAVE_ROWS], search_alts[at[0]],
                  dn[14], dn[15], dn[16])  # fmt: skip
            _ADVANCE(counter, at, strides, shape)
        _PAD(lanes, state, count)
        _LANES(kind, count, lanes, state, lane_values, have, patterns, offsets, order, xtol_m,
               maxiter, k_force0, k_field0, offsets, offsets)  # fmt: skip
        for l in range(count):
            i = start + l
            r0, r1 = state[SOURCE_ROWS + l], state[SOURCE_ROWS + LANES + l]
            dn = sources[0][r0]
            gx, gy = sources[1][r1, 0], sources[1][r1, 1]
            mr, mf, w_slave, aligned, arm = dn[0], dn[1], dn[2], dn[14], dn[16]
            if state[FALLBACK + l] == 0:
                q, found, done, steps = _RESULT(lanes, l)
            else:  # no bracket on the grid: the hump search, or no equilibrium
                q, found, done, steps = _SEARCH(
                    kind, _INPUTS(dn, gx, gy), dn[_SEARCH_ROWS:_SLAVE_ROWS], search_alts[r0],
                    aligned, dn[15], arm, k_force0, k_field0, patterns, offsets, order, xtol_m,
                    maxiter, values, have,
                )  # fmt: skip
            q_eval = q if np.isfinite(q) else aligned
            # the contact forces' inputs (compiled_balance.contact_forces on a bent sheet)
            p = (q_eval, dn[10], dn[11], dn[12], dn[13], 0.0, 1.0, 1.0, -0.0, mr, mf, w_slave,
                 dn[4], dn[5], gx, gy, dn[3], dn[6], dn[7], dn[8], dn[9], 0.0)  # fmt: skip
            # the pose's turn, its sine and cosine once for the contact forces and the gap:
            # the lanes' at their root (the same function of the same angle)
            if state[FALLBACK + l] == 0:
                cos_phi, sin_phi = lanes[COS_BETA + l], lanes[SIN_BETA + l]
            else:
                cos_phi, sin_phi = _TURN_COS_SIN(kind, q_eval)
            (n0, n1, fmu0, fmu1, f_eps, qx, qy, fx, fy, tau_r,
             r0_, r1_, rmu1, rmu0, margin, torque, phi) = _TURNED(
                kind, p, cos_phi, sin_phi, dn[_SLAVE_ROWS:_MASTER_ROWS], slave_alts[r0],
                dn[_MASTER_ROWS:_BODIES], patterns, mu0,
            )  # fmt: skip
            flag = _FLAGS(found, done, n0, n1, r0_, r1_, margin, torque, torque_limit, codes)
            gap = _GAPS(dn, _BODIES, masters, slaves, qx, qy, cos_phi, sin_phi, False)
            _STORE(out, flags, converged, iterations, i, q, (q - aligned) * arm, q, qx, qy,
                   found, done, steps, flag, gap, dn[17] + 0.0, dn[18] + 0.0, (n0, n1, fmu0,
                   fmu1, f_eps, -fx, -fy, tau_r, r0_, r1_, rmu1, rmu0, margin, torque),
                   codes)  # fmt: skip


def bent_inputs(dn, gx, gy):
    """The virtual force's per-point terms on a bent sheet (``DipoleKernel``; the 12
    numbers of :data:`.compiled.BENT_KEYS`): the point's row ``dn`` of the tables and
    gravity's direction ``(gx, gy)`` in the master frame."""
    mr, w_slave = dn[0], dn[2]
    return (mr, dn[10], dn[11], dn[12], dn[13], dn[1], w_slave * gx, w_slave * gy, dn[4],
            dn[5], mr, mr)  # fmt: skip


_SEARCH = _FLAGS = _GAPS = _STORE = _ADVANCE = None
_INPUTS = _FILL = _PAD = _LANES = _RESULT = _TURNED = _TURN_COS_SIN = None


def _kernel():
    global _KERNEL, _SEARCH, _FLAGS, _GAPS, _STORE, _ADVANCE
    global _INPUTS, _FILL, _PAD, _LANES, _RESULT, _TURNED, _TURN_COS_SIN
    if _KERNEL is None:
        from numba import types  # noqa: PLC0415 - optional, and slow to import

        points.point_functions()  # the loop calls them: globals when it compiles
        _SEARCH, _FLAGS = points._SEARCH, points._FLAGS
        _GAPS, _STORE, _ADVANCE = points._GAPS, points._STORE, points._ADVANCE
        _FILL, _PAD, _LANES = lockstep._FILL, lockstep._PAD, lockstep._LANES
        _RESULT = lockstep._RESULT
        _TURNED = balance._TURNED
        compiled_trig.point_functions()
        _TURN_COS_SIN = compiled_trig._TURN_COS_SIN
        _INPUTS = point_function(bent_inputs, inline=True)
        f8, i8 = types.float64, types.int64

        def ro(ndim, dtype=f8):
            return types.Array(dtype, ndim, "C", readonly=True)

        signature = types.void(
            types.UniTuple(ro(2), 2), ro(3), ro(3), ro(2, i8), ro(1, i8), i8, i8, i8, f8, f8,
            ro(2), ro(1), ro(1, i8), f8, i8, ro(1, i8),
            *points.scratch_and_outputs(types),
        )  # fmt: skip
        _KERNEL = compile_loop(_solve, signature, "bent solve")
    return _KERNEL


#: Sheets of at most this many thicknesses and radii keep their tables for the next solve of
#: the same design (a route, or the explorer, solves one bend at many inclinations).
KEPT_MAX_SIZE = 16
_KEPT: dict = {}


def bent_tables(params: Params, plan, t: np.ndarray, rho: np.ndarray, concave: bool):
    """The :class:`.compiled_flat.Tables` of a bend (:data:`BENT_KEYS` first; SI): the track
    and the balance matrices per design, thickness ``t`` and radius ``rho`` (m; Eq. 14-18),
    by NumPy, kept for a few thicknesses and radii while the design's plan ``plan`` is."""
    key = None
    if t.size <= KEPT_MAX_SIZE and rho.size <= KEPT_MAX_SIZE:
        key = (id(plan), t.shape, t.tobytes(), rho.shape, rho.tobytes(), bool(concave))
        kept = _KEPT.get(key)
        if kept is not None and kept[0]() is plan:
            return kept[1]
    track = cylinder_track(params, t, rho, concave)
    solver = Balances(params, track, 0.0)  # the matrices do not depend on the gravity
    s, m = params.slave, params.master
    tables = flat.Tables(params, solver, [
        solver.magnets.master_moment, solver.magnets.slave_moment, s.mass * params.gravity,
        m.mass * params.gravity, s.com_x, s.com_y, m.com_x, m.com_y, m.wheel_friction,
        m.wheel_radius, *track.master_contacts.axis, *track.slave_contacts.axis, track.aligned,
        track.half_window, track.length_per_q, bent_sheet_clearance(params, track), t,
    ])  # fmt: skip
    if key is not None:
        if len(_KEPT) >= 64:  # the oldest goes
            _KEPT.pop(next(iter(_KEPT)))
        _KEPT[key] = (weakref.ref(plan), tables)
    return tables


def solve_cylinder_compiled(
    params: Params, thickness, theta, radius, concave: bool
) -> Equilibrium | None:
    """:func:`~.solve.solve_cylinder` (Eq. 14-18, 11-13, 19-20) with the search, the contact
    forces, the flags and the magnet gap in one compiled loop, within 1e-12 of the NumPy path
    (SI: thickness and radius in m, theta in rad; the :class:`~.result.Equilibrium` in N, m,
    N·m, rad); None where it does not apply (another magnetic model than point dipoles, or not
    :func:`.compiled.use_compiled`), and the NumPy path solves."""
    t, th, rho = (np.asarray(a, dtype=float) for a in (thickness, theta, radius))
    if not flat.takes_compiled(params, t.shape, th.shape, rho.shape):
        return None
    plan = flat.design_plan(params)
    tables = bent_tables(params, plan, t, rho, concave)
    shape, strides, shape_array = flat.layout((tables.shape, th.shape))
    arguments = ((tables.numbers, flat.gravity_rows(th)), tables.search_alts, tables.slave_alts,
                 strides, shape_array, tables.masters, tables.slaves,
                 CONCAVE if concave else CONVEX, tables.mu0, tables.torque_limit)  # fmt: skip
    return points.run_loop(_kernel(), arguments, shape, 2)
