"""No output holds an infinity, and every NaN in one is explained by its point's failures.

Grids that provoke every undefined quantity the model has: a slave left behind, lifted
wheels, a converging ramp that runs out of sheet, a bend that curves into a magnet, a master
wheel without friction; written to the sweep's NetCDF and CSV and the route's CSV and JSON.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import xarray as xr

from upsidedown.cli import main
from upsidedown.conditions import Failure
from upsidedown.design import prototype
from upsidedown.statics import Params, solve_flat
from upsidedown.studies.sweep import save, sweep

ROBOT = prototype()


def _check_dataset(ds) -> int:
    """Every float variable finite or NaN; NaN only where ``failures`` is set. Returns how many
    NaN cells were seen (so a test knows it checked something)."""
    flags = ds["failures"].values
    seen = 0
    for name, var in ds.data_vars.items():
        if var.dtype.kind != "f":
            continue
        values = var.values
        assert not np.isinf(values).any(), name
        nan = np.isnan(values)
        assert not np.any(nan & (flags == 0)), f"{name}: NaN at a point without failures"
        seen += int(nan.sum())
    return seen


def test_friction_free_master_wheel_has_no_infinite_margin():
    """The registry refuses mu_0r = 0, the Python API's overrides do not: the margin is NaN
    (not -inf) and the point says why (wheel_slip)."""
    params = Params.from_robot(ROBOT, master_wheel_friction=np.array([0.0, 0.67]))
    eq = solve_flat(params, 0.003, 0.0)
    assert np.isnan(eq.traction_margin[0]) and np.isfinite(eq.traction_margin[1])
    assert eq.failures[0] & Failure.WHEEL_SLIP


def test_sweeps_to_netcdf_and_csv(tmp_path):
    flat = sweep(
        ROBOT,
        {
            "t": np.array([0.002, 0.02, 0.05]),
            "theta": np.radians([-90.0, 0.0, 60.0]),
            "travel": np.array([0.0, 0.03, 0.08]),
            "gamma": np.radians([-10.0, 0.0, 10.0]),
        },
    )
    flags = flat["failures"].values
    for flag in (Failure.NO_SLAVE_EQUILIBRIUM, Failure.SHEETS_MEET, Failure.SLAVE_SKID_LIFTED):
        assert np.any(flags & int(flag)), flag  # the grid provokes it
    bend = sweep(
        ROBOT,
        {"rho": np.array([0.08, 0.2, 0.5]), "theta": np.radians([-90.0, 0.0, 80.0])},
        surface="cylinder",
        fixed={"face": "convex"},
    )
    assert np.any(bend["failures"].values & int(Failure.MAGNET_IN_SHEET))
    for ds, name in ((flat, "flat"), (bend, "bend")):
        assert _check_dataset(ds) > 0
        for suffix in (".nc", ".csv"):
            path = tmp_path / f"{name}{suffix}"
            save(ds, path)
            if suffix == ".nc":
                assert _check_dataset(xr.load_dataset(path)) > 0
            else:
                text = path.read_text()
                assert "inf" not in text.lower().replace("info", "")


def test_route_csv_and_json(tmp_path, capsys):
    """The figure2 route: a lifted skid, the master alone, the parked slave. An empty cell is
    a point with failures, or a quantity the point's slave state has none of: the slave's
    quantities with the master alone, the bumper force off the slot."""
    out = tmp_path / "route"
    assert main(["route", "--out", str(out)]) == 0
    capsys.readouterr()
    with (out / "route_profile.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    slave_keys = ("slave_wheel_normal_N", "slave_skid_normal_N", "slave_offset_m")
    seen = set()
    for row in rows:
        for key, value in row.items():
            assert "inf" not in value.lower() or key in ("segment_name", "position"), key
            if value != "" or key in ("failures", "parameter"):
                continue
            if row["failures"]:
                continue
            if row["slave"] == "none" and key in (*slave_keys, "bumper_force_N", "thickness_m"):
                seen.add("alone")
                continue
            if row["slave"] != "parked" and key == "bumper_force_N":
                seen.add("no bumper")
                continue
            raise AssertionError(f"unexplained empty {key} at s = {row['s_m']}: {row}")
    assert seen == {"alone", "no bumper"}
    parked = [r for r in rows if r["slave"] == "parked"]
    assert parked and all(r["slave_wheel_normal_N"] != "" for r in parked)
    assert any(float(r["slave_wheel_normal_N"]) < 0 for r in parked)  # the slot presses it
    text = (out / "route.json").read_text()
    json.loads(text)  # strict JSON: no NaN or Infinity literals
    assert "NaN" not in text and "Infinity" not in text
    assert math.isfinite(float(rows[0]["traction_margin"]))
