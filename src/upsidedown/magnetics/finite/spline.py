"""The force table's interpolant: a tensor-product cubic spline on a regular 3-D grid, in NumPy.

The spline is the not-a-knot cubic interpolant of the tabulated values along each axis (the one
``scipy.interpolate.make_interp_spline`` makes, which the tests compare with), written on
uniform knots: every grid node a knot, three more beyond each end. A not-a-knot spline is a
spline on these knots too (its missing knots only add continuity), so the same function is a
sum of uniform cubic B-splines, and a point's cell is ``floor((x - x0) / h)`` on each axis: no
knot search. On a cell of the first two axes the spline is a polynomial in the cell's
coordinates ``(u0, u1)``, kept as 16 coefficients a row.

A call sums the last axis first (its four B-splines), then the cell's polynomial. When every
point of a call has the same last coordinate (on a flat sheet the slave's tilt is the same at
every position the equilibrium search tries), the first sum is done once for the whole grid
and kept, and a point reads one row instead of four. Both ways do the same arithmetic in the
same order, so a point's value does not depend on the other points of its call, to the last bit.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["UniformCubicSpline"]

Array = NDArray[np.float64]

#: How many last-axis contractions (one per distinct last coordinate) are kept.
_KEPT = 8

#: Points evaluated at once (the temporaries stay in the processor's cache).
_CHUNK = 1024


def _not_a_knot_map(n: int) -> Array:
    """``(n + 2, n)``: node values to the coefficients of the uniform cubic B-splines whose sum
    interpolates them with the not-a-knot ends (third derivative continuous at the second and
    the second-to-last node)."""
    system = np.zeros((n + 2, n + 2))
    for j in range(n):  # at node j (the start of cell j): B_j, B_j+1, B_j+2 = 1/6, 4/6, 1/6
        system[j, j : j + 3] = (1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0)
    # the third derivative on a cell is (-d_j + 3 d_j+1 - 3 d_j+2 + d_j+3) / h^3: equal on the
    # cells either side of nodes 1 and n - 2
    system[n, 0:5] = (-1.0, 4.0, -6.0, 4.0, -1.0)
    system[n + 1, n - 3 : n + 2] = (-1.0, 4.0, -6.0, 4.0, -1.0)
    rhs = np.zeros((n + 2, n))
    rhs[:n] = np.eye(n)
    return np.linalg.solve(system, rhs)


def _weights(u):
    """The four uniform cubic B-spline weights at ``u`` in ``[0, 1]`` of a cell."""
    v = 1.0 - u
    u2 = u * u
    u3 = u2 * u
    return (
        v * v * v / 6.0,
        (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0,
        (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0,
        u3 / 6.0,
    )


#: The uniform cubic B-spline weights of :func:`_weights` as polynomials: row ``i`` holds the
#: coefficients of ``1, u, u^2, u^3`` of weight ``i``.
_POWERS = (
    np.array(
        [[1.0, -3.0, 3.0, -1.0], [4.0, 0.0, -6.0, 3.0], [1.0, 3.0, 3.0, -3.0], [0.0, 0.0, 0.0, 1.0]]
    )
    / 6.0
)


def _monomials(u):
    """``(points, 4)``: ``1, u, u^2, u^3``."""
    u2 = u * u
    return np.stack([np.ones_like(u), u, u2, u2 * u], axis=-1)


class UniformCubicSpline:
    """The not-a-knot tensor-product cubic interpolant of ``values`` on a regular grid (the
    force table's, docs/model.md, "Finite magnets"; in the units of its values).

    Parameters
    ----------
    starts, steps : tuple of three floats
        The grid's first node and its spacing on each axis.
    values : array of shape (n0, n1, n2, m)
        ``m`` values at each node (at least 4 nodes on each axis).

    Calling the spline on three 1-D arrays of one length (positions inside the grid) returns
    the interpolated values, an array of shape (points, m).
    """

    def __init__(self, starts, steps, values: Array):
        values = np.asarray(values, dtype=float)
        self.starts = tuple(float(s) for s in starts)
        self.steps = tuple(float(h) for h in steps)
        self.nodes = values.shape[:3]
        maps = [_not_a_knot_map(n) for n in self.nodes]
        coef = np.einsum("ai,bj,ck,ijkm->abcm", *maps, values, optimize=True)
        self.coef = np.ascontiguousarray(coef)  # (n0 + 2, n1 + 2, n2 + 2, m)
        self.sizes = coef.shape[:3]
        self.rows = self.coef.reshape(-1, coef.shape[3])
        self._kept: dict[float, Array] = {}
        self._windows: Array | None = None

    def _cell(self, axis: int, x):
        """The cell of ``x`` on ``axis`` and the position in it, in ``[0, 1]``."""
        s = (x - self.starts[axis]) / self.steps[axis]
        j = np.minimum(np.maximum(np.floor(s), 0.0), self.nodes[axis] - 2.0)
        return j.astype(np.intp), s - j

    def _window(self, coef: Array) -> Array:
        """Each cell of the first two axes as a polynomial in its ``(u0, u1)``: ``coef``
        ``(n0 + 2, n1 + 2, m)`` -> the coefficients of ``u0^a u1^b`` at ``4 a + b``,
        ``(cells, m, 16)``."""
        win = np.lib.stride_tricks.sliding_window_view(coef, (4, 4), axis=(0, 1))
        power = np.einsum("xymij,ia,jb->xymab", win, _POWERS, _POWERS)
        return np.ascontiguousarray(power.reshape(-1, coef.shape[-1], 16))

    def _planes(self) -> Array:
        """:meth:`_window` of every coefficient plane of the last axis, one after the other:
        ``((n2 + 2) * cells, m, 16)``."""
        if self._windows is None:
            planes = [self._window(self.coef[:, :, k]) for k in range(self.sizes[2])]
            self._windows = np.concatenate(planes)
        return self._windows

    def _plane(self, k, u) -> Array:
        """The last axis summed at its cell ``k``, position ``u`` (one value): ``(cells, m,
        16)``, as the points of :meth:`__call__` sum it one by one."""
        c = _weights(u)
        planes, cells = self._planes(), (self.nodes[0] - 1) * (self.nodes[1] - 1)
        p = [planes[(k + i) * cells : (k + i + 1) * cells] for i in range(4)]
        return ((c[0] * p[0] + c[1] * p[1]) + c[2] * p[2]) + c[3] * p[3]

    def plane(self, x2: float) -> Array:
        """The last axis summed at ``x2`` (one value inside the grid): every cell of the first
        two axes as a polynomial in its ``(u0, u1)``, the coefficient of ``u0^a u1^b`` at
        ``4 a + b``, ``(cells, m, 16)`` (cell ``i0 * (n1 - 1) + i1``), read-only; kept for
        the next call (the last :data:`_KEPT` values). A point of :meth:`__call__` with this
        last coordinate reads its cell's row of it."""
        plane = self._kept.get(x2)
        if plane is None:
            k, u = self._cell(2, np.float64(x2))
            plane = self._plane(int(k), u)
            plane.flags.writeable = False
            if len(self._kept) >= _KEPT:
                self._kept.pop(next(iter(self._kept)))
            self._kept[x2] = plane
        return plane

    def __call__(self, x0, x1, x2) -> Array:
        x0, x1, x2 = (np.asarray(x, dtype=float).reshape(-1) for x in (x0, x1, x2))
        out = np.empty((x0.size, self.coef.shape[-1]))
        plane = None
        if x2.size and x2.min() == x2.max():  # one last coordinate: its sum once for all
            plane = self.plane(float(x2[0]))
        (i0, u0), (i1, u1) = self._cell(0, x0), self._cell(1, x1)
        cell = i0 * (self.nodes[1] - 1) + i1
        terms = np.einsum("pa,pb->pab", _monomials(u0), _monomials(u1)).reshape(-1, 16)
        if plane is None:
            i2, u2 = self._cell(2, x2)
            cells = (self.nodes[0] - 1) * (self.nodes[1] - 1)
            at, c2 = i2 * cells + cell, _weights(u2[:, None, None])
        for start in range(0, x0.size, _CHUNK):
            part = slice(start, start + _CHUNK)
            if plane is not None:
                coef = plane.take(cell[part], axis=0)  # (p, m, 16)
            else:
                planes, i, c = self._planes(), at[part], [w[part] for w in c2]
                coef = (
                    (c[0] * planes.take(i, axis=0) + c[1] * planes.take(i + cells, axis=0))
                    + c[2] * planes.take(i + 2 * cells, axis=0)
                ) + c[3] * planes.take(i + 3 * cells, axis=0)
            out[part] = np.einsum("pkj,pj->pk", coef, terms[part])  # u0^a u1^b at 4 a + b
        return out
