"""Quick commands import only what they use: SciPy, xarray, pandas, Matplotlib and Magpylib are
imported where they are needed, not when the package or the command line starts; a signal
that lands during such a late import is still the signal.

Each check runs in a fresh interpreter (a subprocess) and reads its ``sys.modules``; nothing
here is timed (``benchmarks/startup_bench.py`` shows the start-up times)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import pytest

from upsidedown import analysis
from upsidedown.cli.exits import Terminated

#: Heavy packages a quick command must not import.
HEAVY = ("scipy", "scipy.optimize", "xarray", "pandas", "matplotlib", "magpylib", "dask")

PROBE = """
import contextlib, io, json, sys
{setup}
print(json.dumps(sorted(m for m in {heavy!r} if m in sys.modules)))
"""

RUN_COMMAND = """
from upsidedown.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    status = main({args!r})
assert status == 0, status
"""


def imported_heavy(setup: str) -> list[str]:
    out = subprocess.run(
        [sys.executable, "-c", PROBE.format(setup=setup, heavy=HEAVY)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("module", ["upsidedown", "upsidedown.cli"])
def test_importing_imports_no_heavy_package(module):
    assert imported_heavy(f"import {module}") == []


@pytest.mark.parametrize(
    "args",
    [
        ["point"],
        ["point", "--json"],
        ["point", "--theta", "0", "--surface", "cylinder", "--rho", "0.3"],
        ["--version"],
    ],
)
def test_quick_command_imports_no_heavy_package(args):
    assert imported_heavy(RUN_COMMAND.format(args=args)) == []


def test_the_probe_sees_a_heavy_import():
    # the check can fail: a command that draws imports Matplotlib, and the probe says so
    assert "matplotlib" in imported_heavy("import matplotlib.pyplot")


@pytest.mark.parametrize(
    ("raised", "status", "words"),
    [
        (Terminated(signal.SIGTERM), 143, "terminated (SIGTERM)"),
        (KeyboardInterrupt(), 130, "interrupted"),
    ],
    ids=["SIGTERM", "Ctrl-C"],
)
def test_a_signal_during_a_lazy_import_is_the_signal(run_main, monkeypatch, raised, status, words):
    # A signal that lands while an imported module makes a class reaches the command line as
    # Python 3.11's RuntimeError("Error calling __set_name__ ...") wrapping it: still the
    # signal's exit status and message, not an internal error.
    class Field:
        def __set_name__(self, owner, name):
            raise raised

    def importing(*args, **kwargs):
        type("ReportContext", (), {"figures": Field()})

    monkeypatch.setattr(analysis, "operating_point", importing)
    code, text = run_main("point")
    assert code == status and words in text
