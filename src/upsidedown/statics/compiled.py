"""The stable slave equilibrium with point dipoles, compiled (Numba), point by point.

The same algorithm as :func:`.roots.find_equilibrium` with :class:`.evaluators.DipoleKernel`
(the grid visited outwards from the aligned pose, the hump search, the Illinois iteration;
docs/model.md, "Numerical method"), written as one loop over the points, each point's
arithmetic in the NumPy path's order. On a flat sheet that needs nothing but ``+ - * /`` and
``sqrt``, which are exact in IEEE arithmetic, so the results are the same to the last bit; on
a cylinder the turn's cosine and sine are :mod:`.compiled_trig`'s (vectorised, within 1 ulp of
NumPy's libm, rounding differently in about 3 % of the angles), and the results agree within
the search's tolerance (1e-12 m) and 1e-12 of each quantity's scale
(``tests/consistency/test_compiled_kernel.py`` compares both on random batches, failures
included). The loop stops the grid at the first bracket it
meets, where the NumPy path evaluates a whole group of grid positions: the same bracket, one
evaluation fewer when the slave rides near the aligned pose. The contact forces at the
equilibrium found are compiled too (:mod:`.compiled_balance`), and so is the gap between
turned magnet bodies on a bend (:mod:`.compiled_geometry`). Every loop searches
:data:`~.compiled_lanes.LANES` points side by side, a step for all of them at a time, with the
same arithmetic per point (:mod:`.compiled_lanes`; the same results to the last bit), and
falls back on :func:`search_point` for a point whose grid holds no bracket. The solvers mostly
run the whole solve as one loop (:mod:`.compiled_flat`, :mod:`.compiled_bent`); the search and
contact-force loops serve parking and other dipole models attached to a design.

Numba is optional (the ``fast`` extra). :func:`use_compiled` decides: the compiled loop runs
for a batch of at least :data:`COMPILED_MIN_POINTS` points where Numba is installed, and for
every batch once it is loaded in the process (by such a batch, or by :func:`prepare`, which the
studies that solve many small batches call first: the design search and the Monte Carlo
study). A single small solve never imports Numba: the import alone (about 0.3 s) takes longer
than the solve. The machine code is cached on disk, so only the first use on a machine
compiles (about half a minute for the three loops :func:`prepare` loads: the cold row of
``benchmarks/results/kernel.md``; reading them from the cache takes about 0.5 s). The
environment variable :data:`KERNEL_VARIABLE` overrides the choice: ``numpy`` never,
``numba`` always.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import math
import os
from pathlib import Path

import numpy as np

from ..magnetics.dipole import normal_source_terms
from ..progress import task
from .balances import SIGN_PATTERNS

__all__ = [
    "COMPILED_MIN_POINTS",
    "KERNEL_VARIABLE",
    "numba_available",
    "use_compiled",
    "prepare",
    "dipole_search",
]

#: Batches of at least this many points load the compiled loop (where Numba is installed).
COMPILED_MIN_POINTS = 20_000

#: ``numpy``: always the NumPy path; ``numba``: the compiled loop for every point-dipole batch.
KERNEL_VARIABLE = "UPSIDEDOWN_KERNEL"

_KERNEL = None  # the compiled function, made on first use
_LOADED = False  # whether a compiled loop is loaded in this process (compile_loop)
_TERMS = None  # normal_source_terms, compiled: the loop calls it (set before compiling)
_POINT = None  # search_point, compiled (set before compiling the loops that call it)
_TURN_COS_SIN = None  # compiled_trig.turn_cos_sin, compiled: search_point calls it


def numba_available() -> bool:
    """Whether Numba can be imported (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def _choice() -> str:
    choice = os.environ.get(KERNEL_VARIABLE, "").strip().lower()
    if choice not in ("", "numpy", "numba"):
        raise ValueError(f"{KERNEL_VARIABLE}={choice!r}: expected 'numpy' or 'numba'")
    if choice == "numba" and not numba_available():
        raise ModuleNotFoundError(
            f"{KERNEL_VARIABLE}=numba needs Numba: pip install 'upsidedown[fast]'"
        )
    return choice


def use_compiled(size: int) -> bool:
    """Whether a point-dipole batch of ``size`` points takes the compiled loop."""
    choice = _choice()
    if choice:
        return choice == "numba"
    if _LOADED:  # loaded in this process: every batch
        return True
    # a small batch takes NumPy without a search of sys.path for Numba (about 30 us)
    return size >= COMPILED_MIN_POINTS and numba_available()


def prepare() -> bool:
    """Load the compiled loops now, where Numba is installed and :data:`KERNEL_VARIABLE` does
    not say ``numpy``, so that every later batch of this process takes them; whether it did.
    For work that solves many small batches (a design search: hundreds of calls of a few
    thousand points), where loading them (about 0.5 s; a first compilation on a new machine,
    about half a minute) pays for itself after a few calls (docs/model.md, "Numerical method")."""
    global _LOADED
    choice = _choice()
    if choice == "numpy" or not (choice == "numba" or numba_available()):
        return False
    # they import this module
    from . import compiled_balance, compiled_bent, compiled_flat  # noqa: PLC0415

    # the whole solves on flat and bent sheets, and the contact forces a parked slave takes:
    # one import of Numba, a cache read each; the search and gap loops (another dipole model
    # attached, :func:`.solve.ride`) load when first used
    compiled_flat._kernel()
    compiled_bent._kernel()
    compiled_balance._kernel()
    _LOADED = True
    return True


#: The track kinds of the compiled loop: a flat sheet, a cylinder with the master on its
#: concave face, on its convex face; and a flat sheet with finite magnets (the lanes' search,
#: :mod:`.compiled_lanes`).
FLAT, CONCAVE, CONVEX, FINITE = 0, 1, 2, 3

#: The per-point inputs of the virtual force, in the order the loop reads them
#: (:class:`.evaluators.DipoleKernel`'s names); a bent sheet's list is padded to the same length.
FLAT_KEYS = ("mr", "x0", "y0", "dx", "dy", "tx", "ty", "c", "sn", "wx", "wy", "torque_g")
BENT_KEYS = ("mr", "mx", "my", "fx", "fy", "mf", "gx", "gy", "com_x", "com_y", "mr", "mr")


def search_point(
    kind, p, rows, alts, centre_q, window, length_per_q, k_force0, k_field0,
    patterns, offsets, order, xtol_m, maxiter, values, have,
):  # fmt: skip
    """One point's search of :func:`.roots.find_equilibrium` on a track of ``kind``: ``p`` the
    12 inputs of :data:`FLAT_KEYS` or :data:`BENT_KEYS` (a tuple of numbers), ``rows`` (9) and
    ``alts`` (3, 9) its design's slave blocks, the search window ``centre_q +- window`` (units
    of q); ``values`` and ``have`` scratch of the grid's length. Returns ``(position, found,
    converged, iterations)``; the searches of several points side by side
    (:mod:`.compiled_lanes`) fall back on it for a point whose grid holds no bracket."""
    grid = offsets.shape[0]
    ratio = (math.sqrt(5.0) - 1.0) / 2.0

    def virtual(q):
        # F_eps_f at q (DipoleKernel.__call__, coulomb_points), term by term
        mr = p[0]
        if kind == FLAT:
            rx = p[1] + q * p[3]
            ry = p[2] - q * p[4]
            tx, ty, c, sn = p[5], p[6], p[7], p[8]
            wx, wy, tg = p[9], p[10], p[11]
        else:
            cb, sb = _TURN_COS_SIN(kind, q)
            ox, oy = p[3], p[4]
            rx = p[1] + (cb * -ox - sb * -oy)
            ry = p[2] + (sb * -ox + cb * -oy)
            tx, ty = -p[5] * sb, p[5] * cb
            c, sn = cb, -sb
            wx = c * p[6] - sn * p[7]
            wy = sn * p[6] + c * p[7]
            tg = p[8] * wy - p[9] * wx
        fx, fy, tau = _TERMS(mr, tx, ty, rx, ry, k_force0, k_field0)
        torque = tau + tg
        mfx = c * fx - sn * fy
        mfy = sn * fx + c * fy
        bx = mfx + wx
        by = mfy + wy
        f = -(rows[6] * bx + rows[7] * by + rows[8] * torque)
        n0 = -(rows[0] * bx + rows[1] * by + rows[2] * torque)
        n1 = -(rows[3] * bx + rows[4] * by + rows[5] * torque)
        if n0 < 0 or n1 < 0:
            for k in range(patterns.shape[0]):
                m0 = -(alts[k, 0] * bx + alts[k, 1] * by + alts[k, 2] * torque)
                m1 = -(alts[k, 3] * bx + alts[k, 4] * by + alts[k, 5] * torque)
                fk = -(alts[k, 6] * bx + alts[k, 7] * by + alts[k, 8] * torque)
                if patterns[k, 0] * m0 >= 0 and patterns[k, 1] * m1 >= 0:
                    return fk
        return f

    # ---- the grid, visited outwards from the aligned pose
    have[:] = False
    bracket = -1
    for g in range(order.shape[0]):
        # the intervals of one distance from the centre come in ascending order and the
        # lower one wins a tie, so the first bracket met is the one the NumPy path picks;
        # the grid positions past it are not needed (same result, one evaluation fewer)
        j = order[g]
        for jj in (j, j + 1):
            if not have[jj]:
                values[jj] = virtual(centre_q + window * offsets[jj])
                have[jj] = True
        if values[j] > 0 and values[j + 1] <= 0:
            bracket = j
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
            f1, f2 = virtual(x1), virtual(x2)
            best_x = x1 if f1 > f2 else x2
            best_f = np.nan if (f1 != f1 or f2 != f2) else max(f1, f2)
            tol = 1e-9 / length_per_q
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
                new_f = virtual(new_x)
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
    xtol = xtol_m / length_per_q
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
            fc = virtual(cc)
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
    return (root if is_found else np.nan), is_found, done and is_found, steps


def _kernel():
    global _KERNEL
    if _KERNEL is None:
        from numba import types  # noqa: PLC0415 - optional, and slow to import

        from . import compiled_lanes  # noqa: PLC0415 - it imports this module

        compiled_lanes.point_functions()  # the loop calls them: globals when it compiles

        # one signature, whatever the arrays' layouts: a single compilation (cached on disk)
        def ro(dtype, ndim, layout="A"):
            return types.Array(dtype, ndim, layout, readonly=True)

        f8, i8, b1 = types.float64, types.int64, types.boolean
        signature = types.void(
            i8, types.UniTuple(ro(f8, 1), len(FLAT_KEYS)), ro(f8, 2, "C"), ro(f8, 3, "C"),
            ro(i8, 1),
            *[ro(f8, 1)] * 3, f8, ro(f8, 2), ro(f8, 1), ro(i8, 1), f8, i8,
            types.Array(f8, 1, "C"), types.Array(b1, 1, "C"),
            types.Array(f8, 1, "C"), types.Array(i8, 1, "C"), types.Array(f8, 1, "C"),
            types.Array(f8, 1, "C"), types.Array(b1, 1, "C"), types.Array(b1, 1, "C"),
            types.Array(i8, 1, "C"),
        )  # fmt: skip
        _KERNEL = compile_loop(compiled_lanes.search_blocks, signature, "equilibrium search")
    return _KERNEL


def point_functions():
    """Compile (once a process) the per-point functions the loops call, not cached on their
    own: a loop compiled anew compiles them with it, and a loop read from the cache does not
    need them (:func:`compile_loop`)."""
    global _TERMS, _POINT, _TURN_COS_SIN
    if _POINT is None:
        from . import compiled_trig  # noqa: PLC0415 - it imports this module

        compiled_trig.point_functions()
        _TURN_COS_SIN = compiled_trig._TURN_COS_SIN
        _TERMS = point_function(normal_source_terms)
        _POINT = point_function(search_point)


@functools.cache
def sources_hash() -> str:
    """A hash of the source files of every compiled loop and the functions they call (the
    ``compiled*`` modules here and :mod:`upsidedown.magnetics.dipole`)."""
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in [*sorted(here.glob("compiled*.py")), here.parent / "magnetics" / "dipole.py"]:
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


#: Numba's options for the loops and their per-point functions: NumPy's rules for a division
#: by zero (inf or NaN, as the NumPy path), and no reference counting (``_nrt``): the loops
#: allocate nothing (their scratch arrays come from the caller), and counting the references
#: of every array view a point takes cost three times the arithmetic of the contact forces.
_OPTIONS = {"error_model": "numpy", "_nrt": False}


def point_function(function, inline: bool = False):
    """``function`` compiled by Numba, for the loops to call (not cached on its own: a loop
    compiled anew compiles it with it, and a loop read from the cache does not need it).

    ``inline``: its body is copied into each caller (Numba's own inlining) instead of called.
    A call passes every number and array of its arguments through the stack: the contact
    forces' call (some 50 words) and the flat solve's finish took a third of the flat loop's
    time (measured with ``perf``), and inlining them took the 201 x 1001 grid from 4.0 to
    5.8 M equilibria/s. Each copy costs compile time, so the big functions (the searches)
    stay calls: inlining everything made the loops' first compile three times longer."""
    import numba  # noqa: PLC0415 - optional, and slow to import

    return numba.njit(inline="always" if inline else "never", **_OPTIONS)(function)


def compile_loop(function, signature, what: str):
    """``function`` compiled by Numba for ``signature`` (machine code cached on disk), as a
    step of the progress (:mod:`upsidedown.progress`): read from the cache in a fraction of a
    second, compiled on a machine's first use (about half a minute for those :func:`prepare`
    loads)."""
    global _LOADED
    import numba  # noqa: PLC0415 - optional, and slow to import

    # Numba's cache checks only the stamp of the loop's own file, not of the functions it
    # calls from other files: a name carrying a hash of all of them keeps a stale loop unread
    function.__qualname__ = f"{function.__name__}_{sources_hash()}"
    with task(f"{what}: loading the compiled loop (compiled once per machine, seconds)"):
        loop = numba.njit(signature, cache=True, nogil=True, **_OPTIONS)(function)
    _LOADED = True
    return loop


def by_design(shape: tuple[int, ...], *blocks: tuple[np.ndarray, int]):
    """Per-design blocks as tables: each ``(block, k)`` an array ``(..., *tail)`` with ``k``
    trailing axes over the batch's designs ``...`` (which broadcast to the batch ``shape``).
    Returns ``(design, tables)``: each point's design number, 1-D over the batch's points
    (int64), and each block as one row (or matrix) a design, read-only, so that a loop reads
    ``table[design[i]]`` instead of a copy of the block per point."""
    designs = np.broadcast_shapes(*(b.shape[: b.ndim - k] for b, k in blocks))
    count = int(np.prod(designs))
    number = np.arange(count, dtype=np.int64).reshape(designs)
    design = frozen(np.broadcast_to(number, shape).reshape(int(np.prod(shape))))
    tables = []
    for block, k in blocks:
        tail = block.shape[block.ndim - k :]
        table = np.broadcast_to(block, designs + tail).reshape((count,) + tail)
        tables.append(frozen(np.ascontiguousarray(table, dtype=np.float64)))
    return design, tables


def frozen(array: np.ndarray) -> np.ndarray:
    """A read-only view (the kernel's one signature takes read-only inputs)."""
    view = array.view()
    view.flags.writeable = False
    return view


@functools.cache
def _grid(grid_points: int) -> tuple[np.ndarray, np.ndarray]:
    """The search grid's offsets (in half windows) and its intervals in the order visited,
    outwards from the centre, the lower of two equally near first (read-only)."""
    offsets = np.linspace(-1.0, 1.0, grid_points)
    distance = np.abs(np.arange(grid_points - 1) + 0.5 - grid_points // 2)
    order = np.lexsort((np.arange(grid_points - 1), distance)).astype(np.int64)
    return frozen(offsets), frozen(order)


#: Up to this many points the inputs are copied into one block (a few small copies cost less
#: than a broadcast view per input); above it each is a view.
PACKED_MAX_POINTS = 4096

_PATTERNS = frozen(np.array(SIGN_PATTERNS, dtype=np.float64))


def point_lines(values, keys, shape: tuple[int, ...]) -> tuple[np.ndarray, ...]:
    """``values[key]`` for each of ``keys`` (numbers or arrays that broadcast to the batch
    ``shape``) as read-only 1-D lines over the batch's points, C order, for a compiled loop:
    copied into one block up to :data:`PACKED_MAX_POINTS` points, else a view each (one
    value: a stride-0 line)."""
    n = int(np.prod(shape))
    if n <= PACKED_MAX_POINTS:
        packed = np.empty((len(keys), n))
        rows = packed.reshape((len(keys),) + shape)  # a view: assignment broadcasts
        for row, key in enumerate(keys):
            rows[row] = values[key]
        packed.flags.writeable = False
        return tuple(packed)
    return tuple(
        frozen(np.broadcast_to(np.asarray(values[k], dtype=np.float64), shape).reshape(n))
        for k in keys
    )


def dipole_search(ev, grid_points: int = 25, xtol_m: float = 1e-12, maxiter: int = 100):
    """:func:`.roots.find_equilibrium` for a :class:`.evaluators.DipoleKernel` ``ev`` (flat or
    bent sheet), compiled: ``(position, found, converged, iterations)``, 1-D over the batch's
    points (position in m on a flat sheet, rad on a cylinder; docs/model.md, "Numerical
    method")."""
    n = ev.size
    if ev.flat:
        kind, keys = FLAT, FLAT_KEYS
    else:
        kind, keys = (CONCAVE if ev.concave else CONVEX), BENT_KEYS
    lines = point_lines(ev.v, keys + ("aligned", "half", "length_per_q"), (n,))
    data, (aligned, half, length_per_q) = lines[: len(keys)], lines[len(keys) :]
    design, (rows, alts) = by_design(ev.shape, (ev.design_rows, 1), (ev.design_alternatives, 2))
    offsets, order = _grid(grid_points)
    position = np.empty(n)
    found = np.empty(n, dtype=bool)
    converged = np.empty(n, dtype=bool)
    iterations = np.empty(n, dtype=np.int64)
    from .compiled_lanes import lane_scratch  # noqa: PLC0415 - it imports this module

    _kernel()(
        kind, data, rows, alts, design, aligned, half, length_per_q, float(ev.mu0), _PATTERNS,
        offsets, order, float(xtol_m), int(maxiter), np.empty(grid_points),
        np.zeros(grid_points, dtype=bool), *lane_scratch(grid_points), position, found,
        converged, iterations,
    )  # fmt: skip
    return position, found, converged, iterations
