"""An undefined traction margin (wheel lifted) is the worst of all when ranking."""

import numpy as np

from upsidedown.analysis import drive_away_offsets
from upsidedown.conditions import ranked_margin
from upsidedown.design import prototype


def test_undefined_margin_ranks_below_every_number():
    ranked = ranked_margin([0.5, np.nan, -3.0])
    assert ranked.tolist() == [0.5, -np.inf, -3.0]
    assert int(np.argmin(ranked)) == 1


def test_drive_away_offsets_span_twelve_magnet_distances():
    robot = prototype()
    offsets = drive_away_offsets(robot, 0.02)
    distance = robot.master.magnet.height_m + 0.02 + robot.slave.magnet.height_m
    assert offsets[0] == 0.0
    np.testing.assert_allclose(offsets[-1], 12.0 * distance)
