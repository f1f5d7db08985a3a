"""The README's verdict sentences are what the library computes, to the digits printed.

Each test reads a sentence of README.md, pulls out its numbers and names, and compares them with
the analysis they describe: "The prototype's verdict" (the phases and both experiments) and the
built-in route's failing segments (``evaluate_route``).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from upsidedown.analysis import (
    bend_phases,
    experiment_park,
    experiment_slip,
    flat_phases,
    ramp_profile,
)
from upsidedown.design import prototype
from upsidedown.route import builtin_route, evaluate_route
from upsidedown.statics import Params, solve_flat

README = Path(__file__).resolve().parents[2] / "README.md"
#: The routes guide, where the README's route sentence moved with the reference material.
ROUTES_GUIDE = README.parent / "docs" / "howto" / "routes.md"
ROBOT = prototype()


def section(heading: str, page: Path = README) -> str:
    """The text of ``page`` under ``## heading``, up to the next heading, on one line."""
    text = page.read_text(encoding="utf-8")
    body = text.split(f"## {heading}\n", 1)[1]
    body = re.split(r"\n#+ ", body, maxsplit=1)[0]
    return " ".join(body.split()).replace("−", "-")


def claim(pattern: str, text: str) -> re.Match:
    """The README's sentence matching ``pattern`` (a regular expression over ``text``)."""
    match = re.search(pattern, text)
    assert match, f"the README no longer says {pattern!r}"
    return match


def printed(text: str, actual: float) -> None:
    """``text`` (a number as the README prints it) is ``actual`` rounded to its digits."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    assert abs(float(text) - actual) <= 0.5 * 10.0**-decimals * (1 + 1e-9), (text, actual)


@pytest.fixture(scope="module")
def verdict() -> str:
    return section("The prototype's verdict")


@pytest.fixture(scope="module")
def phases() -> dict:
    return {v.phase: v for v in flat_phases(ROBOT) + bend_phases(ROBOT)}


def test_the_phases_that_work_and_their_margins(verdict, phases):
    m = claim(
        r"\*\*works\*\* on the floor \(worst `T_μ` ([\d.]+)\), on the ceiling \(([\d.]+)\), in "
        r"parking at the (\d+) mm gap \(the master breaks free of the parked slave; ([\d.]+)\) "
        r"and alone on the free floor \(([\d.]+)\)",
        verdict,
    )
    for phase, text in zip(("floor", "ceiling", "parking", "free floor"),
                           m.group(1, 2, 4, 5), strict=True):  # fmt: skip
        assert phases[phase].works, phase
        printed(text, phases[phase].worst_margin)
    printed(m.group(3), ROBOT.sheet.park_thickness_m * 1e3)


def test_the_wall_and_the_inclinations(verdict, phases):
    m = claim(
        r"slips on the vertical wall\*\*, by a hair: `T_μ` ≈ (-[\d.]+)\. On a straight 3 mm sheet "
        r"the wheel slips from the wall \(`ϑ` = 0°\) to about `ϑ` = \+(\d+)° \(overhanging; worst "
        r"`T_μ` ≈ (-[\d.]+) at \+(\d+)°\)",
        verdict,
    )
    wall = phases["wall"]
    assert wall.failures == ["wheel_slip"]
    printed(m.group(1), wall.worst_margin)
    angles = np.linspace(-90.0, 90.0, 181)
    eq = solve_flat(Params.from_robot(ROBOT), ROBOT.sheet.thickness_m, np.radians(angles))
    slipping = angles[eq.failures != 0]
    assert slipping[0] == 0.0 and slipping[-1] == float(m.group(2))
    assert np.all(np.diff(slipping) == 1.0)  # one stretch
    printed(m.group(3), phases["any inclination"].worst_margin)
    assert angles[np.argmin(eq.traction_margin)] == float(m.group(4))


def test_the_bend_and_experiment_2(verdict, phases):
    m = claim(
        r"wheel slips from `ϑ` ≈ (-\d+)° on the way up \(Experiment 2: every one of the 16 points "
        r"slips, between (-\d+)° and (-\d+)°",
        verdict,
    )
    bend = phases["bend"]
    assert bend.failures == ["wheel_slip"]
    slip = float(re.search(r"theta = ([-+\d.]+) deg", bend.where).group(1))
    printed(m.group(1), slip)
    points = experiment_slip(ROBOT).points()
    angles = [p["theta_slip_deg"] for p in points]
    assert len(points) == 16 and all(p["failure"] == "wheel_slip" for p in points)
    printed(m.group(2), max(angles))
    printed(m.group(3), min(angles))


def test_the_ramp(verdict):
    m = claim(
        r"On the \*\*(\d+)° ramp\*\* the slave's skid lifts off near the end, at `L` = ([\d.]+) mm "
        r"of the ([\d.]+) mm that reach the parking gap",
        verdict,
    )
    assert float(m.group(1)) == ROBOT.sheet.ramp_angle_deg
    ramp = ramp_profile(ROBOT)
    assert ramp.first_failure.failures == ["slave_skid_lifted"]
    printed(m.group(2), ramp.first_failure.value * 1e3)
    printed(m.group(3), ramp.length_m * 1e3)


def test_experiment_1(verdict):
    m = claim(
        r"breaks free of the parked slave above ([\d.]+) mm of sheet at ([\d.]+) kg, ([\d.]+) mm "
        r"at ([\d.]+) kg, ([\d.]+) mm at ([\d.]+) kg and ([\d.]+) mm at ([\d.]+) kg",
        verdict,
    )
    result = experiment_park(ROBOT)
    assert [float(x) for x in m.group(2, 4, 6, 8)] == list(result.master_masses_kg)
    for text, t_min in zip(m.group(1, 3, 5, 7), result.t_min_m, strict=True):
        printed(text, t_min * 1e3)


def test_check_exits_1_for_the_prototype(verdict, phases):
    assert "`upsidedown check` therefore exits 1 for the prototype" in verdict
    assert not all(v.works for v in phases.values())


def test_the_builtin_route_sentence():
    """The routes guide lists exactly the route's failing segments, in order, with the failing
    condition and position that ``upsidedown route`` prints."""
    text = section("The built-in route", ROUTES_GUIDE)
    m = claim(r"For the prototype the route fails in (\w+) segments: (.*?)\.(?: |$)", text)
    claimed = re.findall(r"\*([^*]+)\* \(`(\w+)` at ([^),]+)", m.group(2))
    result = evaluate_route(builtin_route(), ROBOT)
    failing = [s for s in result.segments if not s.works]
    actual = [
        (s.name, s.first_failure.failures[0], s.first_failure.position) for s in failing
    ]  # fmt: skip
    assert claimed == actual
    words = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}
    assert m.group(1) == words[len(failing)]
    assert all(len(s.first_failure.failures) == 1 for s in failing)
    # the ramp's number is the ramp phase's (one definition of the ramp's first failure)
    ramp = ramp_profile(ROBOT).first_failure
    assert failing[0].first_failure.parameter == ramp.value
    assert math.isclose(result.segments[1].end_m - result.segments[1].start_m,
                        ramp_profile(ROBOT).length_m)  # fmt: skip
