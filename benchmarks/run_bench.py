"""``upsidedown run`` and its figure set, the figures made in one process and in workers.

Run by hand, not in the test suite::

    python benchmarks/run_bench.py
    python benchmarks/run_bench.py --write benchmarks/results/run.md

Prints, for one run on this machine:

1. the figure set (``figures.make_figures``: compute, draw, render PNG + SVG, NetCDF, CSV)
   with ``workers=1`` (everything in this process: the baseline) and with the default
   (``figures.figure_workers``: one forked process per core), each as wall time and as CPU
   time (this process plus its workers);
2. the whole ``upsidedown run`` (a fresh process, the default workers), wall and CPU time.

On a shared machine the wall times depend on the other jobs (the load average is printed);
the CPU times show the work. Workers cut the wall time, never the CPU time.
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

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench import write_results  # noqa: E402

import upsidedown as ud  # noqa: E402
from upsidedown.figures import figure_workers, make_figures  # noqa: E402


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(fn) -> tuple[float, float]:
    """Wall and CPU time (s, this process and the children it waited for) of ``fn()``."""
    wall, cpu, kids = time.perf_counter(), time.process_time(), children_cpu()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu + children_cpu() - kids


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="also write the table (Markdown) here")
    args = parser.parse_args(argv)
    robot = ud.prototype()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"upsidedown run benchmark; load average {load:.1f}, {os.cpu_count()} cores")
    rows = ["| workload | wall time | CPU time |", "|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        make_figures(robot, Path(tmp) / "warm", only=["fig5"], workers=1)  # imports
        workers = figure_workers(12)
        print("\n1. the figure set (12 figures)")
        for label, count in (("1 process (baseline)", 1), (f"{workers} workers (default)", None)):
            wall, cpu = timed(lambda count=count, label=label: make_figures(
                robot, Path(tmp) / label.split()[0], workers=count))  # fmt: skip
            print(f"   {label:<22}: wall {wall:6.2f} s   CPU {cpu:6.2f} s")
            rows.append(f"| figure set, {label} | {wall:.2f} s | {cpu:.2f} s |")
        print("\n2. upsidedown run (a fresh process)")
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        argv = [sys.executable, "-m", "upsidedown", "run", "--out", str(Path(tmp) / "report")]
        wall, cpu = timed(lambda: subprocess.run(argv, env=env, check=True,
                                                 stdout=subprocess.DEVNULL))  # fmt: skip
        print(f"   {'run':<22}: wall {wall:6.2f} s   CPU {cpu:6.2f} s   (target: under 4 s)")
        rows.append(
            f"| `upsidedown run` (fresh process, default workers) | {wall:.2f} s | {cpu:.2f} s |"
        )
    if args.write:
        write_results(args.write, "run_bench.py", "python benchmarks/run_bench.py",
                      "wall and CPU time", rows)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
