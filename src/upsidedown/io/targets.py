"""Output targets: what may be written where, the one-writer lock and stale temporaries.

The checks behind the rule of :mod:`upsidedown.io.atomic` (rules 1 to 3, 5 and 6 there):
:func:`check_target` refuses what may not be replaced, :class:`TargetLock` keeps a second
writer off a target, :func:`remove_stale` removes what an interrupted upsidedown left behind.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import re
import secrets
import shutil
import stat
import time
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from ..errors import FolderExistsError, OutputRefusedError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: an exclusive create stands in for the lock
    fcntl = None

__all__ = [
    "FOLDER_MARKER",
    "STALE_AFTER_S",
    "NO_HARD_LINKS",
    "Kind",
    "Target",
    "resolve_target",
    "lstat_target",
    "check_target",
    "existing_ancestor",
    "is_empty_folder",
    "temp_name",
    "write_marker",
    "manifest",
    "TargetLock",
    "remove_stale",
]

#: Written into every folder upsidedown writes; lists what it wrote (``--force`` checks it).
FOLDER_MARKER = ".upsidedown-output"

#: A temporary of upsidedown's unchanged this long (s), whose target no process is writing,
#: is stale: the next writer in its folder removes it.
STALE_AFTER_S = 15 * 60

Kind = Literal["file", "folder"]

_TAG = "upsidedown"
#: Temporaries' names: ``.SHORT.1a2b3c4d.upsidedown-tmp[.suffix]`` (``-old``: a replaced folder).
_TEMP = re.compile(r"\.(?P<short>.+)\.[0-9a-f]{8}\." + _TAG + r"-(?:tmp|old)(?:\.[^.]{1,16})?",
                   re.S)  # fmt: skip
#: Lock files: ``.SHORT.upsidedown-lock``.
_LOCK = re.compile(r"\..+\." + _TAG + r"-lock", re.S)
#: Temporary folders of upsidedown before the lock (recognised by the marker inside).
_LEGACY_TEMP = re.compile(r"\..+\.[0-9a-f]{8}\.(?:tmp|old)", re.S)

_WHAT_IT_IS = (
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a named pipe (fifo)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISLNK, "a symbolic link that cannot be resolved (a loop?)"),
)

#: ``link()`` cannot make hard links on this file system: fall back to a checked rename.
NO_HARD_LINKS = frozenset(
    getattr(errno, name)
    for name in ("EPERM", "ENOTSUP", "EOPNOTSUPP", "EXDEV", "EMLINK", "ENOSYS", "EACCES")
    if hasattr(errno, name)
)


# ---------------------------------------------------------------------------- names


def _short(name: str) -> str:
    """``name``, or for a long one its first 80 bytes and a hash: temporaries' names fit the
    file system's limit (255 bytes) whatever the target's name."""
    raw = os.fsencode(name)
    if len(raw) <= 100:
        return name
    digest = hashlib.sha1(raw).hexdigest()[:8]
    return os.fsdecode(raw[:80]).encode("utf-8", "ignore").decode("utf-8", "ignore") + "~" + digest


def temp_name(target: Path, role: str, keep_suffix: bool = False) -> Path:
    """A new hidden name beside ``target`` (random, unlikely taken); ``keep_suffix``: it ends in
    the target's suffix, for writers that choose the format by the name (``.nc``, ``.npz``)."""
    suffix = target.suffix if keep_suffix and 1 < len(target.suffix) <= 17 else ""
    return target.parent / f".{_short(target.name)}.{secrets.token_hex(4)}.{_TAG}-{role}{suffix}"


def _lock_name(target: Path) -> Path:
    return target.parent / f".{_short(target.name)}.{_TAG}-lock"


# ---------------------------------------------------------------------------- targets


@dataclass(frozen=True)
class Target:
    """An output path: as given, and the absolute path written (symbolic links resolved)."""

    given: Path
    path: Path
    option: str | None

    @property
    def shown(self) -> str:
        """The path as the user typed it, with the option (``--out report``) and, for a link,
        what it points to."""
        text = f"{self.option} {self.given}" if self.option else str(self.given)
        if self.path != Path(os.path.abspath(self.given)):
            text += f" (a link to {self.path})"
        return text


def resolve_target(path: str | os.PathLike, option: str | None) -> Target:
    """The :class:`Target` of ``path`` (resolved through links), refusing an empty path or the root
    folder; ``option`` names it in messages.
    """
    given = Path(path)
    if str(path) == "":
        raise OutputRefusedError(f"{option or 'output'}: the path is empty", "")
    resolved = Path(os.path.realpath(given))
    if resolved.parent == resolved:
        raise OutputRefusedError(f"{option or 'output'} {given}: cannot replace the root folder")
    return Target(given, resolved, option)


def lstat_target(target: Target) -> os.stat_result | None:
    """The target's own ``os.lstat`` (a link not followed), None when nothing is there; a path that
    cannot be looked at is refused.
    """
    try:
        return os.lstat(target.path)
    except (FileNotFoundError, NotADirectoryError):  # a file on the way: existing_ancestor
        return None
    except OSError as err:  # too long a name, a loop, no permission to look
        raise OutputRefusedError(
            f"{target.shown}: cannot write there ({err.strerror or err})", str(target.given)
        ) from None


def manifest(folder: Path) -> list[str]:
    """Every file and folder inside ``folder``, as relative POSIX paths (links not followed)."""
    out = []
    for root, dirs, files in os.walk(folder):
        rel = Path(root).relative_to(folder)
        out.extend((rel / name).as_posix() for name in [*dirs, *files])
    return sorted(x for x in out if x != FOLDER_MARKER)


def write_marker(folder: Path, entries: list[str] | None) -> None:
    """Write the marker file that says the command line wrote ``folder`` (``entries``: what it
    holds, None while incomplete).
    """
    note = {"written_by": _TAG, "note": "upsidedown --force may replace this folder",
            "complete": entries is not None, "entries": entries or []}  # fmt: skip
    with open(folder / FOLDER_MARKER, "w", encoding="utf-8") as fh:
        json.dump(note, fh, indent=1)
        fh.write("\n")


def _not_ours(folder: Path) -> str | None:
    """Why ``--force`` may not replace ``folder`` (None: upsidedown wrote all of it)."""
    marker = folder / FOLDER_MARKER
    if not marker.is_file():
        return f"it was not written by upsidedown (no {FOLDER_MARKER} in it)"
    try:
        note = json.loads(marker.read_text("utf-8"))
    except (OSError, ValueError):  # the plain-text marker of earlier versions: trusted as is
        return None
    if not isinstance(note, dict) or not isinstance(note.get("entries"), list):
        return None
    added = sorted(set(manifest(folder)) - set(note["entries"]))
    if added:
        shown = ", ".join(added[:3]) + (f" and {len(added) - 3} more" if len(added) > 3 else "")
        return f"it holds {shown}, which upsidedown did not write (move it out first)"
    return None


def is_empty_folder(path: Path) -> bool:
    """Whether the folder ``path`` holds nothing (OSError if it cannot be listed)."""
    with os.scandir(path) as entries:
        return not any(True for _ in entries)


def _holds_cwd(path: Path) -> bool:
    try:
        cwd = Path(os.path.realpath(os.getcwd()))
    except OSError:
        return False
    return path == cwd or path in cwd.parents


def check_target(target: Target, kind: Kind, force: bool) -> None:
    """Refuse (:class:`OutputRefusedError`) what rules 1 to 3 do not allow to write."""
    st = lstat_target(target)
    if st is None:
        return
    where, given = target.shown, str(target.given)
    if stat.S_ISDIR(st.st_mode):
        if kind == "file":
            raise OutputRefusedError(f"{where}: is a folder; give a file name", given)
        try:
            empty = is_empty_folder(target.path)
        except OSError as err:
            message = f"{where}: cannot look inside ({err.strerror})"
            raise OutputRefusedError(message, given) from None
        if _holds_cwd(target.path):
            raise OutputRefusedError(
                f"{where}: is the current folder (or holds it); give a new folder name", given
            )
        if empty:
            return
        if not force:
            raise FolderExistsError(
                f"{where} exists and is not empty; use --force to replace it, or give another "
                "folder", given
            )  # fmt: skip
        why = _not_ours(target.path)
        if why:
            raise FolderExistsError(
                f"{where} is not empty and {why}; not replacing it even with --force: give "
                "another folder", given
            )  # fmt: skip
        return
    if stat.S_ISREG(st.st_mode):
        if kind == "folder":
            raise OutputRefusedError(
                f"{where}: is a file, not a folder; give a folder to write into", given
            )
        if not force:
            raise OutputRefusedError(f"{where} exists; use --force to replace it", given)
        return
    what = next((words for test, words in _WHAT_IT_IS if test(st.st_mode)), "not a regular file")
    raise OutputRefusedError(
        f"{where}: is {what}; upsidedown writes only regular files and folders and replaces "
        "nothing else, even with --force", given
    )  # fmt: skip


def existing_ancestor(target: Target) -> tuple[Path, list[Path]]:
    """The nearest existing folder on the way to the target and the folders missing below it."""
    missing: list[Path] = []
    folder = target.path.parent
    while True:
        try:
            st = os.stat(folder)
        except (FileNotFoundError, NotADirectoryError):
            missing.append(folder)
            folder = folder.parent
            continue
        except OSError as err:
            raise OutputRefusedError(
                f"{target.shown}: cannot write there ({err.strerror or err})", str(target.given)
            ) from None
        if not stat.S_ISDIR(st.st_mode):
            raise OutputRefusedError(
                f"{target.shown}: cannot write there: {folder} is a file, not a folder",
                str(target.given),
            )
        return folder, missing[::-1]


# ---------------------------------------------------------------------------- the lock


class TargetLock:
    """The exclusive lock of one target (rule 5), on ``.NAME.upsidedown-lock`` beside it."""

    def __init__(self, target: Target):
        self.target = target
        self.path = _lock_name(target.path)
        self.fd: int | None = None

    def acquire(self) -> None:
        for _ in range(20):
            try:
                flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0)
                if fcntl is None:  # pragma: no cover
                    flags |= os.O_EXCL
                fd = os.open(self.path, flags, 0o666)
            except FileExistsError:  # pragma: no cover - the non-POSIX stand-in
                self._busy(None)
            except OSError as err:
                raise OutputRefusedError(
                    f"{self.target.shown}: cannot write in {self.path.parent} "
                    f"({err.strerror or err})", str(self.target.given)
                ) from None  # fmt: skip
            if fcntl is not None:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except OSError:
                    holder = _read_pid(fd)
                    os.close(fd)
                    self._busy(holder)
                # the holder before us may have removed the file after we opened it
                try:
                    now = os.stat(self.path)
                    mine = os.fstat(fd)
                    same = (now.st_dev, now.st_ino) == (mine.st_dev, mine.st_ino)
                except FileNotFoundError:
                    same = False
                if not same:
                    os.close(fd)
                    continue
            self.fd = fd
            with suppress(OSError):
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
            return
        self._busy(None)  # pragma: no cover - the lock file changed 20 times meanwhile

    def _busy(self, pid: int | None) -> None:
        who = "another upsidedown" + (f" (process {pid})" if pid else "")
        raise OutputRefusedError(
            f"{self.target.shown}: {who} is writing it right now; wait until it is done, or "
            "give another name", str(self.target.given)
        )  # fmt: skip

    def release(self) -> None:
        if self.fd is None:
            return
        with suppress(OSError):
            os.unlink(self.path)
        os.close(self.fd)
        self.fd = None


def _read_pid(fd: int) -> int | None:
    with suppress(OSError, ValueError):
        return int(os.pread(fd, 32, 0).split()[0])
    return None


def _writer_active(lock: Path) -> bool:
    """Whether a process holds the lock file ``lock`` (False when there is none)."""
    if fcntl is None:  # pragma: no cover
        return lock.exists()
    try:
        fd = os.open(lock, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0))
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except OSError:
        return True
    finally:
        os.close(fd)
    return False


def remove_stale(folder: Path, own_lock: Path) -> list[Path]:
    """Remove the stale temporaries of upsidedown in ``folder`` (rule 6); returns them."""
    removed = []
    now = time.time()
    try:
        with os.scandir(folder) as found:
            entries = list(found)
    except OSError:
        return removed
    for entry in entries:
        if _LOCK.fullmatch(entry.name) and Path(entry.path) != own_lock:
            _remove_stale_lock(Path(entry.path), now)
            continue
        match = _TEMP.fullmatch(entry.name)
        legacy = match is None and _LEGACY_TEMP.fullmatch(entry.name) is not None
        if match is None and not legacy:
            continue
        try:
            st = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if now - st.st_mtime < STALE_AFTER_S:
            continue
        path = Path(entry.path)
        if stat.S_ISDIR(st.st_mode):
            inner = [path / FOLDER_MARKER, *(p / FOLDER_MARKER for p in _subfolders(path))]
            if not any(p.is_file() for p in inner):
                continue
        elif not (stat.S_ISREG(st.st_mode) and match is not None):
            continue
        if match is not None:
            lock = folder / f".{match['short']}.{_TAG}-lock"
            if lock != own_lock and _writer_active(lock):
                continue
        if stat.S_ISDIR(st.st_mode):
            shutil.rmtree(path, ignore_errors=True)
        else:
            with suppress(OSError):
                os.unlink(path)
        removed.append(path)
    if removed:
        import logging

        logging.getLogger(__name__).warning(
            "removed %d stale temporar%s of an interrupted upsidedown: %s",
            len(removed),
            "y" if len(removed) == 1 else "ies",
            ", ".join(str(p) for p in removed),
        )
    return removed


def _remove_stale_lock(lock: Path, now: float) -> None:
    """Remove a lock file nobody holds that has not changed for :data:`STALE_AFTER_S`: taken
    first (so no writer holds it), checked to be the file at that name, then unlinked; a
    writer that opened it meanwhile sees the name gone and takes a new one (:class:`TargetLock`)."""
    if fcntl is None:  # pragma: no cover
        return
    try:
        fd = os.open(lock, os.O_RDWR | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return
    try:
        mine = os.fstat(fd)
        if not stat.S_ISREG(mine.st_mode) or now - mine.st_mtime < STALE_AFTER_S:
            return
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        now_there = os.stat(lock)
        if (now_there.st_dev, now_there.st_ino) == (mine.st_dev, mine.st_ino):
            os.unlink(lock)
    except OSError:
        return
    finally:
        os.close(fd)


def _subfolders(path: Path) -> list[Path]:
    with suppress(OSError), os.scandir(path) as found:
        return [Path(e.path) for e in found if e.is_dir(follow_symlinks=False)]
    return []
