"""Design files (TOML): round trip, partial files on top of the prototype, unknown keys."""

import tomllib

import pytest

from upsidedown import prototype
from upsidedown.design import ASSUMPTIONS, Robot
from upsidedown.io import DesignError, design_from_dict, design_to_toml, load_design, write_design


def test_toml_round_trip_of_the_prototype(tmp_path):
    path = tmp_path / "proto.toml"
    write_design(prototype(), path)
    assert load_design(path) == prototype()


def test_toml_round_trip_of_an_edited_design(tmp_path):
    edited = prototype().replace(
        **{
            "name": "heavy glass",
            "master.mass_kg": 0.45,
            "slave.magnet.height_m": 0.007,
            "sheet.thickness_m": 0.005,
            "sheet.face": "convex",
            "motor_torque_limit_Nm": 0.8,
        }
    )
    path = tmp_path / "edited.toml"
    write_design(edited, path)
    back = load_design(path)
    assert back == edited and back != prototype()
    assert back.master.mass_kg == 0.45 and back.sheet.face == "convex"


def test_toml_text_marks_assumptions_and_is_valid_toml():
    text = design_to_toml(prototype())
    data = tomllib.loads(text)
    assert data["master"]["magnet"]["moment_Am2"] == 0.995
    assert data["sheet"]["park_thickness_m"] == 0.020
    assert text.count("ASSUMED") >= len([k for k in ASSUMPTIONS if "diameter" not in k])


def test_partial_file_takes_prototype_defaults(tmp_path):
    path = tmp_path / "partial.toml"
    path.write_text('name = "mine"\n\n[master]\nmass_kg = 0.4\n\n[sheet]\nthickness_m = 0.002\n')
    robot = load_design(path)
    proto = prototype()
    assert robot.name == "mine"
    assert robot.master.mass_kg == 0.4
    assert robot.sheet.thickness_m == 0.002
    # everything else is the prototype's, including the untouched fields of edited tables
    assert robot.master.magnet == proto.master.magnet
    assert robot.master.wheel_friction == proto.master.wheel_friction
    assert robot.slave == proto.slave
    assert robot.sheet.park_thickness_m == proto.sheet.park_thickness_m
    assert robot.mu0 == proto.mu0


def test_file_setting_nothing_is_refused_with_a_pointer_to_init(tmp_path):
    path = tmp_path / "empty.toml"
    path.write_text("# nothing here\n")
    with pytest.raises(DesignError, match="init"):
        load_design(path)


@pytest.mark.parametrize(
    "data, path, suggestion",
    [
        ({"master": {"mass_kgg": 0.3}}, "master.mass_kgg", "master.mass_kg"),
        (
            {"slave": {"magnet": {"momnet_Am2": 1.0}}},
            "slave.magnet.momnet_Am2",
            "slave.magnet.moment_Am2",
        ),
        ({"shet": {"thickness_m": 0.003}}, "shet", "sheet"),
    ],
)
def test_unknown_key_names_the_path_and_suggests(data, path, suggestion):
    with pytest.raises(DesignError) as info:
        design_from_dict(data)
    message = str(info.value)
    assert path in message
    assert "did you mean" in message and suggestion in message


def test_unknown_key_in_a_file_names_the_file(tmp_path):
    path = tmp_path / "typo.toml"
    path.write_text("[sheet]\nthicknes_m = 0.003\n")
    with pytest.raises(DesignError) as info:
        load_design(path)
    message = str(info.value)
    assert str(path) in message and "sheet.thicknes_m" in message
    assert "did you mean" in message and "thickness_m" in message


def test_unknown_keyword_in_replace_is_an_error():
    with pytest.raises(KeyError, match="master.mass"):
        prototype().replace(**{"master.mass": 0.3})


def test_bad_value_names_the_field():
    with pytest.raises(DesignError) as info:
        design_from_dict({"master": {"mass_kg": -1.0}})
    assert "master.mass_kg" in str(info.value)


def test_not_toml_and_missing_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[master\nmass_kg = ")
    with pytest.raises(DesignError, match="TOML"):
        load_design(bad)
    with pytest.raises(DesignError, match="not found"):
        load_design(tmp_path / "nope.toml")


def test_design_objects_are_immutable():
    robot = prototype()
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        robot.master.mass_kg = 1.0  # type: ignore[misc]
    assert isinstance(robot, Robot)


def test_round_trip_keeps_a_field_set_to_none(tmp_path):
    """Fixed: a None field is written as ``key = "none"`` and read back as None."""
    unlimited = prototype().replace(motor_torque_limit_Nm=None)
    path = tmp_path / "unlimited.toml"
    write_design(unlimited, path)
    assert load_design(path).motor_torque_limit_Nm is None
