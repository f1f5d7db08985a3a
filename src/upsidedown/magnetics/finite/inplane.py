"""Magpylib's force on the slave in the plane of motion, from fewer field evaluations.

``magpylib.getFT`` (:mod:`.direct`) cuts the target into cells, each a dipole in the source's
exact field, and takes the field's gradient by central differences: the field at each cell
centre and at six points ``eps`` away, seven evaluations a cell. The statics need only the
force in the plane of motion and the torque about ``z``, which this module computes as the
same sum from fewer evaluations:

* a block master: the centre and the differences along ``x`` and ``y`` (five);
* a cylinder master: the centre and the difference along its axis (the master frame's ``y``),
  three. Magnetised along its axis, its field is axisymmetric, ``(B_rho, B_z)(rho, z)``, and
  free of curl and divergence, so its derivatives across the axis follow from those along it:
  ``dB_z/drho = dB_rho/dz`` and ``dB_rho/drho = -dB_z/dz - B_rho / rho``. Where the bodies
  overlap (poses the table holds only as nodes of its interpolant) a cell may sit next to the
  master's rim, where a central difference over ``eps`` is no longer the derivative, so there
  the ``x`` difference is taken as ``getFT`` takes it (five).

Both fields are mirror-symmetric about the plane of motion, and so is the slave's mesh: a cell
and its mirror image add the same in-plane force and ``z``-torque, and only one of each pair is
evaluated (weight 2). The fields are Magpylib's (``magpylib.core``), the cells the target mesh
``getFT`` makes; the result agrees with ``getFT`` to rounding (about 1e-9 of the force: the
central difference over ``eps`` amplifies the field's last bits), which the tests check.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...progress import task
from .bodies import MagnetBody, body_gap
from .requirement import magpylib

__all__ = ["SOURCE_SHAPES", "inplane_slave_forces", "slave_cells"]

Array = NDArray[np.float64]

#: Largest number of (pose x cell) field evaluations at once (memory bound).
_CHUNK_CELLS = 150_000


#: The masters' shapes :func:`inplane_slave_forces` computes (``MagnetBody.shape``).
SOURCE_SHAPES = ("cylinder", "block")


def slave_cells(slave: MagnetBody, mesh_level: int) -> tuple[Array, Array, Array]:
    """The cells ``getFT`` cuts the slave into (docs/model.md, "Finite magnets"), in the slave
    magnet's own frame (its axis along local ``z``, local ``y`` across the plane of motion):
    centres ``(n, 3)``, m, moments ``(n, 3)``, A·m², and weights ``(n,)``, dimensionless.

    The master's field is mirror-symmetric about the plane of motion, and so is the slave's
    mesh (local ``y -> -y``): a cell and its mirror image add the same in-plane force and
    ``z``-torque. Where the mesh pairs up so, only the cells with ``y >= 0`` are kept, weight 2
    (1 on the plane itself); else every cell, weight 1."""
    mesh = slave.magpylib_object()._generate_mesh(slave.meshing(mesh_level))
    pts = np.asarray(mesh["pts"], dtype=float)
    moments = np.asarray(mesh["moments"], dtype=float)
    size = max(slave.width_m, slave.length_m, slave.depth_m)
    tol = 1e-9 * size
    upper, on, lower = pts[:, 1] > tol, np.abs(pts[:, 1]) <= tol, pts[:, 1] < -tol
    mirrored = pts[lower] * np.array([1.0, -1.0, 1.0])
    mirrored_m = moments[lower] * np.array([1.0, -1.0, 1.0])

    def ordered(points, m):
        key = np.round(np.column_stack([points, m / max(np.abs(moments).max(), 1e-300)]) / 1e-9)
        order = np.lexsort(key.T[::-1])
        return points[order], m[order]

    if upper.sum() == lower.sum() and np.all(moments[on, 1] == 0):
        (pu, mu), (pl, ml) = ordered(pts[upper], moments[upper]), ordered(mirrored, mirrored_m)
        scale = np.abs(moments).max()
        if np.allclose(pu, pl, rtol=0, atol=tol) and np.allclose(mu, ml, rtol=0, atol=1e-9 * scale):
            keep = upper | on
            return pts[keep], moments[keep], np.where(on[keep], 1.0, 2.0)
    return pts, moments, np.ones(len(pts))


def _master_field(magpy, master: MagnetBody, x, y, z, shift=0.0):
    """The master's field (T) in its cylindrical components ``(B_rho, B_z)`` at master-frame
    points (m; the master's axis, its local ``z``, along ``-y``), moved ``shift`` (m) along
    that axis, and the point's ``rho``."""
    radius = master.width_m / 2
    rho = np.hypot(x, z)
    b_rho, _, b_z = magpy.core.magnet_cylinder_axial_Bfield(
        np.full(rho.size, master.length_m / 2 / radius),
        (rho / radius).ravel(),
        ((shift - y) / radius).ravel(),
    )
    polarization = magpy.mu_0 * master.magnetization_A_m
    return b_rho.reshape(x.shape) * polarization, b_z.reshape(x.shape) * polarization, rho


def _block_field(magpy, master: MagnetBody, x, y, z):
    """A block master's field (T) at master-frame points (m), master-frame components: its
    local axes (width, depth, length) are the master frame's ``(x, z, -y)``."""
    local = np.stack([x.ravel(), z.ravel(), -y.ravel()], axis=-1)
    size = np.broadcast_to([master.width_m, master.depth_m, master.length_m], local.shape)
    polarization = np.broadcast_to([0.0, 0.0, magpy.mu_0 * master.magnetization_A_m], local.shape)
    b = magpy.core.magnet_cuboid_Bfield(local, size, polarization)
    return b[:, 0].reshape(x.shape), -b[:, 2].reshape(x.shape), b[:, 1].reshape(x.shape)


def _cartesian(b_rho, b_z, x, z, rho):
    """The master-frame field ``(bx, by, bz) = (B_lx, -B_lz, B_ly)`` and ``x / rho``,
    ``z / rho`` (1 and 0 on the axis)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ux, uz = np.where(rho > 0, x / rho, 1.0), np.where(rho > 0, z / rho, 0.0)
    return (b_rho * ux, -b_z, b_rho * uz), ux, uz


def _cell_gradients(magpy, master, x, y, z, eps, across: bool):
    """The master's field at the cells and its ``x`` and ``y`` gradients (T, T/m), three
    tuples of master-frame components. The ``y`` gradient is ``getFT``'s central difference;
    the ``x`` gradient follows from it by the field's symmetry, or (``across``) is its
    central difference too (two more evaluations: where a cell may sit next to the master's
    rim, on poses where the bodies overlap, the two differences part)."""
    if master.shape == "block":
        steps = ((0.0, 0.0), (eps, 0.0), (-eps, 0.0), (0.0, eps), (0.0, -eps))
        field, *sides = (_block_field(magpy, master, x + sx, y + sy, z) for sx, sy in steps)
        gx, gy = (
            tuple((p - m) / (2 * eps) for p, m in zip(plus, minus, strict=True))
            for plus, minus in (sides[:2], sides[2:])
        )
        return field, gx, gy
    b_rho, b_z, rho = _master_field(magpy, master, x, y, z)
    plus_rho, plus_z, _ = _master_field(magpy, master, x, y, z, eps)  # along the axis: -y
    minus_rho, minus_z, _ = _master_field(magpy, master, x, y, z, -eps)
    drho_dz = (plus_rho - minus_rho) / (2 * eps)
    dz_dz = (plus_z - minus_z) / (2 * eps)
    field, ux, uz = _cartesian(b_rho, b_z, x, z, rho)
    gy = (-ux * drho_dz, dz_dz, -uz * drho_dz)  # d/dy = -d/d(along the axis)
    if across:
        sides = []
        for step in (eps, -eps):
            xs = x + step
            b_rho_s, b_z_s, rho_s = _master_field(magpy, master, xs, y, z)
            sides.append(_cartesian(b_rho_s, b_z_s, xs, z, rho_s)[0])
        gx = tuple((p - m) / (2 * eps) for p, m in zip(*sides, strict=True))
        return field, gx, gy
    with np.errstate(divide="ignore", invalid="ignore"):
        over_rho = np.where(rho > 0, b_rho / rho, -dz_dz / 2)  # on the axis: its limit
    drho_drho = -dz_dz - over_rho  # the divergence is zero
    dz_drho = drho_dz  # the curl is zero
    gx = (
        ux * ux * drho_drho + uz * uz * over_rho,  # d/dx of bx
        -ux * dz_drho,  # of by
        ux * uz * (drho_drho - over_rho),  # of bz
    )
    return field, gx, gy


def inplane_slave_forces(master, slave, rx, ry, phi, mesh_level, eps, mu0):
    """Force on the slave (N) and its torque about ``Q_f`` (N·m) with the master as the source,
    as :func:`.direct.slave_side_forces` computes them (in the plane; docs/model.md, "Finite
    magnets"): flat pose
    arrays ``(p,)`` ``rx, ry`` (m), ``phi`` (rad). Returns ``(Fx, Fy, tau)``, three ``(p,)``
    arrays; the progress is reported by chunks of poses (:func:`upsidedown.progress.task`)."""
    magpy = magpylib()

    pts, moments, weight = slave_cells(slave, mesh_level)
    n = rx.size
    fx, fy, tau = np.empty(n), np.empty(n), np.empty(n)
    overlap = body_gap(master, slave, rx, ry, phi) <= 0
    # the slave frame: local z -> +y (into the slave cart), then the turn by phi about z:
    # local (a, b, c) -> (a cos phi - c sin phi, a sin phi + c cos phi, -b)
    a, b, c = pts.T
    ma, mb, mc = moments.T
    chunk = max(1, _CHUNK_CELLS // len(pts))
    groups = [(np.flatnonzero(~overlap), False), (np.flatnonzero(overlap), True)]
    chunks = [(g[i : i + chunk], across) for g, across in groups for i in range(0, g.size, chunk)]
    with task(f"Magpylib forces in the plane ({n:,} poses)", total=len(chunks)) as advance:
        for part, across in chunks:
            cos, sin = np.cos(phi[part])[:, None], np.sin(phi[part])[:, None]
            dx, dy = a * cos - c * sin, a * sin + c * cos  # cell centres from Q_f, (poses, cells)
            x, y = rx[part, None] + dx, ry[part, None] + dy
            z = np.broadcast_to(-b, x.shape)
            mx, my, mz = ma * cos - mc * sin, ma * sin + mc * cos, np.broadcast_to(-mb, x.shape)
            (bx, by, _), gx, gy = _cell_gradients(magpy, master, x, y, z, eps, across)
            cell_fx = gx[0] * mx + gx[1] * my + gx[2] * mz
            cell_fy = gy[0] * mx + gy[1] * my + gy[2] * mz
            cell_tau = (mx * by - my * bx) + (dx * cell_fy - dy * cell_fx)
            fx[part], fy[part], tau[part] = (q @ weight for q in (cell_fx, cell_fy, cell_tau))
            advance()
    scale = mu0 / magpy.mu_0
    return fx * scale, fy * scale, tau * scale
