"""Commands ``init``, ``point``, ``experiment park``, ``run`` (in-process), the console script
and ``python -m upsidedown`` (one subprocess each), and the Python guide's example
(docs/howto/python.md)."""

import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from upsidedown import prototype
from upsidedown.analysis import experiment_park, operating_point
from upsidedown.cli import app
from upsidedown.io import load_design
from upsidedown.statics import Params, solve_flat

runner = CliRunner()
PYTHON_GUIDE = Path(__file__).resolve().parents[2] / "docs" / "howto" / "python.md"

POINT_KEYS = {
    "traction_margin",
    "master_wheel_normal_N",
    "master_skid_normal_N",
    "wheel_traction_N",
    "slave_offset_m",
    "slave_wheel_normal_N",
    "slave_skid_normal_N",
    "ok",
    "failures",
}


def invoke_json(*args):
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_point_flat_json_matches_the_library():
    data = invoke_json("point", "--t", "3mm", "--theta", "0")
    assert set(data) >= POINT_KEYS
    expected = operating_point(prototype(), 0.0, 0.003).to_dict()
    assert data["traction_margin"] == pytest.approx(expected["traction_margin"], rel=1e-12)
    assert data["wheel_traction_N"] == pytest.approx(expected["wheel_traction_N"], rel=1e-12)
    assert data["ok"] is False and data["failures"] == ["wheel_slip"]
    assert data["inputs"]["thickness_m"] == pytest.approx(0.003)


def test_point_parking_json():
    data = invoke_json("point", "--t", "20mm", "--park-offset", "15mm")
    assert set(data) >= POINT_KEYS
    assert data["slave_offset_m"] == pytest.approx(-0.015)  # master 15 mm ahead of the slave
    assert data["ok"] is True and data["failures"] == []
    assert 0 < data["traction_margin"] < 1
    assert data["slave_virtual_force_N"] > 0  # the bumper holds the slave back
    assert data["inputs"]["park_offset_m"] == pytest.approx(0.015)


def test_point_ramp_json_matches_the_core():
    data = invoke_json("point", "--t", "3mm", "--gamma", "10", "--travel", "0.05")
    assert set(data) >= POINT_KEYS
    eq = solve_flat(Params.from_robot(prototype()), 0.003, -math.pi / 2, 0.05, math.radians(10))
    assert data["traction_margin"] == pytest.approx(float(eq.traction_margin), rel=1e-12)
    assert data["slave_offset_m"] == pytest.approx(float(eq.slave_offset_m), rel=1e-9)
    assert data["inputs"]["ramp_angle_deg"] == pytest.approx(10.0)


def test_point_json_without_slave_equilibrium_has_nulls_and_names_the_failure():
    data = invoke_json("point", "--t", "60mm")
    assert data["ok"] is False
    assert data["failures"] and data["explanations"]
    if "no_slave_equilibrium" in data["failures"]:
        assert data["traction_margin"] is None and data["slave_offset_m"] is None


@pytest.mark.parametrize("t", ["0.003", "3mm", "0.3cm", "3 mm", "0.003m"])
def test_length_units_accepted(t):
    data = invoke_json("point", "--t", t, "--theta", "90deg")
    assert data["inputs"]["thickness_m"] == pytest.approx(0.003)
    assert data["inputs"]["theta_deg"] == pytest.approx(90.0)


def test_bad_input_is_a_clear_error_with_status_2():
    result = runner.invoke(app, ["point", "--t", "3 parsecs"])
    assert result.exit_code == 2
    assert "--t" in result.output and "unknown unit" in result.output
    assert "Traceback" not in result.output


def test_experiment_park_json():
    data = invoke_json("experiment", "park")
    points = data["points"]
    assert [p["master_mass_kg"] for p in points] == [0.2, 0.4, 0.6, 1.2]
    library = experiment_park(prototype()).points()
    for p, q in zip(points, library, strict=True):
        assert {"master_mass_kg", "t_min_m", "index"} <= set(p)
        assert (p["t_min_m"], p["index"]) == (q["t_min_m"], q["index"])  # the library's
    t_min = [p["t_min_m"] for p in points]
    assert t_min == sorted(t_min, reverse=True)


def test_init_writes_a_design_that_loads_back(tmp_path):
    path = tmp_path / "robot.toml"
    result = runner.invoke(app, ["init", str(path)])
    assert result.exit_code == 0, result.output
    assert load_design(path) == prototype()
    assert "ASSUMED" in path.read_text()
    again = runner.invoke(app, ["init", str(path)])
    assert again.exit_code == 2 and "--force" in again.output
    assert runner.invoke(app, ["init", str(path), "--force"]).exit_code == 0


def test_point_uses_the_design_file(tmp_path):
    path = tmp_path / "heavy.toml"
    path.write_text("[master]\nmass_kg = 0.4\n")
    data = invoke_json("point", "--t", "3mm", "--theta", "0", "--design", str(path))
    heavy = operating_point(prototype().replace(**{"master.mass_kg": 0.4}), 0.0, 0.003)
    assert data["traction_margin"] == pytest.approx(float(heavy.equilibrium.traction_margin))


def test_run_writes_its_data(tmp_path, monkeypatch):
    """``run``'s own data files. The HTML report and its figures (slow to draw, tested with
    the report) are replaced by a stub that records what ``run`` hands it."""
    import contextlib

    import upsidedown.report

    handed = {}

    @contextlib.contextmanager
    def fake_report(robot, folder, magnet_model, **kwargs):
        def finish(analyses, **options):
            handed.update(robot=robot, analyses=analyses, folder=Path(folder))
            (Path(folder) / "index.html").write_text("stub")

        yield finish

    monkeypatch.setattr(upsidedown.report, "report_started", fake_report)
    out = tmp_path / "report"
    result = runner.invoke(app, ["run", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert handed["robot"] == prototype() and "phases" in handed["analyses"]
    assert (out / "index.html").exists()  # built in a temporary folder, moved into place
    summary = json.loads((out / "summary.json").read_text())
    assert summary["design"]["name"] == "prototype"
    phases = {p["phase"]: p for p in summary["phases"]}
    assert {"floor", "wall", "ceiling", "ramp", "parking", "free floor"} <= set(phases)
    assert phases["floor"]["works"] is True and phases["wall"]["works"] is False
    assert [p["master_mass_kg"] for p in summary["experiment_park"]] == [0.2, 0.4, 0.6, 1.2]
    csv = (out / "phases.csv").read_text().splitlines()
    assert csv[0].startswith("phase,works,worst_traction_margin")
    assert len(csv) == 1 + len(summary["phases"])


def test_console_script_and_module_entry_point():
    beside = Path(sys.executable).parent / "upsidedown"  # the venv's console script
    script = str(beside) if beside.exists() else shutil.which("upsidedown")
    assert script, "the upsidedown console script is not installed"
    done = subprocess.run([script, "--help"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    for command in ("init", "point", "experiment", "run"):
        assert command in done.stdout
    done = subprocess.run(
        [sys.executable, "-m", "upsidedown", "--help"], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert "point" in done.stdout


def test_the_python_guide_runs_and_prints_what_it_claims(capsys):
    text = PYTHON_GUIDE.read_text(encoding="utf-8")
    section = text.split("## Python", 1)[1]
    code = re.search(r"```\{python\}\n(.*?)```", section, re.S).group(1)
    namespace: dict = {}
    exec(compile(code, str(PYTHON_GUIDE), "exec"), namespace)  # noqa: S102 - our own docs
    printed = capsys.readouterr().out.split(maxsplit=1)
    claim = re.search(r"# ~ (\S+) (\[.*\])", code)
    assert float(printed[0]) == pytest.approx(float(claim.group(1)), abs=5e-4)
    assert printed[1].strip() == claim.group(2)
    assert namespace["eq"].traction_margin.shape == (51, 181)


def test_point_parking_defaults_to_the_parking_gap():
    """Parking happens at t = t_park (Section 3.4), so that is the default thickness there."""
    data = invoke_json("point", "--park-offset", "15mm")
    assert data["inputs"]["thickness_m"] == pytest.approx(prototype().sheet.park_thickness_m)
    flat = invoke_json("point")
    assert flat["inputs"]["thickness_m"] == pytest.approx(prototype().sheet.thickness_m)


@pytest.mark.parametrize(
    "args, verdict",
    [
        (["--t", "3mm", "--theta", "-90"], "works"),
        (["--t", "3mm", "--theta", "0"], "wheel_slip"),
        (["--t", "20mm", "--park-offset", "15mm"], "works"),
    ],
)
def test_point_table_for_people(args, verdict):
    result = runner.invoke(app, ["point", *args])
    assert result.exit_code == 0, result.output
    assert "traction margin" in result.output and verdict in result.output
