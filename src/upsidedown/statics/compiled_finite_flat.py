"""A whole flat solve with finite magnets, compiled: one loop from the inputs to the result.

After the compiled search (:mod:`.compiled_finite`), the NumPy path's contact forces, flags
and clearances (``solve.assemble``) would take a quarter of a big batch's time.
:func:`solve_flat_finite` does all of it in one loop over the points, as
:func:`.compiled_flat.solve_flat_compiled` does for point dipoles and with the same tables of
the design (:func:`.compiled_flat.design_plan`) and per-point functions: the track, the
finite-magnet search (:func:`.compiled_finite.search_point`, which also returns the
interaction at the position found), the contact forces given that interaction
(:func:`.compiled_balance.contacts_point`), the flags and the clearances
(:mod:`.compiled_points`), in the NumPy path's order. The results agree with the NumPy path's
to rounding, as the search's (``tests/consistency/test_compiled_finite.py``; docs/model.md,
"Numerical method").

A batch where a point's search meets a pose beyond the force table (the NumPy path asks
Magpylib or the point dipoles there), or whose slaves are tilted beyond it, is left to
``solve.ride``: the compiled search, those points searched again by NumPy, NumPy's contact
forces (:func:`.compiled_finite.finite_search`).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from . import compiled_finite, compiled_table
from . import compiled_flat as flat
from . import compiled_lanes as lockstep
from . import compiled_points as points
from .compiled import FINITE, compile_loop, frozen, point_function, use_compiled
from .compiled_finite_lanes import PARALLEL
from .compiled_flat import (
    SEARCH_ROWS,
    SLAVE_ROWS,
    _gamma_group,
    design_plan,
    gravity_rows,
    layout,
)
from .compiled_flat import _column as column
from .compiled_lanes import ALIGNED, FALLBACK, INPUTS, INSIDE, LANES, PLANE, SOURCE_ROWS, UNIT_LOW
from .params import Params

__all__ = ["solve_flat_finite"]

_KERNEL = None
_SEARCH = _ADVANCE = _AT_ROOT = _TRACK = None
_INPUTS = _FILL = _PAD = _LANES = _RESULT = None


def finite_inputs(sources, r0, r1, r2, r3, r4, r5):
    """A point's numbers: its rows ``r0``-``r5`` of the ``sources`` (:func:`_solve`), the
    flat track there (Eq. 4-7; ``flat_track``, ``planar_slave_pose``), its tilt's spline
    plane (its number, -1: beyond the table), the one-point search's inputs ``p``
    (:data:`.compiled_finite.KEYS`) and the lanes' (:data:`.compiled_lanes.FINITE_KEYS`,
    the weight turned into the slave's frame as :func:`.compiled_finite.search_point` does);
    SI."""
    dn, t, gx, gy, travel, g, x0, y0, aligned, half = _TRACK(sources, r0, r1, r2, r3, r4)
    sin_phi, cos_phi, cos_back, sin_back = g[5], g[6], g[7], g[8]
    plane = int(g[9])
    mr, mf, w_slave = dn[2], dn[3], dn[4]
    # the search (PointEvaluator's inputs, compiled_finite.KEYS)
    cg, sg = g[1], g[2]
    p = (x0, y0, cg, sg, -sin_phi, cos_phi, cos_back, sin_back, w_slave * gx,
         w_slave * gy, dn[6], dn[7], mr * mf, aligned, half, 1.0)  # fmt: skip
    # the weight in the slave frame and its moment (compiled_finite.search_point)
    c, sn = cos_back, sin_back
    wx = c * p[8] - sn * p[9]
    wy = sn * p[8] + c * p[9]
    torque_g = dn[6] * wy - dn[7] * wx
    lane = (p[12], x0, y0, cg, sg, p[4], cos_phi, c, sn, wx, wy, torque_g)
    return plane, x0, y0, aligned, half, p, lane


def _solve(
    sources, search_alts, slave_alts, strides, shape, masters, slaves, mu0, torque_limit,
    ramp, parallel, planes, k, inside, lane_planes, lane_k, patterns, offsets, order, xtol_m,
    maxiter, codes, counter, at, values, have, lanes, state, lane_values, out, flags,
    converged, iterations,
):  # fmt: skip
    """Per point: the flat track (Eq. 4-7), the search, the contact forces (Eq. 4-13, 19),
    the flags (Eq. 20) and the clearances, in the NumPy path's order, the searches of
    :data:`.compiled_lanes.LANES` points at a time side by side; the arguments as
    :func:`.compiled_flat`'s loop's, the ramp angle's group with a tenth column, the slave
    tilt's plane of the spline ``planes`` (its number as a float), ``k`` the table's numbers
    (:data:`.compiled_table.CONSTANTS`), and for the lanes the planes flat (``lane_planes``:
    each cell's 48 coefficients in a row) and ``k`` with ``parallel`` after it (``lane_k``);
    ``inside`` (an output) false where the search met a pose beyond the table
    (the loop then stops: the NumPy path solves the batch)."""
    n = flags.shape[0]
    for start in range(0, n, LANES):
        count = min(LANES, n - start)
        for l in range(count):  # the points' inputs into the lanes, their rows kept
            for j in range(6):
                state[SOURCE_ROWS + j * LANES + l] = at[j]
            plane, x0, y0, aligned, half, p, lane = _INPUTS(
                sources, at[0], at[1], at[2], at[3], at[4], at[5])  # fmt: skip
            if plane < 0:  # tilted beyond the table
                inside[start + l] = False
                return
            dn = sources[0][at[0]]
            _FILL(lanes, state, l, lane, at[0], dn[SEARCH_ROWS:SLAVE_ROWS],
                  search_alts[at[0]], aligned, half, 1.0)  # fmt: skip
            lanes[PLANE + l] = plane
            _ADVANCE(counter, at, strides, shape)
        _PAD(lanes, state, count)
        _LANES(FINITE, count, lanes, state, lane_values, have, patterns, offsets, order, xtol_m,
               maxiter, 0.0, 0.0, lane_planes, lane_k)  # fmt: skip
        for l in range(count):
            i = start + l
            row = SOURCE_ROWS + l
            r = (state[row], state[row + LANES], state[row + 2 * LANES], state[row + 3 * LANES],
                 state[row + 4 * LANES], state[row + 5 * LANES])  # fmt: skip
            # the track's numbers as the lane holds them (finite_inputs)
            x0, y0 = lanes[INPUTS + LANES + l], lanes[INPUTS + 2 * LANES + l]
            aligned = lanes[ALIGNED + l]
            if state[FALLBACK + l] == 0:  # the lane's result (compiled_finite.search_point's)
                q, found, done, steps = _RESULT(lanes, l)  # found: a bracket
                ok_root, fx, fy, tau_f, tau_r = _AT_ROOT(
                    x0 + q * lanes[INPUTS + 3 * LANES + l], y0 - q * lanes[INPUTS + 4 * LANES + l],
                    lanes[INPUTS + 5 * LANES + l], lanes[INPUTS + 6 * LANES + l],
                    lanes[UNIT_LOW + l], lanes[UNIT_LOW + LANES + l],
                    lanes[UNIT_LOW + 2 * LANES + l], True, lanes[INPUTS + l],
                    planes[int(lanes[PLANE + l])], k, parallel,
                )  # fmt: skip
                ok = lanes[INSIDE + l] != 0.0 and ok_root
            else:  # no bracket in the lanes' grid: the one-point search
                plane, x0, y0, aligned, half, p, lane = _INPUTS(
                    sources, r[0], r[1], r[2], r[3], r[4], r[5])  # fmt: skip
                q, found, done, steps, ok, fx, fy, tau_f, tau_r = _SEARCH(
                    p, sources[0][r[0]][SEARCH_ROWS:SLAVE_ROWS], search_alts[r[0]],
                    planes[plane], k, parallel, patterns, offsets, order, xtol_m, maxiter,
                    values, have,
                )  # fmt: skip
            if not ok:  # the NumPy path solves the batch
                inside[i] = False
                return
            _FINISH(i, q, found, done, steps, sources, r, x0, y0, aligned, slave_alts[r[0]],
                    masters, slaves, torque_limit, ramp, parallel, patterns, codes, out, flags,
                    converged, iterations, fx, fy, tau_f, tau_r)  # fmt: skip


_FINISH = None


def _kernel():
    global _KERNEL, _SEARCH, _ADVANCE, _AT_ROOT, _TRACK
    global _INPUTS, _FILL, _PAD, _LANES, _RESULT, _FINISH
    if _KERNEL is None:
        from numba import types  # noqa: PLC0415 - optional, and slow to import

        points.point_functions()  # the loop calls them: globals when it compiles
        compiled_finite.point_functions()
        _SEARCH, _AT_ROOT = compiled_finite._POINT, compiled_finite._AT_ROOT
        _ADVANCE = points._ADVANCE
        _FILL, _PAD, _LANES = lockstep._FILL, lockstep._PAD, lockstep._LANES
        _RESULT = lockstep._RESULT
        flat.point_functions()
        _TRACK = flat._TRACK
        _FINISH = flat._POINT_FINISH  # the point dipoles' finish, given the interaction
        _INPUTS = point_function(finite_inputs, inline=True)
        f8, i8, b1 = types.float64, types.int64, types.boolean

        def ro(ndim, dtype=f8):
            return types.Array(dtype, ndim, "C", readonly=True)

        signature = types.void(
            types.UniTuple(ro(2), 6), ro(3), ro(3), ro(2, i8), ro(1, i8), i8, i8, f8, f8,
            b1, b1, ro(4), ro(1), types.Array(b1, 1, "C"), ro(1), ro(1), ro(2), ro(1),
            ro(1, i8), f8, i8, ro(1, i8), *points.scratch_and_outputs(types),
        )  # fmt: skip
        _KERNEL = compile_loop(_solve, signature, "flat solve, finite magnets")
    return _KERNEL


def solve_flat_finite(params: Params, thickness, theta, travel, ramp_angle, ramp_length):
    """:func:`~.solve.solve_flat` (Eq. 4-13, 19-20) with finite magnets in one compiled loop,
    the same numbers to rounding (SI: thickness, travel and ramp length in m, angles in rad;
    the :class:`~.result.Equilibrium` in N, m, N·m); None where it does not apply (another
    magnetic model, not :func:`.compiled.use_compiled`, more than
    :data:`.compiled_finite.MAX_TILTS` slave tilts, a pose beyond the table), and
    ``solve.ride`` solves."""
    finite = sys.modules.get("upsidedown.magnetics.finite.model")
    model = params.magnetic_model
    if finite is None or type(model) is not finite.FiniteMagnetModel:
        return None
    t, th, travel, gamma, length = (np.asarray(a, dtype=float) for a in (
        thickness, theta, travel, ramp_angle, ramp_length))  # fmt: skip
    plan = design_plan(params)
    shape, strides, shape_array = layout(
        (plan.shape, t.shape, th.shape, travel.shape, gamma.shape, length.shape)
    )
    if not use_compiled(math.prod(shape)):
        return None
    group, ramp, parallel = _gamma_group(gamma)
    # the slave's tilt (ForceTable.coordinates' delta), one spline plane per distinct value
    tilt = ((group[:, 4] - np.pi) + np.pi) % (2 * np.pi) - np.pi
    covered = np.abs(tilt) <= model.table.spec.delta_max_rad
    tilts = np.unique(tilt[covered])
    if tilts.size > compiled_finite.MAX_TILTS or not covered.all():
        return None
    planes = frozen(np.stack([model.table.spline.plane(float(v)) for v in tilts]))
    number = np.searchsorted(tilts, tilt).astype(float)
    group = frozen(np.ascontiguousarray(np.column_stack([group, number])))
    sources = (plan.numbers, column(t), gravity_rows(th), column(travel), group, column(length))
    inside = np.ones(max(math.prod(shape), 1), dtype=bool)
    k = compiled_table.constants(model)
    # the lanes' copies: the planes as rows of 48 coefficients, and k with parallel after it
    lane_planes = frozen(planes.reshape(-1))
    lane_k = frozen(np.append(k, 1.0 if parallel else 0.0))
    assert lane_k.size == PARALLEL + 1
    arguments = (sources, plan.search_alts, plan.slave_alts, strides, shape_array, plan.masters,
                 plan.slaves, plan.mu0, plan.torque_limit, ramp, parallel, planes, k, inside,
                 lane_planes, lane_k)  # fmt: skip
    solved = points.run_loop(_kernel(), arguments, shape, len(sources))
    return solved if inside.all() else None
