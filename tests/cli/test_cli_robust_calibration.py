"""``upsidedown robust --calibration calib.json``: the fitted parameters drawn from their
covariance, so that the route's probability of success carries the calibration's
uncertainty."""

import json

import pytest

from upsidedown import prototype
from upsidedown.calibration.parameters import design_value
from upsidedown.cli import main

ROUTE = """
[[segment]]
kind = "straight"
theta_deg = 0.0
length_m = 0.3
"""


def run(capsys, *args):
    status = main(list(args))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err and "internal error" not in out + err
    return status, out, err


def calib_json(path, sd):
    """A calibration of the master's wheel friction at the prototype's value, +- sd."""
    mu = design_value(prototype(), "master_wheel_friction")
    path.write_text(
        json.dumps(
            {
                "converged": True,
                "magnet_model": "dipole",
                "parameters": {"master_wheel_friction": {"value": mu, "stderr": sd}},
                "covariance": [[sd * sd]],
            }
        )
    )
    return path


@pytest.fixture
def wall(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "wall.toml").write_text(ROUTE)
    return tmp_path


def test_the_probability_carries_the_calibrations_uncertainty(capsys, wall):
    """The prototype sits at the wall's slip limit (T_mu ~ 0): with the friction known to
    +-0.02, about half the draws slip; known exactly, the nominal verdict decides."""
    calib_json(wall / "calib.json", 0.02)
    args = ["robust", "wall.toml", "--calibration", "calib.json", "--samples", "400", "--json"]
    status, out, err = run(capsys, *args)
    assert status == 0, err
    result = json.loads(out)
    assert 0.2 < result["probability"] < 0.8
    assert result["sampled"] == ["master_wheel_friction drawn from calib.json"]
    assert "master_wheel_friction" in result["sensitivity"]
    sens = result["sensitivity"]["master_wheel_friction"]
    assert sens["success_high"] > sens["success_low"]  # more friction, fewer slips
    again = json.loads(run(capsys, *args)[1])
    assert again["probability"] == result["probability"]  # the seed decides
    calib_json(wall / "calib.json", 1e-9)
    tight = json.loads(run(capsys, *args)[1])
    assert tight["probability"] in (0.0, 1.0)
    assert (tight["probability"] == 1.0) == tight["nominal"]["ok"]


def test_calibration_and_tolerances_together_and_conflicts(capsys, wall):
    calib_json(wall / "calib.json", 0.02)
    common = ["robust", "wall.toml", "--calibration", "calib.json", "--samples", "50"]
    status, out, _ = run(capsys, *common, "--tol", "t=0.1mm", "--json")
    assert status == 0 and json.loads(out)["tolerances"][0]["name"] == "t"
    status, _, err = run(capsys, *common, "--tol", "friction=5%")
    assert status == 2 and "master_wheel_friction is drawn from" in err


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("{", "--calibration: calib.json: not JSON"),
        ('{"parameters": {"mu": {"value": 1}}}', "unknown parameter 'mu'"),
    ],
)
def test_bad_calibration_files_exit_2(capsys, wall, content, words):
    (wall / "calib.json").write_text(content)
    status, _, err = run(capsys, "robust", "wall.toml", "--calibration", "calib.json")
    assert status == 2 and words in err, err


def test_a_too_uncertain_calibration_is_refused(capsys, wall):
    calib_json(wall / "calib.json", 0.5)  # friction below 0 in many draws
    status, _, err = run(capsys, "robust", "wall.toml", "--calibration", "calib.json")
    assert status == 2 and "too uncertain to sample" in err
