"""Mutation check: do the tests notice a small error in the physics?

Each mutation below changes one expression of the source (a sign in the slave's pose, the
traction margin scaled by 0.9, a dipole prefactor scaled by 1.001, the slave wheel's friction
halved), in a temporary copy of the project; the tests that cover it then run on the copy, and
the number that fail is reported. Every mutation must make at least one test fail: a mutation
the tests miss is physics the tests do not pin. Not part of the test suite (it runs the physics
tests once per mutation, several minutes in all):

    python tools/mutation_check.py            # every mutation
    python tools/mutation_check.py --list     # what each one changes
    python tools/mutation_check.py traction   # the mutations whose name contains "traction"

Exit status 0 when every mutation was caught, 1 when one was not, 2 when the source no longer
contains the text a mutation changes (update the mutation with the code).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The tests of the physics: balances, independent solvers, closed forms, the paper's trends.
PHYSICS_TESTS = (
    "tests/consistency/test_geometry.py",
    "tests/consistency/test_magnetics_basic.py",
    "tests/consistency/test_planar_statics.py",
    "tests/consistency/test_cylinder.py",
    "tests/consistency/test_batched_vs_reference.py",
    "tests/consistency/test_properties.py",
    "tests/validation/test_fig11_12_trends.py",
    "tests/validation/test_fig14_parking_trends.py",
    "tests/validation/test_parking_friction.py",
    "tests/validation/test_experiment1.py",
    "tests/validation/test_experiment2.py",
    "tests/unit/test_failure_modes.py",
    "tests/unit/test_readme_verdicts.py",
)


@dataclass(frozen=True)
class Mutation:
    name: str
    path: str  # under src/upsidedown
    old: str  # must occur exactly once
    new: str
    why: str
    tests: tuple[str, ...] = PHYSICS_TESTS


MUTATIONS = (
    Mutation(
        "slave-pose-sign",
        "geometry.py",
        "return xi_x + s * cg, xi_y - s * sg,",
        "return xi_x + s * cg, xi_y + s * sg,",
        "the slave's pose on a ramp (Eq. 4-6): the sign of the y component of its travel",
    ),
    Mutation(
        "traction-margin-0.9",
        "conditions.py",
        "margin = 1.0 - traction / capacity",
        "margin = 0.9 * (1.0 - traction / capacity)",
        "the traction margin (Eq. 19) scaled by 0.9",
    ),
    Mutation(
        "dipole-prefactor-1.001-force",
        "magnetics/dipole.py",
        "k = 3 * mu0 / (4 * np.pi) / (r2 * r2)",
        "k = 1.001 * 3 * mu0 / (4 * np.pi) / (r2 * r2)",
        "the prefactor 3 mu0 / (4 pi r^4) of the dipole force (Eq. 3), in dipole_force",
    ),
    Mutation(
        "dipole-prefactor-1.001-planar",
        "magnetics/dipole.py",
        "k_force = 3 * mu0 / (4 * np.pi * r2 * r2)",
        "k_force = 1.001 * 3 * mu0 / (4 * np.pi * r2 * r2)",
        "the same prefactor in planar_dipole_interaction (the statics' dipole model)",
    ),
    Mutation(
        "dipole-prefactor-1.001-kernel",
        "magnetics/dipole.py",
        "k_force = force_constant / (r2 * r2)",
        "k_force = 1.001 * force_constant / (r2 * r2)",
        "the same prefactor in the root finder's flattened dipole kernel (normal_source_terms,"
        " which the NumPy kernel and the compiled search both run)",
    ),
    Mutation(
        "slave-wheel-friction-0.5",
        "statics/balances.py",
        "mu0, mu1 = p.slave.wheel_friction, p.slave.skid_friction",
        "mu0, mu1 = 0.5 * p.slave.wheel_friction, p.slave.skid_friction",
        "the slave wheel's friction coefficient halved in its balance (Eq. 9)",
    ),
)


def _copy_project(into: Path) -> Path:
    """The source and the tests (and what the tests read: docs, README, pyproject) in ``into``."""
    ignore = shutil.ignore_patterns(".venv", ".git", "__pycache__", "*.egg-info", "_build")
    for name in ("src", "tests", "docs"):
        shutil.copytree(ROOT / name, into / name, ignore=ignore)
    for name in ("README.md", "pyproject.toml", "CHANGELOG.md"):
        if (ROOT / name).exists():
            shutil.copy2(ROOT / name, into / name)
    return into


def apply(mutation: Mutation, project: Path) -> None:
    """Change the source of ``project`` as ``mutation`` says (its text must occur once)."""
    path = project / "src" / "upsidedown" / mutation.path
    text = path.read_text(encoding="utf-8")
    if text.count(mutation.old) != 1:
        raise LookupError(
            f"{mutation.name}: {mutation.path} contains {mutation.old!r} "
            f"{text.count(mutation.old)} times, not once"
        )
    path.write_text(text.replace(mutation.old, mutation.new), encoding="utf-8")


def run_tests(project: Path, tests: tuple[str, ...]) -> tuple[int, int, str]:
    """``(failed, passed, summary line)`` of pytest on ``tests`` in ``project``."""
    env = {**os.environ, "PYTHONPATH": str(project / "src"), "PYTHONDONTWRITEBYTECODE": "1"}
    check = subprocess.run(
        [sys.executable, "-c", "import upsidedown; print(upsidedown.__file__)"],
        env=env, cwd=project, capture_output=True, text=True, check=True,
    )  # fmt: skip
    if not check.stdout.strip().startswith(str(project)):  # the copy, not the installed tree
        raise RuntimeError(f"the tests would import {check.stdout.strip()}, not the copy")
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--tb=no", "-o",
         "addopts=", *tests],
        env=env, cwd=project, capture_output=True, text=True,
    )  # fmt: skip
    lines = [line for line in proc.stdout.splitlines() if line.strip()]
    summary = lines[-1] if lines else proc.stderr.strip()[-200:]
    count = lambda word: int(m.group(1)) if (m := re.search(rf"(\d+) {word}", summary)) else 0  # noqa: E731
    return count("failed") + count("error"), count("passed"), summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("select", nargs="*", help="run the mutations whose name contains this")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--baseline", action="store_true", help="also run the unmutated tests")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.select or any(s in m.name for s in args.select)]
    if args.list or not chosen:
        for m in MUTATIONS:
            print(f"{m.name}: {m.why}\n    {m.path}: {m.old!r} -> {m.new!r}")
        return 0 if chosen else 2
    missed = []
    with tempfile.TemporaryDirectory(prefix="upsidedown-mutation-") as tmp:
        pristine = _copy_project(Path(tmp) / "pristine")
        if args.baseline:
            failed, passed, summary = run_tests(pristine, PHYSICS_TESTS)
            print(f"{'(no mutation)':32} {failed:4d} failed  {passed:4d} passed   {summary}")
        for m in chosen:
            project = Path(tmp) / m.name
            shutil.copytree(pristine, project)
            try:
                apply(m, project)
            except LookupError as err:
                print(f"error: {err}", file=sys.stderr)
                return 2
            failed, passed, summary = run_tests(project, m.tests)
            print(f"{m.name:32} {failed:4d} failed  {passed:4d} passed   {summary}", flush=True)
            if failed == 0:
                missed.append(m.name)
            shutil.rmtree(project)
    if missed:
        print(f"not caught by any test: {', '.join(missed)}")
        return 1
    print(f"every mutation ({len(chosen)}) makes tests fail")
    return 0


if __name__ == "__main__":
    sys.exit(main())
