"""Design files (TOML) and data output (JSON, CSV), written atomically.

A design file mirrors :class:`~upsidedown.design.Robot`: top-level keys, then the tables
``[master]``, ``[master.magnet]``, ``[slave]``, ``[slave.magnet]`` and ``[sheet]``. Keys left out
take the prototype's value; unknown keys are errors.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import tempfile
import tomllib
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from .design import ASSUMPTIONS, Robot, prototype

__all__ = [
    "DesignError",
    "load_design",
    "design_from_dict",
    "design_to_toml",
    "write_design",
    "atomic_write",
    "write_json",
    "to_jsonable",
]


class DesignError(ValueError):
    """A design file or design dictionary that cannot be used; the message names the field."""


def _merge(base: dict, update: dict) -> dict:
    out = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _known_keys(model: type[BaseModel], prefix: str = "") -> list[str]:
    keys = []
    for name, info in model.model_fields.items():
        keys.append(prefix + name)
        ann = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            keys.extend(_known_keys(ann, prefix + name + "."))
    return keys


def _format_validation(err: ValidationError, source: str) -> str:
    known = _known_keys(Robot)
    lines = [f"{source}: invalid design"]
    for e in err.errors():
        path = ".".join(str(p) for p in e["loc"])
        value = e.get("input")
        if e["type"] == "extra_forbidden":
            hint = difflib.get_close_matches(path, known, n=1, cutoff=0.6)
            leaf = difflib.get_close_matches(
                path.rsplit(".", 1)[-1], [k.rsplit(".", 1)[-1] for k in known], n=1
            )
            suggestion = hint[0] if hint else (leaf[0] if leaf else None)
            more = f" (did you mean {suggestion!r}?)" if suggestion else ""
            lines.append(f"  {path}: unknown key{more}")
        elif e["type"] == "missing":
            lines.append(f"  {path}: required field is missing")
        else:
            msg = e["msg"].removeprefix("Value error, ")
            shown = "" if isinstance(value, dict) else f" (got {value!r})"
            lines.append(f"  {path or '(design)'}: {msg}{shown}")
    return "\n".join(lines)


def design_from_dict(data: dict, source: str = "design") -> Robot:
    """Validate a (partial) design dictionary on top of the prototype's values."""
    base = prototype().model_dump()
    try:
        return Robot.model_validate(_merge(base, data))
    except ValidationError as err:
        raise DesignError(_format_validation(err, source)) from err


def load_design(path: str | os.PathLike) -> Robot:
    """Read and validate a TOML design file; raises :class:`DesignError` with the field path."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError as err:
        raise DesignError(f"{path}: design file not found") from err
    except IsADirectoryError as err:
        raise DesignError(f"{path}: is a folder, expected a TOML design file") from err
    except OSError as err:
        raise DesignError(f"{path}: cannot read ({err.strerror})") from err
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise DesignError(f"{path}: not a text file (expected TOML)") from err
    except tomllib.TOMLDecodeError as err:
        raise DesignError(f"{path}: not valid TOML: {err}") from err
    return design_from_dict(data, str(path))


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _emit(model: BaseModel, table: str, lines: list[str]) -> None:
    nested = []
    for name, info in type(model).model_fields.items():
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            nested.append((name, value))
            continue
        path = f"{table}.{name}" if table else name
        comment = info.description or ""
        if path in ASSUMPTIONS:
            comment += f"  [ASSUMED: {ASSUMPTIONS[path]}]"
        if value is None:
            lines.append(f"# {name} = ...   # {comment} (not set)")
        else:
            lines.append(f"{name} = {_toml_value(value)}" + (f"   # {comment}" if comment else ""))
    for name, value in nested:
        sub = f"{table}.{name}" if table else name
        lines.append("")
        lines.append(f"[{sub}]")
        _emit(value, sub, lines)


def design_to_toml(robot: Robot) -> str:
    """The design as a commented TOML document (SI units; assumptions flagged)."""
    lines = [
        "# upsidedown design file. SI units: metres, kilograms, A*m^2, newton-metres.",
        "# Geometry is in each cart's own frame: origin at its magnet centre, x along the",
        "# direction of travel, y from the sheet into the cart. Keys left out take the",
        "# prototype's value. Lines marked ASSUMED are not given by the paper (Figure 10).",
        "",
    ]
    _emit(robot, "", lines)
    return "\n".join(lines) + "\n"


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w") -> Iterator[Any]:
    """Write to a temporary file beside ``path``, then rename it into place.

    An exception (or Ctrl-C) inside the block leaves ``path`` as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as handle:
            yield handle
        os.replace(tmp, path)
    except BaseException:
        with suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_design(robot: Robot, path: str | os.PathLike) -> None:
    with atomic_write(path) as fh:
        fh.write(design_to_toml(robot))


def to_jsonable(value: Any) -> Any:
    """Plain JSON types; NaN and infinities become None (never printed as numbers)."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, BaseModel):
        return to_jsonable(value.model_dump())
    return value


def write_json(data: Any, path: str | os.PathLike) -> None:
    with atomic_write(path) as fh:
        json.dump(to_jsonable(data), fh, indent=2, allow_nan=False)
        fh.write("\n")
