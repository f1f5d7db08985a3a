"""Magpylib evaluated directly at given poses: the reference for the force table.

``magpylib.getFT`` cuts the target into cells, each a dipole in the source's exact field
(milliseconds per pose). Magpylib uses ``mu0 = 4 pi 1e-7``; magnets are given to it by their
magnetisation ``M = m / V`` and its forces rescaled by ``mu0 / magpylib.mu_0``, so that finite
and dipole models share the project's ``mu0`` (Table 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...progress import task
from ..dipole import MU0
from .bodies import MagnetBody
from .requirement import magpylib

__all__ = [
    "DEFAULT_MESH",
    "DEFAULT_EPS",
    "PairForces",
    "slave_side_forces",
    "direct_forces",
    "direct_slave_force",
    "direct_interaction",
]

Array = NDArray[np.float64]

#: Default mesh level: a cylinder is cut into (2n, n, n) cells (arc, radius, height), a block
#: into (n, n, n). Level 8 is within about 0.3 % of the converged force at the gaps a robot
#: works at (measured in tests/validation/test_finite_reference.py).
DEFAULT_MESH = 8
#: Finite-difference step of Magpylib's field gradient, m (~1e-5 of the magnet size).
DEFAULT_EPS = 1e-7
#: Largest number of (pose x cell) evaluations handed to Magpylib at once (memory bound).
_CHUNK_CELLS = 200_000


@dataclass(frozen=True)
class PairForces:
    """Forces and torques between the two magnets, computed both ways (master frame, SI).

    Every field has the broadcast shape of the poses.

    Attributes
    ----------
    slave_force_x, slave_force_y : N - force on the slave (master as source).
    slave_torque : N·m - z-torque on the slave about its centre ``Q_f``.
    master_force_x, master_force_y : N - force on the master (slave as source).
    master_torque : N·m - z-torque on the master about its centre ``Q_r``.
    """

    slave_force_x: Array
    slave_force_y: Array
    slave_torque: Array
    master_force_x: Array
    master_force_y: Array
    master_torque: Array


def _orientations(phi_flat):
    from scipy.spatial.transform import Rotation  # noqa: PLC0415

    # local axis z -> +y (into the slave cart), then the slave frame's turn by phi about z
    turn = Rotation.from_rotvec(np.stack([0 * phi_flat, 0 * phi_flat, phi_flat], -1))
    return turn * Rotation.from_euler("x", -90, degrees=True)


def _master_orientation():
    from scipy.spatial.transform import Rotation  # noqa: PLC0415

    return Rotation.from_euler("x", 90, degrees=True)  # local z -> -y: moment (0, -m_r)


def _getft_chunks(make_pair, n_poses: int, cells: int, meshing, eps: float):
    """Run ``getFT`` over pose chunks; ``make_pair(sl)`` -> (source, target). Returns (F, T)."""
    magpy = magpylib()

    chunk = max(1, _CHUNK_CELLS // max(cells, 1))
    forces, torques = [], []
    starts = range(0, n_poses, chunk)
    with task(f"Magpylib forces ({n_poses:,} poses)", total=len(starts)) as advance:
        for start in starts:
            sl = slice(start, min(n_poses, start + chunk))
            source, target = make_pair(sl)
            f, t = magpy.getFT(source, target, meshing=meshing, eps=eps, squeeze=False)
            forces.append(f[0, :, 0, :])
            torques.append(t[0, :, 0, :])
            advance()
    return np.concatenate(forces), np.concatenate(torques)


def _side_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0, on_slave: bool):
    """Magpylib force and torque (about the target's centre) for flat pose arrays (p,).

    The target is the slave (``on_slave``: the master is the source) or the master (the slave
    is the source); the slave sits at ``(rx, ry)`` turned by ``phi``. Returns (p, 3) arrays.
    """
    magpy = magpylib()

    n = rx.size
    if n == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    positions = np.stack([rx, ry, np.zeros_like(rx)], -1)
    rots = _orientations(phi)
    fixed = master.magpylib_object(orientation=_master_orientation())
    target = slave if on_slave else master

    def make_pair(sl):
        moving = slave.magpylib_object(position=positions[sl], orientation=rots[sl])
        return (fixed, moving) if on_slave else (moving, fixed)

    meshing = target.meshing(mesh_level)
    f, t = _getft_chunks(make_pair, n, int(np.prod(meshing)), meshing, eps)
    scale = mu0 / magpy.mu_0
    return f * scale, t * scale


def slave_side_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0):
    """Magpylib force on the slave (N) and its torque about ``Q_f`` (N·m), master as the source
    (docs/model.md, "Finite magnets"),
    for flat pose arrays ``(p,)``: ``rx, ry`` (m), ``phi`` (rad). Returns two (p, 3) arrays."""
    return _side_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0, on_slave=True)


def _master_side(master, slave, rx, ry, phi, mesh_level, eps, mu0):
    """Force on the master and its torque about ``Q_r`` (slave as the source)."""
    return _side_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0, on_slave=False)


def direct_forces(
    master: MagnetBody,
    slave: MagnetBody,
    rx: ArrayLike,
    ry: ArrayLike,
    phi: ArrayLike,
    mesh_level: int = DEFAULT_MESH,
    eps: float = DEFAULT_EPS,
    mu0: float = MU0,
) -> PairForces:
    """Magpylib force and torque on each magnet from the other, at the given poses (N, N·m;
    docs/model.md, "Finite magnets").

    Parameters
    ----------
    master, slave : MagnetBody
    rx, ry : arrays, m - slave magnet centre in the master frame (broadcast together).
    phi : array, rad - slave frame rotation relative to the master frame.
    mesh_level : int - target mesh level (:meth:`MagnetBody.meshing`).
    eps : float, m - finite-difference step of the field gradient.
    mu0 : float, N/A² - permeability (the moments are kept, see the module notes).

    Returns
    -------
    PairForces
        Computed independently each way (no use of the third law): their balance is a test.
    """
    rx, ry, phi = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(rx, ry, phi))
    shape = rx.shape
    flat = [a.ravel() for a in (rx, ry, phi)]
    fs, ts = slave_side_forces(master, slave, *flat, mesh_level, float(eps), mu0)
    fm, tm = _master_side(master, slave, *flat, mesh_level, float(eps), mu0)
    return PairForces(
        slave_force_x=fs[:, 0].reshape(shape),
        slave_force_y=fs[:, 1].reshape(shape),
        slave_torque=ts[:, 2].reshape(shape),
        master_force_x=fm[:, 0].reshape(shape),
        master_force_y=fm[:, 1].reshape(shape),
        master_torque=tm[:, 2].reshape(shape),
    )


def direct_slave_force(
    master: MagnetBody,
    slave: MagnetBody,
    rx: ArrayLike,
    ry: ArrayLike,
    phi: ArrayLike,
    mesh_level: int = DEFAULT_MESH,
    eps: float = DEFAULT_EPS,
    mu0: float = MU0,
) -> tuple[Array, Array, Array]:
    """Magpylib force on the slave and its torque about ``Q_f`` only (docs/model.md, "Finite
    magnets"; half the cost of
    :func:`direct_forces`). Returns ``(Fx, Fy, tau_slave)`` in N and N·m, master frame."""
    rx, ry, phi = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(rx, ry, phi))
    f, t = slave_side_forces(
        master, slave, rx.ravel(), ry.ravel(), phi.ravel(), mesh_level, float(eps), mu0
    )
    return f[:, 0].reshape(rx.shape), f[:, 1].reshape(rx.shape), t[:, 2].reshape(rx.shape)


def direct_interaction(
    master: MagnetBody,
    slave: MagnetBody,
    rx: ArrayLike,
    ry: ArrayLike,
    phi: ArrayLike,
    mesh_level: int = DEFAULT_MESH,
    eps: float = DEFAULT_EPS,
    mu0: float = MU0,
) -> tuple[Array, Array, Array, Array]:
    """:meth:`MagneticModel.interaction` evaluated directly with Magpylib (no table; the finite
    magnets' Eq. 1-3, docs/model.md, "Finite magnets").

    Returns ``(Fx, Fy, tau_slave, tau_master)`` like the dipole model: force on the slave
    (N, master frame), torque on the slave about ``Q_f`` and on the master about ``Q_r``
    (N·m), the master's torque computed with the slave as the source.
    """
    p = direct_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0)
    return p.slave_force_x, p.slave_force_y, p.slave_torque, p.master_torque
