"""Fixtures shared by the whole suite: the prototype, the command line, finite-magnet tables.

Finite-magnet force tables are built with Magpylib; the full grid takes seconds, so tests
use :data:`COARSE_TABLE` (built in well under a second) where the table's accuracy is not what
they check, in a temporary cache folder, never the user's.
"""

from __future__ import annotations

import shutil

import pytest
from typer.testing import CliRunner

from upsidedown.cli import app
from upsidedown.cli.common import Settings
from upsidedown.design import prototype
from upsidedown.magnetics.finite import CACHE_VARIABLE, TableCache, TableSpec

#: A force-table grid that builds in well under a second: the wiring, not the accuracy.
COARSE_TABLE = TableSpec(n_psi=9, n_w=6, n_delta=5, mesh_level=1)


@pytest.fixture
def robot():
    """The paper's prototype design."""
    return prototype()


@pytest.fixture(scope="session")
def coarse_table() -> TableSpec:
    """:data:`COARSE_TABLE`."""
    return COARSE_TABLE


@pytest.fixture(scope="session")
def cache_folder(tmp_path_factory):
    """A temporary folder for force tables, shared by the session."""
    return tmp_path_factory.mktemp("force-tables")


@pytest.fixture
def table_cache(cache_folder) -> TableCache:
    """A :class:`TableCache` in :func:`cache_folder` (tables kept in its own memory)."""
    return TableCache(cache_folder)


@pytest.fixture
def shared_cache_folder(monkeypatch, cache_folder):
    """The process's shared cache (the command line's) points to :func:`cache_folder`."""
    monkeypatch.setenv(CACHE_VARIABLE, str(cache_folder))
    return cache_folder


class Cli:
    """Runs the command line in-process (Typer's runner) with the given table grid."""

    def __init__(self, table_spec: TableSpec | None = None):
        self.table_spec = table_spec

    def __call__(self, *args: str, table_spec: TableSpec | None = None):
        """``upsidedown ARGS``: the result has ``exit_code``, ``output`` and ``stdout``."""
        spec = self.table_spec if table_spec is None else table_spec
        return CliRunner().invoke(app, [str(a) for a in args], obj=Settings(table_spec=spec))


@pytest.fixture
def cli(shared_cache_folder) -> Cli:
    """``cli("point", "--json")``: the command line on :data:`COARSE_TABLE` (finite magnets),
    with its force tables in the temporary cache folder."""
    return Cli(COARSE_TABLE)


@pytest.fixture
def make_cli():
    """``make_cli(spec)``: a :class:`Cli` on the table grid ``spec`` (the caller sets the cache
    folder)."""
    return Cli


@pytest.fixture
def run_main(capsys):
    """``run_main("point", "--t", "3")`` -> ``(status, text)``: the real entry point
    (:func:`upsidedown.cli.main`) in-process; ``text`` is stdout and stderr as one line of
    words (Rich panels unwrapped). Fails the test on a traceback or an internal error."""
    from upsidedown.cli import main

    def run(*args) -> tuple[int, str]:
        status = main([str(a) for a in args])
        out, err = capsys.readouterr()
        assert "Traceback" not in out + err and "internal error" not in out + err
        return status, " ".join((out + err).replace("│", " ").split())

    return run


def _never(*args, **kwargs):
    raise AssertionError("must be refused before this is computed")


@pytest.fixture
def never():
    """A stand-in for a long computation that fails the test if it is reached: a refusal
    must come before any computing."""
    return _never


#: The names the system's Chromium goes by (never a downloaded browser).
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")


def chromium_path() -> str | None:
    """The system's Chromium (the first of :data:`CHROMIUM_NAMES` on ``PATH``), or None."""
    return next((path for name in CHROMIUM_NAMES if (path := shutil.which(name))), None)


@pytest.fixture(scope="session")
def chromium() -> str:
    """The path of the system's Chromium; the test is skipped on a machine without one."""
    path = chromium_path()
    if path is None:
        pytest.skip("no Chromium on this machine (apt-get install chromium): the test needs one")
    return path
