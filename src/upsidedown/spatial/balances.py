"""The carts' balances in three dimensions as linear maps (docs/model.md, "Heading and the
lateral direction (three-dimensional model)").

Each cart touches its surface at three points: a wheel pair at ``(x_w, -h, +-w/2)`` (index
0 the wheel on the ``+z`` side, 1 the one on the ``-z`` side) and a skid at
``(x_s, -h, z_s)``. In the cart's own frame the contact geometry does not move, so each 6x6
matrix (three forces, three moments about the cart's reference point) is built and inverted
once per design.

Slave (its own frame, unknowns ``N0, N1, Ns, L, F_eps, C``): the wheels roll along ``x'``
with rolling resistance ``mu_0f N`` along ``+x'``, the skid slides with ``mu_1f Ns`` along
``+x'`` (the slave is dragged along ``-x'``), ``L`` is the wheels' summed side force along
``+z'``, ``F_eps`` the force along ``+x'`` at ``Q_f`` and ``C`` the couple about ``+y'`` that
would hold the slave where it is (both zero at its equilibrium).

Master (its frame, unknowns ``N0, N1, Ns, T0, T1, L``): the skid slides with ``mu_1r Ns``
along ``-x``, ``T0, T1`` are the wheels' tractions along ``+x`` (one driven axle: both turn
at one speed), ``L`` their summed side force along ``+z``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..statics.balances import inverse, stack_matrix
from .params import SpatialCart

__all__ = ["slave_matrix", "master_matrix", "wrench", "wheel_lateral_positions"]

Array = NDArray[np.float64]


def wheel_lateral_positions(cart: SpatialCart) -> tuple[Array, Array]:
    """``z`` of the two wheels (m): ``+w/2`` and ``-w/2``."""
    half = 0.5 * cart.track_width
    return half, -half


def slave_matrix(cart: SpatialCart) -> Array:
    """Inverse of the slave's 6x6 balance matrix (rows Fx', Fy', Fz', Mx', My', Mz' about
    ``Q_f``; columns N0, N1, Ns, L, F_eps, C), shape (..., 6, 6)."""
    p = cart.planar
    h, xw, xs = p.height, p.wheel_x, p.skid_x
    mu0, mu1 = p.wheel_friction, p.skid_friction
    z0, z1 = wheel_lateral_positions(cart)
    zs = cart.skid_z
    zero = np.zeros_like(h + xw + xs + mu0 + mu1 + z0 + zs)
    one = zero + 1.0
    rows = [
        [mu0 + zero, mu0 + zero, mu1 + zero, zero, one, zero],
        [one, one, one, zero, zero, zero],
        [zero, zero, zero, one, zero, zero],
        [-z0 + zero, -z1 + zero, -zs + zero, -h + zero, zero, zero],
        [mu0 * z0, mu0 * z1, mu1 * zs, -xw + zero, zero, one],
        [xw + h * mu0, xw + h * mu0, xs + h * mu1, zero, zero, zero],
    ]
    return inverse(stack_matrix(rows), "slave (three-dimensional)")


def master_matrix(cart: SpatialCart) -> Array:
    """Inverse of the master's 6x6 balance matrix (rows Fx, Fy, Fz, Mx, My, Mz about ``Q_r``;
    columns N0, N1, Ns, T0, T1, L), shape (..., 6, 6)."""
    p = cart.planar
    h, xw, xs, mu1 = p.height, p.wheel_x, p.skid_x, p.skid_friction
    z0, z1 = wheel_lateral_positions(cart)
    zs = cart.skid_z
    zero = np.zeros_like(h + xw + xs + mu1 + z0 + zs)
    one = zero + 1.0
    rows = [
        [zero, zero, -mu1 + zero, one, one, zero],
        [one, one, one, zero, zero, zero],
        [zero, zero, zero, zero, zero, one],
        [-z0 + zero, -z1 + zero, -zs + zero, zero, zero, -h + zero],
        [zero, zero, -mu1 * zs + zero, z0 + zero, z1 + zero, -xw + zero],
        [xw + zero, xw + zero, xs - h * mu1 + zero, h + zero, h + zero, zero],
    ]
    return inverse(stack_matrix(rows), "master (three-dimensional)")


def wrench(force: Array, torque: Array, weight: Array, com: Array) -> Array:
    """The loads on a cart as a 6-vector (..., 6): ``force + weight`` and
    ``torque + com x weight`` (moments about the cart's reference point). All (..., 3)."""
    return np.concatenate([force + weight, torque + np.cross(com, weight)], axis=-1)
