"""The calibrated design file: notes on the fitted fields, the header naming every fitted
parameter with its interval, and reading that header back (calibration.design_file,
io.design_to_toml's notes)."""

import tomllib

import pytest

from upsidedown import prototype
from upsidedown.calibration import calibrate, read_measurements
from upsidedown.calibration.design_file import calibrated_toml, read_fitted
from upsidedown.calibration.examples import data_path
from upsidedown.io import design_to_toml, load_design

ROBOT = prototype()


@pytest.fixture(scope="module")
def fit():
    data = read_measurements(data_path("example_pull.csv"))
    return calibrate(ROBOT, [data], ["polarization", "gap_offset"], "dipole")


def test_notes_replace_the_assumption_on_their_fields():
    text = design_to_toml(ROBOT, notes={"master.mass_kg": "weighed", "sheet.thickness_m": "x"})
    mass = next(line for line in text.splitlines() if line.startswith("mass_kg"))
    assert mass.endswith("[weighed]")
    thickness = next(line for line in text.splitlines() if line.startswith("thickness_m"))
    assert "[x]" in thickness and "ASSUMED" not in thickness
    assert design_to_toml(ROBOT) == design_to_toml(ROBOT, notes={}, header=())


def test_the_calibrated_file_loads_and_names_its_sources(fit, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(calibrated_toml(ROBOT, fit, ["example_pull.csv"]))
    tomllib.loads(path.read_text())
    robot = load_design(path)
    j = fit.parameters[0]
    assert robot.slave.magnet.polarization_T == pytest.approx(j.value, rel=1e-12)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# Calibrated with upsidedown calibrate (dipole magnets)")
    polar = [line for line in lines if line.startswith("polarization_T")]
    assert len(polar) == 2 and all("ASSUMED" not in line for line in polar)
    assert all(f"calibrated from example_pull.csv: {j.value:.6g} ±" in line for line in polar)
    assert any("no field" in line for line in lines[:8])  # the gap offset has no field


def test_read_fitted_gives_back_values_and_intervals(fit, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(calibrated_toml(ROBOT, fit, ["example_pull.csv"]))
    fitted = read_fitted(path)
    assert [f["name"] for f in fitted] == ["polarization", "gap_offset"]
    for f, p in zip(fitted, fit.parameters, strict=True):
        assert f["value"] == pytest.approx(p.value, rel=1e-5)
        assert f["stderr"] == pytest.approx(p.stderr, rel=0.05)
        assert f["ci95"] == pytest.approx(list(p.ci95), rel=1e-5)
    assert fitted[0]["unit"] == "T" and fitted[1]["unit"] == "m"
    plain = tmp_path / "plain.toml"
    plain.write_text(design_to_toml(ROBOT))
    assert read_fitted(plain) == [] and read_fitted(tmp_path / "missing.toml") == []
