"""Sampling a calibration's parameters from their covariance (calibration.sampling)."""

import json

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.calibration import calibrate, read_measurements
from upsidedown.calibration.examples import data_path
from upsidedown.calibration.output import write_calibration_folder
from upsidedown.calibration.sampling import (
    CalibrationFileError,
    design_overrides,
    load_calibration,
    sample_parameters,
)

ROBOT = prototype()


@pytest.fixture(scope="module")
def calib_json(tmp_path_factory):
    folder = tmp_path_factory.mktemp("calib")
    data = read_measurements(data_path("example_pull.csv"))
    fit = calibrate(ROBOT, [data], ["polarization", "gap_offset"], "dipole")
    write_calibration_folder(folder, ROBOT, fit, fit.to_dict(), ["example_pull.csv"])
    return folder / "calib.json", fit


def test_draws_follow_the_fitted_normal_law(calib_json):
    path, fit = calib_json
    calibration = load_calibration(path)
    assert calibration.names == ("polarization", "gap_offset")
    assert calibration.uncertain == calibration.names
    draws = sample_parameters(calibration, ROBOT, 20_000, np.random.default_rng(1))
    stacked = np.stack([draws[n] for n in calibration.names])
    assert np.allclose(stacked.mean(axis=1), [p.value for p in fit.parameters], rtol=1e-3)
    assert np.allclose(np.cov(stacked), fit.covariance, rtol=0.05)


def test_draws_become_design_values(calib_json):
    path, _ = calib_json
    calibration = load_calibration(path)
    draws = sample_parameters(calibration, ROBOT, 50, np.random.default_rng(2))
    values = design_overrides(ROBOT, draws)
    assert set(values) == {"master_moment", "slave_moment", "t_delta", "t_park_delta"}
    ratio = ROBOT.master.magnet.moment_Am2 / ROBOT.master.magnet.polarization
    assert np.allclose(values["master_moment"], draws["polarization"] * ratio)
    assert np.array_equal(values["t_delta"], draws["gap_offset"])


def test_parameters_without_standard_error_stay_fixed(tmp_path):
    data = read_measurements(data_path("example_pull.csv"))
    fit = calibrate(ROBOT, [data], ["polarization", "master_wheel_friction"], "dipole")
    write_calibration_folder(tmp_path, ROBOT, fit, fit.to_dict(), ["example_pull.csv"])
    calibration = load_calibration(tmp_path / "calib.json")
    assert calibration.fixed == ("master_wheel_friction",)
    draws = sample_parameters(calibration, ROBOT, 100, np.random.default_rng(3))
    assert np.all(draws["master_wheel_friction"] == fit.parameters[1].value)
    assert np.std(draws["polarization"]) > 0


def test_a_too_uncertain_calibration_is_refused(calib_json, tmp_path):
    path, _ = calib_json
    data = json.loads(path.read_text())
    data["covariance"][0][0] = 4.0  # J +- 2 T: draws below 0 T
    data["covariance"][0][1] = data["covariance"][1][0] = 0.0
    bad = tmp_path / "wide.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(CalibrationFileError, match="polarization: .* draws fall outside"):
        sample_parameters(load_calibration(bad), ROBOT, 1000, np.random.default_rng(4))


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d.pop("parameters"), "no 'parameters' table"),
        (lambda d: d.update(parameters={}), "'parameters' is empty"),
        (lambda d: d["parameters"].update(polarisation={"value": 1.2}), "did you mean"),
        (lambda d: d["parameters"]["polarization"].update(value="1.2"), "expected a number"),
        (lambda d: d.update(covariance=[[1.0]]), "expected a 2 x 2 matrix"),
        (lambda d: d.update(covariance="none"), "expected a 2 x 2 matrix of numbers"),
        (lambda d: d.update(covariance=[[1.0, 0.5], [0.4, 1.0]]), "not a symmetric matrix"),
        (lambda d: d.update(covariance=[[1.0, 2.0], [2.0, 1.0]]), "not positive semi-definite"),
    ],
)
def test_bad_calibration_files_are_named(calib_json, tmp_path, change, words):
    path, _ = calib_json
    data = json.loads(path.read_text())
    change(data)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(CalibrationFileError, match=words):
        load_calibration(bad)


def test_unreadable_calibration_files(tmp_path):
    with pytest.raises(CalibrationFileError, match="calibration file not found"):
        load_calibration(tmp_path / "none.json")
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(CalibrationFileError, match="not JSON"):
        load_calibration(tmp_path / "x.json")
