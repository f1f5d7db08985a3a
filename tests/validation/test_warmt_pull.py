"""Real measurements: the push between two coaxial NdFeB cylinders, repelling, face to face.

Source of the numbers: the public repository WarmT/EM_harvester_simulation, file
``small_magnet_spring.py`` (arrays ``s_meas``, gap in mm, and ``F_meas``, force in
gram-force); magnet 1 diameter 9.525 x 19.05 mm, magnet 2 diameter 9.525 x 3.175 mm, sold with
Br = 1.31 T. Shipped as ``upsidedown/data/warmt_pull.csv`` with the design
``warmt_magnets.toml``.

The facts the calibration tutorial (docs/tutorials/calibrate.md) states come from these tests:
with one fitted polarisation the finite magnets (Magpylib, directly) match every point within
6 % (J = 1.239 T, largest error 5.2 %, rms 2.4 %); the point dipole is off by tens of percent
near the magnets (at that J, -39 % at the smallest gap; even with its own best J, 27 % off
there).
"""

import re
from pathlib import Path

import numpy as np
import pytest

from upsidedown.calibration import calibrate, read_measurements, validate
from upsidedown.calibration.examples import (
    GRAM_FORCE_N,
    WARMT_FORCE_GF,
    WARMT_GAP_MM,
    data_path,
    warmt_pull_csv,
)
from upsidedown.io import load_design

#: What these tests assert, as the calibration tutorial states it (checked below).
FITTED_J_T, LARGEST_PCT, RMS_PCT, DATASHEET_BIAS_PCT = 1.239, 5.2, 2.4, 12
DIPOLE_AT_J_PCT, DIPOLE_OWN_J_T, DIPOLE_OWN_PCT = -39, 1.35, -27
TUTORIAL = Path(__file__).resolve().parents[2] / "docs" / "tutorials" / "calibrate.md"


@pytest.fixture(scope="module")
def data():
    return read_measurements(data_path("warmt_pull.csv"))


@pytest.fixture(scope="module")
def magnets():
    return load_design(data_path("warmt_magnets.toml"))


@pytest.fixture(scope="module")
def finite_fit(data, magnets):
    return calibrate(magnets, [data], ["polarization"], "finite", pair_force_backend="direct")


def test_the_file_holds_the_published_numbers_with_their_source(data):
    assert data_path("warmt_pull.csv").read_text() == warmt_pull_csv()
    header = " ".join(data.header)
    assert "WarmT/EM_harvester_simulation" in header and "small_magnet_spring.py" in header
    assert data.n == 26 and not data.inputs["attract"].any()  # repelling
    assert np.allclose(data.inputs["face_gap_m"], np.array(WARMT_GAP_MM) / 1000, rtol=1e-6)
    assert np.allclose(data.measured, np.array(WARMT_FORCE_GF) * GRAM_FORCE_N, rtol=1e-5)


def test_the_design_has_the_measured_magnets(magnets):
    for cart, length in ((magnets.master, 0.01905), (magnets.slave, 0.003175)):
        assert cart.magnet.diameter_m == 0.009525 and cart.magnet.length_m == length
        assert cart.magnet.polarization_T == 1.31


def test_finite_magnets_with_one_fitted_polarisation_match_every_point(finite_fit):
    fit = finite_fit
    assert fit.converged
    (j,) = fit.parameters
    assert j.value == pytest.approx(FITTED_J_T, abs=0.001)
    assert j.ci95[0] < FITTED_J_T < j.ci95[1] and j.stderr < 0.005
    after = fit.after[0]
    assert after.max_abs_error < 0.06  # "within about +-6 %"
    assert after.max_abs_error * 100 == pytest.approx(LARGEST_PCT, abs=0.1)
    assert after.rms_error * 100 == pytest.approx(RMS_PCT, abs=0.1)
    # the datasheet's 1.31 T pushes 12 % too hard on average
    assert fit.before[0].mean_error * 100 == pytest.approx(DATASHEET_BIAS_PCT, abs=1)


def test_the_force_table_gives_the_same_fit(data, magnets, finite_fit, tmp_path, monkeypatch):
    """The table the statics use (built once for the pair, coarse grid here) against direct
    Magpylib: the fitted J agrees to 0.1 %."""
    from upsidedown.magnetics.finite import CACHE_VARIABLE, TableSpec

    monkeypatch.setenv(CACHE_VARIABLE, str(tmp_path))
    spec = TableSpec(n_psi=5, n_delta=5, mesh_level=8)  # coaxial poses: psi = 0 is a node
    fit = calibrate(
        magnets, [data], ["polarization"], "finite", pair_force_backend="table", table_spec=spec
    )
    assert fit.parameters[0].value == pytest.approx(finite_fit.parameters[0].value, rel=1e-3)


def test_the_point_dipole_is_off_by_tens_of_percent_near_the_magnets(data, magnets, finite_fit):
    j = finite_fit.parameters[0].value
    at_j = validate(magnets, [data], ["dipole"], {"polarization": j}).datasets[0]
    nearest = int(np.argmin(data.inputs["face_gap_m"]))
    assert at_j.error[nearest] * 100 == pytest.approx(DIPOLE_AT_J_PCT, abs=1)
    assert abs(at_j.error[0]) < 0.08  # 50 mm away it is nearly right
    own = calibrate(magnets, [data], ["polarization"], "dipole")
    assert own.parameters[0].value == pytest.approx(DIPOLE_OWN_J_T, abs=0.01)
    assert own.after[0].error[nearest] * 100 == pytest.approx(DIPOLE_OWN_PCT, abs=1)
    assert own.after[0].rms_error > 5 * finite_fit.after[0].rms_error


def test_the_tutorial_states_what_these_tests_assert():
    text = TUTORIAL.read_text(encoding="utf-8")
    section = text.split("### The WarmT data", 1)[1].split("\n## ", 1)[0]
    words = " ".join(section.split())
    for claim in (
        "WarmT/EM_harvester_simulation",
        "small_magnet_spring.py",
        f"J = {FITTED_J_T} T",
        f"largest error {LARGEST_PCT} %",
        f"rms {RMS_PCT} %",
        f"{DATASHEET_BIAS_PCT} % too hard",
        f"{-DIPOLE_AT_J_PCT} % too weakly at the smallest gap",
        f"its own best J, {DIPOLE_OWN_J_T} T, it is {-DIPOLE_OWN_PCT} % off",
        "within 6 %",
    ):
        assert claim in words, claim
    assert re.search(r"tests/validation/test_warmt_pull\.py", section)


def test_the_readme_states_the_same_facts():
    """The README's short version of the tutorial's facts, from the same constants."""
    text = (TUTORIAL.parents[2] / "README.md").read_text(encoding="utf-8")
    section = text.split("## Checked against real measurements\n", 1)[1].split("\n## ", 1)[0]
    words = " ".join(section.split())
    for claim in (
        "WarmT/EM_harvester_simulation",
        "small_magnet_spring.py",
        f"J = {FITTED_J_T} T",
        "26 points within 6 %",
        f"largest error {LARGEST_PCT} %",
        f"rms {RMS_PCT} %",
        f"{-DIPOLE_AT_J_PCT} % too weak at the smallest gap",
    ):
        assert claim in words, claim
