"""The explorer's state: a URL query read as the command line reads its input, with the
command line's messages by field."""

from __future__ import annotations

import math

import pytest
from explore_support import design_file, run_cli

from upsidedown.design import prototype
from upsidedown.explore.state import (
    MAX_KEYS,
    StateError,
    design_pairs,
    read_state,
    toml_value,
)


def errors(query: str) -> dict[str, str]:
    with pytest.raises(StateError) as info:
        read_state(query)
    return info.value.errors


def test_the_example_link_reads_as_the_command_line():
    state = read_state("t=0.004&theta=0&master.mass_kg=0.3")
    assert state.robot == prototype().replace(**{"master.mass_kg": 0.3})
    assert state.options["thickness_m"] == 0.004
    assert state.options["theta_rad"] == 0.0
    assert state.options["surface"] == "flat"
    assert state.pinned is None


def test_point_options_take_units_and_defaults_as_point_does():
    state = read_state("t=3mm&theta=-30&surface=cylinder&rho=30cm&face=convex")
    assert state.options["thickness_m"] == pytest.approx(0.003)
    assert state.options["theta_rad"] == math.radians(-30)
    assert state.options["bend_radius_m"] == pytest.approx(0.3)
    assert state.options["face"] == "convex"
    default = read_state("")
    assert default.options["thickness_m"] is None  # the design's sheet, as the CLI
    assert default.options["theta_rad"] == -math.pi / 2


def test_page_keys_are_not_state():
    assert read_state("client=abc&seq=3&have=123&t=0.004").options["thickness_m"] == 0.004


@pytest.mark.parametrize(
    ("text", "value"),
    [("0.3", 0.3), ("-1", -1), ("1e-3", 1e-3), ("3mm", "3mm"), ("none", "none"),
     ("cylinder", "cylinder"), ('"1.5"', "1.5"), ("true", True), ("1\nx = 2", "1\nx = 2")],
)  # fmt: skip
def test_design_values_are_toml_values(text, value):
    assert toml_value(text) == value


def test_nan_is_refused_as_in_a_design_file():
    assert "expected a finite number" in errors("master.mass_kg=nan")["master.mass_kg"]


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("master.mass_kg", "-1"),
        ("master.mass_kg", "3mm"),
        ("sheet.thickness_m", "3"),
        ("master.magnet.shape", "sphere"),
        ("master.magnet.length_m", "0.02"),
        ("master.mass", "0.3"),
        ("slave.skid_x_m", "-0.03"),
    ],
)
def test_design_messages_are_those_of_check(capsys, tmp_path, key, value):
    """The message next to a field is the line ``upsidedown check`` prints for the same
    value in a design file."""
    code, _, err = run_cli(capsys, "check", str(design_file([(key, value)], tmp_path / "d.toml")))
    assert code == 2
    found = errors(f"{key}={value}")
    assert len(found) == 1
    (field, message), = found.items()  # fmt: skip
    assert message in err, (message, err)
    assert message.startswith(field)


@pytest.mark.parametrize(
    ("query", "args", "key"),
    [
        ("t=3", ["--t", "3"], "t"),
        ("theta=200", ["--theta", "200"], "theta"),
        ("surface=sphere", ["--surface", "sphere"], "surface"),
        ("t=1,5mm", ["--t", "1,5mm"], "t"),
        ("gamma=95", ["--gamma", "95"], "gamma"),
        ("surface=cylinder&gamma=3", ["--surface", "cylinder", "--gamma", "3"], ""),
        ("surface=cylinder&rho=0.01", ["--surface", "cylinder", "--rho", "0.01"], ""),
        ("rho=0.3", ["--rho", "0.3"], ""),
    ],
)
def test_point_messages_are_those_of_point(capsys, query, args, key):
    code, _, err = run_cli(capsys, "point", *args)
    assert code == 2
    found = errors(query)
    assert list(found) == [key]
    assert err.strip() == f"error: {found[key]}"


def test_a_bad_design_still_checks_the_options_one_by_one():
    found = errors("master.mass_kg=-1&theta=200&surface=cylinder&rho=0.01")
    assert set(found) == {"master.mass_kg", "theta"}


@pytest.mark.parametrize(
    "query",
    [
        "master=1&master.mass_kg=2",
        "master.mass_kg=1&master.mass_kg.x=2",
        "master..mass_kg=1",
        "master.mass_kg=1&master.mass_kg=2",
        "master.magnet=3",
        "foo=1",
        "=1",
        "pin=master.mass_kg%3D-2",
        "pin=master.mass_kg%3D%26",
    ],
)
def test_malformed_states_are_errors_not_crashes(query):
    found = errors(query)
    assert found and all(isinstance(m, str) and m for m in found.values())


def test_size_limits():
    assert "too many keys" in errors("&".join(f"k{i}=1" for i in range(MAX_KEYS + 1)))[""]
    assert "too long" in next(iter(errors("name=" + "x" * 1000).values()))


def test_pinned_design():
    state = read_state("pin=master.mass_kg%3D0.4&theta=0")
    assert state.pinned == prototype().replace(**{"master.mass_kg": 0.4})
    assert read_state("pin=").pinned == prototype()


def test_design_pairs_round_trip():
    robot = prototype().replace(
        **{"name": "1.5", "master.mass_kg": 0.3, "master.magnet.length_m": None,
           "sheet.face": "convex", "slave.magnet.shape": "cylinder"}
    )  # fmt: skip
    pairs = design_pairs(robot)
    assert dict(pairs) == {
        "name": '"1.5"',
        "master.mass_kg": "0.3",
        "master.magnet.length_m": "none",
        "sheet.face": "convex",
        "slave.magnet.shape": "cylinder",
    }
    assert read_state(pairs).robot == robot
    assert design_pairs(prototype()) == []


def test_warnings_are_the_cli_warnings(capsys, tmp_path):
    pairs = [("master.mass_kg", "50")]
    code, _, err = run_cli(
        capsys, "point", "--design", str(design_file(pairs, tmp_path / "w.toml"))
    )
    assert code == 0
    state = read_state(pairs)
    assert list(state.warnings) == ["master.mass_kg"]
    assert state.warnings["master.mass_kg"] in err
