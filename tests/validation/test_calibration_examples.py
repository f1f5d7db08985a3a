"""The shipped example measurements of the prototype (SYNTHETIC, and saying so) and the
calibration the README shows on them: the truth recovered (its CPU time is measured by
``benchmarks/calibration_bench.py``, not here).

These use the real finite-magnet table of the prototype (the default grid and mesh), from the
cache ``upsidedown`` keeps for a user (``$UPSIDEDOWN_CACHE`` or ``~/.cache/upsidedown``): built
once on a fresh machine (about a minute), read afterwards.
"""

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.calibration import calibrate, read_measurements
from upsidedown.calibration.examples import EXAMPLE_TRUTH, data_path, example_files
from upsidedown.magnetics.finite import finite_model

FILES = ("example_pull.csv", "example_exp1.csv", "example_exp2.csv")


@pytest.fixture(scope="module")
def table():
    return finite_model(prototype())  # built (or read from the cache) once for the module


def _values(text):
    rows = [line for line in text.splitlines() if line and not line.startswith("#")][1:]
    return np.array(
        [[float(c) for c in r.split(",") if c not in ("attract", "repel")] for r in rows]
    )


def test_example_files_are_what_the_stated_parameters_give(table):
    for name, text in example_files().items():
        shipped = data_path(name).read_text()
        assert shipped.splitlines()[0].startswith("# SYNTHETIC data, NOT real measurements")
        assert "polarization = 1.22 T and master_wheel_friction = 0.55" in shipped
        assert np.allclose(_values(shipped), _values(text), rtol=1e-5, atol=0)


def test_readme_calibration_recovers_the_truth(table):
    datasets = [read_measurements(data_path(f)) for f in FILES]
    fit = calibrate(prototype(), datasets, list(EXAMPLE_TRUTH), "finite")
    assert fit.converged and not fit.warnings
    for p in fit.parameters:
        assert p.ci95[0] < EXAMPLE_TRUTH[p.name] < p.ci95[1]
    rms = [(b.rms_error, a.rms_error) for b, a in zip(fit.before, fit.after, strict=True)]
    assert all(after < before / 3 for before, after in rms)
