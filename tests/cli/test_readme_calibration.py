"""The README's "Measurements and calibration" commands run as written, in order, from an
empty folder (finite magnets on a coarse force table here; ``run`` with few figure points)."""

import re
import shlex
from pathlib import Path

import pytest

from upsidedown.cli import main
from upsidedown.cli.common import Settings
from upsidedown.magnetics.finite import CACHE_VARIABLE, TableSpec

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_commands() -> list[list[str]]:
    section = README.read_text().split("## Measurements and calibration", 1)[1]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    lines = block.replace("\\\n", " ").splitlines()
    return [shlex.split(line.split("  #")[0])[1:] for line in lines if line.strip()]


def test_the_readme_calibration_commands_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(CACHE_VARIABLE, str(tmp_path / "cache"))
    commands = readme_commands()
    assert [c[0] for c in commands] == [
        "example-data", "validate", "calibrate", "calibrate", "run", "experiment", "experiment",
        "robust",
    ]  # fmt: skip
    for args in commands:
        if args[0] == "run":
            args = [*args, "--points", "6"]
        status = main(args, settings=Settings(table_spec=TableSpec(mesh_level=2)))
        out, err = capsys.readouterr()
        assert status == 0, (args, err)
        assert "Traceback" not in out + err
    assert (tmp_path / "calibrated-report" / "validation.json").exists()
    assert (tmp_path / "calib-report" / "calib.json").exists()
    text = (tmp_path / "calibrated.toml").read_text()
    assert "calibrated from example_pull.csv, example_exp1.csv, example_exp2.csv:" in text


@pytest.mark.parametrize("name", ["validate", "calibrate", "example-data"])
def test_the_command_reference_lists_the_new_commands(name):
    assert f"| `{name}` |" in README.read_text()
