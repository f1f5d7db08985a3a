"""The force table: normalised finite-minus-dipole corrections on a grid over the pose.

Pure: a table is built from Magpylib calls (:mod:`.direct`) and interpolated; reading and
writing it is :mod:`.cache`'s job. See :mod:`upsidedown.magnetics.finite` for its coordinates.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..dipole import MU0, planar_dipole_interaction
from . import inplane
from .bodies import MagnetBody
from .direct import DEFAULT_EPS, DEFAULT_MESH, slave_side_forces
from .requirement import magpylib
from .spline import UniformCubicSpline

__all__ = ["TableSpec", "ForceTable"]

Array = NDArray[np.float64]

#: Version of the table's content; bump when the tabulated quantity changes.
_TABLE_FORMAT = 2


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


#: Stretch ``k`` of the radial table coordinate ``w`` (node density near contact / far: e^k).
_W_STRETCH = 3.0

#: Exponent of the super-ellipse of the table's inner boundary (even: analytic in psi; the
#: powers and the root are taken by squaring and square roots, see ``_inner_radius``).
_SUPER = 8


def _wrap(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


class ForceTable:
    """Normalised finite-minus-dipole force and torque on the slave (dimensionless: over the
    dipole force, N, and torque, N·m), on a pose grid.

    Build with :meth:`build` (or load it with :class:`~.cache.TableCache`). ``values`` has
    shape ``(n_psi, n_w, n_delta, 3)``: ``(Fx - Fx_dip) / F0``, ``(Fy - Fy_dip) / F0``,
    ``(tau_f - tau_f_dip) / T0``.
    """

    def __init__(self, master: MagnetBody, slave: MagnetBody, spec: TableSpec, values: Array):
        self.master, self.slave, self.spec = master, slave, spec
        self.values = np.asarray(values, dtype=float)
        expected = (spec.n_psi, spec.n_w, spec.n_delta, 3)
        if self.values.shape != expected:
            raise ValueError(f"table values have shape {self.values.shape}, expected {expected}")
        grids = (spec.psi, spec.w, spec.delta)
        # tensor-product cubic interpolating spline (not-a-knot), on uniform knots
        self._spline = UniformCubicSpline(
            [g[0] for g in grids], [g[1] - g[0] for g in grids], self.values
        )
        self._reference = None
        ax = (master.width_m + slave.width_m) / 2 + spec.gap_min_m
        ay = (master.length_m + slave.length_m) / 2 + spec.gap_min_m
        grow = 2.0 ** (1.0 / _SUPER)
        self._semi = (ax * grow, ay * grow)

    @property
    def spline(self) -> UniformCubicSpline:
        """The interpolant of :meth:`correction` (coordinates ``(psi, w, delta)``)."""
        return self._spline

    @property
    def w_stretch(self) -> float:
        """The stretch ``k`` of the radial coordinate: ``w = log1p((1 - xi) expm1(k)) / k``."""
        return _W_STRETCH

    @property
    def inner_semi_axes(self) -> tuple[float, float]:
        """The semi-axes ``(a, b)`` of the super-ellipse of the inner boundary (m, along x and
        y of the master frame): ``r_in(psi) = ((sin psi / a)^8 + (cos psi / b)^8)^(-1/8)``."""
        return self._semi

    # -- coordinates
    def inner_radius(self, psi: ArrayLike) -> Array:
        """Radius ``r_in(psi)`` of the table's inner boundary, m."""
        psi = np.asarray(psi, dtype=float)
        return self._inner_radius(np.sin(psi), np.cos(psi))

    def _inner_radius(self, sin_psi, cos_psi):
        a, b = self._semi
        x, y = sin_psi / a, cos_psi / b
        x, y = x * x, y * y
        x, y = x * x, y * y
        # the 8th powers by squaring, the 8th root as three square roots (_SUPER = 8)
        return 1.0 / np.sqrt(np.sqrt(np.sqrt(x * x + y * y)))

    def pose(self, psi, w, delta):
        """``(rx, ry, phi)`` of table coordinates (``w < 1``)."""
        psi, w, delta = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (psi, w, delta)))
        r = self.inner_radius(psi) / (1.0 - np.expm1(_W_STRETCH * w) / math.expm1(_W_STRETCH))
        return r * np.sin(psi), -r * np.cos(psi), np.pi + delta

    def coordinates(self, rx, ry, phi):
        """``(psi, w, delta, xi)`` of poses; ``xi = r_in / r`` (> 1 inside the boundary)."""
        return self.coordinates_at(np.hypot(rx, ry), rx, ry, phi)

    def coordinates_at(self, r, rx, ry, phi, ux=None, uy=None):
        """:meth:`coordinates` with the distance ``r = hypot(rx, ry)`` (m) already known (and
        the direction ``(ux, uy) = (rx, ry) / r``, if it is)."""
        psi = np.arctan2(rx, -ry)
        with np.errstate(divide="ignore", invalid="ignore"):
            if ux is None:
                ux, uy = rx / r, ry / r
            xi = np.where(r > 0, self._inner_radius(ux, -uy) / r, np.inf)
        w = np.log1p(np.clip(1.0 - xi, 0.0, 1.0) * math.expm1(_W_STRETCH)) / _W_STRETCH
        return psi, w, _wrap(np.asarray(phi) - np.pi), xi

    def correction(self, psi, w, delta) -> Array:
        """Interpolated normalised corrections at table coordinates, shape (..., 3)."""
        psi, w = np.broadcast_arrays(psi, w)
        delta = np.asarray(delta, dtype=float)
        if delta.size != 1:  # one tilt for all stays one (the spline sums it once)
            psi, w, delta = np.broadcast_arrays(psi, w, delta)
        return self._spline(psi, w, delta).reshape(psi.shape + (3,))

    def reference_correction(self, psi, w, delta) -> Array:
        """:meth:`correction` computed by SciPy (``make_interp_spline`` along each axis and
        ``NdBSpline``): the independent evaluation of the same spline the tests compare with."""
        from scipy.interpolate import NdBSpline, make_interp_spline  # noqa: PLC0415

        if self._reference is None:  # made on first use, then kept
            coef, knots, spec = self.values, [], self.spec
            for axis, grid in enumerate((spec.psi, spec.w, spec.delta)):
                spl = make_interp_spline(grid, coef, k=3, axis=axis)
                coef = np.moveaxis(spl.c, 0, axis)  # BSpline keeps the fitted axis first
                knots.append(spl.t)
            self._reference = NdBSpline(tuple(knots), coef, 3)
        pts = np.stack(np.broadcast_arrays(psi, w, delta), axis=-1)
        return self._reference(pts.reshape(-1, 3)).reshape(pts.shape[:-1] + (3,))

    # -- building and caching
    @staticmethod
    def key(master: MagnetBody, slave: MagnetBody, spec: TableSpec) -> str:
        """Hash of everything the table depends on: geometries, grid, mesh, code version."""
        magpy = magpylib()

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
        """Compute the table with Magpylib (``n_psi * (n_w - 1) * n_delta / 2`` poses; the
        forces through :mod:`.inplane` for cylinder and block masters, ``getFT`` otherwise).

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
        args = (m_r, m_f, *flat, spec.mesh_level, spec.eps_m, MU0)
        if m_r.shape in inplane.SOURCE_SHAPES:  # the same forces, 3 or 5 field evaluations a cell
            fx, fy, tf = inplane.inplane_slave_forces(*args)
        else:
            f, t = slave_side_forces(*args)
            fx, fy, tf = f[:, 0], f[:, 1], t[:, 2]
        fx_d, fy_d, tf_d, _ = planar_dipole_interaction(
            (0.0, -unit), (-unit * np.sin(flat[2]), unit * np.cos(flat[2])), flat[0], flat[1], MU0
        )
        r = np.hypot(flat[0], flat[1])
        f0 = 3 * MU0 * unit * unit / (4 * np.pi * r**4)
        t0 = MU0 * unit * unit / (4 * np.pi * r**3)
        corr = np.stack([(fx - fx_d) / f0, (fy - fy_d) / f0, (tf - tf_d) / t0], -1)
        values[half:, :-1] = corr.reshape(P.shape + (3,))
        # mirror: (psi, delta) -> (-psi, -delta); Fx, tau odd, Fy even
        mirrored = values[half + 1 :][::-1, :, ::-1] * np.array([-1.0, 1.0, -1.0])
        values[:half] = mirrored
        return cls(master, slave, spec, values)
