"""The README's Performance section is made from the benchmark results, not typed."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def load_script():
    spec = importlib.util.spec_from_file_location(
        "readme_performance", ROOT / "benchmarks" / "readme_performance.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_holds_the_section_the_results_make():
    script = load_script()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert script.section() in readme, (
        "README's Performance section is not what benchmarks/results make: run "
        "python benchmarks/readme_performance.py --write"
    )


def test_every_number_of_the_section_is_a_cell_of_a_results_table():
    script = load_script()
    # a row that is not there is an error naming the file, not a silent blank
    with pytest.raises(KeyError, match="results/kernel.md"):
        script.cell("kernel", "no such row", 1)
    assert script.cell("kernel", "n = 48", 3) == "100 µs"  # the target, from the table
