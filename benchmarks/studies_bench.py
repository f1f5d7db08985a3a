"""The design search and the Monte Carlo study, through the NumPy path and the compiled search.

Run by hand, not in the test suite::

    python benchmarks/studies_bench.py
    python benchmarks/studies_bench.py --write benchmarks/results/studies.md

Both studies solve hundreds of small batches (a design search: one batch per route segment
and generation, a few thousand points each), so their time is the per-call cost of the core,
not its rate on big grids. Each runs here twice per path, in this one process, timed as CPU
time (the best of the two; the first run of the compiled path also loads it):

1. ``search_design`` on the how-to's example (docs/howto/design-search.md: ``--vary
   t=1mm:6mm --vary master_wheel_friction=0.6:0.95 --vary magnet_moment=0.5:1.1 --limit
   "master_mass<=0.25" --limit motor_torque=1.2 --maxiter 30``, the built-in route, seed 0);
2. ``monte_carlo`` with 2,000 samples (``--tol friction=10% --tol t=0.2mm --tol mass=5%``).

Baseline: the NumPy path (``UPSIDEDOWN_KERNEL=numpy``) on the same study; target: each study's
computation under 1 s. The results of both paths are checked to be the same.

3. the whole command ``upsidedown design ...`` (the same example) in a fresh process, wall and
   CPU time: the computation plus the start-up, which with the compiled path includes
   importing Numba and reading the compiled loops from the disk cache.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench import write_results  # noqa: E402
from kernel_bench import PATHS, with_kernel  # noqa: E402

import upsidedown as ud  # noqa: E402
from upsidedown.route import builtin_route  # noqa: E402
from upsidedown.studies.optimize import Limit, search_design  # noqa: E402
from upsidedown.studies.robust import Tolerance, monte_carlo  # noqa: E402


def design():
    ranges = {"t": (0.001, 0.006), "master_wheel_friction": (0.6, 0.95),
              "magnet_moment": (0.5, 1.1)}  # fmt: skip
    limits = [Limit("master_mass", "<=", 0.25), Limit("motor_torque", "=", 1.2)]
    result = search_design(builtin_route(), ud.prototype(), ranges, limits, seed=0, maxiter=30)
    return (result.margin, result.values)


def robust():
    tolerances = [Tolerance("friction", 0.10, relative=True), Tolerance("t", 0.2e-3),
                  Tolerance("mass", 0.05, relative=True)]  # fmt: skip
    result = monte_carlo(builtin_route(), ud.prototype(), tolerances, samples=2000, seed=0)
    return (result.successes, result.first_condition)


DESIGN_COMMAND = ["design", "--vary", "t=1mm:6mm", "--vary", "master_wheel_friction=0.6:0.95",
                  "--vary", "magnet_moment=0.5:1.1", "--limit", "master_mass<=0.25",
                  "--limit", "motor_torque=1.2", "--maxiter", "30"]  # fmt: skip


def command(kernel: str) -> tuple[float, float]:
    """Wall and CPU time of ``upsidedown design ...`` in a fresh process (best of two)."""
    runs = []
    for _ in range(2):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        with tempfile.TemporaryDirectory() as folder:
            subprocess.run([sys.executable, "-m", "upsidedown", *DESIGN_COMMAND], cwd=folder,
                           env=dict(os.environ, UPSIDEDOWN_KERNEL=kernel), check=True,
                           capture_output=True)  # fmt: skip
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        runs.append((wall, cpu))
    return min(runs, key=lambda run: run[1])


def cpu(fn):
    start = time.process_time()
    value = fn()
    return time.process_time() - start, value


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="also write the table (Markdown) here")
    args = parser.parse_args(argv)
    rows = ["| study | NumPy path (baseline) | compiled | target |", "|---|---|---|---|"]
    for label, study in (("design search (the how-to's example, 30 generations)", design),
                         ("Monte Carlo, 2,000 samples", robust)):  # fmt: skip
        got, values = {}, {}
        for kernel in PATHS:
            runs = [with_kernel(kernel, lambda study=study: cpu(study)) for _ in range(2)]
            got[kernel] = min(t for t, _ in runs)
            values[kernel] = runs[-1][1]
        if values["numpy"] != values["numba"]:
            raise SystemExit(f"{label}: the paths disagree: {values}")
        print(f"{label:<56} {got['numpy']:6.2f} s {got['numba']:6.2f} s")
        rows.append(f"| {label} | {got['numpy']:.2f} s | {got['numba']:.2f} s | 1 s |")
    rows += ["", "| `upsidedown design` (the example), fresh process | NumPy path | compiled |",
             "|---|---|---|"]  # fmt: skip
    got = {kernel: command(kernel) for kernel in PATHS}
    for what, column in (("wall time", 0), ("CPU time", 1)):
        numpy_path, compiled = got["numpy"][column], got["numba"][column]
        print(f"fresh process, {what:<9} {numpy_path:6.2f} s {compiled:6.2f} s")
        rows.append(f"| {what} | {got['numpy'][column]:.2f} s | {got['numba'][column]:.2f} s |")
    load = f"{os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else "?"
    print(f"load average {load}")
    if args.write:
        write_results(args.write, "studies_bench.py", "python benchmarks/studies_bench.py",
                      "CPU time, best of 2", rows)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
