"""The flat equilibrium search, NumPy path against the compiled (Numba) loop, side by side.

Run by hand, not in the test suite::

    python benchmarks/kernel_bench.py                    # prints the tables (a few minutes)
    python benchmarks/kernel_bench.py --write benchmarks/results/kernel.md

Every workload runs in this one process through both paths (``UPSIDEDOWN_KERNEL=numpy``, the
baseline, and ``UPSIDEDOWN_KERNEL=numba``), timed as CPU time of this process
(``time.process_time``, the best of a few repeats; the rates of part 1 in rounds, every
case once a round): on a shared machine CPU time shows the
work, wall time the other jobs. Printed (and, with ``--write``, written as the Markdown that
docs/explanation/performance.md includes):

1. full flat equilibria (``solve_flat``: search, master balance, conditions, clearances) per
   second: the 201 x 1001 grid of benchmarks/bench.py and random batches of 1e4 and 1e5
   points (random designs and ramps), the grid on a bend, and the flat grid through the
   separate compiled loops (the search and the contact forces, the rest in NumPy);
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
#: Repeats of each rate measured, the best kept: the machine's speed varies (a shared host).
REPEATS = 7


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
    rows.append("| workload | NumPy path (baseline) | compiled | ratio |")
    rows.append("|---|---|---|---|")
    prototype = ud.Params.from_robot(ud.prototype())
    grid = (np.linspace(0.001, 0.006, 201)[:, None], np.radians(np.linspace(-90, 90, 1001)))
    cases = {"201 x 1001 grid (prototype)": (prototype, grid, 201 * 1001)}
    for n in (10_000, 100_000):
        params, args = random_batch(n)
        cases[f"{n:.0e} random points (designs, ramps)"] = (params, args, n)
    cases["201 x 1001 grid on a 0.3 m bend (concave)"] = (prototype, grid + (0.3,), 201 * 1001)
    # every case and path in turn, round after round, each its best round: a slow spell of
    # the machine (identical runs here differ up to 2x) then slows one round, not one case
    solves = {}
    for label, (params, args, _n) in cases.items():
        how = ud.solve_cylinder if "bend" in label else ud.solve_flat
        for kernel in PATHS:
            solve = lambda params=params, args=args, how=how: how(params, *args)  # noqa: E731
            with_kernel(kernel, solve)  # warm-up (and the compile cache)
            solves[label, kernel] = solve
    best = dict.fromkeys(solves, math.inf)
    for _ in range(REPEATS):
        for (label, kernel), solve in solves.items():
            cpu = with_kernel(kernel, lambda solve=solve: best_cpu_of(solve, 1))
            best[label, kernel] = min(best[label, kernel], cpu)
    for label, (_, _, n) in cases.items():
        got = {kernel: n / best[label, kernel] for kernel in PATHS}
        ratio = got["numba"] / got["numpy"]
        print(f"   {label:<36} {got['numpy']:>12,.0f} /s {got['numba']:>12,.0f} /s {ratio:5.1f}x")
        rows.append(f"| {label} | {got['numpy']:,.0f} /s | {got['numba']:,.0f} /s | {ratio:.1f}x |")
    # the flat grid through the separate compiled loops (search, then contact forces, with the
    # track, the flags and the clearances in NumPy), as before the whole-solve loop
    from upsidedown.statics.solve import ride  # noqa: PLC0415
    from upsidedown.statics.tracks import flat_track  # noqa: PLC0415

    apart = lambda: ride(prototype, flat_track(prototype, grid[0], 0.0, 0.0), grid[1])  # noqa: E731
    with_kernel("numba", apart)
    rate = 201 * 1001 / with_kernel("numba", lambda: best_cpu_of(apart, REPEATS))
    print(f"   201 x 1001 grid, the compiled loops apart: {rate:,.0f} /s")
    rows.append(f"| 201 x 1001 grid, the compiled search and contact-force loops apart, the rest "
                f"NumPy (`ride`) | | {rate:,.0f} /s | |")  # fmt: skip


def small_batches(rows: list[str]) -> None:
    print("\n2. one solve_flat call, CPU time (target: n = 48 <= 100 us, n = 1 <= 30 us)")
    rows.append("")
    rows.append("| one `solve_flat` call | NumPy path (baseline) | compiled | target |")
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
    from upsidedown.statics import compiled
    compiled.prepare()
    t4 = time.process_time()
    print(t1 - t0, t3 - t2, t4 - t3)
    """
)


def start_up(rows: list[str]) -> None:
    print("\n3. the compiled loop in a fresh process (CPU time)")
    rows.append("")
    rows.append(
        "| compiled loops, fresh process | `import numba` | first call (the flat solve's "
        "loop) | then `compiled.prepare()` (the bent solve and the contact forces) |"
    )
    rows.append("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, **{KERNEL_VARIABLE: "numba"})
        for label in ("cold (empty cache: compiles)", "warm (read from the cache)"):
            out = subprocess.run(
                [sys.executable, "-c", START], env=env, capture_output=True, text=True, check=True
            )
            imp, first, rest = (float(x) for x in out.stdout.split())
            print(f"   {label:<30} import numba {imp:5.2f} s, first call {first:5.2f} s, "
                  f"prepare {rest:5.2f} s")  # fmt: skip
            rows.append(f"| {label} | {imp:.2f} s | {first:.2f} s | {rest:.2f} s |")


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


PLAIN = textwrap.dedent(
    """
    The slave's equilibrium search alone, per point: the compiled loop, the NumPy path, and a
    plain Python loop of the same search (math on floats, the grid outwards from the aligned
    pose, then SciPy's brentq to 1e-12 m: what one would write by hand, point by point).
    """
)


def plain_search(ev, i: int, grid_points: int = 25) -> float:
    """Point ``i``'s stable equilibrium, by hand: the virtual force in plain Python floats."""
    from scipy.optimize import brentq  # noqa: PLC0415

    v = {k: (x if isinstance(x, float) else float(x[i])) for k, x in ev.v.items()}
    rows = [float(r) for r in np.broadcast_to(ev.rows, (ev.size, 9))[i]]
    alts = np.broadcast_to(ev.alternatives, (ev.size, 3, 9))[i].tolist()
    k_force, k_field = 3 * ev.mu0 / (4 * math.pi), ev.mu0 / (4 * math.pi)

    def virtual(q: float) -> float:
        rx, ry = v["x0"] + q * v["dx"], v["y0"] - q * v["dy"]
        r2 = rx * rx + ry * ry
        dist = math.sqrt(r2)
        ux, uy = rx / dist, ry / dist
        mr, tx, ty = v["mr"], v["tx"], v["ty"]
        s_u, t_u = -mr * uy, tx * ux + ty * uy
        radial = -mr * ty - 5 * s_u * t_u
        fx = k_force / (r2 * r2) * (s_u * tx + radial * ux)
        fy = k_force / (r2 * r2) * (s_u * ty - t_u * mr + radial * uy)
        tau = k_field / (r2 * dist) * (tx * (3 * uy * s_u + mr) - ty * (3 * ux * s_u))
        c, sn = v["c"], v["sn"]
        bx, by = c * fx - sn * fy + v["wx"], sn * fx + c * fy + v["wy"]
        torque = tau + v["torque_g"]
        load = lambda r: -(r[0] * bx + r[1] * by + r[2] * torque)  # noqa: E731
        if load(rows[0:3]) < 0 or load(rows[3:6]) < 0:
            for (s0, s1), a in zip(((-1, 1), (1, -1), (-1, -1)), alts, strict=True):
                if s0 * load(a[0:3]) >= 0 and s1 * load(a[3:6]) >= 0:
                    return load(a[6:9])
        return load(rows[6:9])

    grid = [v["aligned"] + v["half"] * (2 * j / (grid_points - 1) - 1) for j in range(grid_points)]
    centre = grid_points // 2
    for k in sorted(range(grid_points - 1), key=lambda k: (abs(k + 0.5 - centre), k)):
        lo, hi = virtual(grid[k]), virtual(grid[k + 1])
        if lo > 0 and hi <= 0:
            return brentq(virtual, grid[k], grid[k + 1], xtol=1e-12 / v["length_per_q"])
    return math.nan


def one_point_at_a_time(ev):
    """The compiled one-point search (``compiled.search_point``) over every point of ``ev``,
    one after the other (the compiled loop before the lanes), same inputs as ``dipole_search``:
    a function of no argument that runs it and returns the positions."""
    import numba  # noqa: PLC0415

    from upsidedown.statics import compiled  # noqa: PLC0415

    compiled.point_functions()
    point = compiled._POINT
    keys = compiled.FLAT_KEYS if ev.flat else compiled.BENT_KEYS
    kind = compiled.FLAT if ev.flat else (compiled.CONCAVE if ev.concave else compiled.CONVEX)
    n = ev.size
    lines = compiled.point_lines(ev.v, keys + ("aligned", "half", "length_per_q"), (n,))
    d, (aligned, half, length_per_q) = lines[: len(keys)], lines[len(keys) :]
    design, (rows, alts) = compiled.by_design(
        ev.shape, (ev.design_rows, 1), (ev.design_alternatives, 2)
    )
    offsets, order = compiled._grid(25)
    mu0 = float(ev.mu0)

    @numba.njit(**compiled._OPTIONS)
    def loop(d, rows, alts, design, aligned, half, length_per_q, patterns, offsets, order,
             values, have, position):  # fmt: skip
        for i in range(position.shape[0]):
            p = (d[0][i], d[1][i], d[2][i], d[3][i], d[4][i], d[5][i],
                 d[6][i], d[7][i], d[8][i], d[9][i], d[10][i], d[11][i])  # fmt: skip
            r = design[i]
            position[i] = point(
                kind, p, rows[r], alts[r], aligned[i], half[i], length_per_q[i],
                3 * mu0 / (4 * np.pi), mu0 / (4 * np.pi), patterns, offsets, order, 1e-12, 100,
                values, have,
            )[0]  # fmt: skip

    def run():
        position = np.empty(n)
        loop(d, rows, alts, design, aligned, half, length_per_q, compiled._PATTERNS, offsets,
             order, np.empty(25), np.zeros(25, dtype=bool), position)  # fmt: skip
        return position

    return run


def searches(rows: list[str], n_plain: int) -> None:
    from upsidedown.statics.balances import Balances  # noqa: PLC0415
    from upsidedown.statics.compiled import dipole_search  # noqa: PLC0415
    from upsidedown.statics.evaluators import evaluator_for  # noqa: PLC0415
    from upsidedown.statics.roots import find_equilibrium  # noqa: PLC0415
    from upsidedown.statics.tracks import flat_track  # noqa: PLC0415

    print("\n5." + PLAIN.rstrip())
    params = ud.Params.from_robot(ud.prototype())
    t = np.linspace(0.001, 0.006, 201)[:, None]
    theta = np.radians(np.linspace(-90, 90, 1001))
    solver = Balances(params, flat_track(params, t, 0.0, 0.0), theta)
    ev = evaluator_for(solver)
    compiled = ev.size / best_cpu_of(lambda: dipole_search(ev), 3)
    alone = one_point_at_a_time(ev)
    assert np.array_equal(alone(), dipole_search(ev)[0], equal_nan=True)  # the same bits
    one_by_one = ev.size / best_cpu_of(alone, 3)
    numpy_path = ev.size / with_kernel("numpy", lambda: best_cpu_of(
        lambda: find_equilibrium(solver), 3))  # fmt: skip
    picks = np.random.default_rng(2).choice(ev.size, n_plain, replace=False)
    start = time.process_time()
    plain = [plain_search(ev, int(i)) for i in picks]
    plain_rate = n_plain / (time.process_time() - start)
    position = dipole_search(ev)[0][picks]
    agree = np.nanmax(np.abs(np.array(plain) - position))
    print(f"   compiled {compiled:,.0f} /s, one point at a time {one_by_one:,.0f} /s, "
          f"NumPy path {numpy_path:,.0f} /s, plain loop {plain_rate:,.0f} /s "
          f"(positions agree to {agree:.1e} m)")  # fmt: skip
    rows.append("")
    rows.append("| slave equilibrium search alone, 201 x 1001 grid | rate | compiled / this |")
    rows.append("|---|---|---|")
    for label, rate in (
        ("compiled loop (16 points side by side)", compiled),
        ("compiled, one point at a time (the same search, the same bits)", one_by_one),
        ("NumPy path (batched)", numpy_path),
        (f"plain Python loop, point by point (math + SciPy `brentq`; {n_plain:,} points)",
         plain_rate),
    ):  # fmt: skip
        rows.append(f"| {label} | {rate:,.0f} /s | {compiled / rate:,.1f}x |")
    rows.append("")
    rows.append(f"The plain loop's positions agree with the compiled loop's to {agree:.1e} m.")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="also write the tables (Markdown) here")
    parser.add_argument("--reference-points", type=int, default=20)
    parser.add_argument("--plain-points", type=int, default=5000)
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
    searches(rows, args.plain_points)
    if args.write:
        write_results(args.write, "kernel_bench.py", "python benchmarks/kernel_bench.py",
                      f"CPU time, best of {REPEATS} (the rates) or of 3", rows)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
