"""The finite-magnet :class:`~upsidedown.magnetics.dipole.MagneticModel` the statics call."""

from __future__ import annotations

import copy
import logging
import math

import numpy as np
from numpy.typing import NDArray

from ..dipole import MU0
from .bodies import MagnetBody, body_gap, magnet_dimensions_error, robot_missing_dimensions
from .cache import TableCache, shared_cache
from .direct import slave_side_forces
from .table import ForceTable, TableSpec

__all__ = ["FiniteMagnetModel", "finite_model"]

log = logging.getLogger("upsidedown.magnetics.finite")

Array = NDArray[np.float64]

#: Beyond the table, the dipole fallback is worth a warning closer than ``r_in / r`` = this
#: (the correction is then above ~1 %).
_FALLBACK_WARN_XI = 0.1

#: Poses evaluated at once: larger batches go in blocks of this size.
_BLOCK = 16_384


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
    def touch_radius_m(self) -> float:
        """Half the sum of the bodies' outline diagonals, m: only poses closer than this can
        touch (the interaction is NaN there)."""
        return self._touch_radius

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
        rx, ry, phi = (np.asarray(a, dtype=float) for a in (rx, ry, phi))
        shape = np.broadcast_shapes(rx.shape, ry.shape, phi.shape)
        rx, ry = (np.broadcast_to(a, shape).ravel() for a in (rx, ry))
        # one turn for all poses (a flat sheet's usual case): its sine and cosine once
        phi = phi.reshape(()) if phi.size == 1 else np.broadcast_to(phi, shape).ravel()
        if rx.size <= _BLOCK:
            unit = self._unit_interaction(rx, ry, phi)
        else:  # in blocks whose temporaries stay in the processor's cache
            unit = tuple(np.empty(rx.size) for _ in range(4))
            for start in range(0, rx.size, _BLOCK):
                part = slice(start, start + _BLOCK)
                turn = phi if phi.ndim == 0 else phi[part]
                block = self._unit_interaction(rx[part], ry[part], turn)
                for out, value in zip(unit, block, strict=True):
                    out[part] = value
        scale = self.master_moment * self.slave_moment
        return tuple(a.reshape(shape) * scale for a in unit)

    def _unit_interaction(self, rx, ry, phi):
        """:meth:`interaction` of unit moments at flat pose arrays (``phi``: one, or one a
        pose)."""
        tab, spec, mu0 = self.table, self.table.spec, self.mu0
        # the point dipoles of unit moments, master (0, -1), slave (tx, ty) (Eq. 1-3, as
        # planar_dipole_interaction); the moments in use multiply at the end
        r2 = rx * rx + ry * ry
        dist = np.sqrt(r2)
        with np.errstate(divide="ignore", invalid="ignore"):
            ux, uy = rx / dist, ry / dist
        tx, ty = -np.sin(phi), np.cos(phi)
        s_u = -uy
        t_u = tx * ux + ty * uy
        radial = -ty - 5 * s_u * t_u
        k_field = mu0 / (4 * np.pi) / (r2 * dist)  # also the torque's scale T0 of the table
        k_force = 3 * k_field / dist  # also the force's scale F0 of the table
        fx = s_u * tx + radial * ux
        fy = s_u * ty - t_u + radial * uy
        tf = tx * (3 * uy * s_u + 1) - ty * (3 * ux * s_u)
        psi, w, delta, xi = tab.coordinates_at(dist, rx, ry, phi, ux, uy)
        # a NaN pose has a NaN psi or delta, and an infinite one an infinite distance
        covered = (np.abs(psi) <= spec.psi_max_rad) & (np.abs(delta) <= spec.delta_max_rad)
        covered &= dist < np.inf
        in_table = covered & (xi <= 1.0)
        if not self._state["warned"] and not covered.all():
            finite = np.isfinite(rx) & np.isfinite(ry) & np.isfinite(phi)  # covered: a pose
            if np.any(finite & ~covered & (xi > _FALLBACK_WARN_XI)):
                self._state["warned"] = True  # once per model: the statics call this very often
                log.warning(
                    "finite magnets: poses beyond the force table (|psi| > %.0f deg or tilt > "
                    "%.0f deg) near the master use the point-dipole force",
                    math.degrees(spec.psi_max_rad),
                    math.degrees(spec.delta_max_rad),
                )
        every = bool(in_table.all())  # the usual case: no indexing
        pick = slice(None) if every else in_table
        if every or np.any(in_table):
            c = tab.correction(psi[pick], w[pick], delta if delta.ndim == 0 else delta[pick])
            fx[pick] += c[:, 0]
            fy[pick] += c[:, 1]
            tf[pick] += c[:, 2]
        fx *= k_force
        fy *= k_force
        tf *= k_field
        inside = np.zeros(0, dtype=np.intp) if every else np.flatnonzero(covered & (xi > 1.0))
        poses_phi = np.broadcast_to(phi, rx.shape)
        if inside.size:
            idx = inside
            f_d, t_d = slave_side_forces(
                self.master_geometry,
                self.slave_geometry,
                rx[idx],
                ry[idx],
                poses_phi[idx],
                spec.mesh_level,
                spec.eps_m,
                mu0,
            )
            fx[idx], fy[idx], tf[idx] = f_d[:, 0], f_d[:, 1], t_d[:, 2]
        # bodies touching or overlapping (possible within the bodies' circumscribed circles)
        near = np.flatnonzero(dist < self._touch_radius)
        if near.size:
            master, slave = self.master_geometry, self.slave_geometry
            gap = body_gap(master, slave, rx[near], ry[near], poses_phi[near])
            bad = near[gap <= 0]
            fx[bad] = fy[bad] = tf[bad] = np.nan
        # angular momentum balance: tau_r + tau_f + r x F = 0
        return fx, fy, tf, -tf - (rx * fy - ry * fx)


def finite_model(
    robot,
    params=None,
    spec: TableSpec | None = None,
    cache: TableCache | None = None,
) -> FiniteMagnetModel:
    """The finite-magnet model of ``robot``'s magnets (cylinders or blocks, Magpylib; SI;
    docs/model.md, "Finite magnets").

    Parameters
    ----------
    robot : Robot
        Its magnets need dimensions (see :meth:`MagnetBody.from_magnet`).
    params : Params, optional
        The statics' parameters; their (possibly swept) moments are used. Default: the design's.
    spec : TableSpec, optional
        Table grid and mesh (default ``TableSpec()``: the full grid, mesh level 8).
    cache : TableCache, optional
        Where the table is kept (default :func:`~.cache.shared_cache`).
    """
    problems = robot_missing_dimensions(robot)
    if problems:
        raise magnet_dimensions_error(problems)
    master = MagnetBody.from_magnet(robot.master.magnet, where="master.magnet")
    slave = MagnetBody.from_magnet(robot.slave.magnet, where="slave.magnet")
    spec = TableSpec() if spec is None else spec
    table = (shared_cache() if cache is None else cache).load(master, slave, spec)
    if params is None:
        m_r, m_f, mu0 = robot.master.magnet.moment_Am2, robot.slave.magnet.moment_Am2, robot.mu0
    else:
        m_r, m_f, mu0 = params.master.moment, params.slave.moment, params.mu0
    return FiniteMagnetModel(table, m_r, m_f, mu0)
