"""`upsidedown --version` and `upsidedown schema`: the version from the package metadata, and a
JSON Schema of design files that agrees with what a design file accepts."""

import json
import tomllib
from importlib.metadata import version

import pytest
from typer.testing import CliRunner

import upsidedown
from upsidedown.cli import app, main
from upsidedown.design import Robot, prototype
from upsidedown.io import design_from_dict
from upsidedown.io.designs import design_to_toml
from upsidedown.io.schema import design_json_schema

runner = CliRunner()


def test_version_is_the_package_metadata(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"upsidedown {version('upsidedown')}"
    assert upsidedown.__version__ == version("upsidedown")


def _walk(schema, model, values, path=""):
    """Every property of the schema against the Pydantic model and the prototype's values."""
    from pydantic import BaseModel

    props = schema["properties"]
    assert set(props) == set(model.model_fields), path
    assert "required" not in schema and schema["additionalProperties"] is False
    for name, info in model.model_fields.items():
        where = f"{path}.{name}".lstrip(".")
        if isinstance(info.annotation, type) and issubclass(info.annotation, BaseModel):
            _walk(props[name], info.annotation, values[name], where)
            continue
        expected = "none" if values[name] is None else values[name]
        assert props[name]["default"] == expected, where
        assert props[name]["description"], where


def test_the_schema_has_every_key_with_the_prototypes_value():
    schema = design_json_schema()
    assert schema["$schema"].endswith("2020-12/schema")
    _walk(schema, Robot, prototype().model_dump())


def test_the_schema_accepts_none_for_optional_fields_only():
    magnet = design_json_schema()["properties"]["master"]["properties"]["magnet"]["properties"]
    assert {"const": "none", "description": "not set"} in magnet["width_m"]["anyOf"]
    assert "anyOf" not in magnet["height_m"]
    assert design_from_dict({"master": {"magnet": {"width_m": None}}}).master.magnet.width_m is None


def test_the_schema_validates_the_init_file_and_refuses_what_check_refuses():
    jsonschema = pytest.importorskip("jsonschema")
    schema = design_json_schema()
    validator = jsonschema.Draft202012Validator(schema)
    data = tomllib.loads(design_to_toml(prototype()))
    assert not list(validator.iter_errors(data))
    assert list(validator.iter_errors({"master": {"mass_kgg": 0.3}}))
    assert list(validator.iter_errors({"sheet": {"thickness_m": -1.0}}))


def test_schema_command_prints_the_schema():
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output) == json.loads(json.dumps(design_json_schema()))
