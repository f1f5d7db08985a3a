"""The explorer's state: what the page's URL says, read the way the command line reads it.

A state is a list of ``key=value`` pairs (the URL's query):

- the options of ``upsidedown point`` by their names, as typed on the command line (lengths in
  metres or with a unit, ``3mm``; angles in degrees): ``t``, ``theta``, ``surface``, ``rho``,
  ``face``, ``gamma``, ``travel``, ``park_offset``, ``heading`` (given: the three-dimensional
  model at that heading, :func:`upsidedown.spatial.heading_point`; absent: the planar model);
- design fields by their path in the design file, valued as in the design file (TOML values,
  SI units): ``master.mass_kg=0.3``, ``master.magnet.shape=cylinder``. Fields not given take
  the prototype's value, as in a design file. A magnet array is one TOML inline array of
  inline tables: ``master.magnets=[{x_m = -0.01, y_m = 0.005}, {x_m = 0.01, y_m = 0.005}]``;
- ``pin``: a second design to compare with, itself a query of design fields.

A bad value gets the message the command line gives for it (``upsidedown point`` for the
operating point, ``upsidedown check`` for a design file), attached to the key it is about.
"""

from __future__ import annotations

import json
import re
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import parse_qsl

from ..cli.common import UserError
from ..cli.options import point_options
from ..design import Robot, design_warnings, prototype
from ..io import DesignError, design_from_dict

__all__ = [
    "POINT_OPTIONS",
    "PIN_KEY",
    "MAX_KEYS",
    "MAX_VALUE_CHARS",
    "MAX_LONG_VALUE_CHARS",
    "StateError",
    "State",
    "read_state",
    "read_design",
    "toml_value",
    "design_pairs",
]

#: The operating point's keys and the command-line option each one is.
POINT_OPTIONS: dict[str, str] = {
    "t": "--t",
    "theta": "--theta",
    "surface": "--surface",
    "rho": "--rho",
    "face": "--face",
    "gamma": "--gamma",
    "travel": "--travel",
    "park_offset": "--park-offset",
    "heading": "--heading",
}

#: The key holding the pinned design (a query of design fields).
PIN_KEY = "pin"

#: Keys of the page itself, not of the state (client id and sequence number of a request,
#: the key of the result the page already has).
PAGE_KEYS = frozenset({"client", "seq", "have"})

#: Largest state accepted: a design has about 40 fields.
MAX_KEYS = 200
MAX_VALUE_CHARS = 400
#: Longest value of a key holding many values: a magnet array (``*.magnets``, up to 64
#: magnets) or the pinned design.
MAX_LONG_VALUE_CHARS = 8000


def _longest(key: str) -> int:
    return MAX_LONG_VALUE_CHARS if key == PIN_KEY or key.endswith(".magnets") else MAX_VALUE_CHARS


class StateError(ValueError):
    """A state that cannot be evaluated; ``errors`` maps each key (a design path, an option
    name, a table such as ``master``, or ``""`` for the whole) to its message."""

    def __init__(self, errors: dict[str, str]):
        self.errors = dict(errors)
        super().__init__("; ".join(f"{k or 'state'}: {v}" for k, v in self.errors.items()))


@dataclass(frozen=True)
class State:
    """A read state: the design, the operating point and the pinned design (if any)."""

    robot: Robot
    #: keyword arguments of :func:`upsidedown.analysis.operating_point` (SI, radians)
    options: dict[str, Any]
    #: the pairs as given, design and point apart (for links and downloads)
    design_pairs: tuple[tuple[str, str], ...]
    point_pairs: tuple[tuple[str, str], ...]
    pinned: Robot | None = None
    pin_pairs: tuple[tuple[str, str], ...] | None = None
    warnings: dict[str, str] = field(default_factory=dict)

    @property
    def design_key(self) -> str:
        """The design, canonical (two spellings of one design give one key)."""
        return self.robot.model_dump_json()

    @property
    def point_key(self) -> str:
        return repr(sorted(self.options.items()))


def toml_value(text: str) -> Any:
    """A value typed in a design field, read as in a design file: ``0.3`` and ``-1`` are
    numbers, ``nan`` too; anything that is not one TOML value (``3mm``, ``cylinder``,
    ``none``) is the text itself, as if it were written in quotes."""
    if "\n" in text or "\r" in text:
        return text
    try:
        parsed = tomllib.loads(f"value = {text}")
    except tomllib.TOMLDecodeError:
        return text
    return parsed["value"] if list(parsed) == ["value"] else text


def _field_errors(message: str) -> dict[str, str]:
    """The lines of a :class:`~upsidedown.io.DesignError` message by the key they name."""
    errors: dict[str, str] = {}
    lines = message.splitlines()
    for line in lines[1:] or lines:
        match = re.match(r"\s+([A-Za-z_][\w.]*|\(design\))", line)
        key = match.group(1) if match else ""
        key = "" if key == "(design)" else key
        text = line.strip()
        errors[key] = f"{errors[key]}\n{text}" if key in errors else text
    return errors


def _nest(pairs: Iterable[tuple[str, str]]) -> tuple[dict, dict[str, str]]:
    """Design pairs as the nested tables of a design file; keys that collide are errors."""
    data: dict = {}
    errors: dict[str, str] = {}
    for path, text in pairs:
        keys = path.split(".")
        if not all(keys):
            errors[path] = f"{path}: not a design field (empty part in the path)"
            continue
        node = data
        for key in keys[:-1]:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                errors[path] = f"{path}: {key} is given a value and is also a table"
                break
        else:
            if isinstance(node.get(keys[-1]), dict):
                errors[path] = f"{path}: is a table of the design, not a value"
            else:
                node[keys[-1]] = toml_value(text)
    return data, errors


def read_design(pairs: Iterable[tuple[str, str]], source: str = "design") -> Robot:
    """The design the pairs describe on top of the prototype; :class:`StateError` with the
    messages of ``upsidedown check`` by field."""
    data, errors = _nest(pairs)
    if errors:
        raise StateError(errors)
    try:
        return design_from_dict(data, source)
    except DesignError as err:
        raise StateError(_field_errors(str(err))) from None


def _option_key(message: str) -> str:
    """The key a command-line message is about (``--t: ...`` -> ``t``), else ``""``."""
    match = re.match(r"(--[\w-]+):", message)
    if match:
        for key, option in POINT_OPTIONS.items():
            if option == match.group(1):
                return key
    return ""


def _pairs(query: str | Iterable[tuple[str, str]]) -> list[tuple[str, str]]:
    pairs = parse_qsl(query, keep_blank_values=True) if isinstance(query, str) else list(query)
    if len(pairs) > MAX_KEYS:
        raise StateError({"": f"too many keys ({len(pairs)}; at most {MAX_KEYS})"})
    for key, value in pairs:
        if len(key) > MAX_VALUE_CHARS or len(value) > _longest(key):
            longest = _longest(key[:MAX_VALUE_CHARS])
            raise StateError({key[:60]: f"{key[:60]}: value too long (at most {longest})"})
    return pairs


def read_state(query: str | Iterable[tuple[str, str]]) -> State:
    """Read a state (a URL query or its pairs); :class:`StateError` names every bad key."""
    pairs = [(k, v) for k, v in _pairs(query) if k not in PAGE_KEYS]
    errors: dict[str, str] = {}
    seen: set[str] = set()
    design_pairs, point_pairs, pin = [], [], None
    for key, value in pairs:
        if key in seen:
            errors[key] = f"{key}: given twice"
            continue
        seen.add(key)
        if key == PIN_KEY:
            pin = value
        elif key in POINT_OPTIONS:
            point_pairs.append((key, value.strip()))
        else:
            design_pairs.append((key, value.strip()))
    robot = None
    try:
        robot = read_design(design_pairs)
    except StateError as err:
        errors.update(err.errors)
    pinned = pin_pairs = None
    if pin is not None:
        try:
            pin_pairs = tuple(_pairs(pin))
            pinned = read_design(pin_pairs, "pinned design")
        except StateError as err:
            errors[PIN_KEY] = "pinned design: " + "; ".join(err.errors.values())
    options = None
    try:  # with a bad design, the options are still checked one by one (on the prototype)
        options = point_options(robot or prototype(), **dict(point_pairs))
    except UserError as err:
        message = err.format_message()
        if robot is not None or _option_key(message):
            errors[_option_key(message)] = message
    if errors:
        raise StateError(errors)
    warnings = {path: f"{path}: {text}" for path, text in design_warnings(robot)}
    return State(
        robot=robot,
        options=options,
        design_pairs=tuple(design_pairs),
        point_pairs=tuple(point_pairs),
        pinned=pinned,
        pin_pairs=pin_pairs,
        warnings=warnings,
    )


def _inline(value: Any) -> str:
    """A value as TOML writes it inline (a table's unset fields left out)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, dict):
        items = ", ".join(f"{k} = {_inline(v)}" for k, v in value.items() if v is not None)
        return "{" + items + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return repr(value)


def _text(value: Any) -> str:
    """A design value as typed in the page (the inverse of :func:`toml_value`); a magnet
    array as one TOML inline array of inline tables."""
    if value is None:
        return "none"
    if isinstance(value, str):
        return value if toml_value(value) == value else json.dumps(value)
    if isinstance(value, bool | list | tuple):
        return _inline(value)
    return repr(value)


def design_pairs(robot: Robot) -> list[tuple[str, str]]:
    """The design fields in which ``robot`` differs from the prototype, as state pairs."""

    def leaves(data: dict, prefix: str = "") -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in data.items():
            if isinstance(value, dict):
                out.update(leaves(value, f"{prefix}{key}."))
            else:
                out[prefix + key] = value
        return out

    base = leaves(prototype().model_dump())
    return [(k, _text(v)) for k, v in leaves(robot.model_dump()).items() if base.get(k) != v]
