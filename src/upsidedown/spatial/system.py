"""The slave's and the master's three-dimensional balances on a flattened batch.

:class:`SpatialSystem` broadcasts every per-point input of a batch once, flattens it to 1-D
and evaluates the slave's balance at any pose ``(s_x, s_z, delta)`` of any subset of the
points, so that the equilibrium search (:mod:`.search`) asks only about the points still
iterating. Per-point quantities that are the same for every point stay scalars (or leading
size 1). SI units.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .balances import master_matrix, slave_matrix, wrench
from .frames import FLIP, gravity_vector, slave_rotation
from .magnets import Interaction, MagnetSet, array_interaction
from .params import SpatialParams

__all__ = ["SpatialSystem", "SlaveState"]

Array = NDArray[np.float64]


class SlaveState:
    """The slave's balance at a pose: its unknowns and the magnetic loads (master frame)."""

    def __init__(self, unknowns: Array, interaction: Interaction, offset: Array):
        #: (m, 6): N0, N1, Ns (N), L (N, along +z'), F_eps (N), C (N·m)
        self.unknowns = unknowns
        self.interaction = interaction
        #: (m, 3): the slave's reference point in the master frame, m
        self.offset = offset


def _leading(value: Array, trailing: int) -> tuple[int, ...]:
    return np.shape(value)[: np.ndim(value) - trailing]


class SpatialSystem:
    """A batch of configurations: a design (batch) on a flat sheet of ``thickness`` (m) at
    inclination ``theta`` and heading ``heading`` (rad), flattened to ``n`` points."""

    def __init__(self, p: SpatialParams, thickness, theta, heading):
        m, s = p.master, p.slave
        thickness = np.asarray(thickness, dtype=float)
        gx, gy, gz = gravity_vector(theta, heading)
        distance = m.planar.height + thickness + s.planar.height
        scalars = {
            "y_f": -distance,
            "distance": distance,
            "half": 1.5 * distance,
            "gx": gx,
            "gy": gy,
            "gz": gz,
            "weight_f": s.planar.mass * p.gravity,
            "weight_r": m.planar.mass * p.gravity,
            "cfx": s.planar.com_x,
            "cfy": s.planar.com_y,
            "cfz": s.com_z,
            "crx": m.planar.com_x,
            "cry": m.planar.com_y,
            "crz": m.com_z,
            # forward (+x) distance of the slave's axle from Q_f, and of its skid from the axle
            "axle_x": -s.planar.wheel_x + 0.0 * s.planar.height,
            "skid_arm": s.planar.wheel_x - s.planar.skid_x,
            "mu0f": s.planar.wheel_friction,
            "mu1f": s.planar.skid_friction,
            "side_f": s.side_friction,
            "mu0r": m.planar.wheel_friction,
            "mu1r": m.planar.skid_friction,
            "side_r": m.side_friction,
            "radius_r": m.planar.wheel_radius,
        }
        matrices = {"slave_inv": slave_matrix(s), "master_inv": master_matrix(m)}
        magnets = {
            "mp": m.magnets.positions,
            "mm": m.magnets.moments,
            "sp": s.magnets.positions,
            "sm": s.magnets.moments,
        }
        self.shape = np.broadcast_shapes(
            *(np.shape(v) for v in scalars.values()),
            *(_leading(v, 2) for v in matrices.values()),
            *(_leading(v, 2) for v in magnets.values()),
        )
        self.n = int(np.prod(self.shape, dtype=np.int64))
        self.mu0 = p.mu0
        self.v: dict[str, object] = {}
        for key, value in scalars.items():
            value = np.asarray(value, dtype=float)
            self.v[key] = (
                float(value.reshape(()))
                if value.size == 1
                else np.broadcast_to(value, self.shape).ravel()
            )
        for key, value in {**matrices, **magnets}.items():
            value = np.asarray(value, dtype=float)
            lead, tail = _leading(value, 2), value.shape[-2:]
            if int(np.prod(lead, dtype=np.int64)) == 1:
                self.v[key] = value.reshape((1, *tail))
            else:
                self.v[key] = np.broadcast_to(value, self.shape + tail).reshape((self.n, *tail))

    def full(self, key: str) -> Array:
        """A per-point scalar expanded to all ``n`` points (1-D)."""
        return np.broadcast_to(self.v[key], (self.n,))

    def pick(self, key: str, idx):
        """The values of ``key`` at the points ``idx`` (flat indices)."""
        value = self.v[key]
        if isinstance(value, float) or idx is None:
            return value
        if value.ndim == 3:
            return value if value.shape[0] == 1 else value[idx]
        return value[idx]

    def gravity(self, idx, weight: str) -> Array:
        """A cart's weight, master frame, (m, 3) N."""
        w = self.pick(weight, idx)
        g = [self.pick(k, idx) for k in ("gx", "gy", "gz")]
        return np.stack(np.broadcast_arrays(*(w * c for c in g)), axis=-1)

    def com(self, idx, cart: str) -> Array:
        keys = ("cfx", "cfy", "cfz") if cart == "slave" else ("crx", "cry", "crz")
        return np.stack(np.broadcast_arrays(*(self.pick(k, idx) for k in keys)), axis=-1)

    def slave(self, sx: Array, sz: Array, idx, delta=0.0) -> SlaveState:
        """The slave's balance with its reference point at ``(sx, y_f, sz)`` (master frame, m)
        and yawed by ``delta`` (rad) about the sheet normal, for the points ``idx``."""
        sx = np.asarray(sx, dtype=float)
        y_f = np.broadcast_to(self.pick("y_f", idx), sx.shape)
        offset = np.stack([sx, y_f, np.broadcast_to(sz, sx.shape)], axis=-1)
        rotation = FLIP if np.ndim(delta) == 0 and delta == 0.0 else slave_rotation(delta)
        master = MagnetSet(self.pick("mp", idx), self.pick("mm", idx))
        slave = MagnetSet(self.pick("sp", idx), self.pick("sm", idx))
        inter = array_interaction(master, slave, offset, rotation, self.mu0)
        to_body = np.swapaxes(rotation, -1, -2)
        force = np.einsum("...ij,...j->...i", to_body, inter.force)
        torque = np.einsum("...ij,...j->...i", to_body, inter.slave_torque)
        weight = np.einsum("...ij,...j->...i", to_body, self.gravity(idx, "weight_f"))
        loads = wrench(force, torque, weight, self.com(idx, "slave"))
        unknowns = -np.einsum("...ij,...j->...i", self.pick("slave_inv", idx), loads)
        return SlaveState(unknowns, inter, offset)

    def residual(self, sx: Array, sz: Array, idx, delta=0.0) -> tuple[Array, Array]:
        """``(F_eps, C)`` at the pose: the force along ``+x'`` (N) and the couple about
        ``+y'`` (N·m) that would hold the slave there; both vanish at its equilibrium."""
        u = self.slave(sx, sz, idx, delta).unknowns
        return u[..., 4], u[..., 5]

    def master(self, state: SlaveState, idx) -> Array:
        """The master's unknowns (m, 6): N0, N1, Ns, T0, T1, L (N), for the slave's pose."""
        inter = state.interaction
        loads = wrench(
            -inter.force,
            inter.master_torque,
            self.gravity(idx, "weight_r"),
            self.com(idx, "master"),
        )
        return -np.einsum("...ij,...j->...i", self.pick("master_inv", idx), loads)
