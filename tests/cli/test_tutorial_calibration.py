"""The calibration tutorial's commands (docs/tutorials/calibrate.md) run as written, in order,
from an empty folder (finite magnets on a coarse force table here; ``run`` with few figure
points). The documentation build runs them for real; this is the quick check."""

import re
import shlex
from pathlib import Path

from upsidedown.cli import main
from upsidedown.cli.common import Settings
from upsidedown.magnetics.finite import CACHE_VARIABLE, TableSpec

TUTORIAL = Path(__file__).resolve().parents[2] / "docs" / "tutorials" / "calibrate.md"


def tutorial_commands() -> list[list[str]]:
    """The ``upsidedown`` commands of the tutorial's ``{command}`` blocks, in page order."""
    text = TUTORIAL.read_text(encoding="utf-8")
    commands = []
    for block in re.findall(r"```\{command\}\n(.*?)```", text, re.S):
        lines = [line for line in block.splitlines() if not re.match(r":[a-z-]+:", line)]
        line = "\n".join(lines).replace("\\\n", " ").strip()
        if line.startswith("upsidedown "):
            commands.append(shlex.split(line)[1:])
    return commands


def test_the_tutorial_calibration_commands_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(CACHE_VARIABLE, str(tmp_path / "cache"))
    commands = tutorial_commands()
    assert [c[0] for c in commands] == [
        "example-data", "validate", "calibrate", "calibrate", "run", "experiment", "experiment",
        "robust",
    ]  # fmt: skip
    for args in commands:
        if args[0] == "run":
            at = args.index("--points")
            args = [*args[:at], "--points", "6", *args[at + 2 :]]
        status = main(args, settings=Settings(table_spec=TableSpec(mesh_level=2)))
        out, err = capsys.readouterr()
        assert status == 0, (args, err)
        assert "Traceback" not in out + err
    assert (tmp_path / "calibrated-report" / "validation.json").exists()
    assert (tmp_path / "calib-report" / "calib.json").exists()
    text = (tmp_path / "calibrated.toml").read_text()
    assert "calibrated from example_pull.csv, example_exp1.csv, example_exp2.csv:" in text
