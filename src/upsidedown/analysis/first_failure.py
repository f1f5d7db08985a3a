"""Where an operating condition first fails along a path coordinate, root-found.

A grid over the coordinate (a ramp's travel, a route segment's position) brackets the first
failure between the last working grid point and the first failing one; bisection on the
failure indicator (``flags != 0``) then narrows that bracket. Bisecting the indicator, not one
continuous quantity, finds the crossing whichever condition fails first, and the flags at the
failing end name it. A failure confined between two grid points is not seen: the grid spacing
bounds what is missed (docs/model.md, "Numerical method").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..conditions import NamedFailures

__all__ = ["FirstFailure", "bisect_first_failure", "first_failure_on_grid"]


@dataclass(frozen=True)
class FirstFailure(NamedFailures):
    """The first failing value of a path coordinate and how it was found.

    Attributes
    ----------
    value : float — the coordinate (its own unit, e.g. m of ramp travel) where a condition
        first fails: the failing end of the final bracket.
    flags : int — :class:`~upsidedown.conditions.Failure` flags at ``value``.
    bracket : (float, float) — the final bracket, (last working, first failing); both
        ``value`` when the path fails at its first grid point.
    iterations : int — bisection steps taken.
    converged : bool — the bracket is no wider than the tolerance asked for.
    """

    value: float
    flags: int
    bracket: tuple[float, float]
    iterations: int
    converged: bool

    def to_dict(self) -> dict:
        return {
            "value": self.value,
            "failures": self.failures,
            "bracket": list(self.bracket),
            "iterations": self.iterations,
            "converged": self.converged,
        }


def bisect_first_failure(
    flags_at: Callable[[float], int],
    good: float,
    bad: float,
    bad_flags: int,
    xtol: float,
    max_iterations: int = 100,
) -> FirstFailure:
    """Bisect the failure indicator between a working ``good`` and a failing ``bad``.

    ``flags_at(x)`` gives the Failure flags at one coordinate ``x``; ``bad_flags`` are those
    at ``bad``. Halves the bracket until it is no wider than ``xtol`` (same unit as ``x``), at
    most ``max_iterations`` times.
    """
    iterations = 0
    while iterations < max_iterations and abs(bad - good) > xtol:
        mid = 0.5 * (good + bad)
        flags = int(flags_at(mid))
        if flags:
            bad, bad_flags = mid, flags
        else:
            good = mid
        iterations += 1
    return FirstFailure(
        value=float(bad),
        flags=int(bad_flags),
        bracket=(float(good), float(bad)),
        iterations=iterations,
        converged=abs(bad - good) <= xtol,
    )


def first_failure_on_grid(
    flags_at: Callable[[np.ndarray], ArrayLike],
    grid: ArrayLike,
    xtol: float,
    grid_flags: ArrayLike | None = None,
    max_iterations: int = 100,
) -> FirstFailure | None:
    """The first failure along ``grid`` (increasing), refined by bisection to ``xtol``.

    ``flags_at(x)`` gives the Failure flags at an array of coordinates; ``grid_flags`` are
    those of ``grid`` when already solved. None when no grid point fails; a failure at the
    first grid point is reported there (nothing before it to bracket with).
    """
    grid = np.asarray(grid, dtype=float)
    flags = np.asarray(flags_at(grid) if grid_flags is None else grid_flags).ravel()
    bad = np.nonzero(flags)[0]
    if bad.size == 0:
        return None
    j = int(bad[0])
    if j == 0:
        start = float(grid[0])
        return FirstFailure(start, int(flags[0]), (start, start), 0, True)
    return bisect_first_failure(
        lambda x: int(np.asarray(flags_at(np.asarray(x, dtype=float))).ravel()[0]),
        float(grid[j - 1]),
        float(grid[j]),
        int(flags[j]),
        xtol,
        max_iterations,
    )
