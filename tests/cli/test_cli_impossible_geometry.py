"""Impossible geometry on the command line: a single point an option made impossible is an error
(exit 2) naming the option and the nearest possible value; the design's own impossibility is a
result (exit 0, named failures); nothing impossible is ever "works"."""

from __future__ import annotations

import json
import math

import pytest

from upsidedown.analysis import configuration, geometry_limit, operating_point
from upsidedown.cli import main
from upsidedown.conditions import IMPOSSIBLE_GEOMETRY
from upsidedown.design import prototype

ROBOT = prototype()

BARE = "\n".join(
    f'[{cart}.magnet]\nlength_m = "none"\ndiameter_m = "none"\nheight_m = {h}'
    for cart, h in (("master", 0.004), ("slave", 0.004))
)


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def _possible(**inputs) -> bool:
    eq = operating_point(ROBOT, -math.pi / 2, **inputs).equilibrium
    return not int(eq.failures) & IMPOSSIBLE_GEOMETRY


def test_converging_ramp_past_its_sheet_is_refused_naming_the_angle(capsys):
    """3 mm converging at 10 degrees ends 17 mm ahead: even at L = 0 the master's skid, 40 mm
    ahead, has no sheet under it; the travel is not to blame, the angle is."""
    status, out, err = _run(capsys, "point", "--gamma", "-10", "--travel", "50mm")
    assert status == 2 and "works" not in out
    assert "--gamma -10 deg" in err and "faces of the sheet meet" in err
    assert "the smallest possible --gamma here is -1.909 deg" in err
    # the number shown is possible, a hair steeper is not
    assert _possible(ramp_angle_rad=math.radians(-1.909), travel_m=0.05)
    assert not _possible(ramp_angle_rad=math.radians(-1.91), travel_m=0.05)


def test_converging_ramp_from_the_slot_too_far_is_refused_naming_the_travel(capsys):
    status, out, err = _run(
        capsys, "point", "--t", "20mm", "--gamma", "-10", "--travel", "80mm", "--json"
    )
    assert status == 2 and out == ""
    assert "--travel 80 mm" in err and "the largest possible --travel here is 73.42 mm" in err
    inputs = dict(thickness_m=0.02, ramp_angle_rad=math.radians(-10))
    assert _possible(**inputs, travel_m=0.07342)
    assert not _possible(**inputs, travel_m=0.07343)
    status, out, _ = _run(capsys, "point", "--t", "20mm", "--gamma", "-10", "--travel", "50mm")
    assert status == 0 and "works" in out  # inside its sheet: a ramp like any other


def test_convex_bend_into_the_master_magnet_is_refused(capsys):
    """The issue's point: the sheet reaches the magnet's body below rho = 0.166 m."""
    args = ("--surface", "cylinder", "--face", "convex", "--rho", "0.06", "--t", "3mm")
    status, out, err = _run(capsys, "point", *args, "--theta", "0")
    assert status == 2 and "works" not in out
    assert "--rho" in err and "would cut into the convex face" in err
    assert "it clears from bend_radius_m = 0.1665 m" in err
    status, out, err = _run(capsys, "climb", "--rho", "0.08", "--face", "convex", "--t", "3mm")
    assert status == 2 and "reaches the ceiling" not in out and "convex face" in err


def test_bare_dipoles_on_a_tight_bend_are_refused_naming_the_radius(capsys, tmp_path):
    """Bare dipoles (their size estimated from the moment): the design file is valid, the
    bend asked for is not; the smallest possible radius is named and possible."""
    path = tmp_path / "bare.toml"
    path.write_text(BARE.replace("0.004", "0.008") + '\n[sheet]\nface = "convex"\n')
    status, out, err = _run(capsys, "point", "--design", path, "--surface", "cylinder",
                            "--rho", "0.2")  # fmt: skip
    assert status == 2
    assert "--rho 0.2 m" in err and "a magnet reaches into the sheet" in err
    limit = float(err.split("smallest possible --rho here is ")[1].split()[0])
    from upsidedown.io import load_design

    robot = load_design(path)
    for rho, possible in ((limit, True), (limit * 0.999, False)):
        c = configuration(robot, -math.pi / 2, surface="cylinder", bend_radius_m=rho)
        assert (geometry_limit(robot, c) is None) is possible
    status, out, err = _run(capsys, "climb", "--design", path, "--rho", "0.2")
    assert status == 2 and "--rho 0.2 m" in err


def test_a_design_whose_own_magnets_touch_is_a_result(capsys, tmp_path):
    """4 mm magnet heights, no lengths, a 1 mm sheet: the library and `point` agree that the
    magnets touch (and reach into the sheet); the design is to blame, not an option: exit 0."""
    path = tmp_path / "low.toml"
    path.write_text(BARE + "\n[sheet]\nthickness_m = 0.001\n")
    status, out, err = _run(capsys, "point", "--design", path, "--json")
    assert status == 0
    data = json.loads(out)
    assert data["failures"] == ["magnets_touch", "magnet_in_sheet"] and not data["ok"]
    assert data["magnet_clearance_m"] == pytest.approx(-0.00087, abs=1e-5)
    assert data["traction_margin"] is None  # no forces where none can exist
    from upsidedown.io import load_design

    library = operating_point(load_design(path), -math.pi / 2).to_dict()
    assert library["failures"] == data["failures"] and library["ok"] is False
    assert "overlap the sheet" in err  # and the design warned about it


def test_options_are_not_blamed_for_the_design_itself(capsys, tmp_path):
    """The same low magnets reach into the design's own 3 mm sheet: every configuration of the
    design is impossible, so a thinner --t (which lets the magnets touch as well) is reported
    as the design's failures, not refused as the option's fault."""
    path = tmp_path / "low.toml"
    path.write_text(BARE)
    status, out, _ = _run(capsys, "point", "--design", path, "--json")
    assert status == 0 and json.loads(out)["failures"] == ["magnet_in_sheet"]
    status, out, _ = _run(capsys, "point", "--design", path, "--t", "1mm", "--json")
    assert status == 0 and json.loads(out)["failures"] == ["magnets_touch", "magnet_in_sheet"]


def test_the_bend_reports_its_own_magnet_clearance(capsys):
    data = json.loads(_run(capsys, "point", "--surface", "cylinder", "--json")[1])
    flat = json.loads(_run(capsys, "point", "--json")[1])
    assert flat["magnet_clearance_m"] == pytest.approx(0.0103)
    assert data["magnet_clearance_m"] > 0.012  # concave: the magnets are farther apart
    want = operating_point(ROBOT, -math.pi / 2, surface="cylinder").to_dict()
    assert data["magnet_clearance_m"] == want["magnet_clearance_m"]
    assert data["sheet_clearance_m"] == want["sheet_clearance_m"]


def test_the_exit_statuses_say_so():
    """The exit-status table (the reference pages list it) names the refusal these tests
    check."""
    from upsidedown.cli import EXIT_CODES, EXIT_USAGE

    assert (
        "a configuration that cannot exist asked for with point or climb"
        in (EXIT_CODES[EXIT_USAGE])
    )
