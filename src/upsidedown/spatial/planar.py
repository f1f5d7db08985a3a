"""Magnet arrays in the planar model: the arrays' in-plane loads for the planar core.

:class:`ArrayPlanarModel` is a :class:`~upsidedown.magnetics.MagneticModel`: the planar core
(bends, ramps, parking, routes) calls ``interaction(rx, ry, phi)`` with the slave's pose in the
plane of travel and gets the force on the slave in that plane and the torques about ``z``,
summed over every master-slave pair of the two arrays (:func:`.magnets.array_interaction`).
It leaves out the loads out of the plane, which vanish for arrays symmetric about the centre
line (docs/model.md, "Heading and the lateral direction (three-dimensional model)").
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..design import Robot
from ..magnetics import MU0
from ..statics import Params
from .magnets import MagnetSet, array_interaction
from .params import cart_magnets

__all__ = ["ArrayPlanarModel", "planar_array_model"]

Array = NDArray[np.float64]


def _turn(phi: Array) -> Array:
    """Rotation by ``phi`` about ``z``, (..., 3, 3)."""
    c, s = np.cos(phi), np.sin(phi)
    zero, one = np.zeros_like(c), np.ones_like(c)
    return np.stack(
        [
            np.stack([c, -s, zero], -1),
            np.stack([s, c, zero], -1),
            np.stack([zero, zero, one], -1),
        ],
        -2,
    )


class ArrayPlanarModel:
    """The in-plane interaction of two magnet arrays (point dipoles), for the planar core.

    Parameters
    ----------
    master, slave : MagnetSet — each cart's magnets in its own frame; a batch of designs in
        leading axes that broadcast with the core's batch.
    mu0 : float, N/A²
    """

    def __init__(self, master: MagnetSet, slave: MagnetSet, mu0: float = MU0):
        self.master = master
        self.slave = slave
        self.mu0 = mu0

    def interaction(self, rx, ry, phi):
        """``(Fx, Fy, tau_slave, tau_master)``: the force on the slave (N, master frame) and
        the z-torques on the slave about ``Q_f`` and on the master about ``Q_r`` (N·m), with
        the slave's reference point at ``(rx, ry)`` and its frame turned by ``phi``."""
        rx, ry, phi = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (rx, ry, phi)))
        offset = np.stack([rx, ry, np.zeros_like(rx)], axis=-1)
        inter = array_interaction(self.master, self.slave, offset, _turn(phi), self.mu0)
        return (
            inter.force[..., 0],
            inter.force[..., 1],
            inter.slave_torque[..., 2],
            inter.master_torque[..., 2],
        )

    def take(self, index, shape: tuple[int, ...]) -> ArrayPlanarModel:
        """The model of the points ``index`` (flat C-order indices) of a batch of ``shape``."""

        def pick(values: Array) -> Array:
            lead = values.shape[:-2]
            if int(np.prod(lead, dtype=np.int64)) == 1:
                return values.reshape(values.shape[-2:])
            full = np.broadcast_to(values, (*shape, *values.shape[-2:]))
            return full.reshape((-1, *values.shape[-2:]))[index]

        return ArrayPlanarModel(
            MagnetSet(pick(self.master.positions), pick(self.master.moments)),
            MagnetSet(pick(self.slave.positions), pick(self.slave.moments)),
            self.mu0,
        )


def planar_array_model(robot: Robot, params: Params) -> ArrayPlanarModel:
    """The planar model of the robot's magnet arrays (moments from ``params``: a row's copies
    take the batched moment)."""
    return ArrayPlanarModel(
        cart_magnets(robot.master, "master", params.master.moment),
        cart_magnets(robot.slave, "slave", params.slave.moment),
        params.mu0,
    )
