"""The flat equilibrium search, NumPy path against the compiled (Numba) loop, side by side.

Run by hand, not in the test suite::

    python benchmarks/kernel_bench.py                    # prints the tables (a few minutes)
    python benchmarks/kernel_bench.py --write benchmarks/results/kernel.md

Every workload runs in this one process through both paths (``UPSIDEDOWN_KERNEL=numpy``, the
baseline, and ``UPSIDEDOWN_KERNEL=numba``), timed as CPU time of this process
(``time.process_time``, the best of a few repeats): on a shared machine CPU time shows the
work, wall time the other jobs. Printed (and, with ``--write``, written as the Markdown that
docs/explanation/performance.md includes):

1. full flat equilibria (``solve_flat``: search, master balance, conditions, clearances) per
   second: the 201 x 1001 grid of benchmarks/bench.py and random batches of 1e4 and 1e5
   points (random designs and ramps);
2. one ``solve_flat`` call on n = 1, 48 and 1000 points, microseconds;
3. the compiled loop's start-up in a fresh process: ``import numba`` and the first call,
   cold (an empty cache folder: it compiles) and warm (the machine code read from the cache);
4. two further baselines on the grid's kind of points: the batched core called once per point,
   and the scalar reference solver (``reference.reference_point``: ``np.linalg.solve`` and
   SciPy's ``brentq`` on a fine scan, a deliberately plain, slow check, not a competitor).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import math
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench import best_cpu_of, machine, write_results  # noqa: E402

import upsidedown as ud  # noqa: E402
from upsidedown.reference import reference_point  # noqa: E402
from upsidedown.statics.compiled import KERNEL_VARIABLE  # noqa: E402

PATHS = ("numpy", "numba")


def with_kernel(kernel: str, fn):
    """``fn()`` with the search path ``kernel``."""
    old = os.environ.get(KERNEL_VARIABLE)
    os.environ[KERNEL_VARIABLE] = kernel
    try:
        return fn()
    finally:
        if old is None:
            del os.environ[KERNEL_VARIABLE]
        else:
            os.environ[KERNEL_VARIABLE] = old


def random_batch(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    params = ud.Params.from_robot(
        ud.prototype(), magnet_moment=rng.uniform(0.5, 1.2, n), slave_mass=rng.uniform(0.05, 0.4, n)
    )
    args = (rng.uniform(0.001, 0.006, n), rng.uniform(-math.pi / 2, math.pi / 2, n))
    return params, args + (rng.uniform(0.0, 0.05, n), rng.uniform(-0.2, 0.2, n))


def rates(rows: list[str]) -> None:
    print("\n1. full flat equilibria per second of CPU time")
    rows.append("| workload | NumPy path (baseline) | compiled search | ratio |")
    rows.append("|---|---|---|---|")
    prototype = ud.Params.from_robot(ud.prototype())
    grid = (np.linspace(0.001, 0.006, 201)[:, None], np.radians(np.linspace(-90, 90, 1001)))
    cases = {"201 x 1001 grid (prototype)": (prototype, grid, 201 * 1001)}
    for n in (10_000, 100_000):
        params, args = random_batch(n)
        cases[f"{n:.0e} random points (designs, ramps)"] = (params, args, n)
    for label, (params, args, n) in cases.items():
        got = {}
        for kernel in PATHS:
            solve = lambda params=params, args=args: ud.solve_flat(params, *args)  # noqa: E731
            with_kernel(kernel, solve)  # warm-up (and the compile cache)
            got[kernel] = n / with_kernel(kernel, lambda solve=solve: best_cpu_of(solve, 3))
        ratio = got["numba"] / got["numpy"]
        print(f"   {label:<36} {got['numpy']:>12,.0f} /s {got['numba']:>12,.0f} /s {ratio:5.1f}x")
        rows.append(f"| {label} | {got['numpy']:,.0f} /s | {got['numba']:,.0f} /s | {ratio:.1f}x |")


def small_batches(rows: list[str]) -> None:
    print("\n2. one solve_flat call, CPU time (target: n = 48 <= 100 us, n = 1 <= 30 us)")
    rows.append("")
    rows.append("| one `solve_flat` call | NumPy path (baseline) | compiled search | target |")
    rows.append("|---|---|---|---|")
    targets = {1: "30 µs", 48: "100 µs", 1000: ""}
    for n in (1, 48, 1000):
        params, (t, theta, *_) = random_batch(n, seed=n)
        if n == 1:
            params = ud.Params.from_robot(ud.prototype())
            t, theta = float(t[0]), float(theta[0])
        repeats = 300 if n < 100 else 60
        got = {}
        for kernel in PATHS:

            def calls(params=params, t=t, theta=theta, repeats=repeats):
                for _ in range(repeats):
                    ud.solve_flat(params, t, theta)

            with_kernel(kernel, calls)
            got[kernel] = with_kernel(kernel, lambda calls=calls: best_cpu_of(calls, 3)) / repeats
        print(f"   n = {n:<5} {got['numpy'] * 1e6:9.0f} us {got['numba'] * 1e6:9.0f} us")
        rows.append(
            f"| n = {n} | {got['numpy'] * 1e6:,.0f} µs | {got['numba'] * 1e6:,.0f} µs "
            f"| {targets[n]} |"
        )


START = textwrap.dedent(
    """
    import time
    t0 = time.process_time()
    import numba
    t1 = time.process_time()
    import upsidedown as ud
    p = ud.Params.from_robot(ud.prototype())
    t2 = time.process_time()
    ud.solve_flat(p, 0.003, 0.3)
    t3 = time.process_time()
    print(t1 - t0, t3 - t2)
    """
)


def start_up(rows: list[str]) -> None:
    print("\n3. the compiled loop in a fresh process (CPU time)")
    rows.append("")
    rows.append("| compiled loop, fresh process | `import numba` | first call |")
    rows.append("|---|---|---|")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, **{KERNEL_VARIABLE: "numba"})
        for label in ("cold (empty cache: compiles)", "warm (read from the cache)"):
            out = subprocess.run(
                [sys.executable, "-c", START], env=env, capture_output=True, text=True, check=True
            )
            imp, first = (float(x) for x in out.stdout.split())
            print(f"   {label:<30} import numba {imp:5.2f} s, first call {first:5.2f} s")
            rows.append(f"| {label} | {imp:.2f} s | {first:.2f} s |")


def baselines(rows: list[str], n_ref: int) -> None:
    print("\n4. per-point baselines on the grid's kind of points (CPU time)")
    robot = ud.prototype()
    params = ud.Params.from_robot(robot)
    rng = np.random.default_rng(1)
    ts = rng.uniform(0.001, 0.006, n_ref)
    thetas = rng.uniform(-math.pi / 2, math.pi / 2, n_ref)
    start = time.process_time()
    for t, theta in zip(ts, thetas, strict=True):
        reference_point(robot, "flat", t, theta)
    reference = n_ref / (time.process_time() - start)
    start = time.process_time()
    for t, theta in zip(ts, thetas, strict=True):
        with_kernel("numpy", lambda t=t, theta=theta: ud.solve_flat(params, t, theta))
    per_point = n_ref / (time.process_time() - start)
    print(f"   batched core called once per point (NumPy path): {per_point:10,.0f} /s")
    print(f"   scalar reference (brentq on a fine scan)        : {reference:10,.1f} /s")
    rows.append("")
    rows.append("| per-point baseline (same kind of points) | rate |")
    rows.append("|---|---|")
    rows.append(f"| batched core called once per point (NumPy path) | {per_point:,.0f} /s |")
    rows.append(
        f"| scalar reference `reference_point` (brentq on a fine scan) | {reference:,.1f} /s |"
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="also write the tables (Markdown) here")
    parser.add_argument("--reference-points", type=int, default=20)
    args = parser.parse_args(argv)
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    load = f"{os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else "?"
    head = f"machine: {machine()}; load average {load} at the start; {now}"
    print(head)
    rows: list[str] = []
    rates(rows)
    small_batches(rows)
    start_up(rows)
    baselines(rows, args.reference_points)
    if args.write:
        write_results(args.write, "kernel_bench.py", "python benchmarks/kernel_bench.py",
                      "CPU time, best of 3", rows)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
