"""Performance of the three-dimensional model. Run by hand, not in the test suite:

    python benchmarks/heading_bench.py      # from the repository's root

Prints, for one run on this machine, the CPU time (``time.process_time``: the machine is shared,
so wall time would show the waiting for a core) of:

1. a 37-heading x 37-inclination map of the prototype (the heading figure's grid;
   target < 2 s on one core), and the same map for a design with magnet arrays (a row of three
   master magnets over a pair of slave magnets: 6 pairs);
2. the verdict on a wall (181 headings);
3. the independent one-point reference (SciPy root + linprog) on the same map's points, per
   point, for comparison.

NumPy is pinned to one thread (``OMP_NUM_THREADS=1`` and friends) before it is imported, so the
numbers are for one core. Nothing here asserts a time.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import math  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from bench import best_cpu_of  # noqa: E402 - benchmarks/bench.py, beside this script

from upsidedown.design import ArrayMagnet, prototype  # noqa: E402
from upsidedown.spatial import SpatialParams, solve_heading, wall_verdict  # noqa: E402
from upsidedown.spatial.reference import reference_point  # noqa: E402


def arrays(robot):
    m, s = robot.master.magnet, robot.slave.magnet
    row = tuple(
        ArrayMagnet(y_m=m.height_m, x_m=x, moment_Am2=m.moment_Am2 / 3, direction="-y")
        for x in (-0.012, 0.0, 0.012)
    )
    pair = tuple(
        ArrayMagnet(y_m=s.height_m, x_m=x, moment_Am2=s.moment_Am2 / 2, direction="+y")
        for x in (-0.006, 0.006)
    )
    return robot.model_copy(
        update={
            "master": robot.master.model_copy(update={"magnets": row}),
            "slave": robot.slave.model_copy(update={"magnets": pair}),
        }
    )


def main() -> None:
    robot = prototype()
    headings = np.radians(np.linspace(0, 180, 37))[:, None]
    thetas = np.radians(np.linspace(-90, 90, 37))[None, :]
    print(f"upsidedown three-dimensional model, {platform.processor() or platform.machine()}")
    for label, design in (("prototype (1 x 1 magnets)", robot), ("arrays (3 x 2)", arrays(robot))):
        params = SpatialParams.from_robot(design)
        cpu = best_cpu_of(lambda p=params: solve_heading(p, 0.003, thetas, headings), 5)
        eq = solve_heading(params, 0.003, thetas, headings)
        print(
            f"37 x 37 heading map, {label}: {cpu:.3f} s CPU ({1369 / cpu:,.0f} points/s; "
            f"target < 2 s), at most {int(eq.iterations.max())} iterations"
        )
    cpu = best_cpu_of(lambda: wall_verdict(robot), 3)
    print(f"verdict on a wall (181 headings): {cpu:.3f} s CPU")
    params = SpatialParams.from_robot(robot)
    rng = np.random.default_rng(0)
    sample = [(rng.uniform(-1.5, 1.5), rng.uniform(0, math.pi)) for _ in range(20)]
    start = time.process_time()
    for theta, heading in sample:
        reference_point(params, 0.003, theta, heading)
    per_point = (time.process_time() - start) / len(sample)
    print(
        f"reference (SciPy root + linprog), one point at a time: {per_point * 1e3:.1f} ms CPU a "
        f"point, {1369 * per_point:.1f} s for the map"
    )


if __name__ == "__main__":
    main()
