"""The force table's Magpylib forces from fewer field evaluations (magnetics.finite.inplane).

Truths used: ``magpylib.getFT`` itself (:func:`slave_side_forces`, seven field evaluations a
cell), on the same cells, for every pair of shapes, at poses on the master's axis, tilted, near
contact and overlapping; and a table built through ``getFT``.
"""

import numpy as np
import pytest

from upsidedown.magnetics.dipole import MU0
from upsidedown.magnetics.finite import ForceTable, MagnetBody, TableSpec, body_gap, inplane
from upsidedown.magnetics.finite.direct import DEFAULT_EPS, slave_side_forces

CYLINDER = MagnetBody.cylinder(0.0135, 0.0067, 0.995)
BLOCK = MagnetBody.block(0.012, 0.005, 0.010, 0.8)
SMALL = MagnetBody.cylinder(0.008, 0.004, 0.3)
PAIRS = {
    "cylinder-cylinder": (CYLINDER, CYLINDER),
    "cylinder-small": (CYLINDER, SMALL),
    "cylinder-block": (CYLINDER, BLOCK),
    "block-cylinder": (BLOCK, CYLINDER),
    "block-block": (BLOCK, BLOCK),
}
rng = np.random.default_rng(5)


def poses(master, slave, n=60):
    rx = rng.uniform(-0.02, 0.02, n)
    ry = -rng.uniform(0.006, 0.03, n)
    phi = np.pi + rng.uniform(-0.8, 0.8, n)
    rx[:4], phi[:4] = 0.0, np.pi  # on the master's axis, aligned
    rx[4:8] = rng.uniform(0.012, 0.016, 4)  # beside it, near contact
    ry[4:8] = -rng.uniform(0.0065, 0.0075, 4)
    # overlapping, a corner of the tilted slave in the master
    ry[8:12] = -0.85 * (master.length_m + slave.length_m) / 2
    rx[8:12], phi[8:12] = rng.uniform(-0.004, 0.004, 4), np.pi + rng.uniform(0.2, 0.5, 4)
    return rx, ry, phi


@pytest.mark.parametrize("pair", sorted(PAIRS))
@pytest.mark.parametrize("mesh", [1, 3])
def test_equals_getft(pair, mesh):
    master, slave = PAIRS[pair]
    rx, ry, phi = poses(master, slave)
    want_f, want_t = slave_side_forces(master, slave, rx, ry, phi, mesh, DEFAULT_EPS, MU0)
    fx, fy, tau = inplane.inplane_slave_forces(master, slave, rx, ry, phi, mesh, DEFAULT_EPS, MU0)
    size = np.hypot(want_f[:, 0], want_f[:, 1])
    ok = body_gap(master, slave, rx, ry, phi) > 0
    assert ok.sum() > 40 and (~ok).sum() > 0  # both kinds of pose are checked
    err_f = np.hypot(fx - want_f[:, 0], fy - want_f[:, 1]) / size
    err_t = np.abs(tau - want_t[:, 2]) / (size * np.hypot(rx, ry))
    assert np.max(err_f[ok]) < 1e-7 and np.max(err_t[ok]) < 1e-7
    assert np.max(err_f[~ok]) < 1e-5 and np.max(err_t[~ok]) < 1e-5  # next to the rim


def test_mirror_cells_weigh_the_whole_mesh():
    for body in (CYLINDER, BLOCK):
        for level in (2, 3, 8):
            pts, moments, weight = inplane.slave_cells(body, level)
            full = body.magpylib_object()._generate_mesh(body.meshing(level))["moments"]
            assert weight.sum() == len(full) and len(pts) < len(full)
            np.testing.assert_allclose(weight @ moments, np.sum(full, axis=0), rtol=1e-12)


def test_table_equals_the_table_built_through_getft(monkeypatch):
    spec = TableSpec(n_psi=9, n_w=6, n_delta=5, mesh_level=2)
    fast = ForceTable.build(CYLINDER.with_moment(1.0), CYLINDER.with_moment(1.0), spec)
    monkeypatch.setattr(inplane, "SOURCE_SHAPES", ())
    slow = ForceTable.build(CYLINDER.with_moment(1.0), CYLINDER.with_moment(1.0), spec)
    np.testing.assert_allclose(fast.values, slow.values, rtol=0, atol=1e-7)
