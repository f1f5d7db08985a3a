"""Safe output: a user's file is never lost or replaced silently.

The rule, for every command that writes (and every command added later)
-----------------------------------------------------------------------
1. **An existing output is refused** (a file, or a folder that is not empty) unless ``force``
   (``--force``) is given: :class:`~upsidedown.errors.OutputRefusedError`, exit status 2 on
   the command line, the message naming the path.
2. **``force`` replaces only what upsidedown may own**: a regular file, or a folder that
   upsidedown wrote (its :data:`FOLDER_MARKER` lists what it wrote) and to which nothing has
   been added since. A device, a fifo, a socket, a folder without the marker (``--out ~``)
   or with a file of yours added to it is refused, with ``force`` too.
3. **A symbolic link is written through**: the output replaces the file or folder the link
   points to and the link stays, as :func:`open` would write through it. The rules above apply
   to what it points to.
4. **An output appears complete or not at all**: it is written into a hidden temporary file or
   folder beside the target (``.NAME.1a2b3c4d.upsidedown-tmp``) and renamed into place in one
   step. An error, a full disk, Ctrl-C (SIGINT), SIGTERM or SIGHUP (the command line turns
   both into an exception) removes the temporary, and the folders made on the way to it, and
   leaves the target as it was.
5. **One writer per target**: from the check to the rename a command holds an exclusive lock
   on ``.NAME.upsidedown-lock`` beside the target (:func:`fcntl.flock`, released by the system
   if the process dies); a second command writing the same target is refused at once. Without
   ``force`` the final rename never replaces what appeared meanwhile (a hard link, which fails
   if the name is taken).
6. **Stale temporaries are removed, nothing else**: a process killed outright (SIGKILL, a power
   cut) leaves its temporary. The next writer in that folder removes it when its name is
   upsidedown's (``*.upsidedown-tmp``, ``*.upsidedown-old``; a folder must also hold
   :data:`FOLDER_MARKER`), no process holds its target's lock and it has not changed for
   :data:`STALE_AFTER_S` seconds; a lock file nobody holds, unchanged as long, goes too.

How a command writes (one function: :func:`claim_output`)
---------------------------------------------------------
::

    with claim_output(out, "folder", force=force, option="--out") as claim:
        results = compute(...)            # refused (exit 2) before any computing
        write_files_into(claim.temp)      # a folder; for "file": an empty file to write by name
    # here claim.temp has been renamed to out

``claim.discard()`` inside the block leaves the target as it was (nothing worth writing).
:func:`check_output` makes the same checks without claiming (to refuse before slow work that
runs before the claim). The command line wraps :func:`claim_output` in
:func:`upsidedown.cli.common.output`, which turns a refusal into exit status 2.

The library's single-file writers (:func:`atomic_write`, :func:`atomic_path`, used by
``write_design``, ``write_json``, ``studies.sweep_files.save``) follow rules 2 to 4 and replace
a regular file, as :func:`open` would; the commands claim their target first.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import stat
import threading
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import FolderExistsError, OutputRefusedError
from .targets import (
    FOLDER_MARKER,
    NO_HARD_LINKS,
    STALE_AFTER_S,
    Kind,
    Target,
    TargetLock,
    check_target,
    existing_ancestor,
    is_empty_folder,
    lstat_target,
    manifest,
    remove_stale,
    resolve_target,
    temp_name,
    write_marker,
)

__all__ = [
    "claim_output",
    "check_output",
    "Claim",
    "atomic_write",
    "atomic_path",
    "atomic_folder",
    "FOLDER_MARKER",
    "STALE_AFTER_S",
    "OutputRefusedError",
    "FolderExistsError",
    "signals_deferred",
]


def check_output(
    path: str | os.PathLike, kind: Kind, *, force: bool = False, option: str | None = "--out"
) -> Path:
    """Refuse an output that rules 1 to 3 forbid, or whose folder cannot be written, without
    claiming it; returns the path written (links resolved). Nothing is created.

    Raises :class:`~upsidedown.errors.OutputRefusedError` naming ``option`` and the path.
    """
    target = resolve_target(path, option)
    check_target(target, kind, force)
    folder, _ = existing_ancestor(target)
    if not os.access(folder, os.W_OK | os.X_OK):
        why = "Permission denied"
        with suppress(OSError):
            if os.statvfs(folder).f_flag & os.ST_RDONLY:
                why = "Read-only file system"
        raise OutputRefusedError(
            f"{target.shown}: cannot write in {folder} ({why})", str(target.given)
        )
    return target.path


# ---------------------------------------------------------------------------- temporaries


#: The signals that end a command (:mod:`upsidedown.cli.exits` turns each into an exception).
_ENDING_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)


@contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold Ctrl-C, SIGTERM and SIGHUP for the block: a signal that arrives meanwhile is
    handled when it ends, by the handler that was in place. For the steps that must not be
    cut in two by one: making a temporary and noting it for the clean-up, moving the output
    into place and forgetting the temporary, the clean-up itself (a signal between a ``mkdir``
    and the assignment of its name would leave the folder behind).

    The Python-level handlers are swapped for one that notes the signal (blocking the signal
    in this thread would not do: the system delivers it to any other thread, NumPy's
    included). Off the main thread, where handlers cannot be set, a plain block."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted: list[int] = []
    held: dict[int, Any] = {}
    for signum in _ENDING_SIGNALS:
        current = signal.getsignal(signum)
        if current is not None:  # None: a handler not set from Python; leave it alone
            held[signum] = signal.signal(signum, lambda number, frame: noted.append(number))
    try:
        yield
    finally:
        for signum, handler in held.items():
            signal.signal(signum, handler)
        for signum in dict.fromkeys(noted):  # each once, in the order they came
            signal.raise_signal(signum)


def _create_temp_file(target: Path, binary: bool = True, keep_suffix: bool = False):
    """Create a new temporary file beside ``target``; returns ``(fd, path)``.

    Made with mode 0666 minus the umask, as :func:`open` would make a new file (``mkstemp``
    would make it private, 0600, and the renamed file would stay so).
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    if binary:
        flags |= getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = temp_name(target, "tmp", keep_suffix)
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {target}")  # pragma: no cover


def _make_temp_folder(target: Path, role: str) -> Path:
    """A new folder beside ``target`` holding :data:`FOLDER_MARKER`, mode 0777 minus the umask."""
    for _ in range(100):
        tmp = temp_name(target, role)
        try:
            tmp.mkdir()
        except FileExistsError:
            continue
        write_marker(tmp, None)
        return tmp
    raise FileExistsError(f"no free temporary name beside {target}")  # pragma: no cover


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with suppress(FileNotFoundError):
            os.unlink(path)


def _replace(tmp: Path, path: Path) -> None:
    """Rename the finished ``tmp`` onto ``path``, keeping the permission bits of a file there
    (as writing into it with :func:`open` would); set last, so a read-only file does not stop
    a writer that reopens ``tmp`` by name."""
    with suppress(OSError):
        if path.is_file():
            os.chmod(tmp, stat.S_IMODE(os.stat(path).st_mode) & 0o777)
    os.replace(tmp, path)


def _commit_file(tmp: Path, target: Target, force: bool) -> None:
    if lstat_target(target) is None:
        try:
            os.link(tmp, target.path)  # fails if the name was taken meanwhile: no clobbering
        except FileExistsError:
            pass
        except OSError as err:
            if err.errno not in NO_HARD_LINKS:
                raise
            if lstat_target(target) is None:
                os.replace(tmp, target.path)
                return
        else:
            os.unlink(tmp)
            return
    check_target(target, "file", force)
    _replace(tmp, target.path)


def _commit_folder(tmp: Path, target: Target, force: bool) -> None:
    write_marker(tmp, manifest(tmp))
    st = lstat_target(target)
    if st is None or (stat.S_ISDIR(st.st_mode) and is_empty_folder(target.path)):
        try:
            os.rename(tmp, target.path)  # onto nothing or an empty folder; never a full one
            return
        except OSError as err:
            if err.errno not in (errno.ENOTEMPTY, errno.EEXIST, errno.ENOTDIR, errno.EISDIR):
                raise
    check_target(target, "folder", force)
    old = _make_temp_folder(target.path, "old")
    os.replace(target.path, old / target.path.name)
    try:
        os.rename(tmp, target.path)
    except BaseException:
        os.replace(old / target.path.name, target.path)
        raise
    shutil.rmtree(old, ignore_errors=True)


# ---------------------------------------------------------------------------- claims


@dataclass
class Claim:
    """A claimed output (:func:`claim_output`).

    Attributes
    ----------
    path : Path — the path written (absolute, symbolic links resolved).
    temp : Path — where to write: a folder (``"folder"``) or an empty file with the target's
        suffix (``"file"``), renamed to :attr:`path` when the block ends.
    kind : ``"file"`` or ``"folder"``.
    """

    path: Path
    temp: Path
    kind: Kind
    keep: bool = field(default=True, repr=False)

    def discard(self) -> None:
        """Write nothing: the temporary is removed and the target stays as it was."""
        self.keep = False


@contextmanager
def claim_output(
    path: str | os.PathLike,
    kind: Kind,
    *,
    force: bool = False,
    option: str | None = "--out",
) -> Iterator[Claim]:
    """Claim the output ``path`` (a ``"file"`` or a ``"folder"``), fill its temporary in the
    block, and move it into place when the block ends (the rule in the module docstring).

    On entry: the checks of rules 1 to 3 (:class:`~upsidedown.errors.OutputRefusedError`
    naming ``option`` and the path), the folders on the way made, the lock taken (rule 5), stale
    temporaries removed (rule 6) and the temporary made. On leaving normally: the temporary is
    renamed onto the target (refused if something this rule may not replace appeared
    meanwhile). On any exception, Ctrl-C included: the temporary and the folders made for it
    are removed and the exception goes on.
    """
    target = resolve_target(path, option)
    check_target(target, kind, force)
    _, missing = existing_ancestor(target)
    made: list[Path] = []
    lock = TargetLock(target)
    tmp: Path | None = None
    try:
        for folder in missing:
            try:
                with signals_deferred():  # made and noted, or neither
                    folder.mkdir()
                    made.append(folder)
            except FileExistsError:
                continue
            except OSError as err:
                raise OutputRefusedError(
                    f"{target.shown}: cannot make the folder {folder} ({err.strerror or err})",
                    str(target.given),
                ) from None
        lock.acquire()
        check_target(target, kind, force)  # again: a writer before us may just have finished
        remove_stale(target.path.parent, lock.path)
        with signals_deferred():  # the temporary made and noted for the clean-up, or neither
            if kind == "folder":
                tmp = _make_temp_folder(target.path, "tmp")
            else:
                fd, tmp = _create_temp_file(target.path, keep_suffix=True)
                os.close(fd)
        claim = Claim(target.path, tmp, kind)
        yield claim
        if claim.keep:
            with signals_deferred():  # moved into place and forgotten, or neither
                (_commit_folder if kind == "folder" else _commit_file)(tmp, target, force)
                tmp = None
                made = []
    finally:
        with signals_deferred():  # a second signal does not cut the clean-up short
            if tmp is not None:
                _remove(tmp)
            lock.release()
            for folder in reversed(made):
                with suppress(OSError):
                    folder.rmdir()  # only if still empty


@contextmanager
def atomic_folder(path: str | os.PathLike, force: bool = False) -> Iterator[Path]:
    """Fill a temporary folder, then move it to ``path`` in one rename: :func:`claim_output`
    for a folder, yielding the temporary folder."""
    with claim_output(path, "folder", force=force, option=None) as claim:
        yield claim.temp


def _libraryresolve_target(path: str | os.PathLike) -> Path:
    """The file a library writer replaces: links resolved, refused unless it is missing or a
    regular file (rule 2); its folder is made if needed."""
    target = resolve_target(path, None)
    check_target(target, "file", force=True)
    target.path.parent.mkdir(parents=True, exist_ok=True)
    return target.path


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to (by name); renamed into place at the end.

    For writers that need a file name rather than a handle (NetCDF, NumPy, Matplotlib). The
    file exists (empty) when the block starts, with the permissions :func:`open` would give
    ``path``, and its name ends in ``path``'s suffix. An exception (or Ctrl-C) inside the block
    removes it and leaves ``path`` as it was. A link is written through; a device or a folder
    at ``path`` is refused (:class:`~upsidedown.errors.OutputRefusedError`).
    """
    target = _libraryresolve_target(path)
    tmp: Path | None = None
    try:
        with signals_deferred():  # made and noted for the clean-up, or neither
            fd, tmp = _create_temp_file(target, keep_suffix=True)
            os.close(fd)
        yield tmp
        with signals_deferred():
            _replace(tmp, target)
            tmp = None
    except BaseException:
        with signals_deferred(), suppress(FileNotFoundError):
            if tmp is not None:
                os.unlink(tmp)
        raise


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w") -> Iterator[Any]:
    """Write to a temporary file beside ``path``, then rename it into place.

    The file gets the permissions :func:`open` would give it (0666 minus the umask for a new
    file; an existing file's own). An exception (or Ctrl-C) inside the block leaves ``path``
    as it was. A link is written through; a device or a folder at ``path`` is refused.
    """
    if mode not in ("w", "wb", "wt"):
        raise ValueError(f"atomic_write mode must be 'w' or 'wb', got {mode!r}")
    target = _libraryresolve_target(path)
    binary = "b" in mode
    tmp: Path | None = None
    try:
        with signals_deferred():  # made and noted for the clean-up, or neither
            fd, tmp = _create_temp_file(target, binary)
        encoding = None if binary else "utf-8"  # design files are UTF-8 whatever the locale
        with os.fdopen(fd, mode, encoding=encoding) as handle:
            yield handle
        with signals_deferred():
            _replace(tmp, target)
            tmp = None
    except BaseException:
        with signals_deferred(), suppress(FileNotFoundError):
            if tmp is not None:
                os.unlink(tmp)
        raise
