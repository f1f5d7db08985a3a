"""The sweep's size limit and its range check name the grid and the first bad value."""

from __future__ import annotations

import numpy as np
import pytest

from upsidedown.design import prototype


def test_sweep_refuses_a_grid_over_the_limit(monkeypatch):
    from upsidedown.studies import sweep as sweep_mod

    monkeypatch.setattr(sweep_mod, "MAX_POINTS", 100)
    grid = {"t": np.linspace(0.001, 0.006, 11), "theta": np.radians(np.linspace(-90, 90, 10))}
    with pytest.raises(sweep_mod.SweepError, match=r"110 points \(t 11 x theta 10\).*limit of 100"):
        sweep_mod.sweep(prototype(), grid)
    ds = sweep_mod.sweep(prototype(), {"t": grid["t"], "theta": grid["theta"][:9]})
    assert ds["ok"].shape == (11, 9)


def test_sweep_range_check_names_the_first_bad_value():
    from upsidedown.studies.sweep import SweepError, sweep

    values = np.linspace(0.001, 0.006, 1000)
    values[700] = 0.7
    # the bound of the design field sheet.thickness_m (0.2 m), as design files
    with pytest.raises(SweepError, match=r"t = 0\.7 m is out of range \(0, 0\.2\]"):
        sweep(prototype(), {"t": values})
    with pytest.raises(SweepError, match="not a finite number"):
        sweep(prototype(), {"t": [0.002, np.nan]})
    # (0, 2]: the design refuses a master wheel without friction
    with pytest.raises(SweepError, match=r"master_wheel_friction = 3 is out of range \(0, 2\]$"):
        sweep(prototype(), {"master_wheel_friction": [0.5, 3.0]})
