"""The stable slave equilibrium, every point of a batch at once (bracketing and Illinois).

The stable equilibrium ``q_eq`` (``F_eps_f = 0`` with ``dF_eps_f/dq < 0``, the root nearest the
aligned pose) is bracketed on a grid and refined with a vectorised Illinois (regula falsi)
iteration, every point to the same tolerance (docs/model.md, "Numerical method").
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .balances import Balances
from .compiled import dipole_search, use_compiled
from .evaluators import DipoleKernel, evaluator_for

__all__ = [
    "RootResult",
    "illinois",
    "EquilibriumSearch",
    "find_equilibrium",
    "search_equilibrium",
    "hump_brackets",
]

Array = NDArray[np.float64]


class RootResult(NamedTuple):
    """What :func:`illinois` found, arrays of the batch shape (units of ``x`` and of ``fun``)."""

    root: Array  # the end of the final bracket with the smaller residual
    f_root: Array  # the residual there
    converged: NDArray[np.bool_]  # the bracket narrowed to xtol (or the residual is 0)
    iterations: NDArray[np.int64]  # function evaluations the point took


def illinois(
    fun,
    lo: Array,
    hi: Array,
    f_lo: Array,
    f_hi: Array,
    xtol: Array,
    maxiter=100,
    *,
    indexed: bool = False,
) -> RootResult:
    """Vectorised Illinois (modified regula falsi) on brackets ``[lo, hi]`` (docs/model.md,
    "Numerical method").

    ``f_lo`` and ``f_hi`` must have opposite signs (or be zero) where ``valid``; every point
    iterates until its bracket is narrower than its ``xtol`` or the residual is exactly zero.
    Only the points still iterating are updated (and, with ``indexed``, evaluated), so the
    cost follows the mean number of iterations, not the worst point's.

    Parameters
    ----------
    fun : callable
        ``fun(x)`` with ``x`` of the batch shape, returning the residual at every point; with
        ``indexed=True`` instead ``fun(x, index)``, ``x`` the 1-D positions of the points
        still iterating and ``index`` their flat (C-order) indices into the batch.
    lo, hi, f_lo, f_hi, xtol : arrays broadcasting to the batch shape
        Bracket ends, residuals there, and the bracket width at which a point is done (units
        of ``x``).
    maxiter : int

    Returns a :class:`RootResult` ``(root, f_root, converged, iterations)``, arrays of the
    batch shape: ``root`` is the end of the final bracket with the smaller residual ``f_root``.
    """
    shape = np.broadcast_shapes(*(np.shape(v) for v in (lo, hi, f_lo, f_hi, xtol)))
    a, b, fa, fb, tol = (
        np.array(np.broadcast_to(np.asarray(v, dtype=float), shape)).ravel()
        for v in (lo, hi, f_lo, f_hi, xtol)
    )
    ta, tb = fa.copy(), fb.copy()  # true residuals at the ends (fa, fb get halved)
    iterations = np.zeros(a.shape, dtype=np.int64)
    done = (np.abs(b - a) <= tol) | (fb == 0) | ~np.isfinite(fa) | ~np.isfinite(fb)
    act = np.flatnonzero(~done)
    A, B, FA, FB, TA, TB, TOL = (v[act] for v in (a, b, fa, fb, ta, tb, tol))
    side = np.zeros(act.shape, dtype=np.int8)  # which end was kept last time (Illinois rule)

    def store(sel):
        k = act[sel]
        a[k], b[k], ta[k], tb[k] = A[sel], B[sel], TA[sel], TB[sel]
        return k

    for _ in range(maxiter):
        if act.size == 0:
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            c = (A * FB - B * FA) / (FB - FA)
        bad = ~np.isfinite(c) | (c <= np.minimum(A, B)) | (c >= np.maximum(A, B))
        c = np.where(bad, 0.5 * (A + B), c)
        if indexed:
            fc = np.asarray(fun(c, act), dtype=float)
        else:
            full = b.copy()
            full[act] = c
            fc = np.broadcast_to(np.asarray(fun(full.reshape(shape)), dtype=float), shape)
            fc = fc.ravel()[act]
        iterations[act] += 1
        same_as_a = np.sign(fc) == np.sign(FA)
        # replace the end whose sign fc shares; halve the other end's value if it was kept twice
        FA, FB = (
            np.where(same_as_a, fc, np.where(side == 1, FA * 0.5, FA)),
            np.where(same_as_a, np.where(side == -1, FB * 0.5, FB), fc),
        )
        TA = np.where(same_as_a, fc, TA)
        TB = np.where(same_as_a, TB, fc)
        A = np.where(same_as_a, c, A)
        B = np.where(same_as_a, B, c)
        side = np.where(same_as_a, -1, 1).astype(np.int8)
        finished = (np.abs(B - A) <= TOL) | (fc == 0)
        if finished.any():
            done[store(finished)] = True
            keep = ~finished
            act, A, B, FA, FB, TA, TB, TOL, side = (
                v[keep] for v in (act, A, B, FA, FB, TA, TB, TOL, side)
            )
    store(np.ones(act.shape, dtype=bool))  # points out of iterations: their last bracket
    take_a = np.abs(ta) < np.abs(tb)
    root = np.where(take_a, a, b).reshape(shape)
    f_root = np.where(take_a, ta, tb).reshape(shape)
    return RootResult(root, f_root, done.reshape(shape), iterations.reshape(shape))


def hump_brackets(ev, todo, values, aligned, half, offsets, length_per_q, lo, hi, f_lo, f_hi):
    """Stable roots the grid cannot see (docs/model.md, "Numerical method"): a hump of
    ``F_eps_f`` (N) that rises above zero between two grid positions (m or rad; the edge of the
    slave being left behind, where the stable and the unstable root are closer than the grid
    spacing).

    For the points ``todo`` without a grid bracket whose largest grid value is an interior
    local maximum at or below zero, maximise ``F_eps_f`` between its neighbours by golden
    section (to 1 nm); where the maximum ``q*`` is positive, ``[q*, next grid position]`` is a
    stable bracket. Writes ``lo, hi, f_lo, f_hi`` in place (flat arrays).
    """
    grid = np.stack([values[j][todo] for j in range(len(offsets))])  # (G, m)
    k = np.argmax(grid[1:-1], axis=0) + 1
    col = np.arange(todo.size)
    top, left, right = grid[k, col], grid[k - 1, col], grid[k + 1, col]
    hump = (top <= 0) & (top >= left) & (top >= right)
    pts, k = todo[hump], k[hump]
    if pts.size == 0:
        return
    a = aligned[pts] + half[pts] * offsets[k - 1]
    b = aligned[pts] + half[pts] * offsets[k + 1]
    f_right = values_at(values, k + 1, pts)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = b - ratio * (b - a), a + ratio * (b - a)
    f1, f2 = ev(x1, pts), ev(x2, pts)
    best_x, best_f = np.where(f1 > f2, x1, x2), np.maximum(f1, f2)
    tol = 1e-9 / length_per_q[pts]
    active = (best_f <= 0) & (b - a > tol)
    for _ in range(60):
        if not active.any():
            break
        idx = np.flatnonzero(active)
        left_wins = f1[idx] > f2[idx]
        # keep the better inner point; the new one mirrors it in the shrunken interval
        na = np.where(left_wins, a[idx], x1[idx])
        nb = np.where(left_wins, x2[idx], b[idx])
        keep_x = np.where(left_wins, x1[idx], x2[idx])
        keep_f = np.where(left_wins, f1[idx], f2[idx])
        new_x = np.where(left_wins, nb - ratio * (nb - na), na + ratio * (nb - na))
        new_f = ev(new_x, pts[idx])
        a[idx], b[idx] = na, nb
        x1[idx] = np.where(left_wins, new_x, keep_x)
        f1[idx] = np.where(left_wins, new_f, keep_f)
        x2[idx] = np.where(left_wins, keep_x, new_x)
        f2[idx] = np.where(left_wins, keep_f, new_f)
        better = new_f > best_f[idx]
        best_x[idx] = np.where(better, new_x, best_x[idx])
        best_f[idx] = np.where(better, new_f, best_f[idx])
        active[idx] = (best_f[idx] <= 0) & (nb - na > tol[idx])
    up = best_f > 0
    sel = pts[up]
    lo[sel], f_lo[sel] = best_x[up], best_f[up]
    hi[sel], f_hi[sel] = aligned[sel] + half[sel] * offsets[k[up] + 1], f_right[up]


def present(indices: NDArray[np.intp]) -> NDArray[np.intp]:
    """The distinct values of the non-negative ``indices``, ascending (``np.unique`` without
    its overhead on small batches)."""
    return np.flatnonzero(np.bincount(indices)) if indices.size else indices


def values_at(values: dict, j: NDArray[np.intp], pts: NDArray[np.intp]) -> Array:
    """``values[j[i]][pts[i]]`` for every i: grid values at per-point grid positions."""
    out = np.empty(pts.size)
    for jj in present(j):
        sel = j == jj
        out[sel] = values[int(jj)][pts[sel]]
    return out


class EquilibriumSearch(NamedTuple):
    """What :func:`find_equilibrium` found, arrays of the batch shape (SI: m or rad, N)."""

    position: Array  # q_eq: m on flat sheets, rad on a cylinder; NaN where none was found
    found: NDArray[np.bool_]  # a stable equilibrium exists
    converged: NDArray[np.bool_]  # found, and refined to the tolerance
    iterations: NDArray[np.int64]  # Illinois steps


def find_equilibrium(
    solver: Balances, grid_points: int = 25, xtol_m: float = 1e-12
) -> EquilibriumSearch:
    """Stable root of ``F_eps_f`` (Eq. 10; N) nearest the aligned pose, every point of the batch
    at once (docs/model.md, "Numerical method").

    The search window (``aligned +- half_window``) is cut into ``grid_points - 1`` intervals;
    a point's bracket is the interval with ``F_eps_f`` going from > 0 to <= 0 whose centre is
    nearest the aligned pose (the lower one of two equally near). The intervals are visited
    outwards from the centre and each point stops at its first bracket, so a point evaluates
    ``F_eps_f`` at 3 grid positions when its root is near the aligned pose, and at all of them
    only when it has none; those points are then searched for a narrow hump above zero between
    grid positions (:func:`hump_brackets`). The bracket is refined with :func:`illinois`,
    evaluating only the points still iterating; ``xtol_m`` is its tolerance in metres of
    slave-magnet travel.
    """
    ev = evaluator_for(solver)
    shape, n = ev.shape, ev.size
    if isinstance(ev, DipoleKernel) and use_compiled(n):
        position, found, converged, iterations = dipole_search(ev, grid_points, xtol_m)
        return EquilibriumSearch(*(a.reshape(shape) for a in (position, found, converged,
                                                              iterations)))  # fmt: skip
    return search_equilibrium(ev, grid_points, xtol_m)


def search_equilibrium(ev, grid_points: int = 25, xtol_m: float = 1e-12) -> EquilibriumSearch:
    """:func:`find_equilibrium` (the NumPy path) on an evaluator ``ev`` of ``F_eps_f`` (N) over
    a batch (:mod:`.evaluators`: ``ev(q, index)``, ``ev.full(key)``, ``ev.shape``,
    ``ev.size``; ``aligned_values``, if it has them). Each point's search depends on its own
    values only, so an evaluator of a subset of a batch gives those points' results to the
    last bit (docs/model.md, "Numerical method")."""
    shape, n = ev.shape, ev.size
    aligned, half = ev.full("aligned"), ev.full("half")
    offsets = np.linspace(-1.0, 1.0, grid_points)
    centre = grid_points // 2
    distance = np.abs(np.arange(grid_points - 1) + 0.5 - centre)
    bracket = np.full(n, -1, dtype=np.intp)  # chosen interval per point, -1: none yet
    todo = np.arange(n)
    values: dict[int, Array] = {}  # F_eps_f at grid point j (valid where it was evaluated)
    for d in sorted(set(distance.tolist())):
        if todo.size == 0:
            break
        group = np.flatnonzero(distance == d)  # ascending: the lower interval wins a tie
        for j in sorted({int(i) for i in group} | {int(i) + 1 for i in group}):
            if j in values:
                continue
            values[j] = np.empty(n)
            at_aligned = getattr(ev, "aligned_values", None)
            if at_aligned is not None and offsets[j] == 0.0:  # the centre: known already
                values[j][todo] = at_aligned[todo]
            else:
                values[j][todo] = ev(aligned[todo] + half[todo] * offsets[j], todo)
        for i in group:
            stable = (values[i][todo] > 0) & (values[i + 1][todo] <= 0)
            stable &= bracket[todo] < 0
            bracket[todo[stable]] = i
        todo = todo[bracket[todo] < 0]
    found = bracket >= 0
    k = np.where(found, bracket, 0)
    lo = aligned + half * offsets[k]
    hi = np.where(found, aligned + half * offsets[np.minimum(k + 1, grid_points - 1)], lo)
    f_lo = np.zeros(n)
    f_hi = np.zeros(n)
    for i in present(bracket[found]):
        sel = bracket == i
        f_lo[sel] = values[i][sel]
        f_hi[sel] = values[i + 1][sel]
    length_per_q = np.broadcast_to(ev.full("length_per_q"), (n,))
    if todo.size:
        hump_brackets(ev, todo, values, aligned, half, offsets, length_per_q, lo, hi, f_lo, f_hi)
        found |= f_lo > 0  # brackets found on a hump (f_lo stays 0 where there is none)
    xtol = xtol_m / length_per_q
    root, _, converged, iterations = illinois(ev, lo, hi, f_lo, f_hi, xtol, indexed=True)
    found = found.reshape(shape)
    return EquilibriumSearch(
        np.where(found, root.reshape(shape), np.nan),
        found,
        converged.reshape(shape) & found,
        iterations.reshape(shape),
    )
