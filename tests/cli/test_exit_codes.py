"""Exit statuses: the reference's table is the code's, and 1 means "a design condition fails".

The code's statuses are :class:`upsidedown.cli.exits.ExitCode`; each way out is checked where
it happens (bad input in ``test_cli_errors``, signals and a closed pipe in
``test_safe_output_processes``); here: the table, the internal error and who may exit 1.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

import _upsidedown_entry
import upsidedown.cli
from upsidedown.cli import EXIT_CODES, main
from upsidedown.cli.exits import MEANINGS, ExitCode

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "src" / "upsidedown" / "cli"


def test_the_reference_lists_every_exit_status_of_the_code():
    """The command line reference (generated from ``upsidedown.cli.EXIT_CODES``) lists every
    :class:`ExitCode` with its meaning."""
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    refgen = pytest.importorskip("refgen")
    text = " ".join(refgen.cli_reference().split())
    assert {int(code): MEANINGS[code] for code in ExitCode} == EXIT_CODES
    for code in ExitCode:
        assert f"* - ``{int(code)}`` - {refgen.escape(MEANINGS[code])}" in text, code


def test_the_entry_point_and_the_command_line_agree_on_ctrl_c():
    assert _upsidedown_entry.EXIT_INTERRUPTED == ExitCode.INTERRUPTED == 130


def _exits_with(tree: ast.AST) -> list[tuple[str, object]]:
    """(enclosing function, value) of every ``typer.Exit(value)`` / ``Exit(value)`` call."""
    found = []
    for func in ast.walk(tree):
        if not isinstance(func, ast.FunctionDef):
            continue
        for node in ast.walk(func):
            if (
                isinstance(node, ast.Call)
                and getattr(node.func, "attr", getattr(node.func, "id", None)) == "Exit"
            ):
                value = node.args[0] if node.args else ast.Constant(0)  # Exit() is 0
                shown = value.value if isinstance(value, ast.Constant) else ast.unparse(value)
                found.append((func.name, shown))
    return found


def test_only_check_design_and_calibrate_exit_1():
    """Exit status 1 means a result fails (a design condition, calibrate's fit), and nothing
    else; every other status a command sets itself is a named :class:`ExitCode`."""
    exits = [
        (path.name, func, value)
        for path in sorted(CLI.glob("*.py"))
        for func, value in _exits_with(ast.parse(path.read_text("utf-8")))
    ]
    ones = sorted(e for e in exits if e[2] in (1, "ExitCode.FAILS", "EXIT_FAILS"))
    assert ones == [
        ("calibrate.py", "calibrate", "ExitCode.FAILS"),
        ("check.py", "check", 1),
        ("studies.py", "design_command", 1),
    ]
    others = [e for e in exits if e not in ones]
    assert others and all(v == 0 or str(v).startswith("ExitCode.") for _, _, v in others), others


def test_an_internal_error_has_its_own_status(capsys, monkeypatch):
    def bug(*args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(upsidedown.cli.basic.analysis, "operating_point", bug)
    monkeypatch.delenv("UPSIDEDOWN_DEBUG", raising=False)
    assert main(["point"]) == ExitCode.INTERNAL_ERROR == 70
    assert "internal error: ZeroDivisionError: a bug" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "code"),
    [(["--help"], 0), ([], 2), (["check"], 1), (["point", "--t", "3"], 2)],
)
def test_statuses_of_ordinary_commands(capsys, args, code):
    assert main(args) == code


def test_the_documented_numbers_of_outputs_inputs_and_progress_are_the_code_s():
    """docs/howto/your-files.md: stale temporaries after 15 minutes, inputs of at most 1 MB, a
    bar after a second: the constants behind them."""
    from upsidedown.cli.progress import SHOW_AFTER_S
    from upsidedown.io import STALE_AFTER_S
    from upsidedown.io.inputs import MAX_INPUT_BYTES

    text = " ".join((ROOT / "docs" / "howto" / "your-files.md").read_text("utf-8").split())
    minutes = int(re.search(r"have not changed for (\d+) minutes", text).group(1))
    assert minutes * 60 == STALE_AFTER_S
    megabytes = int(re.search(r"regular UTF-8 file of at most (\d+) MB", text).group(1))
    assert megabytes * 1_000_000 == MAX_INPUT_BYTES
    assert "once it has run for a second" in text and SHOW_AFTER_S == 1.0
