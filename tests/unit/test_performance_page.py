"""The performance page's numbers come from the benchmark scripts, not from a keyboard: the
page includes the tables each script writes (``--write``), every included table exists and
says which script wrote it, and that script is in ``benchmarks/``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "explanation" / "performance.md"
RESULTS = {
    "startup.md": "startup_bench.py",
    "kernel.md": "kernel_bench.py",
    "run.md": "run_bench.py",
    "scale.md": "scale_bench.py",
}


def included(page: Path) -> list[Path]:
    text = page.read_text(encoding="utf-8")
    return [(page.parent / m).resolve() for m in re.findall(r"```\{include\} (\S+)", text)]


def test_the_page_includes_every_benchmark_table():
    names = {p.name for p in included(PAGE)}
    assert set(RESULTS) <= names


@pytest.mark.parametrize("name", sorted(RESULTS))
def test_each_table_was_written_by_its_script(name):
    path = ROOT / "benchmarks" / "results" / name
    assert path in included(PAGE)
    lines = path.read_text(encoding="utf-8").splitlines()
    script = RESULTS[name]
    assert lines[0] == f"<!-- written by benchmarks/{script} --write; do not edit by hand -->"
    assert (ROOT / "benchmarks" / script).is_file()
    assert f"benchmarks/{script}" in lines[2]  # the command, with the machine and the date
    assert "machine:" in lines[2]
    assert any(line.startswith("|---") for line in lines)  # a table
