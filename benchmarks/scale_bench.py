"""Large sweeps: rate and peak memory in memory and streamed to a file, locally and on Dask.

Run by hand, not in the test suite::

    python benchmarks/scale_bench.py                     # 1e4 .. 1e7 points, Dask (minutes)
    python benchmarks/scale_bench.py --big               # and a 1e8-point streamed sweep
    python benchmarks/scale_bench.py --big --write benchmarks/results/scale.md

Every measurement runs in a fresh subprocess (this script with ``--one``), so that its peak
memory is its own: ``resource.getrusage`` ``ru_maxrss`` of that process. A flat sweep of
the prototype over ``t`` (1 to 6 mm) x ``theta`` (-90 to 90 degrees) with the default 18
quantities; the subprocess first streams a small sweep to a file (the imports, the writer's
too, and the compiled search loaded from its cache), then times the sweep itself: wall time
and CPU time of the process. The machine is shared: the load average at the start of each run is
printed beside it; CPU time shows the work, wall time the waiting for a core too.

1. ``sweep`` (results in memory, no file) and ``stream_sweep`` (NetCDF written chunk by
   chunk) on 1e4, 1e5, 1e6 and 1e7 points;
2. with ``--big``: ``stream_sweep`` on 1e8 points (a 15 GB file, removed afterwards);
3. the same 1e7-point streamed sweep in this process (the baseline) and on a local Dask
   cluster of 1, 2 and 4 worker processes of one thread (what ``dask="local:N"`` starts),
   started and warmed up before the clock starts; the workers' CPU time and peak memory
   are their own (``getrusage`` run on each worker);
4. the block size (points handed to the core at once inside a chunk) on 1e6 points, in one
   process, CPU time.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench import machine, write_results  # noqa: E402

SIZES = (10**4, 10**5, 10**6, 10**7)
BIG = 10**8
DASK_POINTS = 10**7
WORKERS = (1, 2, 4)
BLOCKS = (5_000, 10_000, 25_000, 50_000, 100_000, 200_000)


def grid(points: int) -> dict[str, np.ndarray]:
    """``points`` grid points: 100 (or 1000) thicknesses x the rest in inclinations."""
    n_t = 100 if points <= 10**5 else 1000
    return {
        "t": np.linspace(0.001, 0.006, n_t),
        "theta": np.radians(np.linspace(-90.0, 90.0, points // n_t)),
    }


def _worker_usage() -> tuple[float, int]:
    """CPU time (s) and peak RSS (bytes) of this process (run on a Dask worker)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024


def one(mode: str, points: int, workers: int, folder: str) -> dict:
    """One measurement, in this (fresh) process: ``mode`` is "memory" or "stream";
    ``workers`` > 0: on a local Dask cluster of that many worker processes."""
    import upsidedown as ud
    from upsidedown.studies.sweep import stream_sweep, sweep

    robot = ud.prototype()
    out = Path(folder) / "sweep.nc"
    # imports (the writer's too), the compiled search's machine code from its cache
    stream_sweep(robot, grid(10**5), out)
    out.unlink()
    client = cluster = None
    dask = None
    started = 0.0
    if workers:
        from distributed import Client

        from upsidedown.studies.sweep_dask import local_cluster

        started = time.perf_counter()
        cluster = local_cluster(workers)  # what dask="local:N" starts
        client = Client(cluster, set_as_default=False)
        dask = cluster.scheduler_address
        started = time.perf_counter() - started
        sweep(robot, grid(10**5), dask=dask)  # the workers' imports and machine code
        before = client.run(_worker_usage)
    load = os.getloadavg()[0]
    system = resource.getrusage(resource.RUSAGE_SELF).ru_stime
    wall, cpu = time.perf_counter(), time.process_time()
    if mode == "memory":
        ds = sweep(robot, grid(points), dask=dask)
        assert ds["ok"].size == points
        size = 0
    else:
        summary = stream_sweep(robot, grid(points), out, dask=dask)
        assert summary.points == points
        size = out.stat().st_size
        out.unlink()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    system = resource.getrusage(resource.RUSAGE_SELF).ru_stime - system  # the kernel's part
    workers_cpu, worker_rss = 0.0, 0
    if client is not None:
        after = client.run(_worker_usage)
        workers_cpu = sum(after[w][0] - before[w][0] for w in after)
        worker_rss = max(rss for _, rss in after.values())
        client.close()
        cluster.close()
    return {
        "wall": wall,
        "cpu": cpu,
        "system": system,
        "workers_cpu": workers_cpu,
        "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "worker_rss": worker_rss,
        "cluster_start": started,
        "file": size,
        "load": load,
    }


def measure(mode: str, points: int, workers: int = 0) -> dict:
    """:func:`one` in a fresh subprocess."""
    with tempfile.TemporaryDirectory(prefix="scale-bench-") as folder:
        command = [sys.executable, __file__, "--one", mode, str(points), str(workers), folder]
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        if done.returncode:
            raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr}")
        result = json.loads(done.stdout.strip().splitlines()[-1])
    print(f"  {mode} {points:.0e} {workers} workers: {result}", flush=True)
    return result


def mb(nbytes: float) -> str:
    return f"{nbytes / 1e6:,.0f}"


def rate(points: int, seconds: float) -> str:
    return f"{points / seconds / 1e6:.2f}"


def sizes_table(rows: list[str]) -> None:
    rows += [
        "| points | in memory: M points/s (CPU) | wall s | peak RSS MB | B a point above 1e4 "
        "| streamed .nc: M points/s (CPU) | wall s | peak RSS MB | file MB | load avg |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    base = None  # the smallest streamed run's peak: the imports, the warm-up, the solver
    for points in SIZES:
        mem = measure("memory", points)
        st = measure("stream", points)
        base = base or st["rss"]
        per_point = f"{(mem['rss'] - base) / points:,.0f}" if points > SIZES[0] else ""
        rows.append(
            f"| {points:.0e} | {rate(points, mem['cpu'])} | {mem['wall']:.2f} | {mb(mem['rss'])} "
            f"| {per_point} | {rate(points, st['cpu'])} | {st['wall']:.2f} "
            f"| {mb(st['rss'])} | {mb(st['file'])} | {mem['load']:.1f} / {st['load']:.1f} |"
        )
        print(rows[-1], flush=True)


def big_table(rows: list[str]) -> None:
    st = measure("stream", BIG)
    rows += [
        "",
        f"A {BIG:.0e}-point sweep streamed to NetCDF (`stream_sweep`, chunks of 200,000):",
        "",
        "| points | wall s | CPU s | of it in the kernel (system) s | M points/s (CPU) "
        "| M points/s (wall) | peak RSS MB | file MB | bytes a point in the file "
        "| load avg at the start |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        f"| {BIG:.0e} | {st['wall']:.0f} | {st['cpu']:.0f} | {st['system']:.0f} "
        f"| {rate(BIG, st['cpu'])} "
        f"| {rate(BIG, st['wall'])} | {mb(st['rss'])} | {mb(st['file'])} "
        f"| {st['file'] / BIG:.1f} | {st['load']:.1f} |",
    ]
    print(rows[-1], flush=True)


def dask_table(rows: list[str]) -> None:
    rows += [
        "",
        f"The same {DASK_POINTS:.0e}-point streamed sweep in this process (the baseline) and on "
        "a local Dask cluster of N worker processes of one thread each (what `local:N` "
        "starts; started and warmed up before the clock starts, the start timed apart); "
        "CPU time of the coordinator and of the workers:",
        "",
        "| where | wall s | speed-up vs 1 worker | coordinator CPU s | workers CPU s "
        "| M points/s (wall) | peak RSS MB: coordinator / largest worker | cluster start s "
        "| load avg |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    base = measure("stream", DASK_POINTS)
    rows.append(
        f"| this process (baseline) | {base['wall']:.1f} | | {base['cpu']:.1f} | "
        f"| {rate(DASK_POINTS, base['wall'])} | {mb(base['rss'])} | | {base['load']:.1f} |"
    )
    print(rows[-1], flush=True)
    first = None
    for workers in WORKERS:
        r = measure("stream", DASK_POINTS, workers)
        first = first or r["wall"]
        rows.append(
            f"| local:{workers} | {r['wall']:.1f} | {first / r['wall']:.2f}x | {r['cpu']:.1f} "
            f"| {r['workers_cpu']:.1f} | {rate(DASK_POINTS, r['wall'])} "
            f"| {mb(r['rss'])} / {mb(r['worker_rss'])} | {r['cluster_start']:.1f} "
            f"| {r['load']:.1f} |"
        )
        print(rows[-1], flush=True)


def blocks_table(rows: list[str]) -> None:
    import upsidedown as ud
    from upsidedown.studies import sweep as sweep_mod

    robot = ud.prototype()
    points = 10**6
    over = grid(points)
    rows += [
        "",
        f"Block size (points handed to the core at once inside a chunk), {points:.0e} points "
        "in memory, chunks of max(200,000, block), CPU time of one run in this process "
        "(the block size of the path in use: the compiled core's where Numba is installed):",
        "",
        "| block | M points/s (CPU) | load avg |",
        "|---:|---:|---:|",
    ]
    default = sweep_mod._block_size()
    saved = sweep_mod._BLOCK, sweep_mod._COMPILED_BLOCK
    sweep_mod.sweep(robot, grid(10**5))
    try:
        for block in BLOCKS:
            sweep_mod._BLOCK = sweep_mod._COMPILED_BLOCK = block
            load = os.getloadavg()[0]
            cpu = time.process_time()
            sweep_mod.sweep(robot, over, chunk_size=max(200_000, block))
            cpu = time.process_time() - cpu
            mark = " (default)" if block == default else ""
            rows.append(f"| {block:,}{mark} | {rate(points, cpu)} | {load:.1f} |")
            print(rows[-1], flush=True)
    finally:
        sweep_mod._BLOCK, sweep_mod._COMPILED_BLOCK = saved


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--one":
        mode, points, workers, folder = argv[1:]
        print(json.dumps(one(mode, int(points), int(workers), folder)))
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="also write the tables (Markdown) here")
    parser.add_argument("--big", action="store_true", help=f"also stream {BIG:.0e} points")
    args = parser.parse_args(argv)
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f} at the start; {now}")
    rows: list[str] = []
    sizes_table(rows)
    if args.big:
        big_table(rows)
    dask_table(rows)
    blocks_table(rows)
    if args.write:
        command = "python benchmarks/scale_bench.py" + (" --big" if args.big else "")
        what = "wall and CPU time of one run each, peak RSS of a fresh process"
        write_results(args.write, "scale_bench.py", command, what, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
