"""CPU time of the README's calibration (the shipped example measurements, finite magnets).
Run by hand, not in the test suite:

    python benchmarks/calibration_bench.py      # from the repository's root

The force table is built (or read from the cache) first and not counted; the fit's CPU time
(``time.process_time``: the machine may be shared, and wall time would show the waiting) is
printed with whether it recovered the truth. The target is under 30 s of CPU time. Nothing here
asserts a time.
"""

from __future__ import annotations

import platform
import time

from upsidedown import prototype
from upsidedown.calibration import calibrate, read_measurements
from upsidedown.calibration.examples import EXAMPLE_TRUTH, data_path
from upsidedown.magnetics.finite import finite_model

FILES = ("example_pull.csv", "example_exp1.csv", "example_exp2.csv")


def main() -> None:
    finite_model(prototype())  # the table, outside the timing
    datasets = [read_measurements(data_path(f)) for f in FILES]
    started = time.process_time()
    fit = calibrate(prototype(), datasets, list(EXAMPLE_TRUTH), "finite")
    cpu = time.process_time() - started
    recovered = all(
        p.ci95 and p.ci95[0] < EXAMPLE_TRUTH[p.name] < p.ci95[1] for p in fit.parameters
    )
    print(f"{platform.processor() or platform.machine()}, Python {platform.python_version()}")
    print(
        f"calibration of {', '.join(EXAMPLE_TRUTH)}: {cpu:.1f} s of CPU time (target < 30 s); "
        f"converged {fit.converged}, truth inside every 95 % interval: {recovered}"
    )


if __name__ == "__main__":
    main()
