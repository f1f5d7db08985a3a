"""Where force tables are kept: in memory and in a folder on disk.

The only module of :mod:`upsidedown.magnetics.finite` that reads or writes files or looks at
environment variables. A table is built once per magnet pair, grid and mesh (seconds of
Magpylib field evaluations for the default grid), written atomically to the cache folder and kept in
memory for the rest of the process. A cached file that cannot be read (truncated, not a NumPy
archive, wrong shape) is rebuilt, with a warning naming it.
"""

from __future__ import annotations

import logging
import os
import zipfile
from pathlib import Path

import numpy as np

from ...io.atomic import atomic_write
from ...progress import task
from .bodies import MagnetBody
from .table import ForceTable, TableSpec

__all__ = ["CACHE_VARIABLE", "cache_dir", "TableCache", "shared_cache", "save_table"]

log = logging.getLogger(__name__)

#: Environment variable naming the cache folder (else ``$XDG_CACHE_HOME/upsidedown``, else
#: ``~/.cache/upsidedown``).
CACHE_VARIABLE = "UPSIDEDOWN_CACHE"

#: What reading a damaged cache file raises: a truncated or foreign file, a bad archive,
#: values of the wrong shape.
_UNREADABLE = (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile)


def cache_dir() -> Path:
    """Disk cache of force tables: ``$UPSIDEDOWN_CACHE``, ``$XDG_CACHE_HOME/upsidedown`` or
    ``~/.cache/upsidedown``."""
    env = os.environ.get(CACHE_VARIABLE)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "upsidedown"


class TableCache:
    """Force tables in memory and in a folder on disk.

    Parameters
    ----------
    directory : path, optional
        The folder. Default: :func:`cache_dir`, looked up at every load (so that a changed
        environment variable takes effect).
    """

    def __init__(self, directory: str | os.PathLike | None = None):
        self.directory = None if directory is None else Path(directory)
        self._tables: dict[Path, ForceTable] = {}

    def folder(self) -> Path:
        """The folder tables are read from and written to."""
        return cache_dir() if self.directory is None else self.directory

    def path(self, master: MagnetBody, slave: MagnetBody, spec: TableSpec) -> Path:
        """The file holding the table of this pair, grid and mesh."""
        return self.folder() / f"force-table-{ForceTable.key(master, slave, spec)}.npz"

    def clear(self) -> None:
        """Forget the tables held in memory (the files stay)."""
        self._tables.clear()

    def load(self, master: MagnetBody, slave: MagnetBody, spec: TableSpec) -> ForceTable:
        """The table from memory, from the folder, or computed (and then written atomically)."""
        path = self.path(master, slave, spec)
        hit = self._tables.get(path)
        if hit is not None:
            return hit
        geometry = master.with_moment(1.0), slave.with_moment(1.0)
        table = self._read(path, geometry, spec)
        if table is None:
            log.info("computing the finite-magnet force table %s (once per magnet pair)", path)
            with task("finite-magnet force table (built once per magnet pair, then cached)"):
                table = ForceTable.build(*geometry, spec)
            save_table(path, table.values)
        self._tables[path] = table
        return table

    @staticmethod
    def _read(path: Path, geometry, spec: TableSpec) -> ForceTable | None:
        if not path.exists():
            return None
        try:
            # opened here, not by np.load: it leaves its file open when the archive is bad
            with path.open("rb") as fh, np.load(fh) as data:
                return ForceTable(*geometry, spec, data["values"])

        except _UNREADABLE as err:
            log.warning(
                "the cached force table %s is unreadable (%s: %s); rebuilding it",
                path,
                type(err).__name__,
                err,
            )
            return None


_SHARED = TableCache()


def shared_cache() -> TableCache:
    """The cache every finite-magnet model uses unless it is given another: one per process,
    in the folder of :func:`cache_dir`."""
    return _SHARED


def save_table(path: Path, values: np.ndarray) -> None:
    """Write a table to the cache: a temporary file renamed into place (readers never see a
    partial file), with the permissions :func:`open` would give it (not ``mkstemp``'s 0600:
    a cache folder shared by a group stays readable to it)."""
    try:
        with atomic_write(path, "wb") as fh:
            np.savez(fh, values=values)
    except OSError as err:  # a read-only cache only costs time
        log.warning("could not cache the force table at %s: %s", path, err)
