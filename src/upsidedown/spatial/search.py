"""The slave's equilibrium in the sheet's plane, every point of a batch at once.

docs/model.md, "Heading and the lateral direction (three-dimensional model)": the slave
rides where the force ``F_eps`` and the couple ``C`` that would hold it both vanish, a root in
its two in-plane coordinates ``(s_x, s_z)``. The search:

1. ``s_x`` at ``s_z = 0`` exactly as the planar core finds ``s``: the stable bracket of
   ``F_eps`` nearest the aligned pose on a grid of 25 positions over +-1.5 magnet distances,
   the planar hump search (:func:`upsidedown.statics.roots.hump_brackets`) where the grid sees
   none, refined by :func:`upsidedown.statics.illinois` to 1e-12 m;
2. damped Newton iterations in ``(s_x, s_z)`` from there (forward-difference Jacobian, steps
   limited to a quarter magnet distance, halved until the residual falls), to 1e-12 m;
3. the stability of the root from central differences in ``s_x``, ``s_z`` and the yaw
   ``delta`` (:func:`course_stability`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..statics import illinois
from ..statics.roots import hump_brackets
from .system import SpatialSystem

__all__ = ["PlaneSearch", "find_plane_equilibrium", "Stability", "course_stability"]

Array = NDArray[np.float64]

#: Bracketing grid and tolerance of the first (longitudinal) step, as in the planar core.
GRID_POINTS = 25
XTOL_M = 1e-12
#: Newton: most iterations, largest step (in magnet distances), step halvings per iteration.
NEWTON_ITERATIONS = 40
NEWTON_MAX_STEP = 0.25
NEWTON_HALVINGS = 12
#: A point still iterating after the last Newton step with a larger residual (N; the couple
#: divided by the magnet distance) has no root: no slave equilibrium.
STALLED_RESIDUAL_N = 1e-6


class PlaneSearch(NamedTuple):
    """What :func:`find_plane_equilibrium` found (SI; 1-D arrays over the flattened batch)."""

    sx: Array  # m, along the track (NaN where none was found)
    sz: Array  # m, across it
    found: NDArray[np.bool_]
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int64]


def _longitudinal(system: SpatialSystem):
    """Stable root of ``F_eps(s_x, 0)`` nearest ``s_x = 0`` (the planar search)."""
    n = system.n
    aligned = np.zeros(n)
    half = system.full("half")
    offsets = np.linspace(-1.0, 1.0, GRID_POINTS)
    everyone = np.arange(n)

    def ev(x, idx):
        return system.residual(x, np.zeros_like(x), idx)[0]

    values = {j: ev(aligned + half * offsets[j], everyone) for j in range(GRID_POINTS)}
    centre = GRID_POINTS // 2
    order = sorted(range(GRID_POINTS - 1), key=lambda i: (abs(i + 0.5 - centre), i))
    bracket = np.full(n, -1, dtype=np.intp)
    for i in order:
        stable = (values[i] > 0) & (values[i + 1] <= 0) & (bracket < 0)
        bracket[stable] = i
    found = bracket >= 0
    k = np.where(found, bracket, 0)
    lo = aligned + half * offsets[k]
    hi = np.where(found, aligned + half * offsets[np.minimum(k + 1, GRID_POINTS - 1)], lo)
    f_lo, f_hi = np.zeros(n), np.zeros(n)
    for i in np.unique(bracket[found]):
        sel = bracket == i
        f_lo[sel], f_hi[sel] = values[i][sel], values[i + 1][sel]
    todo = np.flatnonzero(~found)
    ones = np.ones(n)
    if todo.size:
        hump_brackets(ev, todo, values, aligned, half, offsets, ones, lo, hi, f_lo, f_hi)
        found |= f_lo > 0
    root, _, converged, iterations = illinois(ev, lo, hi, f_lo, f_hi, XTOL_M, indexed=True)
    return root, found, converged & found, iterations


def _scaled(system: SpatialSystem, sx, sz, idx):
    f, c = system.residual(sx, sz, idx)
    return f, c / system.pick("distance", idx)


def _newton(system: SpatialSystem, sx: Array, sz: Array, idx: Array):
    """Damped Newton in ``(s_x, s_z)`` for the points ``idx`` from ``(sx, sz)``."""
    m = idx.size
    sx, sz = sx.copy(), sz.copy()
    scale = np.broadcast_to(system.pick("distance", idx), (m,))
    half = np.broadcast_to(system.pick("half", idx), (m,))
    f, c = _scaled(system, sx, sz, idx)
    converged = np.zeros(m, dtype=bool)
    failed = np.zeros(m, dtype=bool)
    iterations = np.zeros(m, dtype=np.int64)
    act = np.arange(m)
    for _ in range(NEWTON_ITERATIONS):
        if act.size == 0:
            break
        pts, x, z, f0, c0 = idx[act], sx[act], sz[act], f[act], c[act]
        h = 1e-7 * scale[act]
        fx, cx = _scaled(system, x + h, z, pts)
        fz, cz = _scaled(system, x, z + h, pts)
        j11, j21 = (fx - f0) / h, (cx - c0) / h
        j12, j22 = (fz - f0) / h, (cz - c0) / h
        det = j11 * j22 - j12 * j21
        with np.errstate(divide="ignore", invalid="ignore"):
            dx = -(j22 * f0 - j12 * c0) / det
            dz = -(-j21 * f0 + j11 * c0) / det
        bad = ~(np.isfinite(dx) & np.isfinite(dz))
        dx, dz = np.where(bad, 0.0, dx), np.where(bad, 0.0, dz)
        # a Newton step within the tolerance: the point is where it should be, keep it (the
        # longitudinal root of step 1 stays as the planar core found it)
        within = ~bad & (np.maximum(np.abs(dx), np.abs(dz)) <= XTOL_M)
        if within.any():
            converged[act[within]] = True
            iterations[act[within]] += 1
            keep = ~within
            act, pts, x, z, f0, c0 = act[keep], pts[keep], x[keep], z[keep], f0[keep], c0[keep]
            dx, dz, bad = dx[keep], dz[keep], bad[keep]
            if act.size == 0:
                break
        longest = np.maximum(np.abs(dx), np.abs(dz)) / (NEWTON_MAX_STEP * scale[act])
        shrink = np.where(longest > 1, 1.0 / np.maximum(longest, 1e-300), 1.0)
        dx, dz = dx * shrink, dz * shrink
        norm0 = np.hypot(f0, c0)
        lam = np.ones(act.size)
        accepted = bad.copy()
        new_f, new_c = f0.copy(), c0.copy()
        for _ in range(NEWTON_HALVINGS):
            todo = np.flatnonzero(~accepted)
            if todo.size == 0:
                break
            tx, tz = x[todo] + lam[todo] * dx[todo], z[todo] + lam[todo] * dz[todo]
            tf, tc = _scaled(system, tx, tz, pts[todo])
            better = (np.hypot(tf, tc) < norm0[todo]) | (norm0[todo] == 0)
            tiny = np.maximum(np.abs(lam[todo] * dx[todo]), np.abs(lam[todo] * dz[todo]))
            better |= tiny <= XTOL_M
            good = todo[better]
            new_f[good], new_c[good] = tf[better], tc[better]
            accepted[good] = True
            lam[todo[~better]] *= 0.5
        step = np.maximum(np.abs(lam * dx), np.abs(lam * dz))
        x_new = np.where(accepted, x + lam * dx, x)
        z_new = np.where(accepted, z + lam * dz, z)
        sx[act], sz[act] = x_new, z_new
        f[act], c[act] = np.where(accepted, new_f, f0), np.where(accepted, new_c, c0)
        iterations[act] += 1
        done = accepted & ~bad & (step <= XTOL_M)
        lost = bad | ~accepted | (np.abs(x_new) > half[act]) | (np.abs(z_new) > half[act])
        lost &= ~done
        converged[act[done]] = True
        failed[act[lost]] = True
        act = act[~(done | lost)]
    # out of iterations: a residual that did not fall to round-off means Newton stalled on a
    # minimum of |residual| above zero, no root (the slave is pulled off its course)
    stalled = act[np.hypot(f[act], c[act]) > STALLED_RESIDUAL_N]
    failed[stalled] = True
    return sx, sz, converged, failed, iterations


def find_plane_equilibrium(system: SpatialSystem) -> PlaneSearch:
    """The slave's equilibrium ``(s_x, s_z)`` at zero yaw, every point of ``system``."""
    sx0, found, converged, iterations = _longitudinal(system)
    idx = np.flatnonzero(found)
    sx = np.full(system.n, np.nan)
    sz = np.full(system.n, np.nan)
    if idx.size:
        x, z, ok, failed, steps = _newton(system, sx0[idx], np.zeros(idx.size), idx)
        sx[idx], sz[idx] = x, z
        found[idx] = ~failed
        converged[idx] &= ok
        iterations[idx] += steps
    sx, sz = np.where(found, sx, np.nan), np.where(found, sz, np.nan)
    return PlaneSearch(sx, sz, found, converged & found, iterations)


class Stability(NamedTuple):
    """Derivatives of the slave's holding force and couple at its equilibrium, and what they
    say about its course (docs/model.md, "Heading and the lateral direction
    (three-dimensional model)"). 1-D arrays over the points asked for."""

    longitudinal: Array  # dF_eps/ds_x, N/m (< 0: stable along the track)
    stiffness: Array  # M_z: yaw moment about the axle per metre of lateral offset, N·m/m
    sway: Array  # M_delta + a_x M_z, N·m/rad (< 0: a yaw disturbance decays)
    growth: Array  # largest growth rate of a lateral disturbance, 1/m of travel

    @property
    def holds_course(self) -> NDArray[np.bool_]:
        return (self.stiffness > 0) & (self.sway < 0)


def course_stability(system: SpatialSystem, sx: Array, sz: Array, idx, skid_normal) -> Stability:
    """The stability of the slave's equilibria ``(sx, sz)`` at the points ``idx``.

    ``F_eps`` and the yaw moment ``C`` about the axle (at zero yaw ``C`` is that moment, about
    the master's ``+y``) are differentiated by central differences in ``s_x``, ``s_z`` (step
    1e-6 magnet distances) and the yaw ``delta`` (1e-6 rad); with ``s_x`` following
    ``F_eps = 0``: ``M_z = C_z - C_x F_z / F_x`` and ``M_delta = C_delta - C_x F_delta / F_x``.
    The slave holds its course when ``M_z > 0`` and ``M_delta + a_x M_z < 0`` (``a_x`` the
    axle's forward distance from ``Q_f``). The growth rate is the larger real part of the
    eigenvalues of ``[[a_x M_z, a_x M_delta - D], [M_z, M_delta]] / D`` with the skid's yaw
    damping ``D = mu_1f N_s l^2`` (``l`` its distance from the axle); NaN where ``D <= 0``.
    """
    h = 1e-6 * np.broadcast_to(system.pick("distance", idx), sx.shape)
    hd = 1e-6
    zero = np.zeros_like(sx)

    def at(x, z, d):
        return system.residual(x, z, idx, d)

    fxp, cxp = at(sx + h, sz, 0.0)
    fxm, cxm = at(sx - h, sz, 0.0)
    fzp, czp = at(sx, sz + h, 0.0)
    fzm, czm = at(sx, sz - h, 0.0)
    fdp, cdp = at(sx, sz, zero + hd)
    fdm, cdm = at(sx, sz, zero - hd)
    f_x, c_x = (fxp - fxm) / (2 * h), (cxp - cxm) / (2 * h)
    f_z, c_z = (fzp - fzm) / (2 * h), (czp - czm) / (2 * h)
    f_d, c_d = (fdp - fdm) / (2 * hd), (cdp - cdm) / (2 * hd)
    with np.errstate(divide="ignore", invalid="ignore"):
        m_z = c_z - c_x * f_z / f_x
        m_d = c_d - c_x * f_d / f_x
    a_x = np.broadcast_to(system.pick("axle_x", idx), sx.shape)
    sway = m_d + a_x * m_z
    arm = np.broadcast_to(system.pick("skid_arm", idx), sx.shape)
    damping = np.broadcast_to(system.pick("mu1f", idx), sx.shape) * skid_normal * arm**2
    with np.errstate(divide="ignore", invalid="ignore"):
        trace = sway / damping
        det = m_z / damping
        disc = trace * trace / 4 - det
        growth = np.where(disc >= 0, trace / 2 + np.sqrt(np.abs(disc)), trace / 2)
    growth = np.where(damping > 0, growth, np.nan)
    return Stability(f_x, m_z, sway, growth)
