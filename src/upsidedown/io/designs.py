"""Design files (TOML): reading, validating and writing them.

A design file mirrors :class:`~upsidedown.design.Robot`: top-level keys, then the tables
``[master]``, ``[master.magnet]``, ``[slave]``, ``[slave.magnet]`` and ``[sheet]``. Keys left out
take the prototype's value; unknown keys are errors. An optional field is unset with
``key = "none"`` (TOML has no null): no motor limit, or a bare point dipole without a length.
"""

from __future__ import annotations

import json
import os
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from ..design import Robot, assumptions_kept, prototype
from ..errors import DesignError
from .atomic import atomic_write
from .inputs import MAX_INPUT_BYTES, parse_toml, read_text_file
from .messages import describe_value, format_validation

__all__ = [
    "DesignError",
    "MAX_DESIGN_BYTES",
    "NOT_SET",
    "design_from_dict",
    "load_design",
    "design_to_toml",
    "write_design",
]


def _merge(base: dict, update: dict) -> dict:
    out = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


#: Largest design file read (:data:`upsidedown.io.inputs.MAX_INPUT_BYTES`, as every input).
MAX_DESIGN_BYTES = MAX_INPUT_BYTES


#: How a design file says that an optional field is not set (TOML has no null).
NOT_SET = "none"


def _optional(annotation: Any) -> bool:

    return type(None) in typing.get_args(annotation)


def _table_model(info) -> type[BaseModel] | None:
    """The model of a field that holds a list of tables (``[[master.magnets]]``), or None."""
    for inner in typing.get_args(info.annotation):
        for arg in typing.get_args(inner):
            if isinstance(arg, type) and issubclass(arg, BaseModel):
                return arg
    return None


def _table_list(info) -> bool:
    """Whether a field holds a list of tables (``[[master.magnets]]``)."""
    return _table_model(info) is not None


def _unset_fields(model: type[BaseModel], data: dict) -> dict:
    """``key = "none"`` for an optional field (a magnet dimension, the motor limit) -> None."""
    out = {}
    for key, value in data.items():
        info = model.model_fields.get(key)
        annotation = info.annotation if info is not None else None
        if isinstance(value, dict) and isinstance(annotation, type):
            out[key] = (
                _unset_fields(annotation, value) if issubclass(annotation, BaseModel) else value
            )
        elif isinstance(value, list) and info is not None and _table_list(info):
            item_model = _table_model(info)
            out[key] = [_unset_fields(item_model, v) if isinstance(v, dict) else v for v in value]
        elif (
            isinstance(value, str)
            and value.strip().lower() == NOT_SET
            and info is not None
            and _optional(annotation)
        ):
            out[key] = None
        else:
            out[key] = value
    return out


def design_from_dict(data: dict, source: str = "design") -> Robot:
    """Validate a (partial) design dictionary on top of the prototype's values."""
    if not isinstance(data, dict):
        raise DesignError(f"{source}: expected a table of design keys, got {describe_value(data)}")
    data = _unset_fields(Robot, data)
    base = prototype().model_dump()
    merged = _merge(base, data)
    for cart in ("master", "slave"):
        given = data.get(cart, {}).get("magnet") if isinstance(data.get(cart), dict) else None
        magnet = merged.get(cart, {}).get("magnet") if isinstance(merged.get(cart), dict) else None
        # a material given without a moment: the moment follows from J V / mu0 (Magnet's own
        # rule), not from the prototype's magnet
        if (
            isinstance(given, dict)
            and isinstance(magnet, dict)
            and "polarization_T" in given
            and "moment_Am2" not in given
        ):
            magnet.pop("moment_Am2", None)
    try:
        return Robot.model_validate(merged)
    except ValidationError as err:
        raise DesignError(format_validation(err, source, merged)) from err


def load_design(path: str | os.PathLike) -> Robot:
    """Read and validate a TOML design file; raises :class:`DesignError` with the field path.

    The file is read by :func:`upsidedown.io.inputs.read_text_file` (a regular UTF-8 file of
    at most 1 MB).
    """
    path = Path(path)
    text = read_text_file(
        path,
        "design file",
        DesignError,
        missing_hint=f" (write one with 'upsidedown init {path}')",
    )
    data = parse_toml(
        text,
        path,
        DesignError,
        hint=' (text values need quotes, e.g. shape = "cylinder"; tables are written '
        "[master.magnet])",
    )
    if not data:
        raise DesignError(
            f"{path}: the design file sets nothing (empty or only comments); "
            f"start from the template written by 'upsidedown init {path.name}'"
        )
    return design_from_dict(data, str(path))


def _toml_string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped; any
    character beyond the BMP written as itself (JSON's surrogate pairs are not valid TOML)."""
    out = []
    for char in text:
        code = ord(char)
        if char in '"\\':
            out.append("\\" + char)
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04x}")
        elif 0xD800 <= code <= 0xDFFF:  # a lone surrogate cannot be stored as UTF-8
            out.append("\ufffd")
        else:
            out.append(char)
    return '"' + "".join(out) + '"'


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _emit(
    model: BaseModel,
    table: str,
    lines: list[str],
    notes: Mapping[str, str],
    assumed: Mapping[str, str],
) -> None:
    nested = []
    listed = []
    for name, info in type(model).model_fields.items():
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            nested.append((name, value))
            continue
        path = f"{table}.{name}" if table else name
        if _table_list(info):
            if value is None:
                lines.append(f"# {info.description}: not set ([[{path}]] tables)")
            else:
                listed.append((name, value))
            continue
        comment = info.description or ""
        if path in notes:  # a note replaces the assumption (a calibrated value is measured)
            comment += f"  [{' '.join(notes[path].split())}]"
        elif path in assumed:  # only where the value written is still the assumed one
            comment += f"  [ASSUMED: {assumed[path]}]"
        if value is None:
            lines.append(f"{name} = {json.dumps(NOT_SET)}   # {comment} (not set)")
        else:
            lines.append(f"{name} = {_toml_value(value)}" + (f"   # {comment}" if comment else ""))
    for name, value in nested:
        sub = f"{table}.{name}" if table else name
        lines.append("")
        lines.append(f"[{sub}]")
        _emit(value, sub, lines, notes, assumed)
    for name, items in listed:
        sub = f"{table}.{name}" if table else name
        for item in items:
            lines.append("")
            lines.append(f"[[{sub}]]")
            _emit_entry(item, lines)


def _emit_entry(model: BaseModel, lines: list[str]) -> None:
    """One table of a list (an array magnet): the fields set, ``y_m`` for its height."""
    for name, info in type(model).model_fields.items():
        value = getattr(model, name)
        if value is None:
            continue
        key = "y_m" if name == "height_m" and hasattr(model, "y_m") else name
        comment = (
            "height of the magnet centre above the cart's surface, m"
            if key == "y_m"
            else (info.description or "")
        )
        lines.append(f"{key} = {_toml_value(value)}" + (f"   # {comment}" if comment else ""))


def design_to_toml(
    robot: Robot, notes: Mapping[str, str] | None = None, header: Sequence[str] = ()
) -> str:
    """The design as a commented TOML document (SI units; assumptions flagged).

    ``notes`` (dotted field path -> text) are added to those fields' comments in place of
    their assumption (e.g. "calibrated from pull.csv: 1.24 ± 0.003 T"); ``header`` lines
    (without ``#``) open the file.
    """
    lines = [f"# {' '.join(str(h).split())}" for h in header] + [
        "# upsidedown design file. SI units: metres, kilograms, A*m^2, newton-metres.",
        "# Geometry is in each cart's own frame: origin at its magnet centre, y from the sheet",
        "# into the cart, x along the master's direction of travel for the master; the slave's",
        "# frame is turned by pi, so its +x points AGAINST the travel. Keys left out take the",
        "# prototype's value. Lines marked ASSUMED are not given by the paper (Figure 10).",
        '# An optional field is unset with key = "none" (e.g. no motor torque limit).',
        "",
    ]
    _emit(robot, "", lines, notes or {}, assumptions_kept(robot))
    return "\n".join(lines) + "\n"


def write_design(robot: Robot, path: str | os.PathLike) -> None:
    """Write ``robot`` as a TOML design file at ``path`` (SI field names), atomically."""
    with atomic_write(path) as fh:
        fh.write(design_to_toml(robot))
