"""The stable slave equilibrium with finite magnets on a flat sheet, compiled (Numba).

With finite magnets the NumPy path's search (:func:`.roots.find_equilibrium` through
:class:`.evaluators.PointEvaluator`) spends most of its time in the force table's
interpolation (:meth:`~upsidedown.magnetics.finite.FiniteMagnetModel.interaction`): some
forty NumPy calls an evaluation, a dozen evaluations a point. :func:`finite_search` runs the
same search (the grid visited outwards from the aligned pose, the hump search, the Illinois
iteration; docs/model.md, "Numerical method") as one loop over the points, and in it the
finite model's interaction term by term in the NumPy path's order: the point dipoles of unit
moments (Eq. 1-3), the table's coordinates and the cubic spline's correction of the slave's
tilt (docs/model.md, "Finite magnets"), the touching bodies (NaN), the moments in use.

It covers the poses inside the table. A point whose search meets a pose the table does not
cover (closer than the table's inner boundary, where the NumPy path asks Magpylib directly,
or outside its angles, where it falls back to the point dipoles), or whose slave is tilted
beyond the table, is searched again by the NumPy path, so every point's result is the NumPy
path's. The compiled arctangent, logarithm and sums round differently from NumPy's (SIMD)
ones in the last bit, so the results agree to rounding, not bit for bit: positions within
1e-12 m, forces within 1e-9 of their size (``tests/consistency/test_compiled_finite.py``).

It runs where the point dipoles' compiled search does (:func:`.compiled.use_compiled`), for
batches of up to :data:`MAX_TILTS` slave tilts (ramp angles); the others take the NumPy path.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from . import compiled_table
from .compiled import (
    _grid,
    by_design,
    compile_loop,
    frozen,
    point_function,
    point_lines,
    use_compiled,
)
from .evaluators import PointEvaluator, design_blocks
from .roots import EquilibriumSearch, search_equilibrium

__all__ = ["MAX_TILTS", "KEYS", "finite_search", "point_functions", "search_point"]

#: The distinct slave tilts (ramp angles) a compiled batch may have: one spline plane each.
MAX_TILTS = 8

#: The per-point inputs of the search, in the order the loop reads them: the flat track
#: (``x0 + q dx``, ``y0 - q dy``), the slave's unit moment ``(-sin phi, cos phi)``, the turn
#: into its frame ``(cos -phi, sin -phi)``, its weight's components in the master frame (N),
#: its centre of mass (m), the product of the moments (A²·m⁴), the search window.
KEYS = ("x0", "y0", "dx", "dy", "tx", "ty", "c", "sn", "gx", "gy", "com_x", "com_y",
        "scale", "aligned", "half", "length_per_q")  # fmt: skip

_KERNEL = None
_UNIT = _POINT = _AT_ROOT = None  # the per-point functions, compiled (set before the loop)


def search_point(p, rows, alts, plane, k, parallel, patterns, offsets, order, xtol_m, maxiter,
                 values, have):  # fmt: skip
    """One point's search of :func:`.roots.find_equilibrium` (the root of ``F_eps_f``, Eq. 10;
    docs/model.md, "Numerical method") with finite magnets on a flat sheet: ``p`` the
    numbers of :data:`KEYS`, ``rows`` (9) and ``alts`` (3, 9) its design's slave blocks
    (:func:`.evaluators.design_blocks`), ``plane`` and ``k`` as
    :func:`.compiled_table.unit_point`'s; ``values`` and ``have`` scratch of the grid's
    length. Returns
    ``(position, found, converged, iterations, inside, fx, fy, tau_f, tau_r)``: the
    interaction (N, N·m) at the position found (at the aligned pose where none is), and
    ``inside`` false where a pose the search visited is not in the table (the point's
    results are then not used)."""
    x0, y0, dx, dy, tx, ty, c, sn = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    gx, gy, cx, cy, scale = p[8], p[9], p[10], p[11], p[12]
    centre_q, window, length_per_q = p[13], p[14], p[15]
    # the weight in the slave frame and its moment (PointEvaluator.__call__)
    wx = c * gx - sn * gy
    wy = sn * gx + c * gy
    tg = cx * wy - cy * wx
    grid = offsets.shape[0]
    ratio = (math.sqrt(5.0) - 1.0) / 2.0

    def virtual(q):
        # F_eps_f at q (PointEvaluator.__call__, coulomb_points), whether q is in the table,
        # and the interaction of unit moments there
        ux, uy, ut, inside = _UNIT(x0 + q * dx, y0 - q * dy, tx, ty, plane, k, parallel)
        fx, fy, tau = ux * scale, uy * scale, ut * scale
        mfx = c * fx - sn * fy
        mfy = sn * fx + c * fy
        torque = tau + tg
        bx = mfx + wx
        by = mfy + wy
        f = -(rows[6] * bx + rows[7] * by + rows[8] * torque)
        n0 = -(rows[0] * bx + rows[1] * by + rows[2] * torque)
        n1 = -(rows[3] * bx + rows[4] * by + rows[5] * torque)
        if n0 < 0 or n1 < 0:
            for j in range(patterns.shape[0]):
                m0 = -(alts[j, 0] * bx + alts[j, 1] * by + alts[j, 2] * torque)
                m1 = -(alts[j, 3] * bx + alts[j, 4] * by + alts[j, 5] * torque)
                fj = -(alts[j, 6] * bx + alts[j, 7] * by + alts[j, 8] * torque)
                if patterns[j, 0] * m0 >= 0 and patterns[j, 1] * m1 >= 0:
                    return fj, inside, ux, uy, ut
        return f, inside, ux, uy, ut

    inside = True
    # ---- the grid outwards from the aligned pose; the first bracket met is the NumPy path's
    have[:] = False
    bracket = -1
    for g in range(order.shape[0]):
        j = order[g]
        for jj in (j, j + 1):
            if not have[jj]:
                values[jj], ok, _, _, _ = virtual(centre_q + window * offsets[jj])
                inside = inside and ok
                have[jj] = True
        if values[j] > 0 and values[j + 1] <= 0:
            bracket = j
            break
    found = bracket >= 0
    kk = bracket if found else 0
    lo = centre_q + window * offsets[kk]
    hi = centre_q + window * offsets[min(kk + 1, grid - 1)] if found else lo
    f_lo = values[kk] if found else 0.0
    f_hi = values[kk + 1] if found else 0.0
    # ---- a hump above zero between grid positions (roots.hump_brackets)
    if not found:
        top_k = 1  # np.argmax over the inner positions: the first maximum, or NaN
        for j in range(1, grid - 1):
            if values[j] != values[j]:
                top_k = j
                break
            if values[j] > values[top_k]:
                top_k = j
        top = values[top_k]
        if top <= 0 and top >= values[top_k - 1] and top >= values[top_k + 1]:
            a = centre_q + window * offsets[top_k - 1]
            b = centre_q + window * offsets[top_k + 1]
            x1, x2 = b - ratio * (b - a), a + ratio * (b - a)
            f1, ok1, _, _, _ = virtual(x1)
            f2, ok2, _, _, _ = virtual(x2)
            inside = inside and ok1 and ok2
            best_x = x1 if f1 > f2 else x2
            best_f = np.nan if (f1 != f1 or f2 != f2) else max(f1, f2)
            tol = 1e-9 / length_per_q
            active = best_f <= 0 and b - a > tol
            for _ in range(60):
                if not active:
                    break
                left = f1 > f2
                na, nb = (a, x2) if left else (x1, b)
                keep_x, keep_f = (x1, f1) if left else (x2, f2)
                new_x = nb - ratio * (nb - na) if left else na + ratio * (nb - na)
                new_f, ok, _, _, _ = virtual(new_x)
                inside = inside and ok
                a, b = na, nb
                x1, f1 = (new_x, new_f) if left else (keep_x, keep_f)
                x2, f2 = (keep_x, keep_f) if left else (new_x, new_f)
                if new_f > best_f:
                    best_x, best_f = new_x, new_f
                active = best_f <= 0 and nb - na > tol
            if best_f > 0:
                lo, f_lo = best_x, best_f
                hi, f_hi = centre_q + window * offsets[top_k + 1], values[top_k + 1]
                found = True
    # ---- Illinois (roots.illinois, one point)
    xtol = xtol_m / length_per_q
    a, b, fa, fb = lo, hi, f_lo, f_hi
    ta, tb = fa, fb
    steps = 0
    done = abs(b - a) <= xtol or fb == 0 or not np.isfinite(fa) or not np.isfinite(fb)
    side = 0
    # the unit interaction at the ends, once the iteration has put a point there (NaN: not)
    at_a = at_b = (np.nan, np.nan, np.nan)
    if not done:
        for _ in range(maxiter):
            cc = (a * fb - b * fa) / (fb - fa)
            if not np.isfinite(cc) or cc <= min(a, b) or cc >= max(a, b):
                cc = 0.5 * (a + b)
            fc, ok, ux, uy, ut = virtual(cc)
            inside = inside and ok
            steps += 1
            # the end whose sign fc shares is replaced, the other's value halved if it was
            # kept twice (written as selects: the sign is a coin toss)
            same = np.sign(fc) == np.sign(fa)
            at_a = (ux, uy, ut) if same else at_a
            at_b = at_b if same else (ux, uy, ut)
            kept_a = fa * 0.5 if side == 1 else fa
            kept_b = fb * 0.5 if side == -1 else fb
            fa, fb = (fc if same else kept_a), (kept_b if same else fc)
            ta, tb = (fc if same else ta), (tb if same else fc)
            a, b = (cc if same else a), (b if same else cc)
            side = -1 if same else 1
            if abs(b - a) <= xtol or fc == 0:
                done = True
                break
    take_a = abs(ta) < abs(tb)
    root = a if take_a else b
    position = root if found else np.nan
    # ---- the interaction at the position (the aligned pose where there is none): kept from
    # the iteration where it put the root, else evaluated
    q = position if found else centre_q
    fx, fy, tf = at_a if take_a else at_b
    ok, fx, fy, tf, tau_r = _AT_ROOT(x0 + q * dx, y0 - q * dy, tx, ty, fx, fy, tf, found,
                                     scale, plane, k, parallel)  # fmt: skip
    return position, found, done and found, steps, inside and ok, fx, fy, tf, tau_r


def root_interaction(rx, ry, tx, ty, fx, fy, tf, found, scale, plane, k, parallel):
    """The interaction at the slave's position found (its magnet at ``(rx, ry)``, m; the
    aligned pose where none was found): ``(inside, fx, fy, tau_f, tau_r)``, N and N·m, the
    moments' product ``scale`` in use (docs/model.md, "Finite magnets"). ``fx, fy, tf`` are
    the unit moments' interaction the search kept there, NaN where it kept none; then it is
    evaluated (:func:`.compiled_table.unit_point`, whose ``inside`` this returns, else
    true)."""
    ok = True
    if not found or fx != fx:
        fx, fy, tf, ok = _UNIT(rx, ry, tx, ty, plane, k, parallel)
    tau_r = -tf - (rx * fy - ry * fx)
    return ok, fx * scale, fy * scale, tf * scale, tau_r * scale


def _search(d, plane_of, rows, alts, design, planes, k, parallel, patterns, offsets, order,
            xtol_m, maxiter, values, have, position, found, converged, iterations, forces,
            inside):  # fmt: skip
    """Per point ``i``: :func:`search_point` on the lines ``d`` (:data:`KEYS`), its tilt's
    plane ``planes[plane_of[i]]`` (-1: beyond the table, not searched) and its design's blocks
    ``rows[design[i]]``, ``alts[design[i]]``; writes the outputs (``forces`` ``(4, n)``)."""
    for i in range(position.shape[0]):
        t = plane_of[i]
        if t < 0:
            inside[i] = False
            continue
        p = (d[0][i], d[1][i], d[2][i], d[3][i], d[4][i], d[5][i], d[6][i], d[7][i], d[8][i],
             d[9][i], d[10][i], d[11][i], d[12][i], d[13][i], d[14][i], d[15][i])  # fmt: skip
        r = design[i]
        (position[i], found[i], converged[i], iterations[i], inside[i], forces[0, i],
         forces[1, i], forces[2, i], forces[3, i]) = _POINT(
            p, rows[r], alts[r], planes[t], k, parallel, patterns, offsets, order, xtol_m,
            maxiter, values, have,
        )  # fmt: skip


def point_functions():
    """Compile (once a process) the per-point functions the loops call (not cached on their
    own: :func:`.compiled.point_functions`); :func:`search_point` is ``_POINT``."""
    global _UNIT, _POINT, _AT_ROOT
    if _POINT is None:
        compiled_table.point_functions()
        _UNIT = compiled_table._UNIT
        _AT_ROOT = point_function(root_interaction, inline=True)
        _POINT = point_function(search_point)


def _kernel():
    global _KERNEL
    if _KERNEL is None:
        from numba import types  # noqa: PLC0415 - optional, and slow to import

        point_functions()
        f8, i8, b1 = types.float64, types.int64, types.boolean

        def ro(ndim, dtype=f8, layout="A"):
            return types.Array(dtype, ndim, layout, readonly=True)

        def rw(ndim, dtype=f8):
            return types.Array(dtype, ndim, "C")

        signature = types.void(
            types.UniTuple(ro(1), len(KEYS)), ro(1, i8), ro(2, f8, "C"), ro(3, f8, "C"),
            ro(1, i8), ro(4, f8, "C"), ro(1, f8, "C"), b1, ro(2), ro(1), ro(1, i8), f8, i8,
            rw(1), rw(1, b1), rw(1), rw(1, b1), rw(1, b1), rw(1, i8), rw(2), rw(1, b1),
        )  # fmt: skip
        _KERNEL = compile_loop(_search, signature, "finite-magnet search")
    return _KERNEL


class _Subset:
    """The evaluator ``ev`` (:class:`.evaluators.PointEvaluator`) restricted to the points
    ``index`` of its batch, for :func:`.roots.search_equilibrium`."""

    def __init__(self, ev: PointEvaluator, index: np.ndarray):
        self.ev, self.index = ev, index
        self.size = index.size
        self.shape = (index.size,)
        self.aligned_values = ev.aligned_values[index]

    def full(self, key: str) -> np.ndarray:
        return self.ev.full(key)[self.index]

    def __call__(self, q, idx=None):
        return self.ev(q, self.index if idx is None else self.index[idx])


def finite_search(solver, grid_points: int = 25, xtol_m: float = 1e-12):
    """:func:`.roots.find_equilibrium` with finite magnets on a flat sheet, compiled, and the
    interaction at the position found (the aligned pose where there is none):
    ``(EquilibriumSearch, (fx, fy, tau_f, tau_r))``, arrays of the batch's shape (m; N, N·m;
    docs/model.md, "Numerical method"); None where it does not apply (another magnetic model,
    a bent sheet, more than :data:`MAX_TILTS` tilts, or not :func:`.compiled.use_compiled`),
    and the NumPy path searches."""
    finite = sys.modules.get("upsidedown.magnetics.finite.model")
    model, track = solver.magnets, solver.track
    if finite is None or type(model) is not finite.FiniteMagnetModel or track.is_angle:
        return None
    p, d = solver.p, track.pose_data
    weight = p.slave.mass * p.gravity
    phi = np.asarray(d["phi"], dtype=float)
    values = {
        "x0": d["x0"], "y0": d["y0"], "dx": d["dx"], "dy": d["dy"], "tx": -np.sin(phi),
        "ty": np.cos(phi), "c": np.cos(-phi), "sn": np.sin(-phi), "gx": weight * solver.gx,
        "gy": weight * solver.gy, "com_x": p.slave.com_x, "com_y": p.slave.com_y,
        "scale": model.master_moment * model.slave_moment, "aligned": track.aligned,
        "half": track.half_window, "length_per_q": track.length_per_q,
    }  # fmt: skip
    values = {key: np.asarray(value, dtype=float) for key, value in values.items()}
    shape = np.broadcast_shapes(solver.slave_inv.shape[:-2], *(v.shape for v in values.values()))
    n = math.prod(shape)
    if not use_compiled(n):
        return None
    # the slave's tilt (ForceTable.coordinates' delta), one spline plane per distinct value
    spec = model.table.spec
    tilt = ((phi - np.pi) + np.pi) % (2 * np.pi) - np.pi
    tilts = np.unique(tilt[np.abs(tilt) <= spec.delta_max_rad])
    if tilts.size > MAX_TILTS:
        return None
    spline = model.table.spline
    planes = np.stack([spline.plane(float(t)) for t in tilts]) if tilts.size else np.zeros(
        (1, 1, 3, 16))  # fmt: skip
    plane_of = np.where(np.abs(tilt) <= spec.delta_max_rad, np.searchsorted(tilts, tilt), -1)
    plane_of = frozen(np.broadcast_to(plane_of.astype(np.int64), shape).reshape(n))
    lines = point_lines(values, KEYS, shape)
    pressed, alternatives = design_blocks(solver)
    design, (rows, alts) = by_design(shape, (pressed, 1), (alternatives, 2))
    offsets, order = _grid(grid_points)
    position, forces = np.empty(n), np.empty((4, n))
    found, converged, inside = (np.empty(n, dtype=bool) for _ in range(3))
    iterations = np.empty(n, dtype=np.int64)
    patterns = frozen(np.array([[-1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]]))
    parallel = bool((phi == np.pi).all())
    _kernel()(
        lines, plane_of, rows, alts, design, frozen(np.ascontiguousarray(planes)),
        compiled_table.constants(model), parallel, patterns, offsets, order, float(xtol_m), 100,
        np.empty(grid_points), np.zeros(grid_points, dtype=bool), position, found, converged,
        iterations, forces, inside,
    )  # fmt: skip
    outside = np.flatnonzero(~inside)
    if outside.size:  # the NumPy path's search and interaction for these points
        ev = PointEvaluator(solver)
        again = search_equilibrium(_Subset(ev, outside), grid_points, xtol_m)
        position[outside], found[outside] = again.position, again.found
        converged[outside], iterations[outside] = again.converged, again.iterations
        q = np.where(found[outside], position[outside], ev.full("aligned")[outside])
        pose = [
            np.broadcast_to(a, (n,))[outside]
            for a in (ev.v["x0"], ev.v["y0"], ev.v["dx"], ev.v["dy"])
        ]
        qx, qy = pose[0] + q * pose[2], pose[1] - q * pose[3]
        turn = np.broadcast_to(ev.v["phi"], (n,))[outside]
        forces[:, outside] = ev.model.take(outside, (n,)).interaction(qx, qy, turn)
    search = EquilibriumSearch(*(a.reshape(shape) for a in (position, found, converged,
                                                            iterations)))  # fmt: skip
    return search, tuple(f.reshape(shape) for f in forces)
