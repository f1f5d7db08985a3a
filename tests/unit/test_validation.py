"""Design-file validation: every bad input names the file, the field path, the value and what
was expected. Also the unit parsers of the command line and the safe writers."""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import pytest

from upsidedown.cli.common import UserError, check_sheet, parse_angle, parse_length
from upsidedown.design import (
    design_warnings,
    magnet_clearance_m,
    magnet_half_length_m,
    prototype,
)
from upsidedown.io import (
    FOLDER_MARKER,
    DesignError,
    FolderExistsError,
    OutputRefusedError,
    atomic_folder,
    atomic_write,
    design_from_dict,
    design_to_toml,
    load_design,
    to_jsonable,
    write_json,
)


def _load(tmp_path, text: str | bytes, name: str = "robot.toml"):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return load_design(path)


def _error(tmp_path, text, name: str = "robot.toml") -> str:
    with pytest.raises(DesignError) as info:
        _load(tmp_path, text, name)
    message = str(info.value)
    assert name in message, "every design error names the file"
    return message


# (TOML text, substrings the message must contain: field path, value, expectation)
BAD_FILES = [
    ("[sheet]\nthickness_m = 3\n", ["sheet.thickness_m = 3", "<= 0.2", "millimetres", "0.003"]),
    ("[master.magnet]\nheight_m = 8\n", ["master.magnet.height_m = 8", "<= 1", "0.008 (8 mm)"]),
    ("[master]\nwheel_x_m = -40\n", ["master.wheel_x_m = -40", "did you mean -0.04"]),
    ("[slave]\nmass_kg = -0.045\n", ["slave.mass_kg = -0.045", "> 0"]),
    ("[slave]\nmass_kg = 0\n", ["slave.mass_kg = 0", "> 0"]),
    ("[master.magnet]\nmoment_Am2 = -1\n", ["master.magnet.moment_Am2 = -1", "> 0"]),
    ("[master]\nwheel_friction = 3\n", ["master.wheel_friction = 3", "<= 2"]),
    ("[slave]\nskid_friction = -0.1\n", ["slave.skid_friction = -0.1", ">= 0"]),
    ("[master]\nwheel_friction = 0\n", ["master.wheel_friction = 0", "> 0", "drives"]),
    ("[sheet]\nramp_angle_deg = 95\n", ["sheet.ramp_angle_deg = 95", "< 90"]),
    ("[sheet]\nramp_angle_deg = 0\n", ["sheet.ramp_angle_deg = 0", "> 0"]),
    ('[master.magnet]\nheight_m = "8mm"\n', ["master.magnet.height_m", "'8mm'", "metres"]),
    ("[master]\nmass_kg = true\n", ["master.mass_kg", "expected a number", "boolean true"]),
    ("[master]\nmass_kg = [0.2, 0.3]\n", ["master.mass_kg", "expected a number", "list"]),
    ("[sheet.thickness_m]\nvalue = 1\n", ["sheet.thickness_m", "expected a number", "a table"]),
    ("master = 3\n", ["master", "expected a table [master]", "got 3"]),
    ("[sheet]\nthickness_m = nan\n", ["sheet.thickness_m", "finite", "nan"]),
    ("[sheet]\nthickness_m = inf\n", ["sheet.thickness_m", "inf"]),
    ("[slave]\ncom_x_m = -inf\n", ["slave.com_x_m", "-inf"]),
    ("[sheet]\nthicknes_m = 0.003\n", ["sheet.thicknes_m", "unknown key", "'sheet.thickness_m'"]),
    ("[Master]\nmass_kg = 0.2\n", ["Master", "unknown key", "'master'"]),
    ("thickness_m = 0.003\n", ["thickness_m", "unknown key", "'sheet.thickness_m'"]),
    ("[master]\nwheel_radius = 0.01\n", ["master.wheel_radius", "'master.wheel_radius_m'"]),
    ('[master.magnet]\nshape = "cube"\n', ["master.magnet.shape", "'dipole'", "'cube'"]),
    ('[sheet]\nface = "inside"\n', ["sheet.face", "'concave' or 'convex'", "'inside'"]),
    ("name = 3\n", ["name", "text", "got 3"]),
    ("mu0 = 1.257\n", ["mu0", "1.257e-6", "1.257"]),
    ("[master]\ncom_y_m = -0.02\n", ["master.com_y_m = -0.02", "below the cart's surface"]),
    ("[master]\nwheel_x_m = 0.01\n", ["master.wheel_x_m = 0.01", "opposite sides"]),
    ("[master]\nskid_x_m = -0.03\n", ["master.skid_x_m = -0.03", "wheel radius"]),
    ("[master]\nwheel_radius_m = 0.9\n", ["master.wheel_radius_m = 0.9", "<= 0.5"]),
    ("[master.magnet]\nlength_m = 0.02\n", ["master.magnet.length_m = 0.02", "overlap the sheet"]),
    (
        '[master.magnet]\nshape = "cylinder"\ndiameter_m = 0.01\nlength_m = 0.018\n',
        ["master.magnet.length_m = 0.018", "height_m = 0.008"],
    ),
    ("[sheet]\npark_thickness_m = 0.001\n", ["sheet.park_thickness_m = 0.001", "at least"]),
    ("[sheet]\nbend_radius_m = 0.03\n", ["sheet.bend_radius_m = 0.03", "do not fit"]),
    (
        "[sheet]\nbend_radius_m = 0.07\n[master.magnet]\ndiameter_m = 0.12\nlength_m = 0.004\n",
        ["sheet.bend_radius_m = 0.07", "120 mm wide", "cut into the concave face"],
    ),
    (
        '[sheet]\nface = "convex"\nbend_radius_m = 0.05\nthickness_m = 0.06\n'
        "park_thickness_m = 0.1\n",
        ["sheet.thickness_m = 0.06", "convex"],
    ),
    # the bent sheet must clear the magnets: the master's convex face curves into its magnet
    # below 0.1665 m, the slave's convex face (master concave) into its magnet below 0.0708 m
    (
        '[sheet]\nface = "convex"\nbend_radius_m = 0.15\n',
        [
            "sheet.bend_radius_m = 0.15",
            "master's magnet (13.5 mm wide x 6.7 mm long)",
            "cut into the convex face",
            "it clears from bend_radius_m = 0.1665 m",
        ],
    ),
    (
        "[sheet]\nbend_radius_m = 0.07\n",
        [
            "sheet.bend_radius_m = 0.07",
            "slave's magnet",
            "convex face of radius 0.073 m",
            "it clears from bend_radius_m = 0.07083 m",
        ],
    ),
    (
        '[sheet]\nface = "convex"\nbend_radius_m = 0.09\n'
        '[master.magnet]\nlength_m = "none"\ndiameter_m = "none"\n',
        [
            "master's magnet centre would lie beyond the convex face",
            "it clears from bend_radius_m = 0.096 m",
        ],
    ),
    ("[master]\nmass_kg = \n", ["not valid TOML", "line 2"]),
    ("[master\nmass_kg = 0.2\n", ["not valid TOML", "line 1"]),
    ("shape = cylinder\n", ["not valid TOML", "quotes"]),
]


@pytest.mark.parametrize(("text", "expected"), BAD_FILES, ids=[t for t, _ in BAD_FILES])
def test_bad_design_file_names_field_value_and_expectation(tmp_path, text, expected):
    message = _error(tmp_path, text)
    for part in expected:
        assert part in message, f"{part!r} missing from:\n{message}"
    assert "Traceback" not in message


def test_several_mistakes_are_all_reported(tmp_path):
    message = _error(tmp_path, "[master]\nmass_kg = -1\nwheel_friction = 5\nbogus = 1\n")
    assert "master.mass_kg = -1" in message
    assert "master.wheel_friction = 5" in message
    assert "master.bogus: unknown key" in message


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"", "sets nothing"),
        (b"# a comment only\n\n", "sets nothing"),
        (b"\xff\xfe\x00\x01garbage", "not a UTF-8 text file"),
        (b'name = "caf\xe9"\n', "byte 0xe9"),
        (bytes(range(256)), "not a UTF-8"),
        (b"name = 'x'\x00\n", "NUL"),
    ],
)
def test_unreadable_contents(tmp_path, content, expected):
    assert expected in _error(tmp_path, content)


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(DesignError, match="design file not found.*upsidedown init"):
        load_design(tmp_path / "nope.toml")
    with pytest.raises(DesignError, match="is a folder"):
        load_design(tmp_path)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_unreadable_file(tmp_path):
    path = tmp_path / "secret.toml"
    path.write_text("name = 'x'\n")
    path.chmod(0)
    with pytest.raises(DesignError, match="cannot read"):
        load_design(path)


def test_byte_order_mark_is_accepted(tmp_path):
    robot = _load(tmp_path, '\ufeffname = "bom"\n')
    assert robot.name == "bom"


def test_round_trip_of_the_template_and_a_partial_file(tmp_path):
    robot = _load(tmp_path, design_to_toml(prototype()))
    assert robot == prototype()
    partial = _load(tmp_path, "[master]\nmass_kg = 0.4\n", "partial.toml")
    assert partial.master.mass_kg == 0.4
    assert partial.slave == prototype().slave


def test_design_from_dict_rejects_a_non_table():
    with pytest.raises(DesignError, match="expected a table"):
        design_from_dict([1, 2])  # type: ignore[arg-type]


def test_slave_may_roll_without_resistance_but_master_needs_traction():
    robot = prototype().replace(**{"slave.wheel_friction": 0.0})
    assert robot.slave.wheel_friction == 0.0
    with pytest.raises(ValueError, match="master.wheel_friction"):
        prototype().replace(**{"master.wheel_friction": 0.0})


# ---------------------------------------------------------------- warnings


def test_prototype_has_no_warnings():
    assert design_warnings(prototype()) == []


@pytest.mark.parametrize(
    ("changes", "path", "words"),
    [
        ({"sheet.ramp_angle_deg": 0.17}, "sheet.ramp_angle_deg", "radians"),
        (
            {"sheet.thickness_m": 0.15, "sheet.park_thickness_m": 0.2},
            "sheet.thickness_m",
            "150 mm",
        ),
        ({"master.mass_kg": 200.0}, "master.mass_kg", "usual range"),
        ({"sheet.thickness_m": 0.05, "sheet.park_thickness_m": 0.06}, "sheet.thickness_m", "50 mm"),
        ({"master.wheel_friction": 1.2}, "master.wheel_friction", "above 1"),
        ({"slave.skid_friction": 1.5}, "slave.skid_friction", "above 1"),
        ({"master.com_x_m": 0.07}, "master.com_x_m", "outside the wheelbase"),
        ({"slave.magnet.moment_Am2": 5.0}, "slave.magnet.moment_Am2", "can hold"),
    ],
)
def test_suspicious_but_valid_values_warn(changes, path, words):
    warnings = dict(design_warnings(prototype().replace(**changes)))
    assert path in warnings
    assert words in warnings[path]


def test_friction_up_to_1_gives_no_warning():
    robot = prototype().replace(**{"master.wheel_friction": 1.0, "slave.skid_friction": 0.99})
    assert design_warnings(robot) == []


def test_the_documented_examples_of_warnings_warn():
    """The design file reference: "Valid but unusual values (a 50 mm sheet, a ramp of 0.2°, a
    friction coefficient above 1) are printed as warnings"."""
    docs = Path(__file__).resolve().parents[2] / "docs" / "reference" / "design-file.rst"
    readme = docs.read_text("utf-8")
    text = " ".join(readme.split())
    sheet_mm, ramp_deg, friction = re.search(
        r"Valid but unusual values \(a (\d+) mm sheet, a ramp of ([\d.]+)°, a friction "
        r"coefficient above (\d+)\)",
        text,
    ).groups()
    sheet = float(sheet_mm) / 1000
    robot = prototype().replace(
        **{"sheet.thickness_m": sheet, "sheet.park_thickness_m": 2 * sheet,
           "sheet.ramp_angle_deg": float(ramp_deg),
           "master.wheel_friction": float(friction) + 0.01}
    )  # fmt: skip
    warned = set(dict(design_warnings(robot)))
    assert {"sheet.thickness_m", "sheet.ramp_angle_deg", "master.wheel_friction"} <= warned


def test_warnings_are_printed_by_the_cli(tmp_path, capsys):
    from upsidedown.cli import main

    path = tmp_path / "rad.toml"
    path.write_text("[sheet]\nramp_angle_deg = 0.17\n")
    assert main(["point", "--design", str(path), "--json"]) == 0
    err = capsys.readouterr().err
    assert f"warning: {path}: sheet.ramp_angle_deg" in err


# ---------------------------------------------------------------- magnet size and clearance


def test_magnet_size_and_clearance_of_the_prototype():
    robot = prototype()
    half, given = magnet_half_length_m(robot.master.magnet, robot.mu0)
    assert given and half == pytest.approx(0.0067 / 2)
    # (8 - 3.35) + 3 + (6 - 3.35) mm
    assert magnet_clearance_m(robot) == pytest.approx(0.0103)
    assert magnet_clearance_m(robot, 0.001) == pytest.approx(0.0083)


def test_a_moment_too_large_for_its_magnet_makes_the_magnet_bigger():
    robot = prototype().replace(**{"master.magnet.moment_Am2": 40.0})
    half, given = magnet_half_length_m(robot.master.magnet, robot.mu0)
    assert not given
    assert 2 * half == pytest.approx((40.0 * robot.mu0 / 1.5) ** (1 / 3))


# ---------------------------------------------------------------- CLI units


@pytest.mark.parametrize(
    ("text", "metres"),
    [("0.003", 0.003), ("3mm", 0.003), ("3 mm", 0.003), ("0.3 m", 0.3), ("30cm", 0.3),
     (".5mm", 0.0005), ("1e-3", 0.001), ("2in", 0.0508), ("500um", 0.0005)],
)  # fmt: skip
def test_parse_length_units(text, metres):
    assert parse_length(text, "--x") == pytest.approx(metres)


@pytest.mark.parametrize(
    ("text", "what", "words"),
    [
        ("3", "--t", "did you mean 3mm?"),
        ("25", "--t", "did you mean 25mm?"),
        ("300", "--t", "more than the plausible 0.2 m"),
        ("3km", "--t", "unknown unit 'km'"),
        ("-3mm", "--t", "must be > 0"),
        ("0", "--t", "must be > 0"),
        ("abc", "--t", "not a number"),
        ("", "--t", "not a number"),
        ("nan", "--t", "not a number"),
        ("1e400", "--t", "not a finite number"),
        ("3mm mm", "--t", "not a number"),
        ("3,5mm", "--t", "not a number"),
        ("20", "--park-offset", "more than the plausible 2 m"),
        ("1e9", "--rho", "more than the plausible"),
    ],
)
def test_parse_length_refuses(text, what, words):
    with pytest.raises(UserError) as info:
        parse_length(text, what)
    assert what in info.value.format_message()
    assert words in info.value.format_message()


def test_parse_angle():
    assert parse_angle("90", "--theta") == pytest.approx(math.pi / 2)
    assert parse_angle("1rad", "--theta") == pytest.approx(1.0)
    with pytest.raises(UserError, match=r"'200' is out of range \[-180, 180\]"):
        parse_angle("200", "--theta", -180, 180)
    with pytest.raises(UserError, match="5157 degrees"):
        parse_angle("90rad", "--theta", -180, 180)
    with pytest.raises(UserError, match="unknown unit 'grad'"):
        parse_angle("90grad", "--theta")


def test_check_sheet_refuses_a_bend_the_carts_do_not_fit():
    with pytest.raises(UserError, match="sheet.bend_radius_m = 0.01"):
        check_sheet(prototype(), 0.003, 0.01, "concave")
    robot = check_sheet(prototype(), 0.03, 0.5, "convex")
    assert robot.sheet.park_thickness_m >= 0.03


# ---------------------------------------------------------------- safe output


def test_atomic_write_keeps_the_old_file_on_interrupt(tmp_path):
    path = tmp_path / "data.json"
    path.write_text("old")
    with pytest.raises(KeyboardInterrupt), atomic_write(path) as fh:
        fh.write("half of the new")
        raise KeyboardInterrupt
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.json"]


def test_atomic_folder(tmp_path):
    out = tmp_path / "report"
    with atomic_folder(out) as tmp:
        (tmp / "a.txt").write_text("a")
        assert not out.exists(), "nothing appears until the folder is complete"
    assert (out / "a.txt").read_text() == "a"
    with pytest.raises(FolderExistsError, match="--force"), atomic_folder(out):
        pass
    with pytest.raises(KeyboardInterrupt), atomic_folder(out, force=True) as tmp:
        (tmp / "b.txt").write_text("b")
        raise KeyboardInterrupt
    assert sorted(p.name for p in out.iterdir()) == [FOLDER_MARKER, "a.txt"], "old report intact"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"], "no temporary left"
    with atomic_folder(out, force=True) as tmp:
        (tmp / "c.txt").write_text("c")
    assert sorted(p.name for p in out.iterdir()) == [FOLDER_MARKER, "c.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    (tmp_path / "file").write_text("x")
    with (
        pytest.raises(OutputRefusedError, match="is a file, not a folder"),
        atomic_folder(tmp_path / "file"),
    ):
        pass


def test_force_never_replaces_a_folder_upsidedown_did_not_write(tmp_path):
    """A mistyped ``--out ~ --force`` must not wipe a home folder."""
    home = tmp_path / "home"
    home.mkdir()
    (home / "thesis.tex").write_text("years of work")
    refused = pytest.raises(FolderExistsError, match="not written by upsidedown")
    with refused, atomic_folder(home, force=True):
        raise AssertionError("must not start")
    assert (home / "thesis.tex").read_text() == "years of work"
    empty = tmp_path / "empty"
    empty.mkdir()
    with atomic_folder(empty) as tmp:  # an empty folder may be used
        (tmp / "x").write_text("x")
    assert (empty / "x").exists()


def test_json_never_holds_nan(tmp_path):
    data = {"a": math.nan, "b": [math.inf, 1.0], "c": -math.inf}
    assert to_jsonable(data) == {"a": None, "b": [None, 1.0], "c": None}
    write_json(data, tmp_path / "x.json")
    text = (tmp_path / "x.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text)["a"] is None


def test_a_material_without_a_moment_sets_the_moment():
    """``polarization_T`` alone: the moment follows from J V / mu0, not the prototype's."""
    robot = design_from_dict({"master": {"magnet": {"polarization_T": 1.4}}})
    magnet = robot.master.magnet
    volume = math.pi * magnet.diameter_m**2 / 4 * magnet.length_m
    assert magnet.moment_Am2 == pytest.approx(1.4 * volume / robot.mu0)
    assert robot.slave.magnet.moment_Am2 == prototype().slave.magnet.moment_Am2
    both = design_from_dict({"master": {"magnet": {"polarization_T": 1.4, "moment_Am2": 0.5}}})
    assert both.master.magnet.moment_Am2 == 0.5


def test_optional_fields_are_unset_with_none(tmp_path):
    robot = _load(tmp_path, 'motor_torque_limit_Nm = "none"\n[master.magnet]\nlength_m = "None"\n')
    assert robot.motor_torque_limit_Nm is None
    assert robot.master.magnet.length_m is None  # a bare point dipole: size from its moment
    assert magnet_half_length_m(robot.master.magnet, robot.mu0)[1] is False
    message = _error(tmp_path, '[master]\nmass_kg = "none"\n', "req.toml")
    assert "master.mass_kg" in message and "'none'" in message  # a required number stays one


def test_to_jsonable_takes_dataclasses_paths_and_flags(tmp_path):
    from upsidedown.analysis import flat_phases
    from upsidedown.conditions import Failure

    verdict = flat_phases(prototype())[0]
    data = to_jsonable({"v": verdict, "p": tmp_path, "f": Failure.WHEEL_SLIP, "s": {2, 1}})
    assert data["v"]["phase"] == "floor" and data["p"] == str(tmp_path)
    assert data["f"] == 32 and data["s"] == [1, 2]
    json.dumps(data, allow_nan=False)
