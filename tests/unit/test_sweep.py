"""The sweep engine (upsidedown.studies.sweep) and its command line (upsidedown sweep)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
import xarray as xr

from upsidedown.analysis import POINT_KEYS
from upsidedown.cli import main
from upsidedown.conditions import Failure
from upsidedown.design import prototype
from upsidedown.reference import reference_point
from upsidedown.studies.sweep import PARAMETERS, QUANTITIES, SweepError, load, save, sweep

ROBOT = prototype()
T = np.linspace(0.001, 0.006, 6)
THETA_DEG = np.linspace(-90.0, 90.0, 7)
THETA = np.radians(THETA_DEG)  # the Python API is SI: radians


@pytest.fixture(scope="module")
def flat():
    return sweep(ROBOT, {"t": T, "theta": THETA}, chunk_size=10)


@pytest.fixture(scope="module")
def cylinder():
    return sweep(
        ROBOT, {"theta": THETA, "rho": np.array([0.1, 0.3, 1.0])}, surface="cylinder", chunk_size=8
    )


def test_layout_dims_coords_units_attrs(flat):
    assert flat["ok"].dims == ("t", "theta")
    assert flat.sizes == {"t": 6, "theta": 7}
    np.testing.assert_array_equal(flat["t"].values, T)
    np.testing.assert_array_equal(flat["theta"].values, THETA)
    assert flat["t"].attrs["units"] == "m" and flat["theta"].attrs["units"] == "rad"
    assert all("long_name" in flat[c].attrs for c in flat.coords)
    expected = [k for k in POINT_KEYS if k != "slave_angle_rad"] + ["failures", "ok"]
    assert list(flat.data_vars) == expected
    for name in expected[:-2]:
        assert flat[name].attrs["units"] == QUANTITIES[name][0]
    assert flat["failures"].dtype == np.int32 and flat["ok"].dtype == bool
    masks = flat["failures"].attrs["flag_masks"]
    meanings = flat["failures"].attrs["flag_meanings"].split()
    assert dict(zip(meanings, masks, strict=True))["wheel_slip"] == int(Failure.WHEEL_SLIP)
    assert flat.attrs["surface"] == "flat" and flat.attrs["mode"] == "driving"
    assert flat.attrs["design"] == "prototype" and flat.attrs["magnet_model"] == "dipole"
    assert flat.attrs["fixed_travel"] == 0.0 and flat.attrs["fixed_gamma"] == 0.0
    np.testing.assert_array_equal(flat["ok"].values, flat["failures"].values == 0)


def test_values_match_the_scalar_reference(flat):
    """Unit conversion and grid layout: points against the independent per-point solver."""
    for i, j in [(0, 0), (2, 3), (5, 6), (4, 1)]:
        ref = reference_point(ROBOT, "flat", float(T[i]), math.radians(THETA_DEG[j]))
        point = flat.isel(t=i, theta=j)
        assert int(point["failures"]) == ref.failures
        for key in ("master_wheel_normal_N", "wheel_traction_N", "slave_offset_m"):
            assert float(point[key]) == pytest.approx(getattr(ref, key), rel=1e-8, abs=1e-12)


def test_chunking_does_not_change_results(flat):
    whole = sweep(ROBOT, {"t": T, "theta": THETA}, chunk_size=10_000)
    xr.testing.assert_identical(whole, flat)
    single = sweep(ROBOT, {"t": T, "theta": THETA}, chunk_size=1)
    xr.testing.assert_allclose(single, flat, rtol=1e-12, atol=1e-15)


def test_nan_only_where_failures_say_why(flat, cylinder):
    heavy = sweep(
        ROBOT,
        {"master_mass": np.array([0.2, 5.0, 50.0]), "theta": THETA},
        fixed={"t": 0.012},
        chunk_size=5,
    )
    saw_nan = False
    for ds in (flat, cylinder, heavy):
        flags = ds["failures"].values
        for name in ds.data_vars:
            if name in ("failures", "ok"):
                continue
            nan = np.isnan(ds[name].values)
            saw_nan |= bool(nan.any())
            assert np.all(flags[nan] != 0), name
            why = Failure.NO_SLAVE_EQUILIBRIUM | Failure.MASTER_WHEEL_LIFTED
            assert np.all(flags[nan] & int(why)), name
    assert saw_nan  # the heavy, thick-sheet case does lose the slave somewhere


def test_overrides_reach_the_core():
    ds = sweep(
        ROBOT,
        {"master_mass": np.array([0.2, 0.6]), "magnet_moment": np.array([0.5, 1.5])},
        fixed={"theta": 0.0, "t": 0.002},
    )
    for i, mass in enumerate((0.2, 0.6)):
        for j, moment in enumerate((0.5, 1.5)):
            ref = reference_point(ROBOT, "flat", 0.002, 0.0, master_mass=mass, magnet_moment=moment)
            got = ds.isel(master_mass=i, magnet_moment=j)
            assert float(got["master_wheel_normal_N"]) == pytest.approx(
                ref.master_wheel_normal_N, rel=1e-8
            )
    # a stronger magnet presses the master harder onto a wall
    normal = ds["master_wheel_normal_N"].values
    assert np.all(normal[:, 1] > normal[:, 0])


def test_frictions_and_slave_mass_are_sweepable():
    ds = sweep(
        ROBOT,
        {"master_wheel_friction": np.array([0.3, 0.9]), "slave_mass": np.array([0.02, 0.09])},
        fixed={"theta": 0.0},
        quantities=["traction_margin"],
    )
    margin = ds["traction_margin"].values
    assert np.all(margin[1] > margin[0])  # more grip, more margin
    ref = reference_point(
        ROBOT, "flat", theta=0.0, master_wheel_friction=0.9, slave_mass=0.09
    ).traction_margin
    assert margin[1, 1] == pytest.approx(ref, rel=1e-8)


def test_parking_mode_and_its_default_thickness():
    offsets = np.linspace(0.0, 0.05, 6)
    ds = sweep(ROBOT, {"park_offset": offsets})
    assert ds.attrs["mode"] == "parking"
    assert ds.attrs["fixed_t"] == ROBOT.sheet.park_thickness_m
    ref = reference_point(ROBOT, "flat", ROBOT.sheet.park_thickness_m, park_offset=0.02)
    got = ds.sel(park_offset=0.02)
    assert float(got["slave_virtual_force_N"]) == pytest.approx(ref.slave_virtual_force_N, rel=1e-9)
    assert float(got["traction_margin"]) == pytest.approx(ref.traction_margin, rel=1e-9)


def test_ramp_sweep_in_radians():
    ds = sweep(ROBOT, {"travel": np.array([0.0, 0.03]), "gamma": np.radians([5.0, 15.0])})
    ref = reference_point(ROBOT, "flat", travel=0.03, ramp_angle=math.radians(15.0))
    got = ds.isel(travel=1, gamma=1)
    assert float(got["traction_margin"]) == pytest.approx(ref.traction_margin, rel=1e-7)
    assert ds["gamma"].attrs["units"] == "rad"


def test_cylinder_sweep(cylinder):
    assert cylinder.attrs["surface"] == "cylinder" and cylinder.attrs["face"] == "concave"
    assert "slave_angle_rad" in cylinder and cylinder["slave_angle_rad"].attrs["units"] == "rad"
    ref = reference_point(ROBOT, "cylinder", theta=math.radians(30.0), radius=1.0)
    got = cylinder.sel(theta=math.radians(30.0), rho=1.0)
    assert float(got["master_skid_normal_N"]) == pytest.approx(ref.master_skid_normal_N, rel=1e-8)
    convex = sweep(
        ROBOT, {"theta": np.array([0.0])}, surface="cylinder", fixed={"face": "convex", "rho": 0.2}
    )
    assert convex.attrs["face"] == "convex"
    ref = reference_point(ROBOT, "cylinder", theta=0.0, radius=0.2, concave=False)
    assert float(convex["wheel_traction_N"][0]) == pytest.approx(ref.wheel_traction_N, rel=1e-8)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(over={"thickness": [0.003]}), "did you mean 't'"),
        (dict(over={"t": [0.003]}, quantities=["traction_margn"]), "did you mean"),
        (dict(over={"t": [0.003]}, quantities=["failures"]), "always in the result"),
        (dict(over={"t": [-0.001]}), "out of range"),
        (dict(over={"theta": [math.radians(200.0)]}), "out of range"),
        (dict(over={"t": [0.003, 0.003]}), "distinct"),
        (dict(over={"t": []}), "at least one"),
        (dict(over={"t": [[0.001, 0.002]]}), "1-D"),
        (dict(over={"rho": [0.3]}), "cylinder"),
        (dict(over={"gamma": [math.radians(5.0)]}, surface="cylinder"), "flat"),
        (
            dict(over={"park_offset": [0.01]}, fixed={"gamma": math.radians(5.0)}),
            "cannot be combined",
        ),
        (dict(over={"t": [0.003]}, fixed={"t": 0.002}), "both"),
        (dict(over={"t": [0.003]}, fixed={"master_mass": float("nan")}), "finite"),
        (dict(over={"t": [0.003]}, chunk_size=0), "chunk_size"),
        (dict(over={"t": [0.003]}, surface="sphere"), "surface"),
        (dict(over={"t": [0.003]}, dask="localhost"), "dask"),
        (dict(over={}), "nothing to sweep"),
        (
            dict(
                over={"t": [0.003, 0.15]}, surface="cylinder", fixed={"face": "convex", "rho": 0.1}
            ),
            "thinner",
        ),
        (dict(over={"t": [0.003]}, quantities=["slave_angle_rad"]), "cylinder"),
    ],
)
def test_bad_requests_are_named(kwargs, message):
    with pytest.raises(SweepError, match=message):
        sweep(ROBOT, **kwargs)


def test_every_parameter_has_units_and_range():
    for name, par in PARAMETERS.items():
        assert par.unit and par.long_name and par.low < par.high, name


# --------------------------------------------------------------------------- files


@pytest.mark.parametrize("suffix", [".nc", ".csv"])
def test_save_load_round_trip(flat, tmp_path, suffix):
    path = save(flat, tmp_path / f"sub/sweep{suffix}")
    assert path.exists()
    back = load(path)
    xr.testing.assert_identical(back, flat)
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary left behind
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask  # normal rights, not mkstemp's 0600


def test_csv_is_long_format(flat, tmp_path):
    import pandas as pd

    path = save(flat, tmp_path / "sweep.csv")
    frame = pd.read_csv(path, comment="#")
    assert len(frame) == flat["ok"].size
    assert list(frame.columns[:2]) == ["t", "theta"]
    row = frame.iloc[8]  # C order: t index 1, theta index 1
    assert row["t"] == T[1] and row["theta"] == THETA[1]
    assert row["traction_margin"] == float(flat["traction_margin"][1, 1])


def test_save_is_atomic_and_checks_the_suffix(flat, tmp_path):
    target = tmp_path / "sweep.nc"
    target.write_text("previous")
    broken = flat.copy()
    broken.attrs["not_storable"] = {"a": 1}  # NetCDF cannot store a dict attribute
    with pytest.raises((TypeError, ValueError)):
        save(broken, target)
    assert target.read_text() == "previous"
    assert sorted(os.listdir(tmp_path)) == ["sweep.nc"]
    with pytest.raises(SweepError, match="use .nc or .csv"):
        save(flat, tmp_path / "sweep.xlsx")


def test_load_rejects_foreign_csv(tmp_path):
    path = tmp_path / "other.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(SweepError, match="metadata"):
        load(path)


# --------------------------------------------------------------------------- CLI


def _run(capsys, *args):
    status = main(list(args))
    out, err = capsys.readouterr()
    return status, out, err


def test_cli_sweep_writes_netcdf(capsys, tmp_path):
    out = tmp_path / "sweep.nc"
    status, text, err = _run(
        capsys,
        "sweep",
        "--over",
        "t=1mm:6mm:6",
        "--over",
        "theta=-90:90:7",
        "--surface",
        "cylinder",
        "--rho",
        "30cm",
        "--quantity",
        "traction_margin",
        "--chunk-size",
        "10",
        "--out",
        str(out),
    )
    assert status == 0, err
    ds = load(out)
    assert list(ds.data_vars) == ["traction_margin", "failures", "ok"]
    assert ds.attrs["fixed_rho"] == 0.3
    np.testing.assert_allclose(ds["t"].values, T, rtol=1e-15)
    direct = sweep(
        ROBOT,
        {"t": np.linspace(0.001, 0.006, 6), "theta": THETA},
        surface="cylinder",
        quantities=["traction_margin"],
        fixed={"rho": 0.3},
    )
    xr.testing.assert_allclose(ds, direct, rtol=1e-12)
    assert "42 points" in text and "t 6 x theta 7" in text
    assert "traction margin: min" in text and str(out) in text


def test_cli_sweep_csv_with_fixed_values(capsys, tmp_path):
    out = tmp_path / "park.csv"
    status, text, err = _run(
        capsys,
        "sweep",
        "--over",
        "park_offset=0:50mm:11",
        "--fixed",
        "t=20mm",
        "--fixed",
        "master_mass=0.4",
        "--out",
        str(out),
    )
    assert status == 0, err
    ds = load(out)
    assert ds.attrs["mode"] == "parking" and ds.attrs["fixed_master_mass"] == 0.4
    assert ds.sizes["park_offset"] == 11


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--over", "thta=-90:90:3"], "did you mean 'theta'"),
        (["--over", "t=1mm:6mm:0"], "COUNT must be at least 1"),
        (["--over", "t=1mm:6mm:x"], "whole number"),
        (["--over", "t=6mm:1mm:3"], "STOP must be greater"),
        (["--over", "t=1mm:6mm:1"], "COUNT 1 needs START == STOP"),
        (["--over", "t=1mm:6mm"], "START:STOP:COUNT"),
        (["--over", "t"], "NAME=START:STOP:COUNT"),
        (["--over", "t=1mm:6mm:3", "--over", "t=1mm:2mm:3"], "given twice"),
        (["--over", "t=1mm:6mm:3", "--quantity", "margin"], "unknown quantity"),
        (["--over", "t=1mm:6mm:3", "--fixed", "theta"], "NAME=VALUE"),
        (["--over", "t=1mm:6mm:3", "--fixed", "rho=0.3"], "cylinder"),
        (["--over", "t=1mm:6mm:3", "--rho", "0.3"], "cylinder only"),
        (["--over", "t=1mm:6mm:3", "--surface", "sphere"], "--surface"),
        (["--over", "t=1xx:6mm:3"], "unknown unit"),
        (["--over", "theta=-200:90:3"], "out of range"),
        (["--over", "t=1mm:6mm:3", "--chunk-size", "0"], "--chunk-size"),
        (["--over", "t=1mm:6mm:3", "--dask", "somewhere"], "--dask"),
    ],
)
def test_cli_sweep_errors_are_one_line(capsys, tmp_path, args, message):
    status, _, err = _run(capsys, "sweep", *args, "--out", str(tmp_path / "x.nc"))
    assert status == 2
    assert message in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_cli_sweep_bad_output(capsys, tmp_path):
    status, _, err = _run(capsys, "sweep", "--over", "t=1mm:2mm:2", "--out", str(tmp_path))
    assert status == 2 and "folder" in err
    status, _, err = _run(capsys, "sweep", "--over", "t=1mm:2mm:2", "--out", "x.xlsx")
    assert status == 2 and ".nc or .csv" in err
    blocker = tmp_path / "file"
    blocker.write_text("")
    status, _, err = _run(capsys, "sweep", "--over", "t=1mm:2mm:2", "--out", str(blocker / "x.nc"))
    assert status == 2 and "cannot write" in err


def test_cli_sweep_help_says_the_file_is_in_radians(capsys):
    status, text, _ = _run(capsys, "sweep", "--help")
    assert status == 0
    assert "theta and gamma coordinates are in radians" in " ".join(text.split())
