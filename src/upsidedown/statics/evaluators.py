"""Fast evaluators of the slave's virtual force ``F_eps_f(q)`` on any subset of a batch.

The equilibrium search (:mod:`.roots`) asks only about the points still iterating.
:class:`DipoleKernel` is the flattened arithmetic for point dipoles; :class:`PointEvaluator`
serves magnetic models that can be restricted to a subset (``take``, finite magnets);
:class:`FullEvaluator` the others. :func:`evaluator_for` picks one.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..magnetics import DipoleModel
from .balances import Balances, cross

__all__ = ["DipoleKernel", "PointEvaluator", "FullEvaluator", "evaluator_for", "flatten"]

Array = NDArray[np.float64]


class DipoleKernel:
    """``F_eps_f(q)`` of a whole batch, flattened to 1-D, on any subset of its points.

    The same arithmetic as :meth:`Balances.virtual_force` for point dipoles, but every
    per-point array is broadcast and flattened once, the pose terms that do not depend on
    ``q`` (all of them on a flat sheet: the slave frame does not turn) are computed once, and
    a call evaluates only the points it is given. Arrays that are the same for every point
    stay scalars.
    """

    def __init__(self, solver: Balances):
        p, tr, s = solver.p, solver.track, solver.p.slave
        inv = solver.slave_inv
        mags = solver.magnets
        weight = s.mass * p.gravity
        self.mu0 = mags.mu0
        self.flat = not tr.is_angle
        pieces = {
            "i40": inv[..., 4, 0],
            "i41": inv[..., 4, 1],
            "i44": inv[..., 4, 4],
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
        self.shape = np.broadcast_shapes(*(np.shape(v) for v in pieces.values()))
        self.size = int(np.prod(self.shape))
        self.v = {}
        for key, value in pieces.items():
            value = np.asarray(value, dtype=float)
            if value.size == 1:
                self.v[key] = float(value.reshape(()))
            else:
                self.v[key] = np.broadcast_to(value, self.shape).ravel()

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
        """:func:`~upsidedown.magnetics.planar_dipole_interaction` for the master moment
        ``(0, -mr)`` (its zero x-component dropped) and without the master's torque:
        force ``(fx, fy)`` on the slave moment ``(tx, ty)`` at ``(rx, ry)``, torque on it."""
        r2 = rx * rx + ry * ry
        dist = np.sqrt(r2)
        ux, uy = rx / dist, ry / dist
        s_u = -mr * uy
        t_u = tx * ux + ty * uy
        k_force = 3 * self.mu0 / (4 * np.pi) / (r2 * r2)
        radial = -mr * ty - 5 * s_u * t_u
        fx = k_force * (s_u * tx + radial * ux)
        fy = k_force * (s_u * ty - t_u * mr + radial * uy)
        k_field = self.mu0 / (4 * np.pi) / (r2 * dist)
        tau = k_field * (tx * (3 * uy * s_u + mr) - ty * (3 * ux * s_u))
        return fx, fy, tau

    def __call__(self, q: Array, idx: NDArray[np.intp] | None = None) -> Array:
        """``F_eps_f`` (N) at positions ``q`` (1-D) of the points ``idx`` (all if None)."""
        i40, i41, i44, mr = self._at(idx, "i40", "i41", "i44", "mr")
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
        return -(i40 * (mfx + wx) + i41 * (mfy + wy) + i44 * torque)


def flatten(value, shape: tuple[int, ...]):
    """A per-point array broadcast to ``shape`` and flattened (C order); one value: a float."""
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
        inv = solver.slave_inv
        weight = s.mass * p.gravity
        self.pose_fn = tr.pose_fn
        self.aligned_values = np.asarray(
            solver.virtual_force(np.asarray(tr.aligned, dtype=float)), dtype=float
        )
        self.shape = self.aligned_values.shape
        self.size = int(np.prod(self.shape))
        self.aligned_values = self.aligned_values.ravel()
        pieces = {
            "i40": inv[..., 4, 0],
            "i41": inv[..., 4, 1],
            "i44": inv[..., 4, 4],
            "gx": weight * solver.gx,
            "gy": weight * solver.gy,
            "com_x": s.com_x,
            "com_y": s.com_y,
            "aligned": tr.aligned,
            "half": tr.half_window,
            "length_per_q": tr.length_per_q,
        }
        self.v = {key: flatten(value, self.shape) for key, value in pieces.items()}
        self.pose_args = [flatten(value, self.shape) for value in tr.pose_args]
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
        i40, i41, i44, gx, gy, cx, cy = (
            pick(self.v[k]) for k in ("i40", "i41", "i44", "gx", "gy", "com_x", "com_y")
        )
        qx, qy, phi = self.pose_fn(q, *(pick(a) for a in self.pose_args))
        fx, fy, tau_f, _ = self.model.take(idx, (self.size,)).interaction(qx, qy, phi)
        # Balances.slave_loads and virtual_force (geometry.rotate by -phi, its cos and sin once)
        c, sn = np.cos(-phi), np.sin(-phi)
        wx, wy = c * gx - sn * gy, sn * gx + c * gy
        mfx, mfy = c * fx - sn * fy, sn * fx + c * fy
        torque = tau_f + cross(cx, cy, wx, wy)
        return -(i40 * (mfx + wx) + i41 * (mfy + wy) + i44 * torque)


class FullEvaluator:
    """Fallback for magnetic models that cannot be restricted to a subset of the batch (no
    ``take``, see :class:`PointEvaluator`): evaluates the whole batch through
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
    """The fastest evaluator of ``F_eps_f`` for ``solver``'s magnetic model: the flattened
    kernel for point dipoles, :class:`PointEvaluator` for models with ``take``, else
    :class:`FullEvaluator`."""
    magnets = solver.magnets
    if type(magnets) is DipoleModel:
        return DipoleKernel(solver)
    if callable(getattr(magnets, "take", None)):
        return PointEvaluator(solver)
    return FullEvaluator(solver)
