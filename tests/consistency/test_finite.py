"""Finite-magnet model (upsidedown.magnetics.finite): physics consistency and the table's accuracy.

Truths used: the point-dipole limit far away, Newton's third law and angular momentum balance
computed both ways round with Magpylib, the mirror symmetry of the pair, the exact geometry of
two rectangles' outlines, and direct Magpylib evaluations for the interpolated table.

Tables here use the default grid but a coarse Magpylib mesh (level 2): the interpolation error
depends on the grid, and comparing with direct evaluations at the same mesh isolates it.
"""

import json
import logging
import math

import numpy as np
import pytest

from upsidedown.analysis import POINT_KEYS, make_params, operating_point
from upsidedown.conditions import Failure
from upsidedown.design import prototype
from upsidedown.magnetics import DipoleModel, finite
from upsidedown.magnetics.finite import (
    CACHE_VARIABLE,
    FiniteMagnetModel,
    ForceTable,
    MagnetBody,
    TableCache,
    TableSpec,
    body_gap,
    direct_forces,
    direct_interaction,
    finite_model,
)
from upsidedown.statics import solve_flat

BODY = MagnetBody.cylinder(0.0135, 0.0067, 0.995)
MESH = 2
SPEC = TableSpec(mesh_level=MESH)  # the default grid, a coarse mesh
rng = np.random.default_rng(7)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("upsidedown-cache")


@pytest.fixture(scope="module")
def table(cache):
    return TableCache(cache).load(BODY, BODY, SPEC)


@pytest.fixture(scope="module")
def model(table):
    return FiniteMagnetModel(table, 0.995, 0.995)


@pytest.fixture
def fast_default(monkeypatch, cache):
    """The shared cache (``--magnet-model finite``) in the folder of the coarse-mesh table;
    the tests pass ``SPEC`` as the table grid (the command line: ``Cli(SPEC)``)."""
    monkeypatch.setenv(CACHE_VARIABLE, str(cache))


def random_poses(table, n, gap_factor, tilt):
    """Poses at ``r = r_in(psi) (1 + u)``, ``u`` in ``gap_factor``, tilts up to ``tilt`` rad;
    those where the tilted bodies would overlap are left out."""
    psi = rng.uniform(-1.3, 1.3, n)
    r = table.inner_radius(psi) * (1 + rng.uniform(*gap_factor, n))
    rx, ry, phi = r * np.sin(psi), -r * np.cos(psi), np.pi + rng.uniform(-tilt, tilt, n)
    keep = body_gap(BODY, BODY, rx, ry, phi) > 0
    return rx[keep], ry[keep], phi[keep]


# ----------------------------------------------------------------------- limits and laws


def test_far_away_finite_magnets_are_dipoles():
    r = 0.25
    psi = np.array([0.0, 0.4, -0.9, 1.2])
    rx, ry, phi = r * np.sin(psi), -r * np.cos(psi), np.pi + np.array([0.0, 0.3, -0.2, 0.6])
    got = direct_interaction(BODY, BODY, rx, ry, phi, mesh_level=4)
    want = DipoleModel(0.995, 0.995).interaction(rx, ry, phi)
    scale_f = np.hypot(want[0], want[1])
    scale_t = scale_f * r
    for k, scale in zip(range(4), (scale_f, scale_f, scale_t, scale_t), strict=True):
        np.testing.assert_array_less(np.abs(got[k] - want[k]), 3e-3 * scale)


@pytest.mark.parametrize("distance", [0.1, 0.3, 2.0])
def test_table_model_converges_to_dipoles(model, distance):
    rx, ry, phi = distance * np.sin(0.3), -distance * np.cos(0.3), np.pi + 0.1
    got = np.array(model.interaction(rx, ry, phi))
    want = np.array(DipoleModel(0.995, 0.995).interaction(rx, ry, phi))
    # octupole correction ~ (size/distance)^2, plus the table's interpolation error (1e-4)
    tol = (BODY.width_m / distance) ** 2 + 1e-4
    assert np.max(np.abs(got - want)) <= tol * np.max(np.abs(want))


def test_third_law_and_angular_momentum_balance_both_ways_round():
    """F on the slave = -F on the master, and tau_f + tau_r + r x F_f = 0, each computed by
    Magpylib with the other magnet as the source; the residual shrinks with the mesh."""
    table = ForceTable(BODY, BODY, SPEC, np.zeros((SPEC.n_psi, SPEC.n_w, SPEC.n_delta, 3)))
    rx, ry, phi = random_poses(table, 12, (0.3, 1.5), 0.5)
    residuals = []
    for level in (2, 4, 8):
        p = direct_forces(BODY, BODY, rx, ry, phi, mesh_level=level)
        f = np.hypot(p.slave_force_x, p.slave_force_y)
        r = np.hypot(rx, ry)
        third = np.hypot(p.slave_force_x + p.master_force_x, p.slave_force_y + p.master_force_y)
        balance = p.slave_torque + p.master_torque + rx * p.slave_force_y - ry * p.slave_force_x
        residuals.append(max(np.max(third / f), np.max(np.abs(balance) / (f * r))))
    assert residuals[0] > residuals[1] > residuals[2]
    assert residuals[2] < 5e-3


def test_model_satisfies_the_balance_exactly(model):
    rx, ry, phi = random_poses(model.table, 50, (0.05, 3.0), 0.6)
    fx, fy, tf, tr = model.interaction(rx, ry, phi)
    np.testing.assert_allclose(tf + tr + rx * fy - ry * fx, 0.0, atol=1e-14)


def test_mirror_symmetry(model):
    """A half turn about the master's axis: (rx, phi) -> (-rx, 2 pi - phi); Fx, torques flip."""
    rx, ry, phi = random_poses(model.table, 40, (0.05, 2.0), 0.6)
    a = np.array(model.interaction(rx, ry, phi))
    b = np.array(model.interaction(-rx, ry, 2 * np.pi - phi))
    np.testing.assert_allclose(b, a * np.array([-1, 1, -1, -1])[:, None], rtol=1e-9, atol=1e-12)


# ----------------------------------------------------------------------- the table


@pytest.mark.parametrize(
    ("gap_factor", "tilt", "tol_max"),
    [
        ((1.0, 4.0), 0.7, 1e-3),  # gaps beyond ~7 mm: every prototype pose on a sheet
        ((0.2, 1.0), 0.7, 1.5e-2),
        ((0.0, 0.2), 0.0, 5e-2),  # near contact, aligned
    ],
)
def test_table_against_direct_magpylib(model, gap_factor, tilt, tol_max):
    """Interpolation error of the table, relative to the force's size (same mesh)."""
    rx, ry, phi = random_poses(model.table, 150, gap_factor, tilt)
    got = model.interaction(rx, ry, phi)
    want = direct_interaction(BODY, BODY, rx, ry, phi, mesh_level=MESH)
    size = np.hypot(want[0], want[1])
    err_f = np.hypot(got[0] - want[0], got[1] - want[1]) / size
    err_t = np.abs(got[2] - want[2]) / (size * np.hypot(rx, ry))
    assert np.max(err_f) < tol_max
    assert np.max(err_t) < 2 * tol_max


def test_block_slave_under_a_cylinder_master(cache):
    """Unequal magnets (a cylinder above, a block below): table vs Magpylib, and the far field."""
    block = MagnetBody.block(0.010, 0.005, 0.012, 0.5)
    table = TableCache(cache).load(BODY, block, SPEC)
    pair = FiniteMagnetModel(table, 0.995, 0.5)
    rx, ry, phi = random_poses(table, 60, (0.3, 2.0), 0.5)
    keep = body_gap(BODY, block, rx, ry, phi) > 0
    rx, ry, phi = rx[keep], ry[keep], phi[keep]
    got = pair.interaction(rx, ry, phi)
    want = direct_interaction(BODY, block, rx, ry, phi, mesh_level=MESH)
    size = np.hypot(want[0], want[1])
    assert np.max(np.hypot(got[0] - want[0], got[1] - want[1]) / size) < 1.5e-2
    far = np.array(pair.interaction(0.05, -0.3, np.pi + 0.2))
    dip = np.array(DipoleModel(0.995, 0.5).interaction(0.05, -0.3, np.pi + 0.2))
    assert np.max(np.abs(far - dip)) < 3e-3 * np.max(np.abs(dip))


def test_table_is_smooth_along_the_track(model):
    """The statics need continuous derivatives: the table's second differences along the
    slave's track follow Magpylib's own (a kink would show as a spike)."""
    rx = np.linspace(-0.04, 0.04, 801)
    ry, phi = -0.0145, np.pi
    got = model.interaction(rx, ry, phi)
    want = direct_interaction(BODY, BODY, rx, ry, phi, mesh_level=MESH)
    for k in (0, 1):
        d2_got, d2_want = np.diff(got[k], 2), np.diff(want[k], 2)
        assert np.max(np.abs(d2_got - d2_want)) < 0.05 * np.max(np.abs(d2_want))


def test_moments_scale_the_force(model):
    """Other moments: the table's force times (m_r m_f)/(m_r0 m_f0), broadcast with poses."""
    rx, ry, phi = random_poses(model.table, 5, (0.5, 2.0), 0.3)
    m_r = np.array([[0.5], [1.5], [3.0]])
    scaled = FiniteMagnetModel(model.table, m_r, 2.0)
    got = scaled.interaction(rx, ry, phi)
    assert got[0].shape == (3, 5)
    want = direct_interaction(BODY.with_moment(1.5), BODY.with_moment(2.0), rx, ry, phi, MESH)
    size = np.hypot(want[0], want[1])
    assert np.max(np.hypot(got[0][1] - want[0], got[1][1] - want[1]) / size) < 1.5e-2


def test_beyond_the_table_is_the_dipole_and_inside_is_direct(table, caplog):
    model = FiniteMagnetModel(table, 0.995, 0.995)
    dipole = DipoleModel(0.995, 0.995)
    # tilt beyond delta_max: the point dipoles, and a warning (once)
    with caplog.at_level(logging.WARNING, logger="upsidedown.magnetics.finite"):
        got = model.interaction(0.003, -0.02, np.pi + 1.0)
        model.interaction(0.003, -0.02, np.pi + 1.0)
    assert np.allclose(got, dipole.interaction(0.003, -0.02, np.pi + 1.0), rtol=1e-12)
    assert caplog.text.count("beyond the force table") == 1
    # inside the inner boundary (0.1 mm gap) but not touching: Magpylib directly
    ry = -(BODY.length_m + 1e-4)
    got = model.interaction(0.0, ry, np.pi)
    want = direct_interaction(BODY, BODY, 0.0, ry, np.pi, mesh_level=MESH)
    np.testing.assert_allclose(got[:3], want[:3], rtol=1e-10, atol=1e-9)


# ----------------------------------------------------------------------- touching


def test_body_gap_exact_cases():
    d, length = BODY.width_m, BODY.length_m
    gaps = body_gap(
        BODY, BODY, [0.0, d + 2e-3, 0.0, 0.02], [-length - 1e-3, 0.0, -0.004, 0.02], np.pi
    )
    np.testing.assert_allclose(gaps[:2], [1e-3, 2e-3], atol=1e-12)
    assert gaps[2] < 0  # overlapping
    # diagonal: corner to corner
    corner = np.hypot(0.02 - d, 0.02 - length)
    assert gaps[3] == pytest.approx(corner, rel=1e-12)
    # the slave turned by 90 degrees beside the master: its length now lies along x
    gap = body_gap(BODY, BODY, d / 2 + length / 2 + 1e-3, 0.0, np.pi / 2)
    assert float(gap) == pytest.approx(1e-3, rel=1e-9)


def test_touching_magnets_are_nan_and_flagged(model, fast_default):
    fx, fy, tf, tr = model.interaction([0.0, 0.0], [-0.004, -0.02], np.pi)
    assert np.isnan(fx[0]) and np.isnan(fy[0]) and np.isnan(tr[0])
    assert np.isfinite(fy[1])
    assert model.touching(0.0, -0.004, np.pi) and not model.touching(0.0, -0.02, np.pi)
    # a sheet of negative thickness puts the magnets into each other: flagged, not hidden
    params = make_params(prototype(), "finite", SPEC)
    eq = solve_flat(params, np.array([-0.012, 0.003]), 0.0)
    assert eq.failures[0] & Failure.MAGNETS_TOUCH
    assert not eq.failures[1] & Failure.MAGNETS_TOUCH


# ----------------------------------------------------------------------- the design level


def test_prototype_operating_point_with_finite_magnets(fast_default):
    robot = prototype()  # on the ceiling (Phase A), where the prototype works either way
    fin = operating_point(
        robot, math.pi / 2, thickness_m=0.003, magnet_model="finite", table_spec=SPEC
    )
    dip = operating_point(robot, math.pi / 2, thickness_m=0.003, magnet_model="dipole")
    d = fin.to_dict()
    assert d["converged"] and d["ok"], d["failures"]
    for key in POINT_KEYS:
        if key != "slave_angle_rad":  # a cylinder-only quantity
            assert d[key] is not None and math.isfinite(d[key]), key
    # the real magnets pull less than the dipoles at a 10 mm face gap (ratio ~1.6)
    pull_fin = abs(fin.equilibrium.magnetic_force_y_N)
    pull_dip = abs(dip.equilibrium.magnetic_force_y_N)
    assert 1.3 < pull_dip / pull_fin < 2.0


def test_cylinder_sheet_with_finite_magnets(fast_default):
    point = operating_point(
        prototype(),
        math.radians(30),
        thickness_m=0.003,
        surface="cylinder",
        magnet_model="finite",
        table_spec=SPEC,
    )
    d = point.to_dict()
    assert d["converged"]
    assert all(d[k] is not None for k in ("traction_margin", "slave_angle_rad"))


def test_moment_sweep_uses_the_scaled_table(fast_default):
    moments = np.array([0.5, 0.995, 2.0])
    params = make_params(prototype(), "finite", SPEC, magnet_moment=moments)
    fx, fy, tf, tr = params.magnets().interaction(0.002, -0.017, np.pi + 0.05)
    for a in (fx, fy, tf, tr):
        np.testing.assert_allclose(a / a[1], (moments / 0.995) ** 2, rtol=1e-12)
    eq = solve_flat(params, 0.003, -math.pi / 2)
    assert np.all(eq.converged) and np.all(np.isfinite(eq.traction_margin))


def test_point_dipoles_without_dimensions_are_refused():
    robot = prototype().replace(
        **{"master.magnet.diameter_m": None, "master.magnet.length_m": None}
    )
    with pytest.raises(ValueError, match="dimensions"):
        finite_model(robot)


def test_cli_point_with_finite_magnets(fast_default, make_cli):
    result = make_cli(SPEC)(
        "point", "--t", "3mm", "--theta", "0", "--magnet-model", "finite", "--json"
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["inputs"]["magnet_model"] == "finite"
    assert data["converged"] and data["traction_margin"] is not None


# ----------------------------------------------------------------------- the cache


def test_cache_is_reused_and_survives_corruption(tmp_path, monkeypatch, caplog):
    spec = TableSpec(n_psi=9, n_w=6, n_delta=5, mesh_level=1)
    first = TableCache(tmp_path).load(BODY, BODY, spec)
    files = list(tmp_path.glob("force-table-*.npz"))
    assert len(files) == 1 and not list(tmp_path.glob("*.tmp"))

    def refuse(*args, **kwargs):
        raise AssertionError("rebuilt a cached table")

    monkeypatch.setattr(ForceTable, "build", refuse)
    again = TableCache(tmp_path).load(BODY, BODY, spec)
    np.testing.assert_array_equal(again.values, first.values)
    # another geometry has another key
    assert ForceTable.key(BODY, BODY, spec) != ForceTable.key(
        MagnetBody.cylinder(0.0135, 0.0068, 1.0), BODY, spec
    )
    # the moment is not part of the key (the table is normalised)
    assert ForceTable.key(BODY, BODY, spec) == ForceTable.key(BODY.with_moment(3.0), BODY, spec)
    monkeypatch.undo()
    files[0].write_bytes(b"not a table")
    with caplog.at_level(logging.WARNING, logger="upsidedown.magnetics.finite"):
        rebuilt = TableCache(tmp_path).load(BODY, BODY, spec)
    assert "unreadable" in caplog.text
    np.testing.assert_allclose(rebuilt.values, first.values, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("damage", ["truncated", "empty", "wrong shape"])
def test_a_damaged_cache_file_is_rebuilt_with_a_warning_naming_it(tmp_path, caplog, damage):
    """A truncated archive (BadZipFile), an empty file (EOFError) or values of another shape
    are rebuilt, not an internal error; the warning names the file; the new file is good."""
    spec = TableSpec(n_psi=9, n_w=6, n_delta=5, mesh_level=1)
    first = TableCache(tmp_path).load(BODY, BODY, spec)
    [path] = tmp_path.glob("force-table-*.npz")
    data = path.read_bytes()
    if damage == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "empty":
        path.write_bytes(b"")
    else:
        np.savez(path, values=np.zeros((2, 2, 2, 3)))
    with caplog.at_level(logging.WARNING, logger="upsidedown.magnetics.finite"):
        rebuilt = TableCache(tmp_path).load(BODY, BODY, spec)
    assert f"the cached force table {path} is unreadable" in caplog.text
    assert "rebuilding it" in caplog.text
    np.testing.assert_allclose(rebuilt.values, first.values, rtol=1e-12, atol=1e-15)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="upsidedown.magnetics.finite"):
        again = TableCache(tmp_path).load(BODY, BODY, spec)  # the rebuilt file reads back
    assert caplog.text == ""
    np.testing.assert_array_equal(again.values, rebuilt.values)


# ----------------------------------------------------------------------- the error map


@pytest.fixture(scope="module")
def error_map(cache):
    from upsidedown.figures.dipole_error import dipole_error_map

    with pytest.MonkeyPatch.context() as mp:  # the coarse-mesh table, as ``fast_default``
        mp.setenv(CACHE_VARIABLE, str(cache))
        return dipole_error_map(prototype(), points=7, mesh_level=4, table_spec=SPEC)


def test_error_map_matches_the_models_it_compares(error_map, fast_default):
    ds = error_map
    gap, offset = ds["gap"].values, ds["offset"].values
    ry = -(gap[:, None] + BODY.length_m)
    fx, fy, _ = finite.direct_slave_force(BODY, BODY, offset[None, :], ry, np.pi, mesh_level=4)
    _, fy_d, _, _ = DipoleModel(0.995, 0.995, prototype().mu0).interaction(offset, ry, np.pi)
    np.testing.assert_allclose(ds["normal_finite"].values, fy, rtol=1e-12)
    np.testing.assert_allclose(ds["normal_ratio"].values[:, 0], fy_d[:, 0] / fy[:, 0], rtol=1e-12)
    # the dipoles over-estimate the pull on the axis, less and less with the gap
    on_axis = ds["normal_ratio"].values[:, 0]
    assert np.all(np.diff(on_axis) < 0) and on_axis[0] > 3 and on_axis[-1] < 1.1
    # the traction margins are those of the statics with each model
    assert np.all(np.isfinite(ds["margin_error"].values) | np.isnan(ds["margin_finite"].values))


def test_error_map_plot(error_map, tmp_path):
    from upsidedown.figures.dipole_error import plot_dipole_error_map
    from upsidedown.figures.style import save_figure

    axes = plot_dipole_error_map(error_map)
    assert len(axes) == 3
    for ax in axes:
        assert "(mm)" in ax.get_xlabel() and "(mm)" in ax.get_ylabel()
    assert len(axes[0].figure.axes) == 6  # three panels, three colour bars
    files = save_figure(axes[0].figure, tmp_path / "map")
    assert files["png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_dipole_error(tmp_path, fast_default, make_cli):
    cli = make_cli(SPEC)
    bad = cli("dipole-error", "--out", str(tmp_path), "--points", "2")
    assert bad.exit_code == 2 and "at least 5" in bad.output
    result = cli("dipole-error", "--out", str(tmp_path), "--points", "5", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["normal_ratio_on_axis_at_design_gap"] > 1.2
    for kind in ("png", "svg", "nc", "csv"):
        assert (tmp_path / f"dipole_error.{kind}").stat().st_size > 200
    for kind in ("nc", "csv"):
        assert (tmp_path / f"dipole_error_margin.{kind}").stat().st_size > 200
    # one row per (gap, offset): the two grids are kept apart in flat files
    rows = (tmp_path / "dipole_error.csv").read_text().count("\n")
    assert rows == 2 + 5 * 5


def test_cli_finite_table(fast_default, cache, make_cli):
    result = make_cli(SPEC)("finite-table", "--samples", "8", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["cache_file"].startswith(str(cache))
    assert data["force_error_max"] < 1e-2  # the statics' region of the table
    fine, finer = data["pull_at_design_gap_N"][1:]
    assert abs(fine - finer) < 0.02 * finer  # mesh converged to ~1 % at level 2 vs 4
    bad = make_cli(SPEC)("finite-table", "--samples", "0")
    assert bad.exit_code == 2
