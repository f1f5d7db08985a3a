"""Design files (TOML) and data output (JSON, CSV), written atomically.

A design file mirrors :class:`~upsidedown.design.Robot`: top-level keys, then the tables
``[master]``, ``[master.magnet]``, ``[slave]``, ``[slave.magnet]`` and ``[sheet]``. Keys left out
take the prototype's value; unknown keys are errors. An optional field is unset with
``key = "none"`` (TOML has no null): no motor limit, or a bare point dipole without a length.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import enum
import json
import math
import os
import re
import stat
import tomllib
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from .design import ASSUMPTIONS, Robot, prototype
from .errors import DesignError, FolderExistsError

__all__ = [
    "DesignError",
    "load_design",
    "design_from_dict",
    "design_to_toml",
    "write_design",
    "atomic_write",
    "atomic_path",
    "atomic_folder",
    "check_output_folder",
    "FolderExistsError",
    "FOLDER_MARKER",
    "write_json",
    "to_jsonable",
]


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


#: Unit of a field, from the suffix of its name.
_UNITS = {
    "_m": "m",
    "_kg": "kg",
    "_Am2": "A·m²",
    "_deg": "degrees",
    "_T": "T",
    "_Nm": "N·m",
    "_m_s2": "m/s²",
}

_BOUNDS = {
    "greater_than": "> {gt}",
    "greater_than_equal": ">= {ge}",
    "less_than": "< {lt}",
    "less_than_equal": "<= {le}",
}

#: Largest design file read (a design file is a few kB; this guards against devices).
MAX_DESIGN_BYTES = 1_000_000


def _unit(path: str) -> str:
    leaf = path.rsplit(".", 1)[-1]
    for suffix in sorted(_UNITS, key=len, reverse=True):
        if leaf.endswith(suffix):
            return _UNITS[suffix]
    return ""


def _describe(value: Any) -> str:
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


def _suggest(path: str, known: list[str]) -> str | None:
    hint = difflib.get_close_matches(path, known, n=1, cutoff=0.6)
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


def _format_validation(err: ValidationError, source: str, data: dict | None = None) -> str:
    """One line per problem: the field path, the value given and what was expected."""
    known = _known_keys(Robot)
    lines = [f"{source}: invalid design"]
    for e in err.errors():
        loc = tuple(e["loc"])
        path = ".".join(str(p) for p in loc)
        value = e.get("input")
        kind = e["type"]
        ctx = e.get("ctx") or {}
        unit = _unit(path)
        if kind == "extra_forbidden":
            suggestion = _suggest(path, known)
            more = f" (did you mean {suggestion!r}?)" if suggestion else ""
            lines.append(f"  {path}: unknown key{more}")
            continue
        if kind == "missing":
            lines.append(f"  {path}: required field is missing")
            continue
        if kind in ("model_type", "model_attributes_type", "dict_type"):
            lines.append(f"  {path}: expected a table [{path}], got {_describe(value)}")
            continue
        if kind in _BOUNDS:
            bound = _BOUNDS[kind].format(**{k: ctx.get(k) for k in ("gt", "ge", "lt", "le")})
            expected = f"expected a number {bound}" + (f" ({unit})" if unit else "")
            hint = _millimetre_hint(data, loc, value) if data is not None else ""
            lines.append(f"  {path} = {_describe(value)}: {expected}{hint}")
            continue
        if kind in ("float_type", "float_parsing", "int_type", "int_parsing"):
            expected = "expected a number" + (f" in {unit}" if unit else "")
            lines.append(f"  {path}: {expected}, got {_describe(value)}")
            continue
        if kind == "finite_number":
            lines.append(f"  {path}: expected a finite number, got {_describe(value)}")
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
            lines.append(f"  {path}: {msg} (got {_describe(value)})")
    return "\n".join(lines)


#: How a design file says that an optional field is not set (TOML has no null).
NOT_SET = "none"


def _optional(annotation: Any) -> bool:
    import typing

    return type(None) in typing.get_args(annotation)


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
        raise DesignError(f"{source}: expected a table of design keys, got {_describe(data)}")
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
        raise DesignError(_format_validation(err, source, merged)) from err


def load_design(path: str | os.PathLike) -> Robot:
    """Read and validate a TOML design file; raises :class:`DesignError` with the field path."""
    path = Path(path)
    try:
        if path.is_dir():
            raise DesignError(f"{path}: is a folder, expected a TOML design file")
        with path.open("rb") as fh:
            raw = fh.read(MAX_DESIGN_BYTES + 1)
    except FileNotFoundError as err:
        raise DesignError(
            f"{path}: design file not found (write one with 'upsidedown init {path}')"
        ) from err
    except IsADirectoryError as err:
        raise DesignError(f"{path}: is a folder, expected a TOML design file") from err
    except OSError as err:
        raise DesignError(f"{path}: cannot read ({err.strerror or err})") from err
    if len(raw) > MAX_DESIGN_BYTES:
        raise DesignError(f"{path}: too large for a design file (over 1 MB); is it the right file?")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise DesignError(
            f"{path}: not a UTF-8 text file (byte 0x{raw[err.start]:02x} at offset {err.start}); "
            "a design file is TOML text"
        ) from err
    if "\x00" in text:
        raise DesignError(f"{path}: contains NUL bytes; a design file is TOML text")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise DesignError(
            f'{path}: not valid TOML: {err} (text values need quotes, e.g. shape = "cylinder"; '
            "tables are written [master.magnet])"
        ) from err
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
            lines.append(f"{name} = {json.dumps(NOT_SET)}   # {comment} (not set)")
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
        "# Geometry is in each cart's own frame: origin at its magnet centre, y from the sheet",
        "# into the cart, x along the master's direction of travel for the master; the slave's",
        "# frame is turned by pi, so its +x points AGAINST the travel. Keys left out take the",
        "# prototype's value. Lines marked ASSUMED are not given by the paper (Figure 10).",
        '# An optional field is unset with key = "none" (e.g. no motor torque limit).',
        "",
    ]
    _emit(robot, "", lines)
    return "\n".join(lines) + "\n"


def _temp_name(path: Path, suffix: str, keep_suffix: bool = False) -> Path:
    """A hidden name beside ``path`` for a temporary file or folder (random, unlikely taken).

    With ``keep_suffix`` it ends in ``path``'s own suffix (``.x.1a2b.tmp.npz``), for writers
    that choose the format by the name's suffix or add theirs when it is missing.
    """
    import secrets

    if keep_suffix and path.suffix:
        return path.parent / f".{path.stem}.{secrets.token_hex(4)}{suffix}{path.suffix}"
    return path.parent / f".{path.name}.{secrets.token_hex(4)}{suffix}"


def _create_temp_file(path: Path, binary: bool, keep_suffix: bool = False) -> tuple[int, Path]:
    """Create a new temporary file beside ``path``; returns ``(fd, name)``.

    Made with mode 0666 minus the umask, as :func:`open` would make a new file (``mkstemp``
    would make it private, 0600, and the renamed file would stay so).
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    if binary:
        flags |= getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = _temp_name(path, ".tmp", keep_suffix)
        try:
            fd = os.open(tmp, flags, 0o666)
        except FileExistsError:
            continue
        break
    else:  # pragma: no cover - 100 random names all taken
        raise FileExistsError(f"no free temporary name beside {path}")
    return fd, tmp


def _replace(tmp: Path, path: Path) -> None:
    """Rename the finished ``tmp`` onto ``path``, keeping the permission bits of a file there
    (as writing into it with :func:`open` would); set last, so a read-only file does not stop
    a writer that reopens ``tmp`` by name."""
    with suppress(OSError):
        if path.is_file():
            os.chmod(tmp, stat.S_IMODE(os.stat(path).st_mode) & 0o777)
    os.replace(tmp, path)


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to (by name); renamed into place at the end.

    For writers that need a file name rather than a handle (NetCDF, NumPy, Matplotlib). The
    file exists (empty) when the block starts, with the permissions :func:`open` would give
    ``path``, and its name ends in ``path``'s suffix. An exception (or Ctrl-C) inside the block
    removes it and leaves ``path`` as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _create_temp_file(path, binary=True, keep_suffix=True)
    os.close(fd)
    try:
        yield tmp
        _replace(tmp, path)
    except BaseException:
        with suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w") -> Iterator[Any]:
    """Write to a temporary file beside ``path``, then rename it into place.

    The file gets the permissions :func:`open` would give it (0666 minus the umask for a new
    file; an existing file's own). An exception (or Ctrl-C) inside the block leaves ``path``
    as it was.
    """
    if mode not in ("w", "wb", "wt"):
        raise ValueError(f"atomic_write mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    binary = "b" in mode
    fd, tmp = _create_temp_file(path, binary)
    try:
        encoding = None if binary else "utf-8"  # design files are UTF-8 whatever the locale
        with os.fdopen(fd, mode, encoding=encoding) as handle:
            yield handle
        _replace(tmp, path)
    except BaseException:
        with suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _make_temp_folder(path: Path, suffix: str) -> Path:
    """A new folder beside ``path``, mode 0777 minus the umask (as :func:`os.mkdir` makes)."""
    for _ in range(100):
        tmp = _temp_name(path, suffix)
        try:
            tmp.mkdir()
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"no free temporary name beside {path}")  # pragma: no cover


#: Written into every folder made by :func:`atomic_folder`: ``--force`` replaces only these.
FOLDER_MARKER = ".upsidedown-output"


def check_output_folder(path: str | os.PathLike, force: bool = False) -> Path:
    """Refuse an output folder that would be clobbered or cannot be one; returns it as a Path.

    Raises :class:`FolderExistsError` for a non-empty folder without ``force``, and even with
    ``force`` for a non-empty folder this tool did not write (no :data:`FOLDER_MARKER`): a
    mistyped ``--out ~ --force`` must not replace a home folder. :class:`NotADirectoryError`
    when ``path`` is a file.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise NotADirectoryError(f"{path} is a file, not a folder")
    if path.is_dir() and any(path.iterdir()):
        if not force:
            raise FolderExistsError(
                f"{path} exists and is not empty; use --force to replace it, or --out another "
                "folder"
            )
        if not (path / FOLDER_MARKER).exists():
            raise FolderExistsError(
                f"{path} is not empty and was not written by upsidedown (no {FOLDER_MARKER} "
                "in it); not replacing it even with --force: choose another --out folder"
            )
    return path


@contextmanager
def atomic_folder(path: str | os.PathLike, force: bool = False) -> Iterator[Path]:
    """Fill a temporary folder beside ``path``, then move it into place in one rename.

    An exception or Ctrl-C inside the block removes the temporary folder and leaves ``path``
    as it was; with ``force`` an existing folder is replaced only once the new one is complete.
    """
    import shutil

    path = check_output_folder(path, force).absolute()
    parent = path.parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = _make_temp_folder(path, ".tmp")
    try:
        (tmp / FOLDER_MARKER).write_text("written by upsidedown; --force may replace it\n")
        yield tmp
        if path.exists():
            old = _make_temp_folder(path, ".old")
            os.replace(path, old / path.name)
            try:
                os.replace(tmp, path)
            except BaseException:
                os.replace(old / path.name, path)
                raise
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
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
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return to_jsonable({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    if isinstance(value, enum.Enum):  # integer flags stay numbers (flag sets are ints)
        return int(value) if isinstance(value, int) else str(value.name)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, (set, frozenset)):
        return [to_jsonable(v) for v in sorted(value, key=str)]
    return value


def write_json(data: Any, path: str | os.PathLike) -> None:
    with atomic_write(path) as fh:
        json.dump(to_jsonable(data), fh, indent=2, allow_nan=False)
        fh.write("\n")
