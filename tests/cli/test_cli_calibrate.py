"""``upsidedown validate`` and ``upsidedown calibrate``: JSON keys, exit codes, bad input named
by file, line and column, the calibrated design file, and the output folder."""

import json
import shutil
import tomllib

import pytest

from upsidedown.calibration.examples import data_path
from upsidedown.cli import main
from upsidedown.cli.common import Settings
from upsidedown.io import load_design
from upsidedown.magnetics.finite import CACHE_VARIABLE, TableSpec

#: The default grid with a coarse Magpylib mesh: finite magnets without a minute's table.
COARSE = TableSpec(mesh_level=2)


def run(capsys, *args: str) -> tuple[int, str, str]:
    status = main(list(args), settings=Settings(table_spec=COARSE))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert "internal error" not in out + err
    return status, out, err


@pytest.fixture
def files(tmp_path, monkeypatch):
    """The shipped files copied into a fresh working folder; finite magnets on a coarse table."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("COLUMNS", "200")  # tables without wrapped headings
    monkeypatch.setenv(CACHE_VARIABLE, str(tmp_path / "cache"))
    for name in ("warmt_pull.csv", "warmt_magnets.toml", "example_pull.csv", "example_exp2.csv"):
        shutil.copy(data_path(name), tmp_path / name)
    return tmp_path


def test_validate_json_keys(capsys, files):
    status, out, _ = run(
        capsys, "validate", "warmt_pull.csv", "-d", "warmt_magnets.toml", "--magnet-model",
        "both", "--json",
    )  # fmt: skip
    assert status == 0
    result = json.loads(out)
    assert set(result) == {"datasets", "points"}
    for d in result["datasets"]:
        assert {"file", "kind", "n", "error_unit", "mean_abs_error", "max_abs_error"} <= set(d)
        assert {"rms_error"} <= set(d) and d["error_unit"] == "relative" and d["n"] == 26
    assert [d["magnet_model"] for d in result["datasets"]] == ["dipole", "finite"]
    assert len(result["points"]) == 52
    p = result["points"][0]
    assert {"file", "line", "measured", "model", "error"} <= set(p)
    assert p["file"] == "warmt_pull.csv" and p["line"] == 10
    assert p["error"] == pytest.approx((p["model"] - p["measured"]) / p["measured"])


def test_validate_table_shows_measured_model_and_error(capsys, files):
    status, out, _ = run(capsys, "validate", "example_exp2.csv")
    assert status == 0
    assert "measured" in out and "model, dipole" in out and "Eq. 21" in out


def test_calibrate_json_keys_write_and_out(capsys, files):
    status, out, err = run(
        capsys, "calibrate", "warmt_pull.csv", "-d", "warmt_magnets.toml", "--magnet-model",
        "finite", "--fit", "polarization", "--write", "calibrated.toml", "--out", "report",
        "--json",
    )  # fmt: skip
    assert status == 0, err
    result = json.loads(out)
    assert {"converged", "parameters", "datasets", "points"} <= set(result)
    assert result["converged"] is True
    j = result["parameters"]["polarization"]
    assert {"initial", "value", "stderr", "ci95"} <= set(j)
    assert j["initial"] == 1.31 and 1.2 < j["value"] < 1.28 and j["ci95"][0] < j["value"]
    (d,) = result["datasets"]
    assert d["file"] == "warmt_pull.csv" and d["kind"] == "pair_force" and d["n"] == 26
    assert d["error_unit"] == "relative" and d["rms_error_after"] < d["rms_error_before"]
    p = result["points"][0]
    assert {"file", "line", "measured", "model_before", "model_after"} <= set(p)
    # the calibrated design: the fitted values, each with where it came from
    text = (files / "calibrated.toml").read_text()
    tomllib.loads(text)
    robot = load_design(files / "calibrated.toml")
    assert robot.master.magnet.polarization_T == pytest.approx(j["value"], rel=1e-12)
    assert robot.slave.magnet.polarization == pytest.approx(j["value"], rel=1e-9)
    line = next(x for x in text.splitlines() if x.startswith("polarization_T"))
    assert f"calibrated from warmt_pull.csv: {j['value']:.6g} ± {j['stderr']:.2g} T" in line
    # the output folder
    names = {f.name for f in (files / "report").iterdir()}
    assert {"calib.json", "points.csv", "warmt_pull-measured.png"} <= names
    saved = json.loads((files / "report" / "calib.json").read_text())
    assert saved["parameters"] == result["parameters"] and saved["files"] == ["warmt_pull.csv"]


def test_outputs_are_refused_when_they_exist(capsys, files):
    (files / "calibrated.toml").write_text("keep me\n")
    args = ["calibrate", "example_pull.csv", "--fit", "polarization"]
    status, _, err = run(capsys, *args, "--write", "calibrated.toml")
    assert status == 2 and "--write calibrated.toml exists; use --force" in err
    assert (files / "calibrated.toml").read_text() == "keep me\n"
    status, _, err = run(capsys, *args, "--write", "calibrated.toml", "--force")
    assert status == 0, err
    assert "calibrated from example_pull.csv" in (files / "calibrated.toml").read_text()
    (files / "report").mkdir()
    (files / "report" / "mine.txt").write_text("x")
    status, _, err = run(capsys, *args, "--out", "report")
    assert status == 2 and "report exists and is not empty" in err


def test_the_table_output_and_warnings(capsys, files):
    status, out, err = run(
        capsys, "calibrate", "example_pull.csv", "--fit", "polarization",
        "--fit", "master_wheel_friction",
    )  # fmt: skip
    assert status == 0
    assert "polarization" in out and "95 % interval" in out and "converged" in out
    assert "warning: the measurements do not depend on master_wheel_friction" in err


def test_a_fit_that_does_not_converge_exits_1_and_writes_its_result(capsys, files):
    """Exit status 1 means a result fails: here the fit did not converge (its result is still
    written, for a look)."""
    status, out, _ = run(
        capsys, "calibrate", "example_pull.csv", "--fit", "polarization", "--max-evaluations",
        "1", "--json", "--write", "unconverged.toml",
    )  # fmt: skip
    assert status == 1
    assert json.loads(out)["converged"] is False
    assert load_design(files / "unconverged.toml")


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("face_gap_m,pull_N\n0.01,1\n", "bad.csv:1: the columns face_gap_m, pull_N fit no kind"),
        ("t_m,theta_slip_deg\n3mm,-40\n", "bad.csv:2: column t_m: '3mm' is not a number"),
        ("face_gap_m,force_N\n0.01,1\n-0.01,2\n", "bad.csv:3: column face_gap_m: '-0.01': a gap"),
        ("master_mass_kg,t_min_m\n0.2,\n", "bad.csv:2: column t_min_m: missing value"),
    ],
)
def test_bad_measurement_files_exit_2_naming_file_line_column(capsys, files, content, words):
    (files / "bad.csv").write_text(content)
    for command in (["validate", "bad.csv"], ["calibrate", "bad.csv", "--fit", "polarization"]):
        status, _, err = run(capsys, *command)
        assert status == 2 and words in err, err


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--fit", "polarisation"], "--fit: unknown parameter 'polarisation' (did you mean"),
        (["--fit", "polarization", "--fit", "master_moment"], "both set master.magnet"),
        (["--fit", "polarization", "--magnet-model", "both"], "'both' is for validate"),
        (["--fit", "polarization", "--magnet-model", "exact"], "expected 'dipole' or 'finite'"),
        (["--fit", "polarization", "--max-evaluations", "0"], "--max-evaluations: must be"),
    ],
)
def test_bad_options_exit_2(capsys, files, args, words):
    status, _, err = run(capsys, "calibrate", "example_pull.csv", *args)
    assert status == 2 and words in err, err


def test_a_missing_file_exits_2(capsys, files):
    status, _, err = run(capsys, "validate", "nothing.csv")
    assert status == 2 and "nothing.csv: measurement file not found" in err


def test_example_data_writes_the_shipped_files_once(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, out, _ = run(capsys, "example-data", "data")
    assert status == 0 and "example_*: synthetic" in out
    for name in ("warmt_pull.csv", "warmt_magnets.toml", "example_exp2.csv"):
        assert (tmp_path / "data" / name).read_text() == data_path(name).read_text()
    status, _, err = run(capsys, "example-data", "data")
    assert status == 2 and "warmt_pull.csv exists; use --force" in err
    assert run(capsys, "example-data", "data", "--force")[0] == 0


def test_the_fit_reports_its_evaluations_as_progress_and_prints_nothing(capsys, files):
    """The calibration's progress goes to the one progress callback (drawn by the command line
    on a terminal, see ``test_progress``); under --json nothing reaches stderr."""
    from upsidedown.calibration import calibrate, read_measurements
    from upsidedown.design import prototype
    from upsidedown.progress import reporting

    events = []
    with reporting(events.append):
        fitted = calibrate(prototype(), [read_measurements("example_pull.csv")], ["polarization"])
    assert events[0].kind == "start" and events[0].description.startswith("calibration of")
    assert events[-1].kind == "finish" and events[-1].done == fitted.evaluations
    assert capsys.readouterr() == ("", "")
    status, _, err = run(capsys, "calibrate", "example_pull.csv", "--fit", "polarization", "--json")
    assert status == 0 and err == ""


def test_experiments_with_measurements_side_by_side(capsys, files):
    shutil.copy(data_path("example_exp1.csv"), files / "example_exp1.csv")
    status, out, _ = run(capsys, "experiment", "park", "--measurements", "example_exp1.csv")
    assert status == 0
    assert "measured t_min (mm)" in out and "model t_min (mm)" in out
    assert "paper's metric (relative error of t_min): mean |error|" in out
    status, out, _ = run(capsys, "experiment", "slip", "--measurements", "example_exp2.csv")
    assert status == 0 and "Eq. 21" in out and "paper's metric (Eq. 21 error)" in out
    status, out, _ = run(
        capsys, "experiment", "slip", "--measurements", "example_exp2.csv", "--json"
    )
    result = json.loads(out)
    p = result["points"][0]
    assert p["paper_error"] == pytest.approx(p["error"] / 90)  # Eq. 21: (model - measured)/(pi/2)
    status, _, err = run(capsys, "experiment", "park", "--measurements", "example_exp2.csv")
    assert status == 2 and "experiment park compares break_free measurements" in err
