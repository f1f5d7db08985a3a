"""The paper's figures: each runs on a small grid, writes its files, and its data is the model's.

The data behind every figure is checked against direct evaluations of the same points through
another path (``analysis.operating_point``, ``statics``, ``magnetics.dipole_force``,
``analysis.experiment_park``, ``analysis.experiment_slip``).
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from upsidedown import analysis, magnetics, prototype
from upsidedown.conditions import Failure
from upsidedown.figures import FIGURES, figure_names, make_figures

POINTS = 8


@pytest.fixture(scope="module")
def robot():
    return prototype()


@pytest.fixture(scope="module")
def made(robot, tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    results = make_figures(robot, out, points=POINTS)
    return out, {r.name: r for r in results}


def test_registry_covers_every_figure_of_the_paper():
    assert figure_names() == [
        "fig3",
        "fig5",
        "fig7",
        "fig9",
        "fig11",
        "fig12",
        "fig13",
        "fig14a",
        "fig14b",
        "fig16",
        "fig17",
        "heading",  # the three-dimensional model's heading map
    ]


def test_every_figure_writes_png_svg_and_data(made):
    out, results = made
    assert set(results) == set(FIGURES)
    for name, r in results.items():
        for kind in ("png", "svg", "nc", "csv"):
            path = out / f"{name}.{kind}"
            assert r.files[kind] == path
            assert path.stat().st_size > 200, path
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert "<svg" in (out / f"{name}.svg").read_text()[:2000]
        title = r.data.attrs["title"]
        assert "model (point-dipole)" in title, (name, title)


def test_netcdf_round_trip(made):
    import xarray as xr

    out, results = made
    ds = xr.load_dataset(out / "fig11.nc", engine="scipy")
    np.testing.assert_array_equal(ds.traction_margin.values, results["fig11"].data.traction_margin)


def test_netcdf_files_are_what_xarray_writes(made):
    # the files are written through xarray's scipy store directly: the same bytes as to_netcdf
    from upsidedown.figures.style import _netcdf_ready

    out, results = made
    for name in ("fig3", "fig9", "fig13", "heading"):
        want = bytes(_netcdf_ready(results[name].data).to_netcdf(engine="scipy"))
        assert (out / f"{name}.nc").read_bytes() == want, name


def test_surfaces_come_from_the_sweep_engine(made):
    _, results = made
    for name in ("fig11", "fig12", "fig13", "fig14a", "fig14b"):
        assert results[name].data.attrs["engine"] == "upsidedown.studies.sweep"


def _check_point(ds, index: dict, point: analysis.OperatingPoint, names):
    eq = point.equilibrium
    for var in names:
        got = float(ds[var].isel(index))
        want = float(np.asarray(getattr(eq, var)))
        if math.isnan(want):
            assert math.isnan(got), var
        else:
            assert got == pytest.approx(want, rel=1e-7, abs=1e-9), var
    assert int(ds.failures.isel(index)) == int(eq.failures[()])


PANELS = ("traction_margin", "master_wheel_normal_N", "master_skid_normal_N")


@pytest.mark.parametrize("i,j", [(0, 0), (3, 5), (7, 7)])
def test_fig11_matches_operating_points(made, robot, i, j):
    ds = made[1]["fig11"].data
    t, theta = float(ds.t[i]), float(ds.theta[j])  # SI: theta in radians
    point = analysis.operating_point(
        robot, theta, thickness_m=t, surface="cylinder", bend_radius_m=0.3
    )
    _check_point(ds, {"t": i, "theta": j}, point, PANELS)


@pytest.mark.parametrize("i,j", [(0, 2), (5, 6)])
def test_fig12_matches_operating_points(made, robot, i, j):
    ds = made[1]["fig12"].data
    rho, theta = float(ds.rho[i]), float(ds.theta[j])  # SI: theta in radians
    point = analysis.operating_point(robot, theta, surface="cylinder", bend_radius_m=rho)
    _check_point(ds, {"rho": i, "theta": j}, point, PANELS)


@pytest.mark.parametrize("i,j", [(0, 0), (4, 7), (7, 3)])
def test_fig13_matches_operating_points_on_the_ceiling(made, robot, i, j):
    ds = made[1]["fig13"].data
    t, mass = float(ds.t[i]), float(ds.master_mass[j])
    heavier = robot.replace(**{"master.mass_kg": mass})
    point = analysis.operating_point(heavier, math.pi / 2, thickness_m=t)
    _check_point(ds, {"t": i, "master_mass": j}, point, PANELS)


def test_fig13_failure_region_is_flagged_not_invented(made):
    ds = made[1]["fig13"].data
    margin = ds.traction_margin.values
    flags = ds.failures.values
    # heavy master on a thick sheet: the wheel lifts off, the margin has no value there
    assert np.isnan(margin[-1, -1])
    assert flags[-1, -1] & int(Failure.MASTER_WHEEL_LIFTED)
    assert np.all(flags[np.isnan(margin)] != 0)


@pytest.mark.parametrize("i,j", [(0, 1), (2, 3), (6, 7)])
def test_fig14a_matches_parked_points(made, robot, i, j):
    ds = made[1]["fig14a"].data
    t, s = float(ds.t[i]), float(ds.park_offset[j])
    point = analysis.operating_point(robot, -math.pi / 2, thickness_m=t, park_offset_m=s)
    _check_point(ds, {"t": i, "park_offset": j}, point, ("traction_margin",))


@pytest.mark.parametrize("i,j", [(0, 0), (3, 4), (7, 1)])
def test_fig14b_matches_ramp_points_and_dashed_curve(made, robot, i, j):
    ds = made[1]["fig14b"].data
    gamma, travel = float(ds.gamma[i]), float(ds.travel[j])  # SI: gamma in radians
    point = analysis.operating_point(robot, -math.pi / 2, ramp_angle_rad=gamma, travel_m=travel)
    _check_point(ds, {"gamma": i, "travel": j}, point, ("traction_margin",))
    sheet = robot.sheet
    expected = (sheet.park_thickness_m - sheet.thickness_m) / math.sin(gamma)
    assert float(ds.L_park[i]) == pytest.approx(expected, rel=1e-12)


def test_fig3_force_is_the_dipole_force(made, robot):
    ds = made[1]["fig3"].data
    m = robot.master.magnet.moment_Am2
    checked = 0
    for iy, ix in [(0, 0), (1, 6), (7, 2)]:
        if bool(ds.excluded[iy, ix]):
            continue
        r = np.array([float(ds.x[ix]), float(ds.y[iy]), 0.0])
        f = magnetics.dipole_force([0, -m, 0], [0, -m, 0], r, robot.mu0)
        assert float(ds.Fx[iy, ix]) == pytest.approx(f[0], rel=1e-9)
        assert float(ds.Fy[iy, ix]) == pytest.approx(f[1], rel=1e-9)
        assert bool(ds.repulsive[iy, ix]) == (f[1] * r[1] > 0)
        checked += 1
    assert checked == 3
    # parallel dipoles: F_y = k u_y (3 - 5 u_y^2), so F_y pushes away from the master's plane
    # exactly where u_y^2 < 3/5 (off the cone around the common axis)
    X, Y = np.meshgrid(ds.x.values, ds.y.values)
    u_y2 = Y**2 / (X**2 + Y**2)
    shown = ~ds.excluded.values
    np.testing.assert_array_equal(ds.repulsive.values[shown], (u_y2 < 0.6)[shown])
    assert ds.repulsive.values[shown].any() and not ds.repulsive.values[shown].all()


def test_fig5_marks_the_stable_root_of_the_virtual_force(made, robot):
    ds = made[1]["fig5"].data
    params = analysis.make_params(robot)
    from upsidedown.statics import Balances, flat_track, solve_flat

    for k, theta in enumerate(ds.theta.values):
        s_eq = float(ds.s_eq[k])
        eq = solve_flat(params, robot.sheet.thickness_m, math.radians(theta))
        assert s_eq == pytest.approx(float(eq.slave_position), abs=1e-12)
        solver = Balances(
            params, flat_track(params, robot.sheet.thickness_m, 0, 0), math.radians(theta)
        )
        assert abs(float(solver.virtual_force(s_eq))) < 1e-6
        # restoring: pushes forward just behind it, backward just ahead of it
        assert (
            float(solver.virtual_force(s_eq - 1e-4)) > 0 > float(solver.virtual_force(s_eq + 1e-4))
        )
        np.testing.assert_allclose(
            ds.F_eps.values[k], solver.virtual_force(ds.s.values), rtol=1e-12, atol=1e-12
        )


def test_fig7_marks_alpha_eq(made, robot):
    ds = made[1]["fig7"].data
    for k, theta in enumerate(ds.theta.values):
        point = analysis.operating_point(robot, math.radians(theta), surface="cylinder")
        assert float(ds.alpha_eq[k]) == pytest.approx(
            float(point.equilibrium.slave_angle_rad), abs=1e-12
        )
    # the curve changes sign downwards through alpha_eq
    f = ds.F_eps.values[0]
    assert f[0] > 0 > f[-1] or np.any(np.diff(np.sign(f)) < 0)


def test_fig9_matches_parked_operating_points(made, robot):
    ds = made[1]["fig9"].data
    mu = robot.master.wheel_friction
    for k in (0, 3, POINTS - 1):
        s = float(ds.s[k])
        point = analysis.operating_point(
            robot, -math.pi / 2, thickness_m=robot.sheet.park_thickness_m, park_offset_m=s
        )
        eq = point.equilibrium
        assert float(ds.wheel_normal[k]) == pytest.approx(float(eq.master_wheel_normal_N))
        assert float(ds.skid_normal[k]) == pytest.approx(float(eq.master_skid_normal_N))
        assert float(ds.traction_needed[k]) == pytest.approx(abs(float(eq.wheel_traction_N)))
        assert float(ds.traction_available[k]) == pytest.approx(
            mu * float(eq.master_wheel_normal_N)
        )
        assert float(ds.bumper_force[k]) == pytest.approx(float(eq.slave_virtual_force_N))


def test_fig16_is_experiment_park(made, robot):
    ds = made[1]["fig16"].data
    rows = analysis.experiment_park(robot).points()
    assert list(ds.master_mass.values) == [r["master_mass_kg"] for r in rows]
    for k, r in enumerate(rows):
        assert float(ds.t_min[k]) == pytest.approx(r["t_min_m"])
        assert float(ds["index"][k]) == r["index"]  # the library's, unchanged


def test_fig17_is_experiment_slip(made, robot):
    ds = made[1]["fig17"].data
    rows = analysis.experiment_slip(robot).points()
    assert ds.theta_slip.shape == (4, 4)
    for r in rows:
        value = float(ds.theta_slip.sel(master_mass=r["master_mass_kg"], t=r["t_m"]))
        if r["theta_slip_deg"] is None:
            assert math.isnan(value)
        else:
            assert value == pytest.approx(r["theta_slip_deg"])


def test_unknown_figure_name_lists_the_valid_ones(tmp_path, robot):
    with pytest.raises(KeyError, match="fig99.*valid: fig3, fig5"):
        make_figures(robot, tmp_path, only=["fig99"])
    assert not any(tmp_path.iterdir())


def test_plot_draws_on_given_axes(made):
    from upsidedown.figures import slave
    from upsidedown.figures.style import new_figure

    fig, ax = new_figure()
    assert slave.plot_virtual_force_flat(made[1]["fig5"].data, ax=ax) is ax
    assert ax.get_xlabel().startswith("slave position s")
    assert "(mm)" in ax.get_xlabel() and "(N)" in ax.get_ylabel()
    with pytest.raises(TypeError):
        slave.plot_virtual_force_flat(made[1]["fig5"].data, ax=ax, colour="red")


def test_surface_panel_names_failures_and_zero_line():
    from upsidedown.figures.style import new_figure, surface_panel

    x = np.linspace(0, 1, 6)
    y = np.linspace(0, 1, 5)
    z = np.tile(np.linspace(-0.5, 0.8, 6), (5, 1))
    flags = np.zeros(z.shape, dtype=np.int64)
    z[0, :] = np.nan
    flags[0, :] = int(Failure.NO_SLAVE_EQUILIBRIUM)
    z[1, :2] = np.nan
    flags[1, :2] = int(Failure.MASTER_WHEEL_LIFTED | Failure.WHEEL_SLIP)
    flags[3:, 4:] = int(Failure.SLAVE_SKID_LIFTED)  # a finite, positive margin that still fails
    fig, ax = new_figure()
    handles = surface_panel(
        ax, x, y, z, flags, kind="margin", xlabel="x (mm)", ylabel="y (deg)",
        zlabel="T_μ (–)", title="test",
    )  # fmt: skip
    labels = [h.get_label() for h in handles]
    assert "T_μ = 0: slip limit" in labels
    assert "wheel slips (T_μ ≤ 0)" in labels
    assert "undefined: no slave equilibrium (slave left behind)" in labels
    assert "undefined: master wheel lifts off (no traction)" in labels
    assert "fails: slave skid lifts off" in labels
    assert [t.get_text() for t in ax.get_legend().get_texts()] == labels
    with pytest.raises(ValueError, match="kind"):
        surface_panel(ax, x, y, z, flags, kind="heat", xlabel="", ylabel="", zlabel="", title="")


def test_importing_the_figures_does_not_import_matplotlib():
    code = (
        "import sys, upsidedown, upsidedown.figures, upsidedown.report; "
        "print('matplotlib' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
