"""Frames of the three-dimensional model: gravity at a heading, the slave's rotation.

docs/model.md, "Heading and the lateral direction (three-dimensional model)": the master frame
``(x, y, z)`` has ``x`` along the travel, ``y`` from the sheet into the master and
``z = x × y``; the slave frame is the master frame turned by ``pi`` about ``z`` (flat sheet,
Eq. 6) and then, for the stability analysis only, yawed by ``delta`` about the sheet normal.
All functions are batched over leading axes; SI units and radians.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["gravity_vector", "slave_rotation", "FLIP"]

Array = NDArray[np.float64]

#: The slave frame's axes in the master frame on a flat sheet, unyawed: ``x' = -x``,
#: ``y' = -y``, ``z' = z`` (the rotation by ``pi`` about ``z`` of Eq. 6).
FLIP = np.diag([-1.0, -1.0, 1.0])


def gravity_vector(theta: ArrayLike, heading: ArrayLike) -> tuple[Array, Array, Array]:
    """World-down unit vector in the master frame, ``(gx, gy, gz)``.

    ``g_hat = (-cos(theta) cos(psi), sin(theta), -cos(theta) sin(psi))``: ``theta`` the
    sheet's inclination (-pi/2 floor, 0 wall, +pi/2 ceiling; the planar gravity angle),
    ``psi`` the heading from the direction of steepest ascent (0 straight up, pi/2 across
    with the master's +z side uphill, pi straight down). With ``psi = 0`` it is the planar
    ``(-cos theta, sin theta)`` of :func:`upsidedown.geometry.gravity_direction`.
    """
    theta = np.asarray(theta, dtype=float)
    heading = np.asarray(heading, dtype=float)
    c = np.cos(theta)
    return -c * np.cos(heading), np.sin(theta) + 0.0 * heading, -c * np.sin(heading)


def slave_rotation(delta: ArrayLike = 0.0) -> Array:
    """Rotation (..., 3, 3) taking slave-frame vectors to the master frame: the flat sheet's
    turn by ``pi`` about ``z`` (:data:`FLIP`), then a yaw by ``delta`` (rad) about the master's
    ``+y`` axis (the sheet normal). ``delta > 0`` turns the slave's direction of travel
    (its ``-x'``, the master's ``+x`` at ``delta = 0``) towards ``-z``."""
    delta = np.asarray(delta, dtype=float)
    c, s = np.cos(delta), np.sin(delta)
    zero, one = np.zeros_like(c), np.ones_like(c)
    yaw = np.stack(
        [
            np.stack([c, zero, s], axis=-1),
            np.stack([zero, one, zero], axis=-1),
            np.stack([-s, zero, c], axis=-1),
        ],
        axis=-2,
    )
    return yaw @ FLIP
