"""``upsidedown run`` and its figure set, the figures made in one process and in workers.

Run by hand, not in the test suite::

    python benchmarks/run_bench.py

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

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import upsidedown as ud
from upsidedown.figures import figure_workers, make_figures


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(fn) -> tuple[float, float]:
    """Wall and CPU time (s, this process and the children it waited for) of ``fn()``."""
    wall, cpu, kids = time.perf_counter(), time.process_time(), children_cpu()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu + children_cpu() - kids


def main() -> int:
    robot = ud.prototype()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"upsidedown run benchmark; load average {load:.1f}, {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        make_figures(robot, Path(tmp) / "warm", only=["fig5"], workers=1)  # imports
        workers = figure_workers(12)
        print("\n1. the figure set (12 figures)")
        for label, count in (("1 process (baseline)", 1), (f"{workers} workers (default)", None)):
            wall, cpu = timed(lambda count=count, label=label: make_figures(
                robot, Path(tmp) / label.split()[0], workers=count))  # fmt: skip
            print(f"   {label:<22}: wall {wall:6.2f} s   CPU {cpu:6.2f} s")
        print("\n2. upsidedown run (a fresh process)")
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        argv = [sys.executable, "-m", "upsidedown", "run", "--out", str(Path(tmp) / "report")]
        wall, cpu = timed(lambda: subprocess.run(argv, env=env, check=True,
                                                 stdout=subprocess.DEVNULL))  # fmt: skip
        print(f"   {'run':<22}: wall {wall:6.2f} s   CPU {cpu:6.2f} s   (target: under 4 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
