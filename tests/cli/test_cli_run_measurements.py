"""``upsidedown run --measurements``: the report's Validation section (the model against the
files, Fig. 16 and 17 with the measured points, the fitted values of a calibrated design)."""

import json
import shutil

import pytest

from upsidedown.calibration.examples import data_path
from upsidedown.cli import main
from upsidedown.cli.common import Settings
from upsidedown.magnetics.finite import CACHE_VARIABLE, TableSpec

COARSE = TableSpec(mesh_level=2)
FILES = ("example_pull.csv", "example_exp1.csv", "example_exp2.csv")


def run(capsys, *args):
    status = main(list(args), settings=Settings(table_spec=COARSE))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err and "internal error" not in out + err
    return status, out, err


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("COLUMNS", "200")
    monkeypatch.setenv(CACHE_VARIABLE, str(tmp_path / "cache"))
    for name in FILES:
        shutil.copy(data_path(name), tmp_path / name)
    return tmp_path


def test_report_gets_a_validation_section(capsys, folder):
    """A calibrated design's report: the fitted values, the error table, Fig. 16 and 17 with
    the measured points, measured against model for every file, and the data files."""
    status, _, err = run(
        capsys, "calibrate", "example_pull.csv", "--fit", "polarization", "--write", "cal.toml"
    )
    assert status == 0, err
    status, out, err = run(
        capsys, "run", "-d", "cal.toml", "--measurements", *FILES, "--out", "rep", "--points", "6"
    )
    assert status == 0, err
    assert "example_exp2.csv (slip_bend, dipole magnets): mean |error|" in out
    html = (folder / "rep" / "index.html").read_text()
    assert 'id="validation"' in html and "Errors per file" in html
    assert "Calibrated values of this design" in html and "<td>polarization</td>" in html
    for name in ("fig16-measured.png", "fig17-measured.png", "example_pull-measured.png"):
        assert (folder / "rep" / "figures" / name).stat().st_size > 10_000
    assert not list((folder / "rep" / "figures").glob("*.svg"))  # SVG only with --svg
    summary = json.loads((folder / "rep" / "validation.json").read_text())
    assert {d["file"] for d in summary["datasets"]} == set(FILES)
    assert summary["fitted"][0]["name"] == "polarization"
    assert json.loads((folder / "rep" / "summary.json").read_text())["validation"] == summary
    assert "validation_points.csv" in html


def test_a_design_not_from_calibrate_shows_no_fitted_values(tmp_path):
    from upsidedown import prototype
    from upsidedown.report import ReportContext
    from upsidedown.report.validation import validation_section

    ctx = ReportContext(robot=prototype(), out_dir=tmp_path, magnet_model="dipole", analyses={})
    html = validation_section(ctx, {"datasets": [], "fitted": []}, [])
    assert "Validation" in html and "Calibrated values" not in html


def test_repeated_option_and_bad_files(capsys, folder):
    (folder / "bad.csv").write_text("t_m,theta_slip_deg\n3mm,-40\n")
    status, _, err = run(capsys, "run", "--measurements", "bad.csv", "--out", "rep")
    assert status == 2 and "bad.csv:2: column t_m: '3mm' is not a number" in err
    assert not (folder / "rep").exists()  # refused before computing
    status, _, err = run(capsys, "run", "stray.csv", "--out", "rep")
    assert status == 2 and "unexpected argument(s): stray.csv" in err
