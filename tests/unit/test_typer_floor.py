"""The Typer floor: the command line needs a Typer that brings its own Click (Typer 0.26).

Run once by hand, each in a fresh environment with pip's own resolution of the other packages,
on ``tests/cli/test_cli_errors.py``, ``test_exit_codes.py``, ``test_options.py``,
``test_cli_basic.py`` and ``test_safe_output.py``: Typer 0.26.0 (its own Click) passes;
Typer 0.16.0 to 0.24.0 take the separately installed Click, and with today's (8.5.1) fail at
import ("'click.utils.get_binary_stream' is deprecated"); Typer 0.12.0 with Click 8.5.1 answers
every command with its ``--version`` (``upsidedown point --t 3`` printed "upsidedown 0.1.0",
exit 0); Typer 0.16.0 with Click 8.1.7 shows the help for no arguments with exit 0, not the
documented 2. Here: the floor in pyproject.toml is that version, and the installed Typer is at
least that and has its own Click, whose exception class is the one the entry point catches.
"""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FLOOR = (0, 26)


def _version(text: str) -> tuple[int, ...]:
    return tuple(int(p) for p in re.findall(r"\d+", text)[:2])


def test_pyproject_floor_is_the_typer_that_brings_its_own_click():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    [spec] = [d for d in project["dependencies"] if re.match(r"typer\b", d)]
    assert _version(spec.split(">=", 1)[1]) == FLOOR
    assert _version(metadata.version("typer")) >= FLOOR


def test_the_entry_point_catches_the_click_errors_typer_raises():
    from typer._click.exceptions import ClickException

    from upsidedown.cli import common

    assert common.ClickException is ClickException
