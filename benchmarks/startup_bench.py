"""Start-up of the ``upsidedown`` commands, side by side with ``python -c "import numpy"``.

Run by hand, not in the test suite::

    python benchmarks/startup_bench.py              # 15 rounds
    python benchmarks/startup_bench.py --rounds 40  # steadier numbers on a busy machine
    python benchmarks/startup_bench.py --write benchmarks/results/startup.md

Each round runs every command once, in turn (so a change of the machine's load hits all of
them alike), as a fresh process, and measures the process's CPU time (user + system, from
``resource.getrusage(RUSAGE_CHILDREN)``), not its wall time: on a shared machine CPU time shows
the work itself. Printed: the smallest and the median CPU time of each command and its ratio to
the baseline ``python -c "import numpy"`` (the target: ``upsidedown point`` within 3x), and the
heavy packages each command imported.

The bytecode cache is used as an installed package uses it: ``PYTHONDONTWRITEBYTECODE`` is
removed from the children's environment and one warm-up round writes the ``.pyc`` files first
(without them every start compiles the package's sources, about 70 ms more).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

#: Packages a quick command should not import (they are imported where they are used).
HEAVY = ("scipy", "scipy.optimize", "xarray", "pandas", "matplotlib", "magpylib", "dask")

#: Prints, after running a command in-process, the heavy packages it imported.
PROBE = """
import contextlib, io, json, sys
from upsidedown.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    main(sys.argv[1:])
print(json.dumps([m for m in {heavy!r} if m in sys.modules]))
"""


def commands(python: str) -> dict[str, list[str]]:
    """The commands timed, by label (the first is the baseline)."""
    return {
        'python -c "import numpy"': [python, "-c", "import numpy"],
        'python -c "pass"': [python, "-c", "pass"],
        "upsidedown --version": [python, "-m", "upsidedown", "--version"],
        "upsidedown point": [python, "-m", "upsidedown", "point"],
        "upsidedown point --json": [python, "-m", "upsidedown", "point", "--json"],
    }


def child_cpu_seconds(argv: list[str], env: dict[str, str]) -> float:
    """User + system CPU time (s) of one run of ``argv`` as a child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def imported_heavy(python: str, args: list[str], env: dict[str, str]) -> list[str]:
    """The packages of :data:`HEAVY` that ``upsidedown ARGS`` imports."""
    out = subprocess.run(
        [python, "-c", PROBE.format(heavy=HEAVY), *args],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15, help="runs of every command")
    parser.add_argument("--write", type=Path, help="also write the table (Markdown) here")
    args = parser.parse_args(argv)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    cmds = commands(sys.executable)
    for argv_ in cmds.values():  # warm-up: writes the bytecode caches, fills the disk cache
        child_cpu_seconds(argv_, env)
    times: dict[str, list[float]] = {label: [] for label in cmds}
    for _ in range(args.rounds):
        for label, argv_ in cmds.items():
            times[label].append(child_cpu_seconds(argv_, env))
    load = f"{os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else "?"
    print(f"start-up, CPU time of a fresh process, {args.rounds} rounds (load average {load})")
    print(f"python {sys.version.split()[0]}: {sys.executable}")
    base_label = next(iter(cmds))
    base_min, base_med = min(times[base_label]), statistics.median(times[base_label])
    print(f"  {'command':<28} {'min (s)':>8} {'median (s)':>10} {'ratio min':>9} {'median':>7}")
    rows = [
        "| command | CPU time, min | median | ratio to `import numpy` (min) | (median) |",
        "|---|---|---|---|---|",
    ]
    for label, ts in times.items():
        lo, med = min(ts), statistics.median(ts)
        print(
            f"  {label:<28} {lo:>8.3f} {med:>10.3f} {lo / base_min:>8.2f}x {med / base_med:>6.2f}x"
        )
        rows.append(
            f"| `{label}` | {lo:.3f} s | {med:.3f} s "
            f"| {lo / base_min:.2f}x | {med / base_med:.2f}x |"
        )
    print("  target: upsidedown point <= 3x the baseline")
    imports = []
    for args_ in (["point"], ["--version"]):
        heavy = ", ".join(imported_heavy(sys.executable, args_, env))
        line = f"upsidedown {' '.join(args_)} imports: {heavy or 'none of ' + ', '.join(HEAVY)}"
        print("  " + line)
        imports.append(line)
    if args.write:
        from bench import write_results  # noqa: PLC0415 - the same header as every benchmark

        lines = [*rows, "", *(f"- {line}" for line in imports)]
        write_results(args.write, "startup_bench.py",
                      f"python benchmarks/startup_bench.py --rounds {args.rounds}",
                      "CPU time of a fresh process, bytecode cached", lines)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
