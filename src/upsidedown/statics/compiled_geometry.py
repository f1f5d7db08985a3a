"""The gap between two magnets' bodies, compiled (Numba), point by point.

:func:`~upsidedown.geometry.rectangle_gap` on turned rectangles (a bent sheet turns the slave
frame with its position) builds some forty temporary arrays in NumPy, most of the clearances'
time on a big batch. :func:`rectangle_gap` here does the same arithmetic, term by term in the
same order, as one loop (the rotation's sine and cosine from NumPy), so the results are the
same to the last bit (``tests/consistency/test_compiled_kernel.py``); docs/model.md,
"Impossible geometry". Used where the compiled search is (:func:`.compiled.use_compiled`).
Where no number is NaN (nearly always) :func:`corners_gap` takes plain comparisons, NumPy's
rules for NaN (``minimum``, ``maximum``) otherwise, and the corners' distances only where the
rectangles are apart: the same bits, and :func:`rectangle_gap` on 2e6 turned
pairs in 55 instead of 83 ns a pair (NumPy's sine and cosine included).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .compiled import compile_loop, frozen, point_function

__all__ = ["rectangle_gap"]

_KERNEL = None
_POINT = None  # gap_point, compiled (set before compiling the loops that call it)
_CORNERS_GAP = None  # corners_gap, compiled: gap_point calls it


def point_functions():
    """Compile (once a process) the per-point function the loops call (not cached on its
    own: :func:`.compiled.point_functions`)."""
    global _POINT, _CORNERS_GAP
    if _POINT is None:
        _CORNERS_GAP = point_function(corners_gap, inline=True)
        _POINT = point_function(gap_point)


def gap_point(wa, la, wb, lb, xi, yi, ci, si):
    """One point's gap of :func:`upsidedown.geometry.rectangle_gap` (m): the rectangle of half
    sizes ``(wa, la)`` at the origin, the other ``(wb, lb)`` centred at ``(xi, yi)`` and turned
    by the angle of cosine ``ci`` and sine ``si``."""

    # the second's corners in the first's frame (_corner_list)
    bx0, by0 = xi + ci * -wb - si * -lb, yi + si * -wb + ci * -lb
    bx1, by1 = xi + ci * wb - si * -lb, yi + si * wb + ci * -lb
    bx2, by2 = xi + ci * wb - si * lb, yi + si * wb + ci * lb
    bx3, by3 = xi + ci * -wb - si * lb, yi + si * -wb + ci * lb
    # the first's corners (centred, unturned), then in the second's frame
    corners = (
        (0.0 + 1.0 * -wa - 0.0 * -la, 0.0 + 0.0 * -wa + 1.0 * -la),
        (0.0 + 1.0 * wa - 0.0 * -la, 0.0 + 0.0 * wa + 1.0 * -la),
        (0.0 + 1.0 * wa - 0.0 * la, 0.0 + 0.0 * wa + 1.0 * la),
        (0.0 + 1.0 * -wa - 0.0 * la, 0.0 + 0.0 * -wa + 1.0 * la),
    )
    ax0 = ci * (corners[0][0] - xi) + si * (corners[0][1] - yi)
    ay0 = ci * (corners[0][1] - yi) - si * (corners[0][0] - xi)
    ax1 = ci * (corners[1][0] - xi) + si * (corners[1][1] - yi)
    ay1 = ci * (corners[1][1] - yi) - si * (corners[1][0] - xi)
    ax2 = ci * (corners[2][0] - xi) + si * (corners[2][1] - yi)
    ay2 = ci * (corners[2][1] - yi) - si * (corners[2][0] - xi)
    ax3 = ci * (corners[3][0] - xi) + si * (corners[3][1] - yi)
    ay3 = ci * (corners[3][1] - yi) - si * (corners[3][0] - xi)
    # where no number is NaN (their sum is a number) np.minimum and np.maximum are plain
    # comparisons, ties to the first: the same bits, without the tests for NaN
    total = (bx0 + bx1 + bx2 + bx3 + by0 + by1 + by2 + by3 + ax0 + ax1 + ax2 + ax3 + ay0 + ay1
             + ay2 + ay3 + wa + la + wb + lb)  # fmt: skip
    if total == total:  # each call its own copy: the compiler drops the tests for NaN here
        return _CORNERS_GAP(False, wa, la, wb, lb, bx0, by0, bx1, by1, bx2, by2, bx3, by3,
                            ax0, ay0, ax1, ay1, ax2, ay2, ax3, ay3)  # fmt: skip
    return _CORNERS_GAP(True, wa, la, wb, lb, bx0, by0, bx1, by1, bx2, by2, bx3, by3,
                        ax0, ay0, ax1, ay1, ax2, ay2, ax3, ay3)  # fmt: skip


def corners_gap(nan_rules, wa, la, wb, lb, bx0, by0, bx1, by1, bx2, by2, bx3, by3,
                ax0, ay0, ax1, ay1, ax2, ay2, ax3, ay3):  # fmt: skip
    """:func:`gap_point`'s gap (m) from the corners of each rectangle in the other's frame
    (``b`` the second's in the first's, ``a`` the first's in the second's; m): the
    separating axes' depth, and where it is positive the nearest corner's distance.
    ``nan_rules``: NumPy's rules for NaN (``minimum`` and ``maximum``: NaN wins); without,
    plain comparisons, for numbers none of which is NaN."""

    def lowest(v0, v1, v2, v3):  # np.minimum's reduction
        low = v0
        for v in (v1, v2, v3):
            low = (
                v if (v < low or (nan_rules and v != v)) and (not nan_rules or low == low) else low
            )
        return low

    def highest(v0, v1, v2, v3):  # np.maximum's
        high = v0
        for v in (v1, v2, v3):
            high = (
                v
                if (v > high or (nan_rules and v != v)) and (not nan_rules or high == high)
                else high
            )
        return high

    def bigger(a, b):  # np.maximum
        if nan_rules and (a != a or b != b):
            return a + b
        return a if a >= b else b

    def smaller(a, b):  # np.minimum
        if nan_rules and (a != a or b != b):
            return a + b
        return a if a <= b else b

    def apart(v0, v1, v2, v3, half):
        return bigger(lowest(v0, v1, v2, v3) - half, -half - highest(v0, v1, v2, v3))

    def square_to_box(x, y, hw, hl):
        ox = bigger(abs(x) - hw, 0.0)
        oy = bigger(abs(y) - hl, 0.0)
        return ox * ox + oy * oy

    separation = bigger(
        bigger(
            bigger(apart(bx0, bx1, bx2, bx3, wa), apart(by0, by1, by2, by3, la)),
            apart(ax0, ax1, ax2, ax3, wb),
        ),
        apart(ay0, ay1, ay2, ay3, lb),
    )
    if not separation > 0:  # touching, overlapping (or NaN): the corners' distance unused
        return separation
    to_a = lowest(square_to_box(bx0, by0, wa, la), square_to_box(bx1, by1, wa, la),
                  square_to_box(bx2, by2, wa, la), square_to_box(bx3, by3, wa, la))  # fmt: skip
    to_b = lowest(square_to_box(ax0, ay0, wb, lb), square_to_box(ax1, ay1, wb, lb),
                  square_to_box(ax2, ay2, wb, lb), square_to_box(ax3, ay3, wb, lb))  # fmt: skip
    return np.sqrt(smaller(to_a, to_b))


def _gaps(hw_a, hl_a, hw_b, hl_b, rx, ry, c, s, out):
    """Per point: :func:`gap_point`, written to ``out``."""
    for i in range(out.shape[0]):
        out[i] = _POINT(hw_a[i], hl_a[i], hw_b[i], hl_b[i], rx[i], ry[i], c[i], s[i])


def _kernel():
    global _KERNEL
    if _KERNEL is None:
        from numba import types  # noqa: PLC0415

        point_functions()
        line = types.Array(types.float64, 1, "A", readonly=True)
        signature = types.void(*[line] * 8, types.Array(types.float64, 1, "C"))
        _KERNEL = compile_loop(_gaps, signature, "magnet gaps")
    return _KERNEL


def rectangle_gap(
    first: tuple[ArrayLike, ArrayLike],
    second: tuple[ArrayLike, ArrayLike],
    rx: ArrayLike,
    ry: ArrayLike,
    phi: ArrayLike,
) -> NDArray[np.float64]:
    """:func:`upsidedown.geometry.rectangle_gap`, compiled: the distance (m; ``<= 0`` where
    they touch or overlap) between the rectangle ``first = (half_width, half_length)`` (m) at
    the origin and ``second`` centred at ``(rx, ry)`` (m), turned by ``phi`` (rad)
    (docs/model.md, "Impossible geometry")."""
    phi = np.asarray(phi, dtype=float)
    arrays = [np.asarray(a, dtype=float) for a in (*first, *second, rx, ry)]
    arrays += [np.cos(phi), np.sin(phi)]
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    size = int(np.prod(shape))
    # the points in C order (one value: a stride-0 line)
    lines = [frozen(np.broadcast_to(a, shape).reshape(size)) for a in arrays]
    out = np.empty(size)
    _kernel()(*lines, out)
    return out.reshape(shape)
