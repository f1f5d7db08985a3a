"""Finite (cylinder and block) magnets through Magpylib: the statics' alternative to dipoles.

The paper models both cart magnets as point dipoles (Eq. 1-3). Real magnets are cylinders or
blocks of uniformly magnetised material, and at the gaps a sandwich robot works at the point
dipole over-estimates the pull by a factor of 1.2-4 (see :mod:`upsidedown.figures.dipole_error`).
This module computes the force and torque between two uniformly magnetised bodies with
Magpylib (``magpylib.getFT``: the target is cut into cells, each a dipole in the source's exact
field) and makes it fast enough for the batched statics with a precomputed, cached table.

Layers, from the bottom up:

1. :class:`MagnetBody` - shape, dimensions and moment of one magnet (SI); the outline of both
   bodies in the plane of motion and :func:`body_gap`, the distance between them.
2. :func:`direct_forces` / :func:`direct_interaction` - Magpylib evaluated at given poses
   (milliseconds per pose): the reference for everything above it.
3. :class:`ForceTable` - normalised corrections to the dipole force and torque on a grid over
   the relative pose, interpolated with a tensor-product cubic B-spline (continuous first and
   second derivatives, which the equilibrium search relies on), cached on disk.
4. :class:`FiniteMagnetModel` - the :class:`~upsidedown.magnetics.MagneticModel` the statics
   call; :func:`finite_model` builds it for a design.

Frames (MODEL.md): master frame ``(x, y)``, ``y`` from the sheet into the master, ``z`` out of
the plane of motion. Both magnets are magnetised along their own cart's normal: the master's
axis along ``y`` with moment ``(0, -m_r)``, the slave's along ``y'`` with moment ``(0, +m_f)`` in
its frame, which is the master frame turned by ``phi`` (``phi = pi``: aligned, attracting). A
magnet's ``width`` lies along its cart's ``x``, its ``length`` along the axis (normal to the
cart) and its ``depth`` along ``z`` (a cylinder's width and depth are its diameter).

Table coordinates. A pose ``(rx, ry, phi)`` is written as

* ``psi = atan2(rx, -ry)``: direction of the slave magnet seen from the master magnet
  (0: straight across the sheet, > 0 ahead), tabulated over ``|psi| <= psi_max``;
* ``w`` in ``[0, 1]``, a radial coordinate with ``1 - r_in(psi) / r = (e^{k w} - 1) / (e^k - 1)``
  (``k = 3``): 0 on the table's inner boundary ``r_in(psi)`` (a smooth super-ellipse just outside
  the touching outline of the aligned bodies, ``gap_min`` away from it), 1 at infinite distance;
  nodes are 20 times denser near contact than far away, and ``r(w)`` is smooth with a non-zero
  slope everywhere, so the interpolant's derivatives in ``r`` stay bounded;
* ``delta = phi - pi``: relative tilt of the two magnet axes, ``|delta| <= delta_max``.

What is tabulated is the finite result minus the dipole result, divided by the dipole scale
``F0 = 3 mu0 m_r m_f / (4 pi r^4)`` (forces) and ``T0 = mu0 m_r m_f / (4 pi r^3)`` (torque). It is
independent of the moments and of ``mu0`` and vanishes at infinite distance (finite magnets
converge to dipoles), which the grid enforces exactly at ``w = 1``.

Where the table does not reach:

* ``|psi| > psi_max`` or ``|delta| > delta_max``: the point-dipole model (the slave beside or
  above the master, or tilted further than any ramp the table was built for); a jump of the
  size of the local correction at that boundary. Such poses do not occur on the sheets this
  project models with the default ranges.
* inside the inner boundary but not touching: Magpylib directly (slow, exact to the mesh).
* bodies touching or overlapping (``body_gap <= 0``): NaN, and
  :meth:`FiniteMagnetModel.touching` says so (the statics flag ``MAGNETS_TOUCH``).

The master's torque is not tabulated: it follows from angular momentum balance,
``tau_r = -tau_f - (Q_f - Q_r) x F_f``, exact for the interaction of two rigid bodies (checked
against the direct Magpylib computation the other way round in the tests).

Moments other than the table's (sweeps over ``magnet_moment``) scale every force and torque by
``(m_r m_f) / (m_r0 m_f0)``: exact for uniformly magnetised magnets of fixed shape.

Magpylib uses ``mu0 = 4 pi 1e-7``; the project uses the paper's ``mu0`` (Table 1). Magnets are
given to Magpylib by their magnetisation ``M = m / V`` and its forces rescaled by
``mu0 / magpylib.mu_0``, so that finite and dipole models share one ``mu0`` and converge
exactly far away.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .io import DesignError, atomic_write
from .magnetics import MU0, planar_dipole_interaction

__all__ = [
    "MagnetBody",
    "MagnetDimensionsError",
    "missing_dimensions",
    "TableSpec",
    "PairForces",
    "ForceTable",
    "FiniteMagnetModel",
    "body_gap",
    "direct_forces",
    "direct_slave_force",
    "direct_interaction",
    "finite_model",
    "cache_dir",
    "DEFAULT_MESH",
    "DEFAULT_EPS",
    "DEFAULT_TABLE",
]

log = logging.getLogger(__name__)

Array = NDArray[np.float64]

#: Default mesh level: a cylinder is cut into (2n, n, n) cells (arc, radius, height), a block
#: into (n, n, n). Level 8 is within about 0.3 % of the converged force at the gaps a robot
#: works at (measured in tests/validation/test_finite_reference.py).
DEFAULT_MESH = 8
#: Finite-difference step of Magpylib's field gradient, m (~1e-5 of the magnet size).
DEFAULT_EPS = 1e-7
#: Largest number of (pose x cell) evaluations handed to Magpylib at once (memory bound).
_CHUNK_CELLS = 200_000
#: Version of the table's content; bump when the tabulated quantity changes.
_TABLE_FORMAT = 2


# --------------------------------------------------------------------------- bodies


class MagnetDimensionsError(DesignError):
    """A design whose magnets have no dimensions, used with the finite-magnet model.

    A :class:`~upsidedown.io.DesignError` (bad input, exit status 2 on the command line); the
    message names the missing fields, e.g. ``master.magnet.diameter_m``.
    """


def missing_dimensions(magnet, where: str = "magnet") -> list[str]:
    """Fields ``where.<field>`` a magnet lacks for the finite model (empty when it has enough).

    A cylinder needs ``diameter_m`` and ``length_m``, a block ``width_m``, ``depth_m`` and
    ``length_m``; a point dipole (``shape = "dipole"``) either set. For a dipole missing both,
    the fields of the nearer shape (fewer missing; the cylinder on a tie) are named.
    """
    needs = {
        "cylinder": ("diameter_m", "length_m"),
        "block": ("width_m", "depth_m", "length_m"),
    }
    shapes = (magnet.shape,) if magnet.shape in needs else tuple(needs)
    lacking = [[f for f in needs[s] if getattr(magnet, f, None) is None] for s in shapes]
    if any(not fields for fields in lacking):
        return []
    best = min(lacking, key=len)
    return [f"{where}.{f}" for f in best]


def _dimensions_error(problems: dict[str, list[str]]) -> MagnetDimensionsError:
    missing = [f for fields in problems.values() for f in fields]
    shown = ", ".join(missing)
    return MagnetDimensionsError(
        f"the finite-magnet model needs the magnets' dimensions: {shown} "
        f"{'is' if len(missing) == 1 else 'are'} not set; give diameter_m and length_m "
        "(cylinder) or width_m, depth_m and length_m (block) in "
        + " and ".join(f"[{w}]" for w in problems)
    )


@dataclass(frozen=True)
class MagnetBody:
    """A uniformly magnetised magnet, magnetised along its axis (its cart's normal).

    Parameters
    ----------
    shape : "cylinder" or "block"
    width_m : float, m
        Extent along the cart's direction of travel (a cylinder's diameter).
    length_m : float, m
        Extent along the axis, normal to the cart's surface.
    depth_m : float, m
        Extent across the plane of motion (a cylinder's diameter).
    moment_Am2 : float, A·m²
        Magnetic moment ``M V``.
    """

    shape: Literal["cylinder", "block"]
    width_m: float
    length_m: float
    depth_m: float
    moment_Am2: float

    def __post_init__(self) -> None:
        if self.shape not in ("cylinder", "block"):
            raise ValueError(f"shape must be 'cylinder' or 'block', got {self.shape!r}")
        for name in ("width_m", "length_m", "depth_m", "moment_Am2"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.shape == "cylinder" and self.width_m != self.depth_m:
            raise ValueError("a cylinder's width_m and depth_m are both its diameter")

    @classmethod
    def cylinder(cls, diameter_m: float, length_m: float, moment_Am2: float) -> MagnetBody:
        return cls("cylinder", diameter_m, length_m, diameter_m, moment_Am2)

    @classmethod
    def block(
        cls, width_m: float, length_m: float, depth_m: float, moment_Am2: float
    ) -> MagnetBody:
        return cls("block", width_m, length_m, depth_m, moment_Am2)

    @classmethod
    def from_magnet(
        cls, magnet, moment_Am2: float | None = None, where: str = "magnet"
    ) -> MagnetBody:
        """The body of a :class:`upsidedown.design.Magnet`.

        A magnet recorded as ``shape="dipole"`` (the paper's model) is taken as a cylinder when
        it has ``diameter_m`` and ``length_m``, as a block when it has ``width_m``, ``depth_m``
        and ``length_m``. The moment is the design's ``moment_Am2`` unless given. Without
        dimensions it raises :class:`MagnetDimensionsError` naming the missing fields as
        ``where.<field>`` (e.g. ``where="master.magnet"``).
        """
        moment = magnet.moment_Am2 if moment_Am2 is None else moment_Am2
        missing = missing_dimensions(magnet, where)
        if missing:
            raise _dimensions_error({where: missing})
        shape = magnet.shape
        if shape == "dipole":
            shape = "cylinder" if None not in (magnet.diameter_m, magnet.length_m) else "block"
        if shape == "cylinder":
            return cls.cylinder(magnet.diameter_m, magnet.length_m, moment)
        return cls.block(magnet.width_m, magnet.length_m, magnet.depth_m, moment)

    @property
    def volume_m3(self) -> float:
        if self.shape == "cylinder":
            return math.pi * self.width_m**2 / 4 * self.length_m
        return self.width_m * self.length_m * self.depth_m

    @property
    def magnetization_A_m(self) -> float:
        """Magnetisation ``M = m / V``, A/m."""
        return self.moment_Am2 / self.volume_m3

    def geometry_key(self) -> dict:
        """What the normalised table depends on (not the moment)."""
        return {"shape": self.shape, "w": self.width_m, "l": self.length_m, "d": self.depth_m}

    def with_moment(self, moment_Am2: float) -> MagnetBody:
        return dataclasses.replace(self, moment_Am2=moment_Am2)

    def meshing(self, level: int) -> tuple[int, int, int]:
        """Magpylib meshing triple for a mesh level (see :data:`DEFAULT_MESH`)."""
        level = int(level)
        if level < 1:
            raise ValueError(f"mesh level must be >= 1, got {level}")
        if self.shape == "cylinder":
            return (2 * level, level, level)
        return (level, level, level)

    def magpylib_object(self, position=(0.0, 0.0, 0.0), orientation=None):
        """The Magpylib magnet, axis (local z) magnetised with ``M``, at a pose (paths ok)."""
        import magpylib as magpy  # noqa: PLC0415 - optional, heavy dependency

        mag = (0.0, 0.0, self.magnetization_A_m)
        if self.shape == "cylinder":
            return magpy.magnet.Cylinder(
                dimension=(self.width_m, self.length_m),
                magnetization=mag,
                position=position,
                orientation=orientation,
            )
        # local axes (x, y, z) -> (travel, out of plane after the turn, axis)
        return magpy.magnet.Cuboid(
            dimension=(self.width_m, self.depth_m, self.length_m),
            magnetization=mag,
            position=position,
            orientation=orientation,
        )


def _corners(body: MagnetBody, cx, cy, angle):
    """Corners of the body's outline in the plane: ``(x, y)``, each of shape (..., 4).

    ``angle`` is the rotation of the body's own frame (0 for a frame whose +y is the body's
    axis pointing into its cart). The outline is the section by the plane of motion, which for
    these bodies (axes in the plane) contains every other section.
    """
    hw, hl = body.width_m / 2, body.length_m / 2
    local_x = np.array([-hw, hw, hw, -hw])
    local_y = np.array([-hl, -hl, hl, hl])
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    x = cx[..., None] + c * local_x - s * local_y
    y = cy[..., None] + s * local_x + c * local_y
    return x, y


def _point_edge_distance(px, py, ax, ay, abx, aby, length2):
    """Distance of points ``(px, py)`` from the segments from ``a`` to ``a + ab`` (squared
    length ``length2``, at least 1e-300); arrays that broadcast."""
    t = ((px - ax) * abx + (py - ay) * aby) / length2
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(px - (ax + t * abx), py - (ay + t * aby))


def body_gap(master: MagnetBody, slave: MagnetBody, rx: ArrayLike, ry: ArrayLike, phi: ArrayLike):
    """Distance between the two magnets' bodies, m; ``<= 0`` when they touch or overlap.

    Exact for separated bodies (smallest vertex-edge distance of the two outlines in the plane
    of motion); for overlapping ones the negative separating-axis depth.

    Parameters
    ----------
    master, slave : MagnetBody
    rx, ry : arrays, m - slave magnet centre in the master frame.
    phi : array, rad - slave frame rotation (pi: aligned).

    Returns
    -------
    gap : array of the broadcast shape, m
    """
    rx, ry, phi = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(rx, ry, phi))
    zero = np.zeros_like(rx)
    one = np.ones_like(rx)
    ax, ay = _corners(master, zero, zero, zero)  # (..., 4) each
    bx, by = _corners(slave, rx, ry, phi)
    # separating-axis test: the two rectangles' edge normals
    cos, sin = np.cos(phi), np.sin(phi)
    axes = [(one, zero), (zero, one), (cos, sin), (-sin, cos)]
    separation = np.full(rx.shape, -np.inf)
    for nx, ny in axes:
        nx, ny = nx[..., None], ny[..., None]
        pa = ax * nx + ay * ny
        pb = bx * nx + by * ny
        sep = np.maximum(pb.min(-1) - pa.max(-1), pa.min(-1) - pb.max(-1))
        separation = np.maximum(separation, sep)
    # every corner of one body against the four edges of the other (edge j: corner j to j+1)
    dist = np.full(rx.shape, np.inf)
    for (px, py), (qx, qy) in (((ax, ay), (bx, by)), ((bx, by), (ax, ay))):
        ex, ey = np.roll(qx, -1, axis=-1) - qx, np.roll(qy, -1, axis=-1) - qy
        length2 = np.maximum(ex * ex + ey * ey, 1e-300)
        for i in range(4):
            d = _point_edge_distance(px[..., i, None], py[..., i, None], qx, qy, ex, ey, length2)
            dist = np.minimum(dist, d.min(-1))
    return np.where(separation > 0, dist, separation)


# --------------------------------------------------------------------------- direct Magpylib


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
    import magpylib as magpy  # noqa: PLC0415

    chunk = max(1, _CHUNK_CELLS // max(cells, 1))
    forces, torques = [], []
    for start in range(0, n_poses, chunk):
        sl = slice(start, min(n_poses, start + chunk))
        source, target = make_pair(sl)
        f, t = magpy.getFT(source, target, meshing=meshing, eps=eps, squeeze=False)
        forces.append(f[0, :, 0, :])
        torques.append(t[0, :, 0, :])
    return np.concatenate(forces), np.concatenate(torques)


def _side_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0, on_slave: bool):
    """Magpylib force and torque (about the target's centre) for flat pose arrays (p,).

    The target is the slave (``on_slave``: the master is the source) or the master (the slave
    is the source); the slave sits at ``(rx, ry)`` turned by ``phi``. Returns (p, 3) arrays.
    """
    import magpylib as magpy  # noqa: PLC0415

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


def _slave_side(master, slave, rx, ry, phi, mesh_level, eps, mu0):
    """Force on the slave and its torque about ``Q_f`` for flat pose arrays (p,)."""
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
    """Magpylib force and torque on each magnet from the other, at the given poses.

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
    fs, ts = _slave_side(master, slave, *flat, mesh_level, float(eps), mu0)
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
    """Magpylib force on the slave and its torque about ``Q_f`` only (half the cost of
    :func:`direct_forces`). Returns ``(Fx, Fy, tau_slave)`` in N and N·m, master frame."""
    rx, ry, phi = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(rx, ry, phi))
    f, t = _slave_side(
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
    """:meth:`MagneticModel.interaction` evaluated directly with Magpylib (no table).

    Returns ``(Fx, Fy, tau_slave, tau_master)`` like the dipole model: force on the slave
    (N, master frame), torque on the slave about ``Q_f`` and on the master about ``Q_r``
    (N·m), the master's torque computed with the slave as the source.
    """
    p = direct_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0)
    return p.slave_force_x, p.slave_force_y, p.slave_torque, p.master_torque


# --------------------------------------------------------------------------- the table


@dataclass(frozen=True)
class TableSpec:
    """Grid and mesh of a :class:`ForceTable` (see the module notes for the coordinates).

    Parameters
    ----------
    n_psi : int - nodes over ``psi`` in ``[-psi_max, psi_max]`` (odd: includes 0).
    psi_max_rad : float, rad
    n_w : int - nodes over the radial coordinate ``w`` in ``[0, 1]``.
    n_delta : int - nodes over the tilt ``delta`` in ``[-delta_max, delta_max]`` (odd).
    delta_max_rad : float, rad
    gap_min_m : float, m - the inner boundary stays this far outside the touching outline.
    mesh_level : int - Magpylib mesh level of the target.
    eps_m : float, m - Magpylib finite-difference step.
    """

    n_psi: int = 61
    psi_max_rad: float = math.pi / 2
    n_w: int = 21
    n_delta: int = 11
    delta_max_rad: float = math.radians(45.0)
    gap_min_m: float = 0.3e-3
    mesh_level: int = DEFAULT_MESH
    eps_m: float = DEFAULT_EPS

    def __post_init__(self) -> None:
        if self.n_psi < 5 or self.n_psi % 2 == 0:
            raise ValueError(f"n_psi must be odd and >= 5, got {self.n_psi}")
        if self.n_delta < 5 or self.n_delta % 2 == 0:
            raise ValueError(f"n_delta must be odd and >= 5, got {self.n_delta}")
        if self.n_w < 5:
            raise ValueError(f"n_w must be >= 5, got {self.n_w}")
        if not 0 < self.psi_max_rad <= math.pi / 2:
            raise ValueError("psi_max_rad must be in (0, pi/2]")
        if not 0 < self.delta_max_rad < math.pi:
            raise ValueError("delta_max_rad must be in (0, pi)")
        if self.gap_min_m <= 0:
            raise ValueError("gap_min_m must be > 0")

    @property
    def psi(self) -> Array:
        return np.linspace(-self.psi_max_rad, self.psi_max_rad, self.n_psi)

    @property
    def w(self) -> Array:
        return np.linspace(0.0, 1.0, self.n_w)

    @property
    def delta(self) -> Array:
        return np.linspace(-self.delta_max_rad, self.delta_max_rad, self.n_delta)


#: The table :func:`finite_model` builds unless told otherwise (module attribute: tests may
#: swap in a coarser one).
DEFAULT_TABLE = TableSpec()

#: Beyond the table, the dipole fallback is worth a warning closer than ``r_in / r`` = this
#: (the correction is then above ~1 %).
_FALLBACK_WARN_XI = 0.1

#: Stretch ``k`` of the radial table coordinate ``w`` (node density near contact / far: e^k).
_W_STRETCH = 3.0

#: Exponent of the super-ellipse of the table's inner boundary (even: analytic in psi).
_SUPER = 8


def _wrap(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


class ForceTable:
    """Normalised finite-minus-dipole force and torque on the slave, on a pose grid.

    Build with :meth:`load_or_build`. ``values`` has shape ``(n_psi, n_w, n_delta, 3)``:
    ``(Fx - Fx_dip) / F0``, ``(Fy - Fy_dip) / F0``, ``(tau_f - tau_f_dip) / T0``.
    """

    def __init__(self, master: MagnetBody, slave: MagnetBody, spec: TableSpec, values: Array):
        from scipy.interpolate import NdBSpline, make_interp_spline  # noqa: PLC0415

        self.master, self.slave, self.spec = master, slave, spec
        self.values = np.asarray(values, dtype=float)
        expected = (spec.n_psi, spec.n_w, spec.n_delta, 3)
        if self.values.shape != expected:
            raise ValueError(f"table values have shape {self.values.shape}, expected {expected}")
        # tensor-product cubic interpolating spline (not-a-knot), one axis at a time
        coef = self.values
        knots = []
        for axis, grid in enumerate((spec.psi, spec.w, spec.delta)):
            spl = make_interp_spline(grid, coef, k=3, axis=axis)
            coef = np.moveaxis(spl.c, 0, axis)  # BSpline keeps the fitted axis first
            knots.append(spl.t)
        self._spline = NdBSpline(tuple(knots), coef, 3)
        ax = (master.width_m + slave.width_m) / 2 + spec.gap_min_m
        ay = (master.length_m + slave.length_m) / 2 + spec.gap_min_m
        grow = 2.0 ** (1.0 / _SUPER)
        self._semi = (ax * grow, ay * grow)

    # -- coordinates
    def inner_radius(self, psi: ArrayLike) -> Array:
        """Radius ``r_in(psi)`` of the table's inner boundary, m."""
        a, b = self._semi
        psi = np.asarray(psi, dtype=float)
        return ((np.sin(psi) / a) ** _SUPER + (np.cos(psi) / b) ** _SUPER) ** (-1.0 / _SUPER)

    def pose(self, psi, w, delta):
        """``(rx, ry, phi)`` of table coordinates (``w < 1``)."""
        psi, w, delta = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (psi, w, delta)))
        r = self.inner_radius(psi) / (1.0 - np.expm1(_W_STRETCH * w) / math.expm1(_W_STRETCH))
        return r * np.sin(psi), -r * np.cos(psi), np.pi + delta

    def coordinates(self, rx, ry, phi):
        """``(psi, w, delta, xi)`` of poses; ``xi = r_in / r`` (> 1 inside the boundary)."""
        return self._coordinates(np.hypot(rx, ry), rx, ry, phi)

    def _coordinates(self, r, rx, ry, phi):
        """:meth:`coordinates` with ``r = hypot(rx, ry)`` given."""
        psi = np.arctan2(rx, -ry)
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = self.inner_radius(psi) / r
        w = np.log1p(np.clip(1.0 - xi, 0.0, 1.0) * math.expm1(_W_STRETCH)) / _W_STRETCH
        return psi, w, _wrap(np.asarray(phi) - np.pi), xi

    def correction(self, psi, w, delta) -> Array:
        """Interpolated normalised corrections at table coordinates, shape (..., 3)."""
        pts = np.stack(np.broadcast_arrays(psi, w, delta), axis=-1)
        return self._spline(pts.reshape(-1, 3)).reshape(pts.shape[:-1] + (3,))

    # -- building and caching
    @staticmethod
    def key(master: MagnetBody, slave: MagnetBody, spec: TableSpec) -> str:
        """Hash of everything the table depends on: geometries, grid, mesh, code version."""
        import magpylib as magpy  # noqa: PLC0415

        payload = {
            "format": _TABLE_FORMAT,
            "super": _SUPER,
            "stretch": _W_STRETCH,
            "magpylib": ".".join(magpy.__version__.split(".")[:2]),
            "master": master.geometry_key(),
            "slave": slave.geometry_key(),
            "spec": dataclasses.asdict(spec),
        }
        text = json.dumps(payload, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:20]

    @classmethod
    def build(cls, master: MagnetBody, slave: MagnetBody, spec: TableSpec) -> ForceTable:
        """Compute the table with Magpylib (``n_psi * (n_w - 1) * n_delta / 2`` poses).

        Uses the mirror symmetry of the pair (a half turn about the master's axis maps
        ``(psi, delta)`` to ``(-psi, -delta)``, ``Fx`` and the torque change sign) to compute
        only ``psi >= 0``.
        """
        unit = 1.0  # the table is moment-independent; compute with unit moments
        m_r, m_f = master.with_moment(unit), slave.with_moment(unit)
        values = np.zeros((spec.n_psi, spec.n_w, spec.n_delta, 3))
        tmp = cls(master, slave, spec, values)  # for the coordinate maps
        half = spec.n_psi // 2
        psi = spec.psi[half:]
        w = spec.w[:-1]  # w = 1 is infinitely far: correction 0
        P, W, D = np.meshgrid(psi, w, spec.delta, indexing="ij")
        rx, ry, phi = tmp.pose(P, W, D)
        flat = [a.ravel() for a in (rx, ry, phi)]
        f, t = _slave_side(m_r, m_f, *flat, spec.mesh_level, spec.eps_m, MU0)
        fx_d, fy_d, tf_d, _ = planar_dipole_interaction(
            (0.0, -unit), (-unit * np.sin(flat[2]), unit * np.cos(flat[2])), flat[0], flat[1], MU0
        )
        r = np.hypot(flat[0], flat[1])
        f0 = 3 * MU0 * unit * unit / (4 * np.pi * r**4)
        t0 = MU0 * unit * unit / (4 * np.pi * r**3)
        corr = np.stack([(f[:, 0] - fx_d) / f0, (f[:, 1] - fy_d) / f0, (t[:, 2] - tf_d) / t0], -1)
        values[half:, :-1] = corr.reshape(P.shape + (3,))
        # mirror: (psi, delta) -> (-psi, -delta); Fx, tau odd, Fy even
        mirrored = values[half + 1 :][::-1, :, ::-1] * np.array([-1.0, 1.0, -1.0])
        values[:half] = mirrored
        return cls(master, slave, spec, values)

    @classmethod
    def load_or_build(
        cls,
        master: MagnetBody,
        slave: MagnetBody,
        spec: TableSpec | None = None,
        directory: Path | None = None,
    ) -> ForceTable:
        """The table from memory, the disk cache, or computed (and then cached atomically)."""
        spec = DEFAULT_TABLE if spec is None else spec
        key = cls.key(master, slave, spec)
        geometry_m = master.with_moment(1.0), slave.with_moment(1.0)
        hit = _MEMORY.get(key)
        if hit is not None:
            return hit
        folder = cache_dir() if directory is None else Path(directory)
        path = folder / f"force-table-{key}.npz"
        table = None
        if path.exists():
            try:
                with np.load(path) as data:
                    table = cls(*geometry_m, spec, data["values"])
            except (OSError, ValueError, KeyError) as err:
                log.warning("ignoring unreadable force table %s (%s); recomputing", path, err)
        if table is None:
            log.info("computing the finite-magnet force table %s (once per magnet pair)", key)
            table = cls.build(*geometry_m, spec)
            _atomic_save(path, table.values)
        _MEMORY[key] = table
        return table


_MEMORY: dict[str, ForceTable] = {}


def cache_dir() -> Path:
    """Disk cache of force tables: ``$UPSIDEDOWN_CACHE`` or ``~/.cache/upsidedown``."""
    env = os.environ.get("UPSIDEDOWN_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "upsidedown"


def _atomic_save(path: Path, values: Array) -> None:
    """Write a table to the cache: a temporary file renamed into place (readers never see a
    partial file), with the permissions :func:`open` would give it (not ``mkstemp``'s 0600:
    a cache folder shared by a group stays readable to it)."""
    try:
        with atomic_write(path, "wb") as fh:
            np.savez(fh, values=values)
    except OSError as err:  # a read-only cache only costs time
        log.warning("could not cache the force table at %s: %s", path, err)


# --------------------------------------------------------------------------- the model


class FiniteMagnetModel:
    """Finite magnets: the :class:`~upsidedown.magnetics.MagneticModel` of Magpylib's physics.

    Parameters
    ----------
    table : ForceTable
        The pair's normalised table (geometry only).
    master_moment, slave_moment : float or array, A·m²
        Moments in use (they broadcast with the poses; sweeps over moments scale the force).
    mu0 : float, N/A²
    """

    def __init__(self, table: ForceTable, master_moment, slave_moment, mu0: float = MU0):
        self.table = table
        self.master_moment = np.asarray(master_moment, dtype=float)
        self.slave_moment = np.asarray(slave_moment, dtype=float)
        self.mu0 = float(mu0)
        m, f = table.master, table.slave
        self._state = {"warned": False}  # shared with the views of :meth:`take`
        self._touch_radius = (
            math.hypot(m.width_m, m.length_m) + math.hypot(f.width_m, f.length_m)
        ) / 2

    @property
    def master_geometry(self) -> MagnetBody:
        """The master magnet's shape, with a unit moment (the moments in use are separate)."""
        return self.table.master

    @property
    def slave_geometry(self) -> MagnetBody:
        """The slave magnet's shape, with a unit moment (the moments in use are separate)."""
        return self.table.slave

    def gap(self, rx, ry, phi) -> Array:
        """Distance between the magnets' bodies, m (<= 0: touching or overlapping)."""
        return body_gap(self.master_geometry, self.slave_geometry, rx, ry, phi)

    def touching(self, rx, ry, phi) -> NDArray[np.bool_]:
        """Where the bodies touch or overlap (the interaction is NaN there)."""
        rx, ry, phi = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(rx, ry, phi))
        out = np.zeros(rx.shape, dtype=bool)
        # only poses within the bodies' circumscribed circles (with a margin) can touch
        near = np.hypot(rx, ry) <= self._touch_radius * (1 + 1e-9)
        if np.any(near):
            out[near] = self.gap(rx[near], ry[near], phi[near]) <= 0
        return out

    def take(self, index: NDArray[np.intp], shape: tuple[int, ...]) -> FiniteMagnetModel:
        """The model of the points ``index`` (flat C-order indices, 1-D) of a batch of
        ``shape``: its moments broadcast to ``shape``, flattened and picked (a moment that is
        one value stays one). It shares the table (and the warning given once) with this one.

        The statics' equilibrium search asks about only the points still iterating through it;
        their interaction is the same, bit for bit, as in the whole batch's.
        """
        view = copy.copy(self)
        view.master_moment, view.slave_moment = (
            m.reshape(()) if m.size == 1 else np.broadcast_to(m, shape).reshape(-1)[index]
            for m in (self.master_moment, self.slave_moment)
        )
        return view

    def interaction(self, rx, ry, phi):
        """``(Fx, Fy, tau_slave, tau_master)``; see :class:`~upsidedown.magnetics.MagneticModel`.

        Arrays of any broadcastable shapes (moments included); N and N·m.
        """
        rx, ry, phi = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(rx, ry, phi))
        shape = rx.shape
        rx, ry, phi = rx.ravel(), ry.ravel(), phi.ravel()
        tab, spec, mu0 = self.table, self.table.spec, self.mu0
        # unit moments here; the moments in use multiply at the end
        fx, fy, tf, _ = (
            np.array(a, dtype=float).reshape(-1)
            for a in planar_dipole_interaction(
                (0.0, -1.0), (-np.sin(phi), np.cos(phi)), rx, ry, mu0
            )
        )
        dist = np.hypot(rx, ry)
        psi, w, delta, xi = tab._coordinates(dist, rx, ry, phi)
        finite = np.isfinite(rx) & np.isfinite(ry) & np.isfinite(phi)
        covered = finite & (np.abs(psi) <= spec.psi_max_rad) & (np.abs(delta) <= spec.delta_max_rad)
        in_table = covered & (xi <= 1.0)
        inside = covered & (xi > 1.0)
        warned = self._state["warned"]
        if not warned and np.any(finite & ~covered & (xi > _FALLBACK_WARN_XI)):
            self._state["warned"] = True  # once per model: the statics call this very often
            log.warning(
                "finite magnets: poses beyond the force table (|psi| > %.0f deg or tilt > "
                "%.0f deg) near the master use the point-dipole force",
                math.degrees(spec.psi_max_rad),
                math.degrees(spec.delta_max_rad),
            )
        if np.any(in_table):
            r = dist[in_table]
            c = tab.correction(psi[in_table], w[in_table], delta[in_table])
            f0 = 3 * mu0 / (4 * np.pi * r**4)
            t0 = mu0 / (4 * np.pi * r**3)
            fx[in_table] += f0 * c[:, 0]
            fy[in_table] += f0 * c[:, 1]
            tf[in_table] += t0 * c[:, 2]
        if np.any(inside):
            idx = np.flatnonzero(inside)
            f_d, t_d = _slave_side(
                self.master_geometry,
                self.slave_geometry,
                rx[idx],
                ry[idx],
                phi[idx],
                spec.mesh_level,
                spec.eps_m,
                mu0,
            )
            fx[idx], fy[idx], tf[idx] = f_d[:, 0], f_d[:, 1], t_d[:, 2]
        # bodies touching or overlapping (possible within the bodies' circumscribed circles)
        near = np.flatnonzero(finite & (dist < self._touch_radius))
        if near.size:
            gap = body_gap(self.master_geometry, self.slave_geometry, rx[near], ry[near], phi[near])
            bad = near[gap <= 0]
            fx[bad] = fy[bad] = tf[bad] = np.nan
        # angular momentum balance: tau_r + tau_f + r x F = 0
        tr = -tf - (rx * fy - ry * fx)
        scale = self.master_moment * self.slave_moment
        return tuple(a.reshape(shape) * scale for a in (fx, fy, tf, tr))


def finite_model(
    robot,
    params=None,
    spec: TableSpec | None = None,
    directory: Path | None = None,
) -> FiniteMagnetModel:
    """The finite-magnet model of ``robot``'s magnets (cylinders or blocks, Magpylib).

    Parameters
    ----------
    robot : Robot
        Its magnets need dimensions (see :meth:`MagnetBody.from_magnet`).
    params : Params, optional
        The statics' parameters; their (possibly swept) moments are used. Default: the design's.
    spec : TableSpec, optional
        Table grid and mesh (default :class:`TableSpec`).
    directory : Path, optional
        Cache folder (default :func:`cache_dir`).
    """
    problems = {
        where: missing
        for where in ("master.magnet", "slave.magnet")
        if (missing := missing_dimensions(getattr(robot, where.split(".")[0]).magnet, where))
    }
    if problems:
        raise _dimensions_error(problems)
    master = MagnetBody.from_magnet(robot.master.magnet, where="master.magnet")
    slave = MagnetBody.from_magnet(robot.slave.magnet, where="slave.magnet")
    table = ForceTable.load_or_build(master, slave, spec, directory)
    if params is None:
        m_r, m_f, mu0 = robot.master.magnet.moment_Am2, robot.slave.magnet.moment_Am2, robot.mu0
    else:
        m_r, m_f, mu0 = params.master.moment, params.slave.moment, params.mu0
    return FiniteMagnetModel(table, m_r, m_f, mu0)
