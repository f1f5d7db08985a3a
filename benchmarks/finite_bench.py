"""Finite magnets: the force table's first build and a flat sweep, each beside its baseline.

Run by hand, not in the test suite (a few minutes: the baseline build alone is most of it)::

    python benchmarks/finite_bench.py
    python benchmarks/finite_bench.py --write benchmarks/results/finite.md

Times are CPU time (``time.process_time``, the best of a few repeats where repeated: for the
sweeps the best of 9 rounds, each round running every case once in turn): the machine is
shared. Printed (and, with ``--write``, written as the Markdown that
docs/explanation/performance.md includes):

1. the prototype's force table (default grid, Magpylib mesh level 8) built from nothing: today's
   build (Magpylib's fields at 3 or 5 evaluations a cell, :mod:`upsidedown.magnetics.finite.
   inplane`) and the build before it (``magpylib.getFT``, 7 a cell: the code of the commit
   ``--baseline``, extracted with ``git archive`` and run in a fresh process); the largest
   difference between the two tables; the first use in an empty cache folder (build, write,
   load: wall and CPU time); and today's table against direct Magpylib calls
   (``table_accuracy``: random poses the statics visit), the accuracy it states.
2. a flat sweep of 1e5 random points (thickness 1-6 mm, gravity angle +-90 deg, ``solve_flat``,
   the table already built) with point dipoles (NumPy path, and the compiled search) and with
   finite magnets (NumPy path, and the compiled search: ``statics.compiled_finite``), today
   and with the baseline's code (a fresh process, the same points and the
   same table file), and the largest change of the slave's position between the two.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench import best_cpu_of, write_results  # noqa: E402
from kernel_bench import with_kernel  # noqa: E402

import upsidedown as ud  # noqa: E402
from upsidedown.analysis import make_params  # noqa: E402
from upsidedown.magnetics.finite import (  # noqa: E402
    CACHE_VARIABLE,
    ForceTable,
    MagnetBody,
    TableCache,
    TableSpec,
    table_accuracy,
)

#: Rounds of the sweeps (each case once a round, the best round kept).
ROUNDS = 9
#: The commit before the finite-magnet speed work (the baseline's code).
BASELINE = "2b2e19310bce67a98f38632b5e77994300b1d894"

POINTS = 100_000

#: Run in a fresh process on the baseline's code (``PYTHONPATH`` first): prints JSON.
BASELINE_SCRIPT = textwrap.dedent(
    """
    import json, math, os, sys, time
    import numpy as np
    import upsidedown as ud
    mode, out = sys.argv[1], sys.argv[2]
    robot = ud.prototype()
    result = {"package": ud.__file__}
    if mode == "build":
        from upsidedown.magnetics.finite import ForceTable, MagnetBody, TableSpec
        m = MagnetBody.from_magnet(robot.master.magnet).with_moment(1.0)
        s = MagnetBody.from_magnet(robot.slave.magnet).with_moment(1.0)
        start = time.process_time()
        table = ForceTable.build(m, s, TableSpec())
        result["cpu_s"] = time.process_time() - start
        np.save(out, table.values)
    else:
        from upsidedown.analysis import make_params
        n = int(sys.argv[3])
        rng = np.random.default_rng(0)
        t = rng.uniform(0.001, 0.006, n)
        theta = rng.uniform(-math.pi / 2, math.pi / 2, n)
        finite, dipole = make_params(robot, "finite"), ud.Params.from_robot(robot)
        os.environ["UPSIDEDOWN_KERNEL"] = "numpy"
        for name, params in (("dipole_s", dipole), ("finite_s", finite)):
            ud.solve_flat(params, t, theta)
            best = math.inf
            for _ in range(3):
                start = time.process_time()
                eq = ud.solve_flat(params, t, theta)
                best = min(best, time.process_time() - start)
            result[name] = best
        np.save(out, np.asarray(eq.slave_position))
    print(json.dumps(result))
    """
)


def baseline_tree(commit: str, folder: Path) -> Path | None:
    """The baseline's ``src`` extracted into ``folder`` (None: no git history here)."""
    repo = HERE.parent
    archive = folder / "baseline.tar"
    try:
        with archive.open("wb") as fh:
            subprocess.run(["git", "-C", str(repo), "archive", commit, "src"], stdout=fh,
                           check=True, stderr=subprocess.PIPE)  # fmt: skip
    except (OSError, subprocess.CalledProcessError) as err:
        print(f"   no baseline: git archive {commit[:10]} failed ({err})")
        return None
    with tarfile.open(archive) as tar:
        tar.extractall(folder / "baseline", filter="data")
    return folder / "baseline" / "src"


def run_baseline(src: Path, mode: str, out: Path, cache: Path, *extra: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), **{CACHE_VARIABLE: str(cache)})
    proc = subprocess.run(
        [sys.executable, "-c", BASELINE_SCRIPT, mode, str(out), *extra],
        env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    if not result["package"].startswith(str(src)):
        raise RuntimeError(f"the baseline imported {result['package']}, not the code in {src}")
    return result


def table_build(rows: list[str], src: Path | None, folder: Path) -> Path:
    print("\n1. the prototype's force table from nothing (default grid, mesh level 8)")
    robot = ud.prototype()
    master = MagnetBody.from_magnet(robot.master.magnet).with_moment(1.0)
    slave = MagnetBody.from_magnet(robot.slave.magnet).with_moment(1.0)
    spec = TableSpec()
    start = time.process_time()
    table = ForceTable.build(master, slave, spec)
    cpu_new = time.process_time() - start
    cache = folder / "cache"
    start_wall, start_cpu = time.perf_counter(), time.process_time()
    TableCache(cache).load(master, slave, spec)  # the first use: build, write, load
    first_wall, first_cpu = time.perf_counter() - start_wall, time.process_time() - start_cpu
    check = table_accuracy(robot, samples=100, cache=TableCache(cache))
    rows.append("| force table (prototype, default grid, mesh level 8) | CPU time |")
    rows.append("|---|---|")
    if src is not None:
        old = run_baseline(src, "build", folder / "old.npy", folder / "old-cache")
        diff = float(np.max(np.abs(np.load(folder / "old.npy") - table.values)))
        print(f"   before (getFT, 7 evaluations a cell): {old['cpu_s']:6.1f} s")
        rows.append(
            f"| before: `magpylib.getFT`, 7 field evaluations a cell | {old['cpu_s']:.1f} s |"
        )
    print(f"   today (3 evaluations a cell)         : {cpu_new:6.1f} s")
    print(
        f"   first use, empty cache folder        : {first_wall:6.1f} s wall, {first_cpu:.1f} s CPU"
    )
    rows.append(
        f"| today: Magpylib's field, 3 evaluations a cell (cylinder master) | {cpu_new:.1f} s |"
    )
    first = f"{first_cpu:.1f} s ({first_wall:.1f} s wall)"
    rows.append(f"| first use in an empty cache folder (build, write, load) | {first} |")
    rows.append("")
    rows.append("| the table | value |")
    rows.append("|---|---|")
    if src is not None:
        print(f"   largest |today - before| over the nodes : {diff:.1e} (normalised correction)")
        rows.append(f"| largest difference today - before over the {table.values.size:,} "
                    f"values (normalised corrections, up to {np.abs(table.values).max():.1f}) "
                    f"| {diff:.1e} |")  # fmt: skip
    err_max, err_med = check["force_error_max"], check["force_error_median"]
    poses = check["poses_checked"]
    print(f"   against direct Magpylib, {poses} poses: max {err_max:.1e}, median {err_med:.1e}")
    rows.append(f"| force error against direct Magpylib, {check['poses_checked']} random "
                f"statics poses: largest / median (stated: below 1e-2) "
                f"| {err_max:.1e} / {err_med:.1e} |")  # fmt: skip
    return cache


def flat_sweep(rows: list[str], src: Path | None, folder: Path, cache: Path) -> None:
    print(f"\n2. a flat sweep of {POINTS:,} random points (solve_flat, table cached)")
    os.environ[CACHE_VARIABLE] = str(cache)
    robot = ud.prototype()
    rng = np.random.default_rng(0)
    t = rng.uniform(0.001, 0.006, POINTS)
    theta = rng.uniform(-math.pi / 2, math.pi / 2, POINTS)
    cases = {
        "point dipoles, NumPy path": ("numpy", ud.Params.from_robot(robot)),
        "point dipoles, compiled search": ("numba", ud.Params.from_robot(robot)),
        "finite magnets": ("numpy", make_params(robot, "finite")),
        "finite magnets, compiled search": ("numba", make_params(robot, "finite")),
    }
    solves = {}
    for label, (kernel, params) in cases.items():
        solves[label] = (kernel, lambda params=params: ud.solve_flat(params, t, theta))
        with_kernel(kernel, solves[label][1])  # warm-up (and the compile cache)
    # the cases in turn, round after round, each its best round: a slow spell of the machine
    # (it has them, seconds long, up to twice as slow) then slows every case, not only one
    got = dict.fromkeys(solves, math.inf)
    for _ in range(ROUNDS):
        for label, (kernel, solve) in solves.items():
            took = with_kernel(kernel, lambda solve=solve: best_cpu_of(solve, 1))
            got[label] = min(got[label], took)
    finite = got["finite magnets"]
    rows.append("")
    compiled = got["finite magnets, compiled search"]
    rows.append(f"| flat sweep, {POINTS:,} points | CPU time | equilibria/s | finite / this "
                "| finite compiled / this |")  # fmt: skip
    rows.append("|---|---|---|---|---|")
    for label, seconds in got.items():
        ratio = finite / seconds
        rate = POINTS / seconds
        versus = compiled / seconds
        print(f"   {label:<34} {seconds:6.3f} s {rate:>11,.0f} /s  finite/this {ratio:4.2f}  "
              f"finite compiled/this {versus:4.2f}")  # fmt: skip
        rows.append(f"| today: {label} | {seconds:.3f} s | {POINTS / seconds:,.0f} | {ratio:.2f} "
                    f"| {versus:.2f} |")  # fmt: skip
    if src is not None:
        old = run_baseline(src, "sweep", folder / "old-q.npy", cache, str(POINTS))
        eq = with_kernel("numpy", lambda: ud.solve_flat(cases["finite magnets"][1], t, theta))
        q_old, q_new = np.load(folder / "old-q.npy"), np.asarray(eq.slave_position)
        both = np.isfinite(q_old) & np.isfinite(q_new)
        same_nan = bool(np.array_equal(np.isnan(q_old), np.isnan(q_new)))
        change = float(np.max(np.abs(q_old[both] - q_new[both])))
        for label, key in (
            ("point dipoles, NumPy path", "dipole_s"),
            ("finite magnets", "finite_s"),
        ):
            seconds = old[key]
            ratio = old["finite_s"] / seconds
            rate = POINTS / seconds
            print(
                f"   before: {label:<26} {seconds:6.3f} s {rate:>11,.0f} /s finite/this {ratio:.2f}"
            )
            rows.append(f"| before: {label} | {seconds:.3f} s | {rate:,.0f} | {ratio:.2f} | |")
        print(f"   largest change of the slave position, finite today - before: {change:.1e} "
              f"(same points without an equilibrium: {same_nan})")  # fmt: skip
        rows.append("")
        rows.append(f"Largest change of the slave's position, finite magnets today - before: "
                    f"{change:.1e} (in units of `q`, m); the same points without an equilibrium: "
                    f"{'yes' if same_nan else 'no'}.")  # fmt: skip
    eqs = [with_kernel(k, lambda k=k: ud.solve_flat(cases["finite magnets"][1], t, theta))
           for k in ("numpy", "numba")]  # fmt: skip
    q_np, q_nb = (np.asarray(e.slave_position) for e in eqs)
    agree = float(np.nanmax(np.abs(q_np - q_nb)))
    flags = bool(np.array_equal(np.asarray(eqs[0].failures), np.asarray(eqs[1].failures)))
    print(f"   finite magnets, compiled - NumPy: slave position within {agree:.1e} m, "
          f"the same flags: {flags}")  # fmt: skip
    rows.append("")
    rows.append(f"Finite magnets, compiled search - NumPy path: the slave's position within "
                f"{agree:.1e} m; the same failure flags: {'yes' if flags else 'no'}.")  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="also write the tables (Markdown) here")
    parser.add_argument("--baseline", default=BASELINE, help="commit of the baseline's code")
    args = parser.parse_args(argv)
    load = f"{os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else "?"
    print(f"load average {load} at the start")
    rows: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        src = baseline_tree(args.baseline, folder)
        cache = table_build(rows, src, folder)
        flat_sweep(rows, src, folder, cache)
    if args.write:
        write_results(args.write, "finite_bench.py", "python benchmarks/finite_bench.py",
                      f"CPU time; baseline: commit {args.baseline[:10]}", rows)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
