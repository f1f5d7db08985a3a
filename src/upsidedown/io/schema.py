"""The JSON Schema of design files, for editors (completion, hover text, checking of TOML).

Made from the Pydantic models of :mod:`upsidedown.design`, adapted to what a design *file*
accepts (:func:`upsidedown.io.load_design`): every key is optional (a key left out takes the
prototype's value, which is each key's ``default``), an optional field is unset with the text
``"none"`` (TOML has no null), unknown keys are refused (``additionalProperties: false``),
and the master's and the slave's tables each carry their own defaults. The checks that tie
fields together (the skid a wheel radius away from the wheel, the carts fitting the bend, ...)
are beyond a schema: ``upsidedown check`` makes them.
"""

from __future__ import annotations

import copy
from typing import Any

from ..design import ASSUMPTIONS, Robot, prototype
from ..quantities import field_unit
from .designs import NOT_SET

__all__ = ["SCHEMA_DIALECT", "design_json_schema"]

#: The JSON Schema dialect the schema declares.
SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


def _inline(node: Any, defs: dict[str, Any]) -> Any:
    """``node`` with every ``$ref`` into ``$defs`` replaced by a copy of its target."""
    if isinstance(node, dict):
        ref = node.get("$ref", "")
        if ref.startswith("#/$defs/"):
            return _inline(copy.deepcopy(defs[ref.removeprefix("#/$defs/")]), defs)
        return {key: _inline(value, defs) for key, value in node.items()}
    if isinstance(node, list):
        return [_inline(value, defs) for value in node]
    return node


def _adapt(node: dict[str, Any], values: dict[str, Any], path: str) -> None:
    """Defaults from the prototype, no required keys, ``"none"`` for null, units in words."""
    node.pop("required", None)
    node.pop("title", None)
    for key, prop in node.get("properties", {}).items():
        dotted = f"{path}.{key}" if path else key
        if prop.get("type") == "object":
            _adapt(prop, values.get(key) or {}, dotted)
            continue
        prop.pop("title", None)
        options = prop.get("anyOf")
        if options and {"type": "null"} in options:
            prop["anyOf"] = [o for o in options if o != {"type": "null"}] + [
                {"const": NOT_SET, "description": "not set"}
            ]
        value = values.get(key)
        prop["default"] = NOT_SET if value is None else value
        words = [prop.get("description", "")]
        unit = field_unit(dotted)
        if unit and unit not in words[0]:
            words.append(f"unit: {unit}")
        if dotted in ASSUMPTIONS:
            words.append(f"the prototype's value is ASSUMED: {ASSUMPTIONS[dotted]}")
        prop["description"] = "; ".join(w for w in words if w) or key


def design_json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a TOML design file, as a JSON-ready dict."""
    raw = Robot.model_json_schema(mode="validation")
    schema = _inline({k: v for k, v in raw.items() if k != "$defs"}, raw.get("$defs", {}))
    _adapt(schema, prototype().model_dump(), "")
    schema.pop("description", None)
    return {
        "$schema": SCHEMA_DIALECT,
        "title": "upsidedown design file",
        "description": (
            "A design of a magnetic-adhesion sandwich robot (TOML, SI units; angles in degrees "
            "where the key says _deg). Keys left out take the prototype's value (the defaults "
            'here); an optional key is unset with "none". Written by upsidedown schema.'
        ),
        **schema,
    }
