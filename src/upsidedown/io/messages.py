"""Messages about bad input: one line per problem, naming the field, the value and what was
expected, and the one "did you mean" helper every name lookup uses.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
from collections.abc import Iterable, Mapping
from typing import Any

from pydantic import BaseModel, ValidationError

from ..design import ArrayMagnet, Robot
from ..quantities import field_unit

__all__ = [
    "BOUND_WORDS",
    "unit_of",
    "describe_value",
    "known_keys",
    "did_you_mean",
    "suggestion",
    "format_validation",
]


def known_keys(model: type[BaseModel], prefix: str = "") -> list[str]:
    """Every field path of ``model`` and its nested models (``master.magnet.height_m``), for "did
    you mean" hints.
    """
    keys = []
    for name, info in model.model_fields.items():
        keys.append(prefix + name)
        ann = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            keys.extend(known_keys(ann, prefix + name + "."))
    return keys


BOUND_WORDS = {
    "greater_than": "> {gt}",
    "greater_than_equal": ">= {ge}",
    "less_than": "< {lt}",
    "less_than_equal": "<= {le}",
}


def unit_of(path: str) -> str:
    """The unit of a design field in a message (``sheet.ramp_angle_deg`` -> ``degrees``), from
    :func:`upsidedown.quantities.field_unit`."""
    unit = field_unit(path)
    return "degrees" if unit == "deg" else unit


def describe_value(value: Any) -> str:
    """``value`` in words for an error message: "a table", "the text '3mm'", "the boolean true"."""
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return f"a list {value!r}"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the text {value!r}"
    return repr(value)


def _set_path(data: dict, loc: tuple, value: Any) -> dict | None:
    out = copy.deepcopy(data)
    node = out
    for key in loc[:-1]:
        if not isinstance(node, dict) or not isinstance(node.get(key), dict):
            return None
        node = node[key]
    node[loc[-1]] = value
    return out


def _millimetre_hint(data: dict, loc: tuple, value: Any) -> str:
    """' -- looks like millimetres ...' when the value divided by 1000 would be accepted."""
    if not str(loc[-1]).endswith("_m") or isinstance(value, bool):
        return ""
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value == 0:
        return ""
    trial = _set_path(data, loc, value / 1000)
    if trial is None:
        return ""
    try:
        Robot.model_validate(trial)
    except ValidationError as err:
        if any(tuple(e["loc"]) == tuple(loc) for e in err.errors()):
            return ""
    return (
        f"; this looks like millimetres: did you mean {value / 1000:g} "
        f"({value:g} mm)? Lengths in design files are in metres"
    )


def did_you_mean(
    path: str,
    known: Iterable[str],
    aliases: Mapping[str, str] | None = None,
    cutoff: float = 0.6,
) -> str | None:
    """The known name ``path`` was most likely meant to be, or None: the one did-you-mean of
    design keys, route keys, sweep names, quantities and design variables.

    In order: a word people type for a known name (``aliases``, e.g. ``mass`` for
    ``master_mass``); the closest known name (:func:`difflib.get_close_matches`, ``cutoff``);
    for dotted paths (``master.magnet.heigth_m``) the closest sibling, then the closest leaf
    anywhere.
    """
    known = list(known)
    if aliases is not None and aliases.get(path) in known:
        return aliases[path]
    hint = difflib.get_close_matches(path, known, n=1, cutoff=cutoff)
    if hint:
        return hint[0]
    leaf = path.rsplit(".", 1)[-1]
    prefix = path.rsplit(".", 1)[0] + "." if "." in path else ""
    siblings = [k for k in known if k.startswith(prefix) and "." not in k[len(prefix) :]]
    near = difflib.get_close_matches(leaf, [k[len(prefix) :] for k in siblings], n=1)
    if near:
        return prefix + near[0]
    anywhere = difflib.get_close_matches(leaf, [k.rsplit(".", 1)[-1] for k in known], n=1)
    if anywhere:
        return next(k for k in known if k.rsplit(".", 1)[-1] == anywhere[0])
    return None


def suggestion(
    name: str,
    known: Iterable[str],
    aliases: Mapping[str, str] | None = None,
    cutoff: float = 0.6,
) -> str:
    """``" (did you mean 'x'?)"`` for a mistyped ``name`` (:func:`did_you_mean`), or ``""``."""
    hint = did_you_mean(name, known, aliases, cutoff)
    return f" (did you mean {hint!r}?)" if hint else ""


def format_validation(err: ValidationError, source: str, data: dict | None = None) -> str:
    """One line per problem: the field path, the value given and what was expected."""
    known = known_keys(Robot)
    lines = [f"{source}: invalid design"]
    errors = err.errors()
    for e in errors:
        loc = tuple(e["loc"])
        path = ".".join(str(p) for p in loc)
        value = e.get("input")
        kind = e["type"]
        ctx = e.get("ctx") or {}
        unit = unit_of(path)
        if kind in ("too_short", "tuple_type", "list_type") and isinstance(value, (list, str)):
            if any(tuple(o["loc"])[: len(loc)] == loc and len(o["loc"]) > len(loc) for o in errors):
                continue  # a table of the list is wrong: that is the message, not the count
            lines.append(
                f"  {path}: expected one or more [[{path}]] tables, got {describe_value(value)}"
            )
            continue
        if kind == "extra_forbidden":
            index = next((i for i, p in enumerate(loc) if isinstance(p, int)), None)
            if index is not None:  # a key of one [[cart.magnets]] table
                head = ".".join(str(p) for p in loc[: index + 1])
                known_here = [f"{head}.{name}" for name in ArrayMagnet.model_fields]
                suggestion = did_you_mean(path, known_here)
            else:
                suggestion = did_you_mean(path, known)
            more = f" (did you mean {suggestion!r}?)" if suggestion else ""
            lines.append(f"  {path}: unknown key{more}")
            continue
        if kind == "missing":
            lines.append(f"  {path}: required field is missing")
            continue
        if kind in ("model_type", "model_attributes_type", "dict_type"):
            lines.append(f"  {path}: expected a table [{path}], got {describe_value(value)}")
            continue
        if kind in BOUND_WORDS:
            bound = BOUND_WORDS[kind].format(**{k: ctx.get(k) for k in ("gt", "ge", "lt", "le")})
            expected = f"expected a number {bound}" + (f" ({unit})" if unit else "")
            hint = _millimetre_hint(data, loc, value) if data is not None else ""
            lines.append(f"  {path} = {describe_value(value)}: {expected}{hint}")
            continue
        if kind in ("float_type", "float_parsing", "int_type", "int_parsing"):
            expected = "expected a number" + (f" in {unit}" if unit else "")
            lines.append(f"  {path}: {expected}, got {describe_value(value)}")
            continue
        if kind == "finite_number":
            lines.append(f"  {path}: expected a finite number, got {describe_value(value)}")
            continue
        msg = e["msg"].removeprefix("Value error, ")
        if kind == "literal_error":
            msg = "expected " + msg.removeprefix("Input should be ")
        if kind == "string_type":
            msg = "expected text in quotes"
        named = re.match(r"([A-Za-z_][\w.]*) = ", msg)
        if isinstance(value, dict) and named:  # a table's own check names the field it blames
            lines.append(f"  {path + '.' if path else ''}{msg}")
        elif isinstance(value, dict) or not path:
            lines.append(f"  {path or '(design)'}: {msg}")
        elif "got " in msg:
            lines.append(f"  {path}: {msg}")
        else:
            lines.append(f"  {path}: {msg} (got {describe_value(value)})")
    return "\n".join(lines)
