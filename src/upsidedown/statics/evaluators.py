"""Fast evaluators of the slave's virtual force ``F_eps_f(q)`` on any subset of a batch.

The equilibrium search (:mod:`.roots`) asks only about the points still iterating.
:class:`DipoleKernel` is the flattened arithmetic for point dipoles; :class:`PointEvaluator`
serves magnetic models that can be restricted to a subset (``take``, finite magnets);
:class:`FullEvaluator` the others. :func:`evaluator_for` picks one.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray

from ..magnetics import DipoleModel
from ..magnetics.dipole import normal_source_terms
from .balances import SIGN_PATTERNS, Balances, cross

__all__ = [
    "DipoleKernel",
    "PointEvaluator",
    "FullEvaluator",
    "evaluator_for",
    "flatten",
]

Array = NDArray[np.float64]

_LOADS = (0, 1, 4)  # the rows of B_f that carry loads (force x', force y', moment)
# np.ix_(_LOADS, _LOADS), made once (np.ix_ itself costs more than a small batch's search)
_LOAD_ROWS, _LOAD_COLUMNS = (np.array(_LOADS)[:, None], np.array(_LOADS)[None, :])


def design_blocks(solver: Balances) -> tuple[Array, Array]:
    """The entries of the slave's inverse matrices the kernels need, one block a design: the
    rows of ``N0``, ``N1`` and ``F_eps`` times the load columns (force x', force y', moment),
    9 numbers, of the pressed matrix (``(..., 9)``) and of each sign pattern of
    :data:`~.balances.SIGN_PATTERNS` (Eq. 9 with |N|: ``(..., 3, 9)``), ``...`` the shape of
    the batch's designs."""

    def block(inv: Array) -> Array:
        return inv[..., _LOAD_ROWS, _LOAD_COLUMNS].reshape(inv.shape[:-2] + (9,))

    pressed = block(solver.slave_inv)
    return pressed, np.stack([block(m) for m in solver.slave_sign_inverses], axis=-2)


def per_point_blocks(pressed: Array, alternatives: Array, shape: tuple[int, ...]):
    """:func:`design_blocks` as one block a point of a batch of ``shape`` (``(points, 9)``,
    ``(points, 3, 9)``); one design gives one block for all points (``(9,)``, ``(3, 9)``)."""
    if int(np.prod(pressed.shape[:-1])) != 1:  # several designs (or none: an empty batch)
        size = int(np.prod(shape))
        pressed = np.broadcast_to(pressed, shape + (9,)).reshape(size, 9)
        alternatives = np.broadcast_to(alternatives, shape + (3, 9)).reshape(size, 3, 9)
    else:
        pressed, alternatives = pressed.reshape(9), alternatives.reshape(3, 9)
    return np.ascontiguousarray(pressed), np.ascontiguousarray(alternatives)


def slave_blocks(solver: Balances, shape: tuple[int, ...]) -> tuple[Array, Array]:
    """:func:`design_blocks` one block a point (:func:`per_point_blocks`)."""
    return per_point_blocks(*design_blocks(solver), shape)


def pressed_rows(pressed: Array, idx) -> Array:
    """The points ``idx``' (None: all) blocks of :func:`slave_blocks`' pressed matrix."""
    return pressed if pressed.ndim == 1 or idx is None else pressed[idx]


def coulomb_points(
    rows: Array, alternatives: Array, idx, f: Array, bx: Array, by: Array, torque: Array
) -> Array:
    """``F_eps_f`` at points ``idx`` (None: all) of a flattened kernel with Coulomb friction
    ``mu |N|`` (Eq. 9): ``f`` and the loads ``(bx, by, torque)`` in the slave frame (1-D) were
    computed with the pressed law (``rows``: its blocks at these points, :func:`pressed_rows`);
    where a normal force of that solution is negative, the first consistent sign pattern's
    ``F_eps_f`` (as :func:`~.balances.coulomb`, point by point)."""
    n0 = -(rows[..., 0] * bx + rows[..., 1] * by + rows[..., 2] * torque)
    n1 = -(rows[..., 3] * bx + rows[..., 4] * by + rows[..., 5] * torque)
    negative = (n0 < 0) | (n1 < 0)
    if not np.any(negative):
        return f
    sel = np.flatnonzero(np.broadcast_to(negative, np.shape(f)))
    if alternatives.ndim == 3:
        alternatives = alternatives[sel if idx is None else np.asarray(idx)[sel]]
    bx, by, torque = (np.broadcast_to(a, np.shape(f))[sel] for a in (bx, by, torque))
    f = np.array(f, dtype=float)
    todo = np.ones(sel.size, dtype=bool)
    for k, (s0, s1) in enumerate(SIGN_PATTERNS):
        a = alternatives[..., k, :]
        m0, m1, fk = (-(a[..., 3 * r] * bx + a[..., 3 * r + 1] * by + a[..., 3 * r + 2] * torque)
                      for r in range(3))  # fmt: skip
        ok = todo & (s0 * m0 >= 0) & (s1 * m1 >= 0)
        f[sel[ok]] = np.broadcast_to(fk, sel.shape)[ok]
        todo &= ~ok
        if not todo.any():
            break
    return f


class DipoleKernel:
    """``F_eps_f(q)`` (Eq. 10, N) of a whole batch, flattened to 1-D, on any subset of its points.

    The same arithmetic as :meth:`Balances.virtual_force` for point dipoles, but every
    per-point array is broadcast and flattened once, the pose terms that do not depend on
    ``q`` (all of them on a flat sheet: the slave frame does not turn) are computed once, and
    a call evaluates only the points it is given. Arrays that are the same for every point
    stay scalars.
    """

    def __init__(self, solver: Balances):
        p, tr, s = solver.p, solver.track, solver.p.slave
        mags = solver.magnets
        weight = s.mass * p.gravity
        self.mu0 = mags.mu0
        self.flat = not tr.is_angle
        pieces = {
            "mr": mags.master_moment,
            "aligned": tr.aligned,
            "half": tr.half_window,
            "length_per_q": tr.length_per_q,
        }
        d = tr.pose_data
        if self.flat:
            phi = d["phi"]
            c, sn = np.cos(-phi), np.sin(-phi)
            wx = c * (weight * solver.gx) - sn * (weight * solver.gy)
            wy = sn * (weight * solver.gx) + c * (weight * solver.gy)
            pieces.update(
                x0=d["x0"],
                y0=d["y0"],
                dx=d["dx"],
                dy=d["dy"],
                tx=-mags.slave_moment * np.sin(phi),
                ty=mags.slave_moment * np.cos(phi),
                c=c,
                sn=sn,
                wx=wx,
                wy=wy,
                torque_g=cross(s.com_x, s.com_y, wx, wy),
            )
        else:
            self.concave = bool(d["sign"])
            pieces.update(
                mx=d["mx"],
                my=d["my"],
                fx=d["fx"],
                fy=d["fy"],
                mf=mags.slave_moment,
                gx=weight * solver.gx,
                gy=weight * solver.gy,
                com_x=s.com_x,
                com_y=s.com_y,
            )
        self.shape = np.broadcast_shapes(
            solver.slave_inv.shape[:-2], *(np.shape(v) for v in pieces.values())
        )
        self.size = int(np.prod(self.shape))
        #: the slave's blocks, one per design (:func:`design_blocks`); per point on demand
        self.design_rows, self.design_alternatives = design_blocks(solver)
        self.v = {}
        for key, value in pieces.items():
            value = np.asarray(value, dtype=float)
            if value.size == 1:
                self.v[key] = float(value.reshape(()))
            else:
                self.v[key] = np.broadcast_to(value, self.shape).ravel()

    @functools.cached_property
    def _blocks(self) -> tuple[Array, Array]:
        return per_point_blocks(self.design_rows, self.design_alternatives, self.shape)

    @property
    def rows(self) -> Array:
        """The pressed matrix's blocks, one a point (``(points, 9)``; ``(9,)``: one design)."""
        return self._blocks[0]

    @property
    def alternatives(self) -> Array:
        """The sign patterns' blocks, one a point (``(points, 3, 9)``; ``(3, 9)``)."""
        return self._blocks[1]

    def full(self, key: str) -> Array:
        """A per-point array (or scalar) expanded to all points, 1-D."""
        return np.broadcast_to(self.v[key], (self.size,))

    def _at(self, idx, *keys):
        out = []
        for key in keys:
            value = self.v[key]
            out.append(value if isinstance(value, float) or idx is None else value[idx])
        return out

    def _dipole(self, mr, tx, ty, rx, ry):
        """:func:`~upsidedown.magnetics.dipole.normal_source_terms` with this batch's ``mu0``:
        force ``(fx, fy)`` on the slave moment ``(tx, ty)`` at ``(rx, ry)``, torque on it."""
        return normal_source_terms(
            mr, tx, ty, rx, ry, 3 * self.mu0 / (4 * np.pi), self.mu0 / (4 * np.pi)
        )

    def __call__(self, q: Array, idx: NDArray[np.intp] | None = None) -> Array:
        """``F_eps_f`` (N) at positions ``q`` (1-D) of the points ``idx`` (all if None)."""
        (mr,) = self._at(idx, "mr")
        if self.flat:
            x0, y0, dx, dy, tx, ty, c, sn, wx, wy, tg = self._at(
                idx, "x0", "y0", "dx", "dy", "tx", "ty", "c", "sn", "wx", "wy", "torque_g"
            )
            fx, fy, tau_f = self._dipole(mr, tx, ty, x0 + q * dx, y0 - q * dy)
            torque = tau_f + tg
        else:
            mx, my, ox, oy, mf, gx, gy, cx, cy = self._at(
                idx, "mx", "my", "fx", "fy", "mf", "gx", "gy", "com_x", "com_y"
            )
            beta = np.pi + (q if self.concave else -q)
            cb, sb = np.cos(beta), np.sin(beta)
            qx = mx + (cb * -ox - sb * -oy)
            qy = my + (sb * -ox + cb * -oy)
            fx, fy, tau_f = self._dipole(mr, -mf * sb, mf * cb, qx, qy)
            c, sn = cb, -sb  # rotation by -beta into the slave frame
            wx, wy = c * gx - sn * gy, sn * gx + c * gy
            torque = tau_f + cross(cx, cy, wx, wy)
        mfx, mfy = c * fx - sn * fy, sn * fx + c * fy
        bx, by = mfx + wx, mfy + wy
        rows = pressed_rows(self.rows, idx)
        f = -(rows[..., 6] * bx + rows[..., 7] * by + rows[..., 8] * torque)
        return coulomb_points(rows, self.alternatives, idx, f, bx, by, torque)


def flatten(value, shape: tuple[int, ...]):
    """A per-point array broadcast to ``shape`` and flattened (C order; its own unit); one
    value: a float (docs/model.md, "Numerical method")."""
    value = np.asarray(value, dtype=float)
    if value.size == 1:
        return float(value.reshape(()))
    return np.broadcast_to(value, shape).ravel()


class PointEvaluator:
    """``F_eps_f(q)`` of a whole batch, flattened to 1-D, on any subset of its points, for
    magnetic models other than point dipoles that can be restricted to a subset of the batch:
    ``model.take(index, shape)``, the model of the points ``index`` (flat C-order indices) of a
    batch of ``shape`` (:meth:`upsidedown.magnetics.finite.FiniteMagnetModel.take`).

    The arithmetic of :meth:`Balances.virtual_force`, term by term, on the points asked for:
    every per-point array of the solver and the track is broadcast and flattened once (one
    value stays a scalar), and a call poses, and asks the model about, only its own points.
    ``aligned_values`` holds ``F_eps_f`` at every point's aligned pose (computed to find the
    batch's shape, reused by the grid search).
    """

    def __init__(self, solver: Balances):
        p, tr, s = solver.p, solver.track, solver.p.slave
        weight = s.mass * p.gravity
        self.pose_fn = tr.pose_fn
        self.aligned_values = np.asarray(
            solver.virtual_force(np.asarray(tr.aligned, dtype=float)), dtype=float
        )
        self.shape = self.aligned_values.shape
        self.size = int(np.prod(self.shape))
        self.aligned_values = self.aligned_values.ravel()
        pieces = {
            "gx": weight * solver.gx,
            "gy": weight * solver.gy,
            "com_x": s.com_x,
            "com_y": s.com_y,
            "aligned": tr.aligned,
            "half": tr.half_window,
            "length_per_q": tr.length_per_q,
        }
        self.v = {key: flatten(value, self.shape) for key, value in pieces.items()}
        self.rows, self.alternatives = slave_blocks(solver, self.shape)
        self.pose_args = [flatten(value, self.shape) for value in tr.pose_args]
        # on a flat sheet the slave frame does not turn with q: its pose terms, and the cosine
        # and sine of the turn, once (planar_slave_pose, term by term)
        self.flat = not tr.is_angle
        if self.flat:
            d = tr.pose_data
            phi = flatten(d["phi"], self.shape)  # one turn for all stays one value
            for key in ("x0", "y0", "dx", "dy"):
                self.v[key] = flatten(d[key], self.shape)
            self.v["phi"], self.v["c"], self.v["sn"] = phi, np.cos(-phi), np.sin(-phi)
        # the model's per-point parameters flattened once; a call then only indexes them
        self.model = solver.magnets.take(np.arange(self.size), self.shape)

    def full(self, key: str) -> Array:
        """A per-point array (or scalar) expanded to all points, 1-D."""
        return np.broadcast_to(self.v[key], (self.size,))

    def __call__(self, q: Array, idx: NDArray[np.intp] | None = None) -> Array:
        """``F_eps_f`` (N) at positions ``q`` (1-D) of the points ``idx`` (all if None)."""
        if idx is None:
            idx = np.arange(self.size)
        pick = lambda v: v if isinstance(v, float) else v[idx]  # noqa: E731
        gx, gy, cx, cy = (pick(self.v[k]) for k in ("gx", "gy", "com_x", "com_y"))
        if self.flat:
            x0, y0, dx, dy, phi, c, sn = (
                pick(self.v[k]) for k in ("x0", "y0", "dx", "dy", "phi", "c", "sn")
            )
            qx, qy = x0 + q * dx, y0 - q * dy
        else:
            qx, qy, phi = self.pose_fn(q, *(pick(a) for a in self.pose_args))
        fx, fy, tau_f, _ = self.model.take(idx, (self.size,)).interaction(qx, qy, phi)
        if not self.flat:
            # Balances.slave_loads and virtual_force (geometry.rotate by -phi, cos and sin once)
            c, sn = np.cos(-phi), np.sin(-phi)
        wx, wy = c * gx - sn * gy, sn * gx + c * gy
        mfx, mfy = c * fx - sn * fy, sn * fx + c * fy
        torque = tau_f + cross(cx, cy, wx, wy)
        bx, by = mfx + wx, mfy + wy
        rows = pressed_rows(self.rows, idx)
        f = -(rows[..., 6] * bx + rows[..., 7] * by + rows[..., 8] * torque)
        return coulomb_points(rows, self.alternatives, idx, f, bx, by, torque)


class FullEvaluator:
    """``F_eps_f`` (Eq. 10, N) for magnetic models that cannot be restricted to a subset of the
    batch (no ``take``, see :class:`PointEvaluator`): evaluates the whole batch through
    :meth:`Balances.virtual_force` and picks the points asked for."""

    def __init__(self, solver: Balances):
        tr = solver.track
        self.solver = solver
        self.shape = np.shape(solver.virtual_force(np.asarray(tr.aligned, dtype=float)))
        self.size = int(np.prod(self.shape))
        self.v = {
            key: np.broadcast_to(np.asarray(val, dtype=float), self.shape).ravel()
            for key, val in (
                ("aligned", tr.aligned),
                ("half", tr.half_window),
                ("length_per_q", tr.length_per_q),
            )
        }

    def full(self, key: str) -> Array:
        return self.v[key]

    def __call__(self, q: Array, idx: NDArray[np.intp] | None = None) -> Array:
        x = self.v["aligned"].copy()
        x[slice(None) if idx is None else idx] = q
        f = self.solver.virtual_force(x.reshape(self.shape))
        f = np.broadcast_to(f, self.shape).ravel()
        return f if idx is None else f[idx]


def evaluator_for(solver: Balances):
    """The fastest evaluator of ``F_eps_f`` (Eq. 10, N; docs/model.md, "Numerical method") for
    ``solver``'s magnetic model: the flattened
    kernel for point dipoles, :class:`PointEvaluator` for models with ``take``, else
    :class:`FullEvaluator`."""
    magnets = solver.magnets
    if type(magnets) is DipoleModel:
        return DipoleKernel(solver)
    if callable(getattr(magnets, "take", None)):
        return PointEvaluator(solver)
    return FullEvaluator(solver)
