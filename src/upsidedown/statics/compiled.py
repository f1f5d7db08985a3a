"""The stable slave equilibrium on flat sheets with point dipoles, compiled (Numba), point by point.

The same algorithm as :func:`.roots.find_equilibrium` with :class:`.evaluators.DipoleKernel`
(the grid visited outwards from the aligned pose, the hump search, the Illinois iteration;
docs/model.md, "Numerical method"), written as one loop over the points, each point's
arithmetic in the NumPy path's order, so that the results are the same to the last bit
(``tests/consistency/test_compiled_kernel.py`` compares them on random batches, failures
included). Only the flat sheet is compiled: it needs nothing but ``+ - * /`` and ``sqrt``,
which are exact in IEEE arithmetic; the cylinder's ``sin`` and ``cos`` are not guaranteed
to round as NumPy's do, so bent sheets keep the NumPy path.

Numba is optional (the ``fast`` extra). :func:`use_compiled` decides: the compiled loop runs
for batches of at least :data:`COMPILED_MIN_POINTS` points where Numba is installed (the
machine code is cached on disk, so only the first use on a machine compiles, a few seconds),
never for small batches (importing Numba alone takes longer than they do). The environment
variable :data:`KERNEL_VARIABLE` overrides it: ``numpy`` never, ``numba`` always.
"""

from __future__ import annotations

import importlib.util
import math
import os

import numpy as np

from .balances import SIGN_PATTERNS

__all__ = [
    "COMPILED_MIN_POINTS",
    "KERNEL_VARIABLE",
    "numba_available",
    "use_compiled",
    "flat_dipole_search",
]

#: Batches of at least this many points use the compiled loop (where Numba is installed).
COMPILED_MIN_POINTS = 20_000

#: ``numpy``: always the NumPy path; ``numba``: the compiled loop for every flat batch.
KERNEL_VARIABLE = "UPSIDEDOWN_KERNEL"

_KERNEL = None  # the compiled function, made on first use


def numba_available() -> bool:
    """Whether Numba can be imported (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def use_compiled(size: int) -> bool:
    """Whether a flat point-dipole batch of ``size`` points takes the compiled loop."""
    choice = os.environ.get(KERNEL_VARIABLE, "").strip().lower()
    if choice == "numpy":
        return False
    if choice not in ("", "numba"):
        raise ValueError(f"{KERNEL_VARIABLE}={choice!r}: expected 'numpy' or 'numba'")
    if choice == "" and size < COMPILED_MIN_POINTS:  # NumPy, without a search of sys.path
        return False
    if not numba_available():
        if choice == "numba":
            raise ModuleNotFoundError(
                f"{KERNEL_VARIABLE}=numba needs Numba: pip install 'upsidedown[fast]'"
            )
        return False
    return choice == "numba" or size >= COMPILED_MIN_POINTS


def _search(
    mr, x0, y0, dx, dy, tx, ty, c, sn, wx, wy, tg, rows, alts, aligned, half, length_per_q,
    mu0, patterns, offsets, order, group_end, xtol_m, maxiter,
    position, found, converged, iterations,
):  # fmt: skip
    """Per point ``i``: the search of :func:`.roots.find_equilibrium` (the arrays broadcast to
    the batch, 1-D; ``rows`` ``(n, 9)``, ``alts`` ``(n, 3, 9)``); writes the outputs."""
    n = position.shape[0]
    grid = offsets.shape[0]
    values = np.empty(grid)
    have = np.zeros(grid, dtype=np.bool_)
    k_force0 = 3 * mu0 / (4 * np.pi)
    k_field0 = mu0 / (4 * np.pi)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0

    def virtual(q, i):
        # F_eps_f at q for point i (DipoleKernel.__call__ on a flat sheet, coulomb_points)
        rx = x0[i] + q * dx[i]
        ry = y0[i] - q * dy[i]
        r2 = rx * rx + ry * ry
        dist = np.sqrt(r2)
        ux, uy = rx / dist, ry / dist
        s_u = -mr[i] * uy
        t_u = tx[i] * ux + ty[i] * uy
        k_force = k_force0 / (r2 * r2)
        radial = -mr[i] * ty[i] - 5 * s_u * t_u
        fx = k_force * (s_u * tx[i] + radial * ux)
        fy = k_force * (s_u * ty[i] - t_u * mr[i] + radial * uy)
        k_field = k_field0 / (r2 * dist)
        tau = k_field * (tx[i] * (3 * uy * s_u + mr[i]) - ty[i] * (3 * ux * s_u))
        torque = tau + tg[i]
        mfx = c[i] * fx - sn[i] * fy
        mfy = sn[i] * fx + c[i] * fy
        bx = mfx + wx[i]
        by = mfy + wy[i]
        f = -(rows[i, 6] * bx + rows[i, 7] * by + rows[i, 8] * torque)
        n0 = -(rows[i, 0] * bx + rows[i, 1] * by + rows[i, 2] * torque)
        n1 = -(rows[i, 3] * bx + rows[i, 4] * by + rows[i, 5] * torque)
        if n0 < 0 or n1 < 0:
            for k in range(patterns.shape[0]):
                m0 = -(alts[i, k, 0] * bx + alts[i, k, 1] * by + alts[i, k, 2] * torque)
                m1 = -(alts[i, k, 3] * bx + alts[i, k, 4] * by + alts[i, k, 5] * torque)
                fk = -(alts[i, k, 6] * bx + alts[i, k, 7] * by + alts[i, k, 8] * torque)
                if patterns[k, 0] * m0 >= 0 and patterns[k, 1] * m1 >= 0:
                    return fk
        return f

    for i in range(n):
        centre_q, window = aligned[i], half[i]
        # ---- the grid, visited outwards from the aligned pose
        have[:] = False
        bracket = -1
        start = 0
        for g in range(order.shape[0]):
            j = order[g]
            for jj in (j, j + 1):
                if not have[jj]:
                    values[jj] = virtual(centre_q + window * offsets[jj], i)
                    have[jj] = True
            if group_end[g]:
                for h in range(start, g + 1):
                    interval = order[h]
                    if bracket < 0 and values[interval] > 0 and values[interval + 1] <= 0:
                        bracket = interval
                start = g + 1
                if bracket >= 0:
                    break
        is_found = bracket >= 0
        kk = bracket if is_found else 0
        lo = centre_q + window * offsets[kk]
        hi = centre_q + window * offsets[min(kk + 1, grid - 1)] if is_found else lo
        f_lo = values[kk] if is_found else 0.0
        f_hi = values[kk + 1] if is_found else 0.0
        # ---- a hump of F_eps_f above zero between grid positions (hump_brackets)
        if not is_found:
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
                f_right = values[top_k + 1]
                x1, x2 = b - ratio * (b - a), a + ratio * (b - a)
                f1, f2 = virtual(x1, i), virtual(x2, i)
                best_x = x1 if f1 > f2 else x2
                best_f = np.nan if (f1 != f1 or f2 != f2) else max(f1, f2)
                tol = 1e-9 / length_per_q[i]
                active = best_f <= 0 and b - a > tol
                for _ in range(60):
                    if not active:
                        break
                    left_wins = f1 > f2
                    na = a if left_wins else x1
                    nb = x2 if left_wins else b
                    keep_x = x1 if left_wins else x2
                    keep_f = f1 if left_wins else f2
                    new_x = nb - ratio * (nb - na) if left_wins else na + ratio * (nb - na)
                    new_f = virtual(new_x, i)
                    a, b = na, nb
                    x1 = new_x if left_wins else keep_x
                    f1 = new_f if left_wins else keep_f
                    x2 = keep_x if left_wins else new_x
                    f2 = keep_f if left_wins else new_f
                    if new_f > best_f:
                        best_x, best_f = new_x, new_f
                    active = best_f <= 0 and nb - na > tol
                if best_f > 0:
                    lo, f_lo = best_x, best_f
                    hi, f_hi = centre_q + window * offsets[top_k + 1], f_right
                    is_found = True
        # ---- Illinois (roots.illinois, one point)
        xtol = xtol_m / length_per_q[i]
        a, b, fa, fb = lo, hi, f_lo, f_hi
        ta, tb = fa, fb
        steps = 0
        done = abs(b - a) <= xtol or fb == 0 or not np.isfinite(fa) or not np.isfinite(fb)
        side = 0
        if not done:
            for _ in range(maxiter):
                cc = (a * fb - b * fa) / (fb - fa)
                if not np.isfinite(cc) or cc <= min(a, b) or cc >= max(a, b):
                    cc = 0.5 * (a + b)
                fc = virtual(cc, i)
                steps += 1
                same_as_a = np.sign(fc) == np.sign(fa)
                if same_as_a:
                    fa = fc
                    fb = fb * 0.5 if side == -1 else fb
                    ta = fc
                    a = cc
                    side = -1
                else:
                    fa = fa * 0.5 if side == 1 else fa
                    fb = fc
                    tb = fc
                    b = cc
                    side = 1
                if abs(b - a) <= xtol or fc == 0:
                    done = True
                    break
        root = a if abs(ta) < abs(tb) else b
        position[i] = root if is_found else np.nan
        found[i] = is_found
        converged[i] = done and is_found
        iterations[i] = steps


def _kernel():
    global _KERNEL
    if _KERNEL is None:
        import numba  # noqa: PLC0415 - optional, and slow to import
        from numba import types  # noqa: PLC0415

        # one signature, whatever the arrays' layouts: a single compilation (cached on disk)
        def ro(dtype, ndim):
            return types.Array(dtype, ndim, "A", readonly=True)

        f8, i8, b1 = types.float64, types.int64, types.boolean
        signature = types.void(
            *[ro(f8, 1)] * 12, ro(f8, 2), ro(f8, 3), *[ro(f8, 1)] * 3, f8, ro(f8, 2),
            ro(f8, 1), ro(i8, 1), ro(b1, 1), f8, i8,
            types.Array(f8, 1, "C"), types.Array(b1, 1, "C"), types.Array(b1, 1, "C"),
            types.Array(i8, 1, "C"),
        )  # fmt: skip
        _KERNEL = numba.njit(signature, cache=True, nogil=True)(_search)
    return _KERNEL


def _frozen(array: np.ndarray) -> np.ndarray:
    """A read-only view (the kernel's one signature takes read-only inputs)."""
    view = array.view()
    view.flags.writeable = False
    return view


def flat_dipole_search(ev, grid_points: int = 25, xtol_m: float = 1e-12, maxiter: int = 100):
    """:func:`.roots.find_equilibrium` for a flat :class:`.evaluators.DipoleKernel` ``ev``,
    compiled: ``(position, found, converged, iterations)``, 1-D over the batch's points
    (position in m; docs/model.md, "Numerical method")."""
    n = ev.size
    line = lambda key: np.broadcast_to(np.asarray(ev.v[key], dtype=np.float64), (n,))  # noqa: E731
    keys = ("mr", "x0", "y0", "dx", "dy", "tx", "ty", "c", "sn", "wx", "wy", "torque_g")
    rows = np.broadcast_to(np.asarray(ev.rows, dtype=np.float64), (n, 9))
    alts = np.broadcast_to(np.asarray(ev.alternatives, dtype=np.float64), (n, 3, 9))
    offsets = np.linspace(-1.0, 1.0, grid_points)
    centre = grid_points // 2
    distance = np.abs(np.arange(grid_points - 1) + 0.5 - centre)
    order = np.lexsort((np.arange(grid_points - 1), distance)).astype(np.int64)
    d_sorted = distance[order]
    group_end = np.append(d_sorted[1:] != d_sorted[:-1], True)
    position = np.empty(n)
    found = np.empty(n, dtype=bool)
    converged = np.empty(n, dtype=bool)
    iterations = np.empty(n, dtype=np.int64)
    _kernel()(
        *(line(k) for k in keys), rows, alts, line("aligned"), line("half"),
        line("length_per_q"), float(ev.mu0), _frozen(np.array(SIGN_PATTERNS)),
        _frozen(offsets), _frozen(order), _frozen(group_end), float(xtol_m), int(maxiter),
        position, found, converged, iterations,
    )  # fmt: skip
    return position, found, converged, iterations
