"""Magnet arrays of point dipoles in three dimensions (Eq. 1-3 summed pair by pair).

A cart carries a :class:`MagnetSet`: the positions and moments of its magnets in the cart's
own frame (origin at its reference point ``Q``, docs/model.md, "Heading and the lateral
direction (three-dimensional model)"). :func:`array_interaction` sums the exact point-dipole
force and torque (:func:`upsidedown.magnetics.dipole_force`, :func:`dipole_torque`) over
every master-slave pair; torques are taken about each cart's reference point.

Everything is batched: positions and moments are ``(..., K, 3)`` (``K`` magnets; a batch of
designs in the leading axes), the slave's pose ``(..., 3)`` and ``(..., 3, 3)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..magnetics import MU0, dipole_energy, dipole_force, dipole_torque

__all__ = ["MagnetSet", "Interaction", "array_interaction", "array_energy", "single_magnet"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class MagnetSet:
    """A cart's point dipoles in its own frame.

    Attributes
    ----------
    positions : array (..., K, 3), m — magnet centres relative to the cart's reference point.
    moments : array (..., K, 3), A·m² — dipole moments, cart frame. A magnet of zero moment
        (padding a batch of rows of different lengths) contributes nothing.
    """

    positions: Array
    moments: Array

    def __post_init__(self):
        for name in ("positions", "moments"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.ndim < 2 or value.shape[-1] != 3:
                raise ValueError(f"{name} must have shape (..., K, 3), got {value.shape}")
            object.__setattr__(self, name, value)

    @property
    def count(self) -> int:
        return int(np.broadcast_shapes(self.positions.shape, self.moments.shape)[-2])


def single_magnet(moment: ArrayLike, sign: float) -> MagnetSet:
    """One magnet at the reference point, moment ``sign * moment`` along the cart's ``y``
    (``sign = -1``: the master's magnet, into the sheet; ``+1``: the slave's). ``moment``
    (A·m²) may be a batch of shape (...); the set then has shape (..., 1, 3)."""
    moment = np.asarray(moment, dtype=float)
    zero = np.zeros_like(moment)
    m = np.stack([zero, sign * moment, zero], axis=-1)[..., None, :]
    return MagnetSet(np.zeros((1, 3)), m)


@dataclass(frozen=True)
class Interaction:
    """Magnetic loads between the carts, master frame (arrays (..., 3)).

    ``force`` acts on the slave (the master feels ``-force``); ``slave_torque`` is about the
    slave's reference point ``Q_f``, ``master_torque`` about the master's ``Q_r``.
    """

    force: Array
    slave_torque: Array
    master_torque: Array


def _slave_in_master(slave: MagnetSet, offset: Array, rotation: Array):
    """Slave magnet centres relative to ``Q_f`` and moments, both in the master frame."""
    arm = np.einsum("...ij,...kj->...ki", rotation, slave.positions)
    moments = np.einsum("...ij,...kj->...ki", rotation, slave.moments)
    return arm, moments


def array_interaction(
    master: MagnetSet,
    slave: MagnetSet,
    offset: ArrayLike,
    rotation: ArrayLike,
    mu0: float = MU0,
) -> Interaction:
    """Force and torques between two magnet arrays, summed over all pairs (Eq. 1-3).

    Parameters
    ----------
    master, slave : MagnetSet — each in its own cart frame.
    offset : array (..., 3), m — the slave's reference point ``Q_f`` in the master frame.
    rotation : array (..., 3, 3) — slave-frame vectors to the master frame
        (:func:`~upsidedown.spatial.frames.slave_rotation`).
    mu0 : float, N/A²

    Returns
    -------
    Interaction — force on the slave, torque on the slave about ``Q_f`` and torque on the
    master about ``Q_r``, all in the master frame. The master's torque follows from the
    angular-momentum balance ``tau_r + tau_f + Q_f x F = 0``, exact for point dipoles.
    """
    offset = np.asarray(offset, dtype=float)
    rotation = np.asarray(rotation, dtype=float)
    arm, m_slave = _slave_in_master(slave, offset, rotation)  # (..., J, 3)
    centres = offset[..., None, :] + arm
    r = centres[..., None, :, :] - master.positions[..., :, None, :]  # (..., K, J, 3)
    m_master = master.moments[..., :, None, :]
    m_target = m_slave[..., None, :, :]
    force_pairs = dipole_force(m_master, m_target, r, mu0)
    torque_pairs = dipole_torque(m_master, m_target, r, mu0)
    force_on_each = force_pairs.sum(axis=-3)  # (..., J, 3), per slave magnet
    force = force_on_each.sum(axis=-2)
    torque = torque_pairs.sum(axis=(-3, -2)) + np.cross(arm, force_on_each).sum(axis=-2)
    master_torque = -torque - np.cross(offset, force)
    return Interaction(force, torque, master_torque)


def array_energy(
    master: MagnetSet,
    slave: MagnetSet,
    offset: ArrayLike,
    rotation: ArrayLike,
    mu0: float = MU0,
) -> Array:
    """Interaction energy of the two arrays, J: ``U = -sum m_j . B_k(r_kj)`` (Eq. 1)."""
    offset = np.asarray(offset, dtype=float)
    rotation = np.asarray(rotation, dtype=float)
    arm, m_slave = _slave_in_master(slave, offset, rotation)
    r = (offset[..., None, :] + arm)[..., None, :, :] - master.positions[..., :, None, :]
    pairs = dipole_energy(master.moments[..., :, None, :], m_slave[..., None, :, :], r, mu0)
    return pairs.sum(axis=(-2, -1))
