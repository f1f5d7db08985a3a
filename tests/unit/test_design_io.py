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


def _comments(text: str) -> dict[str, str]:
    """``table.key`` -> the comment of its line in a design file written by upsidedown."""
    out, table = {}, ""
    for line in text.splitlines():
        if line.startswith("["):
            table = line.strip("[]") + "."
        elif "=" in line and not line.startswith("#"):
            key, _, rest = line.partition("=")
            out[table + key.strip()] = rest.partition("#")[2]
    return out


def test_a_written_design_flags_only_the_assumptions_it_keeps():
    """``design --write best.toml`` wrote "typical sheet, 3 mm" next to a 1.0 mm sheet."""
    changed = prototype().replace(
        **{"sheet.thickness_m": 0.001, "master.magnet.moment_Am2": 0.8, "slave.com_y_m": 0.005}
    )
    comments = _comments(design_to_toml(changed))
    assert "ASSUMED" not in comments["sheet.thickness_m"]
    assert "3 mm" not in comments["sheet.thickness_m"]
    assert "ASSUMED" not in comments["slave.com_y_m"]
    # the cylinder "has the paper's moment" no more once the moment changed ...
    assert "ASSUMED" not in comments["master.magnet.diameter_m"]
    assert "ASSUMED" not in comments["master.magnet.length_m"]
    # ... but the slave's magnet and every unchanged dimension keep their assumption
    for path in ("slave.magnet.diameter_m", "sheet.park_thickness_m", "master.wheel_x_m"):
        assert f"[ASSUMED: {ASSUMPTIONS[path]}]" in comments[path]
    assert "ASSUMED" in comments["master.magnet.polarization_T"]  # 1.3 T is still assumed
    flagged = {p for p, c in comments.items() if "ASSUMED" in c}
    assert flagged == set(ASSUMPTIONS) - {
        "sheet.thickness_m", "slave.com_y_m", "master.magnet.diameter_m",
        "master.magnet.length_m",
    }  # fmt: skip


def test_the_prototype_flags_every_assumption():
    comments = _comments(design_to_toml(prototype()))
    for path, text in ASSUMPTIONS.items():
        assert f"[ASSUMED: {text}]" in comments[path]
