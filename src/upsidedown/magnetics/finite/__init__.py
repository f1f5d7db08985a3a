"""Finite (cylinder and block) magnets through Magpylib: the statics' alternative to dipoles.

The paper models both cart magnets as point dipoles (Eq. 1-3). Real magnets are cylinders or
blocks of uniformly magnetised material, and at the gaps a sandwich robot works at the point
dipole over-estimates the pull by a factor of 1.2-4 (see :mod:`upsidedown.figures.dipole_error`).
This package computes the force and torque between two uniformly magnetised bodies with
Magpylib (``magpylib.getFT``: the target is cut into cells, each a dipole in the source's exact
field) and makes it fast enough for the batched statics with a precomputed, cached table.

Layers, from the bottom up, one module each:

1. :mod:`.bodies`: :class:`MagnetBody` - shape, dimensions and moment of one magnet (SI); the
   outline of both bodies in the plane of motion and :func:`body_gap`, the distance between them.
2. :mod:`.direct`: :func:`direct_forces` / :func:`direct_interaction` - Magpylib evaluated at
   given poses (milliseconds per pose): the reference for everything above it.
3. :mod:`.table`: :class:`ForceTable` - normalised corrections to the dipole force and torque on
   a grid over the relative pose (:class:`TableSpec`), computed from Magpylib's fields with
   fewer evaluations (:mod:`.inplane`, the same sum as ``getFT``'s) and interpolated with a
   tensor-product cubic B-spline (:mod:`.spline`; continuous first and second derivatives,
   which the equilibrium search relies on).
4. :mod:`.cache`: :class:`TableCache` - the tables in memory and on disk (the only module with
   file I/O and environment variables).
5. :mod:`.model`: :class:`FiniteMagnetModel` - the
   :class:`~upsidedown.magnetics.MagneticModel` the statics call; :func:`finite_model` builds
   it for a design.

Frames (docs/model.md, "Frames and signs" and "Finite magnets"): master frame ``(x, y)``, ``y``
from the sheet into the master, ``z`` out of the plane of motion. Both magnets are magnetised
along their own cart's normal: the master's axis along ``y`` with moment ``(0, -m_r)``, the
slave's along ``y'`` with moment ``(0, +m_f)`` in its frame, which is the master frame turned by
``phi`` (``phi = pi``: aligned, attracting). A magnet's ``width`` lies along its cart's ``x``,
its ``length`` along the axis (normal to the cart) and its ``depth`` along ``z`` (a cylinder's
width and depth are its diameter).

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

from .accuracy import table_accuracy  # noqa: E402 - after the modules it builds on
from .bodies import (
    MagnetBody,
    body_gap,
    magnet_dimensions_error,
    missing_dimensions,
    robot_missing_dimensions,
)
from .cache import CACHE_VARIABLE, TableCache, cache_dir, shared_cache
from .direct import (
    DEFAULT_EPS,
    DEFAULT_MESH,
    PairForces,
    direct_forces,
    direct_interaction,
    direct_slave_force,
)
from .model import FiniteMagnetModel, finite_model
from .table import ForceTable, TableSpec

__all__ = [
    "MagnetBody",
    "missing_dimensions",
    "robot_missing_dimensions",
    "magnet_dimensions_error",
    "body_gap",
    "DEFAULT_MESH",
    "DEFAULT_EPS",
    "PairForces",
    "direct_forces",
    "direct_slave_force",
    "direct_interaction",
    "TableSpec",
    "ForceTable",
    "CACHE_VARIABLE",
    "TableCache",
    "cache_dir",
    "shared_cache",
    "FiniteMagnetModel",
    "finite_model",
    "table_accuracy",
]
