"""Point-dipole magnetics (paper Section 3.1, Eq. 1-3), batched over leading axes.

Layers, from the bottom up:

1. ``dipole_field``, ``dipole_force``, ``dipole_torque``: the public 3-D contract, arrays of
   shape ``(..., 3)`` in SI units (A·m² moments, metres, tesla, newtons, newton-metres).
2. ``planar_dipole_interaction``: the same physics specialised to moments and offsets in the
   plane of motion (the model is 2-D), written component by component because the statics
   evaluate it millions of times. Tests check it against layer 1.
3. ``MagneticModel``: what the statics call. ``DipoleModel`` is the paper's model; a
   finite-magnet model (Magpylib) can stand in its place with the same method.

Sign conventions: ``r`` is the offset of the *target* dipole from the *source* dipole,
``r = Q_target - Q_source``. Forces and torques returned are those acting on the target
(the source receives ``-F`` by Newton's third law, and its own torque from the target's field).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "MU0",
    "dipole_field",
    "dipole_force",
    "dipole_torque",
    "dipole_energy",
    "planar_dipole_interaction",
    "planar_dipole_terms",
    "normal_source_terms",
    "MagneticModel",
    "DipoleModel",
]

#: Vacuum permeability used by the paper (Table 1), N/A².
MU0 = 1.257e-6


def _as3(a: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = np.asarray(a, dtype=float)
    if arr.shape[-1:] != (3,):
        raise ValueError(f"{name} must have a last axis of length 3, got shape {arr.shape}")
    return arr


#: Rows per block when a long (N, 3) stack is evaluated: the temporaries then stay in cache.
_BLOCK_ROWS = 16_384


def _rowwise(kernel, *arrays: NDArray[np.float64]) -> NDArray[np.float64]:
    """``kernel(*arrays)`` (an element-wise map to (..., 3)), in blocks of rows for a long
    (N, 3) batch; the same numbers, without N-sized temporaries."""
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    if len(shape) != 2 or shape[0] <= 2 * _BLOCK_ROWS:
        return kernel(*arrays)
    out = np.empty(shape)
    for start in range(0, shape[0], _BLOCK_ROWS):
        rows = slice(start, start + _BLOCK_ROWS)
        out[rows] = kernel(*(a[rows] if a.ndim == 2 and a.shape[0] != 1 else a for a in arrays))
    return out


def dipole_field(moment: ArrayLike, r: ArrayLike, mu0: float = MU0) -> NDArray[np.float64]:
    """Flux density of a point dipole, Eq. 2.

    Parameters
    ----------
    moment : array (..., 3), A·m²
        Dipole moment of the source.
    r : array (..., 3), m
        Offset of the field point from the dipole. Must be non-zero.
    mu0 : float, N/A²
        Permeability.

    Returns
    -------
    B : array (..., 3), T
        ``mu0/(4 pi) (3 r_hat (m . r_hat) - m) / |r|^3``.
    """
    return _rowwise(lambda m, r: _field(m, r, mu0), _as3(moment, "moment"), _as3(r, "r"))


def _field(m: NDArray[np.float64], r: NDArray[np.float64], mu0: float) -> NDArray[np.float64]:
    (mx, my, mz), (rx, ry, rz) = np.moveaxis(m, -1, 0), np.moveaxis(r, -1, 0)
    r2 = rx * rx + ry * ry + rz * rz
    inv = 1.0 / np.sqrt(r2)
    ux, uy, uz = rx * inv, ry * inv, rz * inv
    mu3 = 3.0 * (mx * ux + my * uy + mz * uz)
    k = mu0 / (4 * np.pi) * inv / r2
    out = np.empty(np.broadcast_shapes(m.shape, r.shape))
    out[..., 0] = k * (mu3 * ux - mx)
    out[..., 1] = k * (mu3 * uy - my)
    out[..., 2] = k * (mu3 * uz - mz)
    return out


def dipole_force(
    m_source: ArrayLike, m_target: ArrayLike, r: ArrayLike, mu0: float = MU0
) -> NDArray[np.float64]:
    """Force on ``m_target`` at offset ``r`` from ``m_source``, Eq. 3.

    The paper's Eq. 3 (after Yung et al.) lost a bracket in print; this is the exact
    point-dipole force, as restated in docs/model.md, "Magnetic model (Eq. 1–3)"::

        F = 3 mu0 / (4 pi |r|^4) [ (r_hat x m_s) x m_t + (r_hat x m_t) x m_s
                                   - 2 r_hat (m_s . m_t) + 5 r_hat ((r_hat x m_s) . (r_hat x m_t)) ]

    Parameters
    ----------
    m_source, m_target : arrays (..., 3), A·m²
    r : array (..., 3), m
        ``Q_target - Q_source``.

    Returns
    -------
    F : array (..., 3), N — force on the target. The source feels ``-F``.
    """
    ms = _as3(m_source, "m_source")
    mt = _as3(m_target, "m_target")
    return _rowwise(lambda ms, mt, r: _force(ms, mt, r, mu0), ms, mt, _as3(r, "r"))


def _force(ms, mt, r, mu0: float) -> NDArray[np.float64]:
    # With (a x b) x c = b (a.c) - a (b.c) the bracket is
    # m_s (u.m_t) + m_t (u.m_s) + u (m_s.m_t) - 5 u (u.m_s)(u.m_t), u = r_hat; written per
    # component (no (..., 3) temporaries from np.cross), it is about 3x faster.
    (sx, sy, sz), (tx, ty, tz), (rx, ry, rz) = (np.moveaxis(a, -1, 0) for a in (ms, mt, r))
    r2 = rx * rx + ry * ry + rz * rz
    inv = 1.0 / np.sqrt(r2)
    ux, uy, uz = rx * inv, ry * inv, rz * inv
    su = sx * ux + sy * uy + sz * uz
    tu = tx * ux + ty * uy + tz * uz
    radial = (sx * tx + sy * ty + sz * tz) - 5.0 * su * tu
    k = 3 * mu0 / (4 * np.pi) / (r2 * r2)
    out = np.empty(np.broadcast_shapes(ms.shape, mt.shape, r.shape))
    out[..., 0] = k * (sx * tu + tx * su + ux * radial)
    out[..., 1] = k * (sy * tu + ty * su + uy * radial)
    out[..., 2] = k * (sz * tu + tz * su + uz * radial)
    return out


def dipole_torque(
    m_source: ArrayLike, m_target: ArrayLike, r: ArrayLike, mu0: float = MU0
) -> NDArray[np.float64]:
    """Torque on ``m_target`` about its own centre, ``tau = m_target x B_source(r)`` (Eq. 1).

    Returns an array (..., 3) in N·m.
    """
    ms, mt = _as3(m_source, "m_source"), _as3(m_target, "m_target")
    return _rowwise(lambda ms, mt, r: _torque(ms, mt, r, mu0), ms, mt, _as3(r, "r"))


def _torque(ms, mt, r, mu0: float) -> NDArray[np.float64]:
    b = _field(ms, r, mu0)
    (tx, ty, tz), (bx, by, bz) = np.moveaxis(mt, -1, 0), np.moveaxis(b, -1, 0)
    out = np.empty(np.broadcast_shapes(mt.shape, b.shape))
    out[..., 0] = ty * bz - tz * by
    out[..., 1] = tz * bx - tx * bz
    out[..., 2] = tx * by - ty * bx
    return out


def dipole_energy(
    m_source: ArrayLike, m_target: ArrayLike, r: ArrayLike, mu0: float = MU0
) -> NDArray[np.float64]:
    """Interaction energy ``U = -m_target . B_source(r)`` in joules, shape (...); the force of
    Eq. 1 is ``-grad U`` (moments in A·m², ``r`` in m, ``mu0`` in N/A²)."""
    return -np.sum(_as3(m_target, "m_target") * dipole_field(m_source, r, mu0), axis=-1)


def planar_dipole_interaction(
    m_source_xy: tuple[ArrayLike, ArrayLike],
    m_target_xy: tuple[ArrayLike, ArrayLike],
    rx: ArrayLike,
    ry: ArrayLike,
    mu0: float = MU0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """In-plane dipoles: force on the target and torques on both, component-wise (Eq. 1-3).

    Equivalent to :func:`dipole_force` / :func:`dipole_torque` for moments and offsets with
    zero z-component (checked in the tests), but without building ``(..., 3)`` arrays.

    Parameters
    ----------
    m_source_xy, m_target_xy : pairs of arrays, A·m²
        x and y components of the moments.
    rx, ry : arrays, m
        Offset of the target from the source.

    Returns
    -------
    (Fx, Fy, tau_target, tau_source) : arrays, N and N·m
        Force on the target; z-torques on the target (about its centre) and on the source
        (about its centre).
    """
    sx, sy = (np.asarray(c, dtype=float) for c in m_source_xy)
    tx, ty = (np.asarray(c, dtype=float) for c in m_target_xy)
    rx = np.asarray(rx, dtype=float)
    ry = np.asarray(ry, dtype=float)
    return planar_dipole_terms(sx, sy, tx, ty, rx, ry, mu0)


def planar_dipole_terms(sx, sy, tx, ty, rx, ry, mu0: float):
    """:func:`planar_dipole_interaction`'s arithmetic (Eq. 1-3) on plain numbers or arrays:
    source moment ``(sx, sy)`` and target moment ``(tx, ty)`` (A·m²), target offset
    ``(rx, ry)`` (m); ``(Fx, Fy, tau_target, tau_source)`` in N and N·m. Nothing but
    ``+ - * /`` and ``sqrt``, so that a compiled loop (:mod:`upsidedown.statics.compiled_balance`)
    runs this very function and gets the same bits."""
    r2 = rx * rx + ry * ry
    dist = np.sqrt(r2)
    ux, uy = rx / dist, ry / dist
    s_u = sx * ux + sy * uy
    t_u = tx * ux + ty * uy
    s_t = sx * tx + sy * ty
    # F = 3 mu0/(4 pi r^4) [ (s.u) t + (t.u) s + (s.t) u - 5 (s.u)(t.u) u ]
    k_force = 3 * mu0 / (4 * np.pi * r2 * r2)
    radial = s_t - 5 * s_u * t_u
    fx = k_force * (s_u * tx + t_u * sx + radial * ux)
    fy = k_force * (s_u * ty + t_u * sy + radial * uy)
    # B_source at the target and B_target at the source (u -> -u leaves 3u(m.u) unchanged).
    k_field = mu0 / (4 * np.pi * r2 * dist)
    bsx = k_field * (3 * ux * s_u - sx)
    bsy = k_field * (3 * uy * s_u - sy)
    btx = k_field * (3 * ux * t_u - tx)
    bty = k_field * (3 * uy * t_u - ty)
    tau_target = tx * bsy - ty * bsx
    tau_source = sx * bty - sy * btx
    return fx, fy, tau_target, tau_source


def normal_source_terms(mr, tx, ty, rx, ry, force_constant: float, field_constant: float):
    """:func:`planar_dipole_terms` for a source moment ``(0, -mr)`` normal to its cart
    (the master's, A·m²), its zero x-component dropped, without the source's torque: force
    ``(Fx, Fy)`` (N) on the target moment ``(tx, ty)`` (A·m²) at ``(rx, ry)`` (m) and the
    torque on it (N·m), Eq. 1-3. ``force_constant`` is ``3 mu0 / (4 pi)``, ``field_constant``
    ``mu0 / (4 pi)`` (made once by the caller). Plain numbers or arrays: the slave's virtual
    force runs it in NumPy (:class:`upsidedown.statics.evaluators.DipoleKernel`) and compiled
    (:mod:`upsidedown.statics.compiled`), with the same bits."""
    r2 = rx * rx + ry * ry
    dist = np.sqrt(r2)
    ux, uy = rx / dist, ry / dist
    s_u = -mr * uy
    t_u = tx * ux + ty * uy
    k_force = force_constant / (r2 * r2)
    radial = -mr * ty - 5 * s_u * t_u
    fx = k_force * (s_u * tx + radial * ux)
    fy = k_force * (s_u * ty - t_u * mr + radial * uy)
    k_field = field_constant / (r2 * dist)
    tau = k_field * (tx * (3 * uy * s_u + mr) - ty * (3 * ux * s_u))
    return fx, fy, tau


class MagneticModel(Protocol):
    """Interaction between the master magnet(s) and the slave magnet(s) in the plane.

    ``interaction(rx, ry, phi)`` takes the slave magnet centre ``(rx, ry)`` in the master
    frame (m) and the slave frame's rotation ``phi`` relative to the master frame (rad), and
    returns ``(Fx, Fy, tau_slave, tau_master)``: force on the slave (N, master frame; the
    master feels the opposite), torque on the slave about ``Q_f`` and on the master about
    ``Q_r`` (N·m).
    """

    def interaction(
        self, rx: NDArray[np.float64], ry: NDArray[np.float64], phi: NDArray[np.float64]
    ) -> tuple[
        NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]
    ]: ...


class DipoleModel:
    """The paper's point-dipole model of the two cart magnets.

    Both moments are normal to their cart's surface. In its own frame the master moment is
    ``(0, -m_r)`` (pointing into the sheet) and the slave moment ``(0, +m_f)``; with the slave
    frame turned by ``pi`` they are parallel and attract (docs/model.md, "Frames and signs").

    Parameters
    ----------
    master_moment, slave_moment : float or array, A·m²
    mu0 : float, N/A²
    """

    def __init__(self, master_moment: ArrayLike, slave_moment: ArrayLike, mu0: float = MU0):
        self.master_moment = np.asarray(master_moment, dtype=float)
        self.slave_moment = np.asarray(slave_moment, dtype=float)
        self.mu0 = mu0

    def interaction(self, rx, ry, phi):
        # slave moment (0, m_f) in its own frame, rotated by phi into the master frame
        m_f = self.slave_moment
        target = (-m_f * np.sin(phi), m_f * np.cos(phi))
        zero = np.zeros_like(self.master_moment)
        source = (zero, -self.master_moment)
        return planar_dipole_interaction(source, target, rx, ry, self.mu0)
