"""``upsidedown run`` and its figure set: the old settings (baseline) and today's, side by side.

Run by hand, not in the test suite::

    python benchmarks/run_bench.py
    python benchmarks/run_bench.py --write benchmarks/results/run.md

Prints, for one run on this machine, each as wall time and CPU time (this process plus every
process it waited for: the figures' workers, the command's process and its workers):

1. the figure set (``figures.make_figures``: compute, draw, render, NetCDF, CSV of the 12
   figures) with the old ``run``'s settings (PNG + SVG, everything in one process: the
   baseline), PNG only in one process, and PNG only in workers (``figures.figure_workers``:
   one forked process per core; what ``run`` does);
2. the whole ``upsidedown run`` in a fresh process: with the old settings (``--svg``, the
   figures made in that one process after the analyses: the baseline) and as it runs by
   default (PNG only, the figures made in worker processes while the analyses run).

Each line is the best of ``--repeats`` runs (on a shared machine the other jobs only add time;
the load average is printed). Workers cut the wall time, not the CPU time: forked workers
each warm their own caches and send their results back, so they add some.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench import write_results  # noqa: E402

import upsidedown as ud  # noqa: E402
from upsidedown.figures import figure_workers, make_figures  # noqa: E402

#: The old ``run``: its figures made in its own process (the workers' count forced to 1).
SERIAL_RUN = (
    "import sys, upsidedown.figures as f; f._workers_wanted = lambda *a: 1; "
    "from upsidedown.cli import main; sys.exit(main(sys.argv[1:]))"
)


#: The label of the table's row for the whole command (the README reads it).
RUN_ROW = "`upsidedown run` (fresh process)"


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(fn) -> tuple[float, float]:
    """Wall and CPU time (s, this process and the children it waited for) of ``fn()``."""
    wall, cpu, kids = time.perf_counter(), time.process_time(), children_cpu()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu + children_cpu() - kids


def best(fn, repeats: int) -> tuple[float, float]:
    """The smallest wall and the smallest CPU time of ``repeats`` calls of ``fn``."""
    walls, cpus = zip(*(timed(fn) for _ in range(repeats)), strict=True)
    return min(walls), min(cpus)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="also write the table (Markdown) here")
    parser.add_argument("--repeats", type=int, default=3, help="runs per line (default 3)")
    args = parser.parse_args(argv)
    robot = ud.prototype()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    workers = figure_workers(12)
    print(f"upsidedown run benchmark; load average {load:.1f}, {os.cpu_count()} cores")
    rows = [
        "| workload | baseline wall | baseline CPU | today wall | today CPU |",
        "|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        make_figures(robot, Path(tmp) / "warm", only=["fig5"], workers=1)  # imports
        print("\n1. the figure set (12 figures)")
        figure_cases = {
            "baseline": ("1 process, PNG + SVG", 1, ("png", "svg")),
            "png": ("1 process, PNG", 1, ("png",)),
            "today": (f"{workers} workers, PNG", None, ("png",)),
        }
        times = {}
        for key, (label, count, formats) in figure_cases.items():

            def figure_set(count=count, formats=formats):
                make_figures(robot, Path(tmp) / "figs", workers=count, formats=formats)

            times[key] = best(figure_set, args.repeats)
            print(f"   {label:<22}: wall {times[key][0]:6.2f} s   CPU {times[key][1]:6.2f} s")
        rows.append(_row("figure set, PNG only, one process", times, "png"))
        rows.append(_row(f"figure set, PNG only, {workers} workers", times))

        print("\n2. upsidedown run (a fresh process)")
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["UPSIDEDOWN_NO_PROGRESS"] = "1"
        out = ["--out", str(Path(tmp) / "report"), "--force"]
        commands = {
            "baseline": ("run --svg, 1 process", ["-c", SERIAL_RUN, "run", "--svg"]),
            "today": ("run (default)", ["-m", "upsidedown", "run"]),
        }
        runs = {}
        for key, (label, argv_) in commands.items():

            def command(argv_=argv_):
                run = [sys.executable, *argv_, *out]
                subprocess.run(run, env=env, check=True, stdout=subprocess.DEVNULL)

            runs[key] = best(command, args.repeats)
            print(f"   {label:<22}: wall {runs[key][0]:6.2f} s   CPU {runs[key][1]:6.2f} s")
        print("   (target: under 4 s wall on an idle 2-core machine)")
        rows.append(_row(RUN_ROW, runs))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(f"\nload average at the end: {load:.1f}")
    if args.write:
        write_results(
            args.write,
            "run_bench.py",
            "python benchmarks/run_bench.py",
            f"wall and CPU time, each the best of {args.repeats} runs; {installed()}",
            rows,
        )
    return 0


#: What the results file says when neither optional package is installed (the README reads it).
QUICK_START = "the package as the quick start installs it (no Dask, no Numba)"


def installed() -> str:
    """Which optional packages that change ``run``'s time are installed (xarray imports Dask
    on its first Dataset when it is there)."""
    import importlib.util  # noqa: PLC0415

    present = [name for name in ("dask", "numba") if importlib.util.find_spec(name)]
    return QUICK_START if not present else "with " + " and ".join(present) + " installed"


def _row(label: str, times: dict, after: str = "today") -> str:
    (bw, bc), (aw, ac) = times["baseline"], times[after]
    return f"| {label} | {bw:.2f} s | {bc:.2f} s | {aw:.2f} s | {ac:.2f} s |"


if __name__ == "__main__":
    sys.exit(main())
