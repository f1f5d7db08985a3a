"""Input files the command line reads (design, route, measurement and calibration files): one
way to read them.

Every input file is a small text file (TOML, CSV or JSON). :func:`read_text_file` refuses
what is not one before reading it: a folder, a device (``/dev/zero`` would be read for
ever), a fifo or a socket (reading would block), a file over :data:`MAX_INPUT_BYTES`, text
that is not UTF-8 or holds NUL bytes. :func:`parse_toml` names the key a TOML error is about
(tomllib says only "Cannot overwrite a value" for a key set twice).
"""

from __future__ import annotations

import os
import re
import stat
import tomllib
from collections.abc import Callable
from pathlib import Path

__all__ = ["MAX_INPUT_BYTES", "read_text_file", "parse_toml"]

#: Largest input file read (a design or route file is a few kB; this guards against devices
#: and wrong files).
MAX_INPUT_BYTES = 1_000_000

_NOT_REGULAR = (
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a named pipe (fifo)"),
    (stat.S_ISSOCK, "a socket"),
)


def read_text_file(
    path: str | os.PathLike,
    what: str,
    error: Callable[[str], Exception],
    missing_hint: str = "",
    text_format: str = "TOML",
    name: str | None = None,
) -> str:
    """The text of the input file ``path`` (``what``: "design file", "route file", ...).

    Raises ``error(message)`` naming the file (``name``, default: the path) and the reason for
    a missing file (plus ``missing_hint``), a folder, anything but a regular file, a file over
    :data:`MAX_INPUT_BYTES`, text that is not UTF-8 (a byte-order mark is allowed) or holds
    NUL bytes. ``text_format`` ("TOML", "CSV", "JSON") words the messages.
    """
    shown = os.fspath(path) if name is None else name
    try:
        # O_NONBLOCK: opening a fifo must not wait for a writer (it is refused below)
        fd = os.open(
            Path(path), os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
        )
    except FileNotFoundError as err:
        raise error(f"{shown}: {what} not found{missing_hint}") from err
    except IsADirectoryError as err:  # pragma: no cover - O_RDONLY opens a folder on Linux
        raise error(f"{shown}: is a folder, expected a {text_format} {what}") from err
    except OSError as err:
        raise error(f"{shown}: cannot read ({err.strerror or err})") from err
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise error(f"{shown}: is a folder, expected a {text_format} {what}")
        kind = next((words for test, words in _NOT_REGULAR if test(st.st_mode)), None)
        if kind is not None:
            raise error(
                f"{shown}: is {kind}, not a regular file; a {what} must be a file "
                "(save it to one first)"
            )
    except BaseException:
        os.close(fd)
        raise
    too_large = f"{shown}: too large for a {what} (over 1 MB); is it the right file?"
    with os.fdopen(fd, "rb") as fh:
        if st.st_size > MAX_INPUT_BYTES:
            raise error(too_large)
        try:
            raw = fh.read(MAX_INPUT_BYTES + 1)  # a size of 0 proves nothing (/proc)
        except OSError as err:
            raise error(f"{shown}: cannot read ({err.strerror or err})") from err
    if len(raw) > MAX_INPUT_BYTES:
        raise error(too_large)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise error(
            f"{shown}: not a UTF-8 text file (byte 0x{raw[err.start]:02x} at offset {err.start}); "
            f"a {what} is {text_format} text"
        ) from err
    if "\x00" in text:
        raise error(f"{shown}: contains NUL bytes; a {what} is {text_format} text")
    return text


_WHERE = re.compile(r"\(at line (\d+), column (\d+)\)")
_TABLE = re.compile(r"\s*\[\[?\s*([^\[\]]+?)\s*\]\]?\s*(?:#.*)?$")
_TWICE = re.compile(r"Cannot declare \((.*)\) twice")


def _key_parts(text: str) -> list[str]:
    """``a."b c".d`` -> ``["a", "b c", "d"]`` (quoted parts kept whole)."""
    parts = re.findall(r'"(?:[^"\\]|\\.)*"|\'[^\']*\'|[^.\s]+', text)
    return [p[1:-1] if p[:1] in "\"'" else p for p in parts]


def _key_at(lines: list[str], index: int) -> tuple[str, str] | None:
    """``(dotted key, table)`` set on line ``index`` (0-based), or None."""
    line = lines[index]
    match = re.match(r"""\s*((?:"(?:[^"\\]|\\.)*"|'[^']*'|[^=#"'])+?)\s*=""", line)
    if not match:
        return None
    table = ""
    for above in reversed(lines[:index]):
        header = _TABLE.match(above)
        if header:
            table = ".".join(_key_parts(header.group(1)))
            break
    key = ".".join(_key_parts(match.group(1)))
    return (f"{table}.{key}" if table else key), table


def _explain(err: tomllib.TOMLDecodeError, text: str) -> str:
    """tomllib's message, with the key or table named when it is one set twice."""
    message = str(err)
    where = _WHERE.search(message)
    if where is None:
        return message
    line = int(where.group(1))
    lines = text.splitlines()
    twice = _TWICE.match(message)
    if twice:
        name = ".".join(
            part.strip().strip("'\"") for part in twice.group(1).split(",") if part.strip()
        )
        return f"the table [{name}] is given twice (line {line}); put its keys under one [{name}]"
    if message.startswith("Cannot overwrite a value") and 0 < line <= len(lines):
        found = _key_at(lines, line - 1)
        if found is not None:
            key, _ = found
            first = next(
                (i + 1 for i in range(line - 1) if (_key_at(lines, i) or ("", ""))[0] == key),
                None,
            )
            lines_text = f"lines {first} and {line}" if first else f"line {line}"
            return f"the key {key!r} is set twice ({lines_text}); keep one"
    return message


def parse_toml(text: str, path: str | os.PathLike, error: type[Exception], hint: str = "") -> dict:
    """``tomllib.loads(text)``; a syntax error raises ``error`` naming ``path``, the line and,
    for a key or table given twice, its name (``hint`` is added to other syntax errors)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        explained = _explain(err, text)
        more = hint if explained == str(err) else ""
        raise error(f"{path}: not valid TOML: {explained}{more}") from err
    except RecursionError:  # "a = [[[[..." within the size cap: deeper than Python parses
        raise error(
            f"{path}: not a design or route file: its lists or tables are nested too deeply "
            "(thousands of brackets)"
        ) from None
