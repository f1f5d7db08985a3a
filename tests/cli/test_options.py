"""The command line's shared options are defined once (``upsidedown.cli.options``) and the
ranges of the quantities typed come from the registry (``upsidedown.quantities``)."""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import pytest

from upsidedown.cli import main
from upsidedown.quantities import INPUTS

CLI = Path(__file__).resolve().parents[2] / "src" / "upsidedown" / "cli"

#: Options several commands share: each is defined in ``cli/options.py`` only.
SHARED = {
    "--design", "--json", "--magnet-model", "--force", "--out", "--t", "--theta", "--gamma",
    "--travel", "--park-offset", "--surface", "--rho", "--face", "--seed", "--resolution",
}  # fmt: skip
#: Commands whose option of a shared name means something else (and says so in its help).
OWN_MEANING = {("check.py", "--design"), ("calibrate.py", "--magnet-model")}


def run(capsys, *args) -> tuple[int, str]:
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, " ".join((out + err).replace("│", " ").split())


def _options_defined(path: Path) -> list[str]:
    """The flags of every ``typer.Option(...)`` written in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "Option":
            found += [a.value for a in node.args if isinstance(a, ast.Constant)
                      and isinstance(a.value, str) and a.value.startswith("--")]  # fmt: skip
    return found


def test_shared_options_are_defined_once():
    defined = {
        (path.name, flag)
        for path in CLI.glob("*.py")
        if path.name != "options.py"
        for flag in _options_defined(path)
        if flag in SHARED
    }
    assert defined == OWN_MEANING
    assert set(_options_defined(CLI / "options.py")) >= SHARED


@pytest.mark.parametrize(("name", "option"), [("theta", "--theta"), ("gamma", "--gamma")])
def test_angle_ranges_come_from_the_registry(capsys, monkeypatch, name, option):
    """Narrow the registry's range: the command line follows it (it typed its own before)."""
    narrower = dataclasses.replace(INPUTS[name], low=math.radians(-40), high=math.radians(45))
    monkeypatch.setitem(INPUTS, name, narrower)
    status, text = run(capsys, "point", option, "50")
    assert status == 2 and f"{option}: '50' is out of range [-40, 45] degrees" in text
    assert run(capsys, "point", option, "44", "--json")[0] == 0


def test_length_ranges_come_from_the_registry(capsys, monkeypatch):
    narrower = dataclasses.replace(INPUTS["travel"], high=0.05)
    monkeypatch.setitem(INPUTS, "travel", narrower)
    status, text = run(capsys, "point", "--gamma", "10", "--travel", "60mm")
    assert status == 2 and "--travel: travel must be <= 50 mm, got 60 mm" in text


def test_the_help_gives_the_registry_ranges(capsys):
    status, text = run(capsys, "point", "--help")
    assert status == 0 and "[-180, 180]" in text and "[-89, 89]" in text


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["point", "--face", "inside", "--surface", "cylinder"], "--face: expected 'concave'"),
        (["climb", "--face", "inside"], "--face: expected 'concave'"),
        (["experiment", "slip", "--face", "inside"], "--face: expected 'concave'"),
        (["sweep", "--over", "t=1mm:2mm:2", "--out", "s.nc", "--face", "x", "--surface",
          "cylinder"], "--face: expected 'concave'"),
        (["point", "--surface", "sphere"], "--surface: expected 'flat' or 'cylinder'"),
        (["sweep", "--over", "t=1mm:2mm:2", "--out", "s.nc", "--surface", "sphere"],
         "--surface: expected 'flat' or 'cylinder'"),
        (["point", "--rho", "0.3"], "--rho and --face apply to --surface cylinder only"),
        (["sweep", "--over", "t=1mm:2mm:2", "--out", "s.nc", "--rho", "0.3"],
         "--rho and --face apply to --surface cylinder only"),
        (["climb", "--rho", "-30cm"], "--rho: must be > 0, got '-30cm'"),
        (["experiment", "slip", "--rho", "1e9"], "more than the plausible"),
    ],
)  # fmt: skip
def test_one_parser_one_message_in_every_command(capsys, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    status, text = run(capsys, *args)
    assert status == 2 and words in text, text
    assert list(tmp_path.iterdir()) == []
