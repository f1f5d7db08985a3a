"""Performance benchmarks of upsidedown (issue 5). Run by hand, not in the test suite:

    python benchmarks/bench.py            # everything (about a minute on 2 cores)
    python benchmarks/bench.py --quick    # smaller sizes, for a smoke run

Prints, for one run on this machine:

1. point-dipole force + torque evaluations per second, N = 1e2, 1e4, 1e6, through the 3-D
   public API (``dipole_force`` + ``dipole_torque`` on (N, 3) arrays) and the planar kernel
   the statics use (``planar_dipole_interaction``: force and both torques). Target >= 5e6/s
   for N >= 1e4.
2. full planar equilibria per second (slave equilibrium, master balance, traction margin)
   through the sweep engine on a large t x theta grid, against a per-point loop of the scalar
   reference solver (``reference.reference_point``: np.linalg.solve + brentq) on the same
   kind of points. Targets: >= 200,000/s and >= 100x the reference loop.
3. Experiment 2 (16 slip angles on the 0.3 m bend), wall time. Target < 1 s.
4. the full figure set (compute, draw, save to a temporary folder), wall time.
5. finite magnets (``--magnet-model finite``, a cached spline table): batched equilibria per
   second on a bend and a ramp (1,000 designs x 91 gravity angles), and the finite model's
   poses evaluated per equilibrium (the search evaluates only the points still iterating).
   The first run builds the table (seconds), later ones read it from the disk cache.

The machine is shared: numbers are the best of a few repeats. Nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import math
import os
import platform
import sys
import tempfile
import time

import numpy as np

import upsidedown as ud
from upsidedown.magnetics import dipole_force, dipole_torque, planar_dipole_interaction
from upsidedown.reference import reference_point
from upsidedown.studies.sweep import sweep


def best_of(fn, repeats: int) -> float:
    """Smallest wall time (s) of ``repeats`` calls of ``fn``."""
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def best_cpu_of(fn, repeats: int) -> float:
    """Smallest CPU time (s) of this process over ``repeats`` calls: on a shared machine it
    shows the work itself, not the waiting for a core."""
    best = math.inf
    for _ in range(repeats):
        start = time.process_time()
        fn()
        best = min(best, time.process_time() - start)
    return best


def machine() -> str:
    cpu = platform.processor() or "unknown cpu"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    blas = ""
    try:
        from threadpoolctl import threadpool_info

        info = [f"{i.get('internal_api')} {i.get('version')}" for i in threadpool_info()]
        blas = "; " + ", ".join(info)
    except ImportError:
        pass
    env = {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE") if k in os.environ}
    return (
        f"{cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, "
        f"NumPy {np.__version__}{blas}; env {env or 'no OPENBLAS_* overrides'}"
    )


def write_results(path, script: str, command: str, what: str, lines: list[str]) -> None:
    """Write a benchmark's tables (Markdown ``lines``) to ``path`` for the performance page,
    headed by the marker naming ``script``, the ``command`` run, the machine, the load and the
    time, and ``what`` was measured."""
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    load = f"{os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else "?"
    text = [
        f"<!-- written by benchmarks/{script} --write; do not edit by hand -->",
        "",
        f"`{command}` (machine: {machine()}; load average {load} at the end; {now}; {what}):",
        "",
        *lines,
        "",
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(text), encoding="utf-8")
    print(f"written to {path}")


def bench_dipoles(sizes) -> None:
    print("\n1. dipole force + torque evaluations per second")
    print(f"   {'N':>9}  {'3-D API (/s)':>14}  {'planar kernel (/s)':>18}")
    rng = np.random.default_rng(0)
    for n in sizes:
        ms = rng.normal(size=(n, 3))
        mt = rng.normal(size=(n, 3))
        r = rng.normal(size=(n, 3)) * 0.02 + 0.01
        repeats = max(3, int(2e6 // n))

        def api(ms=ms, mt=mt, r=r):
            dipole_force(ms, mt, r)
            dipole_torque(ms, mt, r)

        planar_args = [np.ascontiguousarray(a) for a in (*ms.T[:2], *mt.T[:2], *r.T[:2])]

        def planar(a=planar_args):
            planar_dipole_interaction((a[0], a[1]), (a[2], a[3]), a[4], a[5])

        t_api = best_of(api, min(repeats, 20))
        t_planar = best_of(planar, min(repeats, 20))
        print(f"   {n:>9.0e}  {n / t_api:>14.3e}  {n / t_planar:>18.3e}")


def bench_equilibria(n_t: int, n_theta: int, n_ref: int) -> None:
    print("\n2. full planar equilibria (slave s_eq + master + traction margin) per second")
    robot = ud.prototype()
    theta = np.radians(np.linspace(-90.0, 90.0, n_theta))  # the sweep takes radians
    over = {"t": np.linspace(0.001, 0.006, n_t), "theta": theta}
    points = n_t * n_theta
    sweep(robot, {"t": over["t"][:3], "theta": over["theta"][:3]})  # warm-up (imports)
    t_sweep = best_of(lambda: sweep(robot, over), 3)
    cpu_sweep = best_cpu_of(lambda: sweep(robot, over), 2)
    ds = sweep(robot, over, quantities=["traction_margin"])
    params = ud.Params.from_robot(robot)
    t_core = best_of(lambda: ud.solve_flat(params, over["t"][:, None], over["theta"][None, :]), 3)
    rng = np.random.default_rng(1)
    ts = rng.uniform(0.001, 0.006, n_ref)
    thetas = rng.uniform(-math.pi / 2, math.pi / 2, n_ref)
    start = time.perf_counter()
    for t, theta in zip(ts, thetas, strict=True):
        reference_point(robot, "flat", t, theta)
    t_ref = (time.perf_counter() - start) / n_ref
    start = time.perf_counter()
    for t, theta in zip(ts, thetas, strict=True):
        ud.solve_flat(params, t, theta)
    t_scalar_core = (time.perf_counter() - start) / n_ref
    rate_sweep = points / t_sweep
    print(f"   grid t {n_t} x theta {n_theta} = {points:,} points, {ds['ok'].mean():.1%} ok")
    print(f"   sweep engine (all quantities, Dataset) : {rate_sweep:>12,.0f} /s")
    print(f"   the same, per second of CPU time        : {points / cpu_sweep:>12,.0f} /s")
    print(f"   batched core solve_flat on the grid     : {points / t_core:>12,.0f} /s")
    t_cyl = best_of(lambda: sweep(robot, over, surface="cylinder"), 2)
    print(f"   sweep engine, cylinder rho = 0.3 m      : {points / t_cyl:>12,.0f} /s")
    print(f"   reference loop (brentq, 1 point a call) : {1 / t_ref:>12,.1f} /s  ({n_ref} points)")
    print(f"   batched core called per point (loop)    : {1 / t_scalar_core:>12,.0f} /s")
    print(f"   ratio sweep / reference loop            : {rate_sweep * t_ref:>12,.0f} x")
    print(f"   ratio sweep / batched core per point    : {rate_sweep * t_scalar_core:>12,.0f} x")


def bench_experiment2() -> None:
    print("\n3. Experiment 2 (16 slip angles on the 0.3 m bend)")
    try:
        from upsidedown.analysis import experiment_slip
    except ImportError:
        print("   skipped: upsidedown.analysis.experiment_slip is not available")
        return
    robot = ud.prototype()
    experiment_slip(robot)  # warm-up
    wall = best_of(lambda: experiment_slip(robot), 3)
    points = experiment_slip(robot).points()
    print(f"   {len(points)} points in {wall:.3f} s (best of 3)")


def bench_figures() -> None:
    print("\n4. the full figure set")
    try:
        from upsidedown.figures import figure_names, make_figures
    except ImportError:
        print("   skipped: upsidedown.figures is not available")
        return
    robot = ud.prototype()
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        outputs = make_figures(robot, tmp)
        wall = time.perf_counter() - start
    print(f"   {len(outputs)} figures ({', '.join(figure_names())}) in {wall:.2f} s")


def bench_finite(n_designs: int) -> None:
    print("\n5. finite magnets: batched equilibria (spline table)")
    try:
        from upsidedown.analysis import make_params
        from upsidedown.magnetics.finite import FiniteMagnetModel
    except ImportError as err:
        print(f"   skipped: {err}")
        return
    robot = ud.prototype()
    start = time.perf_counter()
    try:
        make_params(robot, "finite")  # builds (once) or loads the table
    except ImportError as err:
        print(f"   skipped: {err}")
        return
    print(f"   table ready in {time.perf_counter() - start:.1f} s (built or read from the cache)")
    theta = np.radians(np.linspace(-90.0, 90.0, 91))
    t = robot.sheet.thickness_m
    cases = {
        "bend rho 0.3 m, magnet_moment": (
            {"magnet_moment": np.linspace(0.6, 1.2, n_designs)[:, None]},
            lambda p: ud.solve_cylinder(p, t, theta, 0.3),
        ),
        "ramp 15 deg, slave_mass": (
            {"slave_mass": np.linspace(0.05, 0.4, n_designs)[:, None]},
            lambda p: ud.solve_flat(p, t, theta, 0.02, math.radians(15.0)),
        ),
    }
    original = FiniteMagnetModel.interaction
    poses = [0]

    def counted(self, rx, ry, phi):
        poses[0] += np.broadcast(rx, ry, phi).size
        return original(self, rx, ry, phi)

    for name, (overrides, solve) in cases.items():
        params = make_params(robot, "finite", **overrides)
        points = n_designs * theta.size
        wall = best_of(lambda solve=solve, params=params: solve(params), 2)
        FiniteMagnetModel.interaction = counted
        try:
            poses[0] = 0
            solve(params)
        finally:
            FiniteMagnetModel.interaction = original
        print(
            f"   {name:<30}: {points:,} points in {wall:.2f} s = {points / wall:>9,.0f} /s, "
            f"{poses[0] / points:.1f} poses a point"
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes (smoke run)")
    parser.add_argument("--skip-figures", action="store_true", help="leave out the figure set")
    parser.add_argument(
        "--skip-finite", action="store_true", help="leave out the finite-magnet model"
    )
    args = parser.parse_args(argv)
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    print(f"upsidedown {ud.__version__} benchmarks, {now}")
    print(f"machine: {machine()}")
    if hasattr(os, "getloadavg"):
        print(f"load average before the run: {os.getloadavg()[0]:.1f} ({os.cpu_count()} cores)")
    print(f"command: {sys.executable} {' '.join(sys.argv)}")
    sizes = (100, 10_000, 100_000) if args.quick else (100, 10_000, 1_000_000)
    bench_dipoles(sizes)
    if args.quick:
        bench_equilibria(51, 181, 5)
    else:
        bench_equilibria(201, 1001, 20)
    bench_experiment2()
    if not args.skip_figures:
        bench_figures()
    if not args.skip_finite:
        bench_finite(100 if args.quick else 1000)
    return 0


if __name__ == "__main__":
    sys.exit(main())
