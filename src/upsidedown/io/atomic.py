"""Atomic output: a file or folder appears complete or not at all.

Writers fill a temporary file or folder beside the target and rename it into place; an
exception or Ctrl-C leaves the target as it was.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

from ..errors import FolderExistsError

__all__ = [
    "atomic_write",
    "atomic_path",
    "atomic_folder",
    "check_output_folder",
    "FolderExistsError",
    "FOLDER_MARKER",
]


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
