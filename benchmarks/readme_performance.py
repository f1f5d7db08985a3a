"""The README's Performance section, made from the benchmark results (``benchmarks/results``).

Every number of that section is a cell of a table a benchmark script wrote (``--write``), so
the README states what was measured, not what was typed::

    python benchmarks/readme_performance.py --write    # rewrite the README's section
    python benchmarks/readme_performance.py            # print it

``tests/unit/test_readme_performance.py`` checks that the README holds the section this script
makes from the results in the repository.
"""

from __future__ import annotations

import argparse
import re
import sys
import textwrap
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
README = HERE.parent / "README.md"
START, END = "<!-- performance: benchmarks/readme_performance.py -->", "<!-- /performance -->"


def cell(name: str, row: str, column: int) -> str:
    """The cell ``column`` (0: the row's label) of the table row labelled ``row`` in
    ``results/<name>.md``."""
    for line in (RESULTS / f"{name}.md").read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] == row:
            return cells[column]
    raise KeyError(f"results/{name}.md has no row {row!r}")


def within_2x(numpy_ratio: float, compiled_ratio: float) -> str:
    """Whether the finite magnets' times over point dipoles' meet the target of 2x, per path."""
    compiled_ok, numpy_ok = compiled_ratio <= 2.0, numpy_ratio <= 2.0
    if compiled_ok and numpy_ok:
        return "met on both paths"
    if compiled_ok:
        return "met compiled, not on the NumPy path"
    return "met on the NumPy path, not compiled" if numpy_ok else "not met"


def rate(name: str, row: str, column: int) -> str:
    """A rate cell without its ``/s``."""
    return cell(name, row, column).removesuffix("/s").strip()


def per_second(row: str) -> float:
    """The compiled rate (per second) of the kernel table's row ``row``."""
    return float(rate("kernel", row, 2).replace(",", ""))


def machine(name: str) -> str:
    text = (RESULTS / f"{name}.md").read_text(encoding="utf-8")
    found = re.search(r"machine: ([^;]+); Python ([^,]+), NumPy ([^;]+);", text)
    if found is None:
        raise KeyError(f"results/{name}.md names no machine")
    return f"{found[1]}, Python {found[2]}, NumPy {found[3]}"


def load_average(name: str) -> str:
    """The load average a results file was measured at (its header says it)."""
    text = (RESULTS / f"{name}.md").read_text(encoding="utf-8")
    found = re.search(r"load average ([0-9.]+)", text)
    if found is None:
        raise KeyError(f"results/{name}.md names no load average")
    return found[1]


def run_install() -> str:
    """How the package was installed for ``run``'s times, in words (run.md's header says)."""
    text = (RESULTS / "run.md").read_text(encoding="utf-8")
    if "as the quick start installs it" in text:
        return "installed as in the quick start"
    found = re.search(r"with ([a-z ]+) installed", text)
    if found is None:
        raise KeyError("results/run.md does not say how the package was installed")
    return f"with {found[1]} installed"


def dask_verdict() -> str:
    """Whether local Dask workers sped the sweep up, in words, from the scale table."""
    two = float(cell("scale", "local:2", 2).removesuffix("x"))
    return "speed a sweep up" if two >= 1.15 else "do not speed a sweep up"


def section() -> str:
    """The section's Markdown, between its markers."""
    grid, bend = "201 x 1001 grid (prototype)", "201 x 1001 grid on a 0.3 m bend (concave)"
    plain = next(
        line.split("|")[1].strip()
        for line in (RESULTS / "kernel.md").read_text(encoding="utf-8").splitlines()
        if line.startswith("| plain Python loop")
    )
    lanes = "compiled loop (16 points side by side)"
    one_point = "compiled, one point at a time (the same search, the same bits)"
    design = "design search (the how-to's example, 30 generations)"
    table = "today: Magpylib's field, 3 evaluations a cell (cylinder master)"
    table_before = "before: `magpylib.getFT`, 7 field evaluations a cell"
    sweep, sweep_before = "today: point dipoles, NumPy path", "before: point dipoles, NumPy path"
    finite_compiled = "today: finite magnets, compiled search"
    numpy_ratio = float(cell("finite", sweep, 3))
    compiled_ratio = float(cell("finite", "today: point dipoles, compiled search", 4))
    run = "`upsidedown run` (fresh process)"  # benchmarks/run_bench.py's RUN_ROW
    lines = [
        START,
        "## Performance",
        "",
        f"Measured by the scripts in `benchmarks/` ({machine('kernel')}; CPU time, each "
        "baseline run side by side in the same process). Every table, with its date and "
        "load: [performance](docs/explanation/performance.md).",
        "",
        f"- **Big grids**: {rate('kernel', grid, 2)} full flat equilibria per second (slave "
        "search, master balance, conditions, clearances) on a 201 x 1001 grid compiled "
        "(`pip install 'upsidedown[fast]'`: the whole flat solve is one compiled loop), "
        f"{rate('kernel', grid, 1)} on the NumPy path (the baseline); on a 0.3 m bend, where "
        "NumPy computes the track and the balance matrices per thickness and a compiled loop "
        f"the rest, {rate('kernel', bend, 2)} ({rate('kernel', bend, 1)}): the compiled flat "
        f"grid {per_second(grid) / per_second(bend):.2f} times as fast as the bend (target: "
        "within 1.5x).",
        f"- **Against a plain loop**: the slave's equilibrium search alone runs at "
        f"{rate('kernel', lanes, 1)} points per second compiled, 16 points side by side "
        f"({cell('kernel', one_point, 2)} the same compiled search one point at a time, with "
        f"the same bits), {cell('kernel', plain, 2)} the rate of the same search written as a "
        "plain Python "
        f"loop, point by point (floats and SciPy's `brentq`: {rate('kernel', plain, 1)} per "
        "second).",
        f"- **Small batches**: one `solve_flat` call takes {cell('kernel', 'n = 48', 2)} on 48 "
        f"points (NumPy path {cell('kernel', 'n = 48', 1)}; target "
        f"{cell('kernel', 'n = 48', 3)}) and {cell('kernel', 'n = 1', 2)} on one point "
        f"(target {cell('kernel', 'n = 1', 3)}), once the compiled loops are loaded.",
        f"- **Studies**: the how-to's design search takes {cell('studies', design, 2)} of CPU "
        f"time ({cell('studies', design, 1)} on the NumPy path), a Monte Carlo study of 2,000 "
        f"samples {cell('studies', 'Monte Carlo, 2,000 samples', 2)} "
        f"({cell('studies', 'Monte Carlo, 2,000 samples', 1)}).",
        f"- **Finite magnets**: a new magnet pair's force table (the prototype's cylinders) "
        f"is built in {cell('finite', table, 1)} of CPU time (before: "
        f"{cell('finite', table_before, 1)} through `magpylib.getFT`); a flat sweep of "
        f"100,000 points with finite magnets takes {cell('finite', sweep, 3)} times as long as "
        f"with point dipoles on the NumPy path (before: {cell('finite', sweep_before, 3)}); "
        f"compiled (the `fast` extra), {cell('finite', finite_compiled, 1)} of CPU time, "
        f"{cell('finite', 'today: point dipoles, compiled search', 4)} times as long as point "
        f"dipoles compiled (target: within 2x; {within_2x(numpy_ratio, compiled_ratio)}).",
        f"- **Large sweeps**: 100 million points streamed to one NetCDF file in "
        f"{cell('scale', '1e+08', 2)} s of CPU time ({cell('scale', '1e+08', 3)} s of it in "
        f"the kernel, writing) at a peak of {cell('scale', '1e+08', 6)} MB "
        f"(a {cell('scale', '1e+08', 7)} MB file, {cell('scale', '1e+08', 8)} bytes a point, "
        "which a sweep in memory would have to hold). On this machine's 2 cores local Dask "
        f"workers {dask_verdict()} ({cell('scale', 'local:2', 2)} with two workers, "
        f"{cell('scale', 'local:4', 2)} with four, against one): see the performance page.",
        f"- **Commands**: `upsidedown point` starts in {cell('startup', '`upsidedown point`', 3)}"
        ' the CPU time of `python -c "import numpy"`; `upsidedown run` takes '
        f"{cell('run', run, 3)} wall (load average {load_average('run')} on the 2 cores), "
        f"{cell('run', run, 4)} of CPU time (the figures as PNG, made in worker processes "
        "that a server process forks once it has imported what they need, while the analyses "
        f"run; {run_install()}; with the old settings, SVG too and "
        f"every figure in its one process: {cell('run', run, 1)} wall, {cell('run', run, 2)}).",
        END,
    ]
    wrapped = []
    for line in lines:
        indent = "  " if line.startswith("- ") else ""
        wrapped.extend(textwrap.wrap(line, 96, subsequent_indent=indent, break_on_hyphens=False)
                       or [""])  # fmt: skip
    return "\n".join(wrapped)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="rewrite the README's section")
    args = parser.parse_args(argv)
    text = section()
    if not args.write:
        print(text)
        return 0
    readme = README.read_text(encoding="utf-8")
    if START in readme:
        head, rest = readme.split(START, 1)
        readme = head + text + rest.split(END, 1)[1]
    else:  # first time: before the documentation section
        readme = readme.replace("## Documentation", text + "\n\n## Documentation", 1)
    README.write_text(readme, encoding="utf-8")
    print(f"written to {README}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
