"""Command line for the bend: ``climb``, ``experiment slip``, the cylinder ``point``, ``run``."""

from __future__ import annotations

import json
import math

import pytest

from upsidedown.analysis import climb_profile, experiment_slip
from upsidedown.cli import main
from upsidedown.design import prototype
from upsidedown.statics import Params, solve_cylinder

ROBOT = prototype()


def _run(capsys, *args):
    status = main(list(args))
    out, err = capsys.readouterr()
    return status, out, err


def _json(capsys, *args):
    status, out, err = _run(capsys, *args, "--json")
    assert status == 0, err
    return json.loads(out)


def test_climb_json_keys_and_values(capsys):
    data = _json(capsys, "climb", "--rho", "0.3", "--t", "0.003")
    for key in ("rho_m", "t_m", "face", "theta_slip_deg", "failure", "failures", "profile"):
        assert key in data
    assert data["rho_m"] == 0.3 and data["t_m"] == 0.003 and data["face"] == "concave"
    assert data["reaches_top"] is False
    assert data["failure"] == "wheel_slip"
    expected = climb_profile(ROBOT, rho=0.3, t=0.003).theta_slip_deg()
    assert data["theta_slip_deg"] == pytest.approx(expected, abs=1e-9)
    assert len(data["profile"]) == 181
    assert data["at_slip"]["theta_deg"] == pytest.approx(expected, abs=1e-9)
    assert data["at_slip"]["traction_margin"] == pytest.approx(0.0, abs=1e-6)
    first, last = data["profile"][0], data["profile"][-1]
    assert first["theta_deg"] == pytest.approx(-90.0) and last["theta_deg"] == pytest.approx(90.0)
    assert {"traction_margin", "master_wheel_normal_N", "master_skid_normal_N"} <= set(first)
    # rows past the slip angle carry the failure, the floor works
    assert first["failures"] == []
    assert any("wheel_slip" in row["failures"] for row in data["profile"])


def test_climb_units_on_the_command_line(capsys):
    data = _json(capsys, "climb", "--rho", "30cm", "--t", "3mm", "--points", "19")
    assert data["rho_m"] == pytest.approx(0.3) and data["t_m"] == pytest.approx(0.003)
    assert len(data["profile"]) == 19
    assert [round(r["theta_deg"]) for r in data["profile"]] == list(range(-90, 91, 10))


def test_climb_convex_reaches_the_top(capsys):
    data = _json(capsys, "climb", "--face", "convex")
    assert data["reaches_top"] is True
    assert data["theta_slip_deg"] is None and data["failure"] is None
    status, out, _ = _run(capsys, "climb", "--face", "convex")
    assert status == 0
    assert "reaches the ceiling" in out


def test_climb_table_for_people(capsys):
    status, out, _ = _run(capsys, "climb", "--step", "30")
    assert status == 0
    expected = climb_profile(ROBOT).theta_slip_deg()
    assert f"fails at theta = {expected:+.2f} deg" in out
    assert "wheel_slip" in out
    assert f"{expected:+.2f}" in out and "slips here" in out
    for theta in ("-90.0", "-60.0", "+0.0", "+90.0"):
        assert theta in out


@pytest.mark.parametrize(
    "args, words",
    [
        (("--face", "inside"), "--face"),
        (("--rho", "-1"), "--rho"),
        (("--t", "abc"), "--t"),
        (("--points", "1"), "--points"),
        (("--step", "0"), "--step"),
        (("--face", "convex", "--rho", "2mm", "--t", "3mm"), "thinner"),
        (("--magnet-model", "magic"), "--magnet-model"),
    ],
)
def test_climb_bad_input_is_one_line_exit_2(capsys, args, words):
    status, out, err = _run(capsys, "climb", *args)
    assert status == 2
    assert words in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_experiment_slip_json(capsys):
    data = _json(capsys, "experiment", "slip")
    assert data["rho_m"] == 0.3
    assert len(data["points"]) == 16
    for p in data["points"]:
        assert {"master_mass_kg", "t_m", "theta_slip_deg", "failure"} <= set(p)
        assert p["failure"] == "wheel_slip"
    model = experiment_slip(ROBOT)
    assert [p["theta_slip_deg"] for p in data["points"]] == pytest.approx(
        [p["theta_slip_deg"] for p in model.points()], abs=1e-9
    )


def test_experiment_slip_table_lists_all_sixteen_points(capsys):
    status, out, _ = _run(capsys, "experiment", "slip")
    assert status == 0
    assert out.count("wheel_slip") == 16
    for p in experiment_slip(ROBOT).points():
        assert f"{p['theta_slip_deg']:+.2f}" in out


def test_point_on_a_cylinder_reports_the_slave_angle(capsys):
    data = _json(
        capsys, "point", "--surface", "cylinder", "--rho", "0.3", "--t", "0.003", "--theta", "-30"
    )
    eq = solve_cylinder(Params.from_robot(ROBOT), 0.003, math.radians(-30.0), 0.3)
    assert data["slave_angle_rad"] == pytest.approx(float(eq.slave_angle_rad), abs=1e-12)
    assert data["traction_margin"] == pytest.approx(float(eq.traction_margin), abs=1e-12)
    assert data["inputs"]["face"] == "concave"


def test_run_summarises_the_bend():
    """What ``upsidedown run`` writes to summary.json (the command itself also builds the
    figures of the report, which is slow and tested with it)."""
    from upsidedown.cli.basic import run_analyses

    data = run_analyses(ROBOT, "dipole")
    bend = [v for v in data["phases"] if v["phase"] == "bend"]
    assert len(bend) == 1
    assert bend[0]["works"] is False and bend[0]["failures"] == ["wheel_slip"]
    slip = climb_profile(ROBOT).theta_slip_deg()
    assert f"{slip:+.2f} deg" in bend[0]["where"]
    assert bend[0]["worst_margin"] == pytest.approx(float(climb_profile(ROBOT).worst_margin))
    assert data["experiment_slip"]["rho_m"] == 0.3
    assert data["experiment_slip"] == experiment_slip(ROBOT).to_dict()


def test_climb_with_a_design_file(capsys, tmp_path):
    """A design file with a 0.4 kg master slips where Experiment 2's 0.4 kg point does."""
    path = tmp_path / "heavy.toml"
    assert main(["init", str(path)]) == 0
    text = path.read_text()
    assert text.count("mass_kg = 0.2 ") == 1
    path.write_text(text.replace("mass_kg = 0.2 ", "mass_kg = 0.4 "))
    capsys.readouterr()
    data = _json(capsys, "climb", "--design", str(path), "--t", "3mm")
    point = next(
        p
        for p in experiment_slip(ROBOT).points()
        if p["master_mass_kg"] == 0.4 and p["t_m"] == 0.003
    )
    assert data["theta_slip_deg"] == pytest.approx(point["theta_slip_deg"], abs=1e-5)
