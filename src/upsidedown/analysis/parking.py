"""Parking (Phase E, Section 3.4, Figures 9 and 14a) and the break-free thickness (Exp. 1).

The conditions of the slot: docs/model.md, "Parking and engaging (Section 3.4)". The
translation from the balances' flags to the slot's two conditions is written once here
(:func:`approach_failures`, :func:`drive_away_failures`) and used by the phases, the routes
and the report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..conditions import Failure, ranked_margin
from ..design import Robot
from ..statics import Equilibrium, Params, solve_flat, solve_parked
from .models import MagnetModelName, make_params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "PARK_SEARCH_DISTANCES",
    "PARK_SEARCH_POINTS",
    "SLAVE_FLAGS",
    "DRIVE_FLAGS",
    "APPROACH_LABEL",
    "approach_failures",
    "drive_away_failures",
    "ParkingResult",
    "parking_profile",
    "drive_away_offsets",
    "BREAK_FREE_XTOL_M",
    "BreakFreeThickness",
    "break_free_thickness",
]

#: Where the master breaks free is searched up to this many magnet distances from the slave.
PARK_SEARCH_DISTANCES = 12.0
PARK_SEARCH_POINTS = 1201


#: Flags of a configuration that mean the slave is not pulled along on its surface: no stable
#: position under the master, or a contact lost (condition (ii) of Section 3.4).
SLAVE_FLAGS = int(
    Failure.NO_SLAVE_EQUILIBRIUM | Failure.SLAVE_WHEEL_LIFTED | Failure.SLAVE_SKID_LIFTED
)
#: Flags of a drive-away configuration that mean the master's wheel cannot drive it away: the
#: wheel slips, or it carries no load (condition (i) of Section 3.4).
DRIVE_FLAGS = int(Failure.WHEEL_SLIP | Failure.MASTER_WHEEL_LIFTED)

#: The approach configuration in words (the slave riding with the master in the slot).
APPROACH_LABEL = "the approach before the bumper, slave pulled along at the parking gap"


def approach_failures(flags: ArrayLike) -> NDArray[np.int64]:
    """Condition (ii) of Section 3.4 on the approach, element by element.

    ``flags`` are the :class:`~upsidedown.conditions.Failure` flags of the slave riding with
    the master at the parking gap, before the bumper (``solve_flat`` at ``t_park``). Where
    the slave is not pulled along on its surface (:data:`SLAVE_FLAGS`: no stable
    equilibrium, a lifted wheel or skid) ``SLAVE_NOT_PULLED`` is added; the flags keep their
    own names, so a slipping master wheel there stays ``wheel_slip`` alone.
    """
    flags = np.asarray(flags, dtype=np.int64)
    return np.where(flags & SLAVE_FLAGS, flags | int(Failure.SLAVE_NOT_PULLED), flags)


def drive_away_failures(flags: ArrayLike) -> NDArray[np.int64]:
    """Condition (i) of Section 3.4 on the drive-away, element by element.

    ``flags`` are those of the master ahead of the parked slave (``solve_parked``). Where
    its wheel slips or lifts (:data:`DRIVE_FLAGS`) the master cannot break free:
    ``CANNOT_DRIVE_AWAY`` replaces ``WHEEL_SLIP`` (which it restates); a lifted wheel and the
    master's other failures keep their names.
    """
    flags = np.asarray(flags, dtype=np.int64)
    drive = (flags & ~int(Failure.WHEEL_SLIP)) | int(Failure.CANNOT_DRIVE_AWAY)
    return np.where(flags & DRIVE_FLAGS, drive, flags)


def _magnet_distance(robot: Robot, thickness) -> np.ndarray:
    return robot.master.magnet.height_m + np.asarray(thickness) + robot.slave.magnet.height_m


@dataclass(frozen=True)
class ParkingResult:
    """The master driving away from the parked slave (Phase E, Figure 9 and 14a).

    ``offsets_m`` is how far the master is ahead of the parked slave; ``approach`` is the
    slave riding at its equilibrium at the parking gap just before the bumper (condition ii).
    The slot's verdict (:attr:`failures`) is condition (ii) on the approach
    (:func:`approach_failures`) and condition (i) on the drive-away
    (:func:`drive_away_failures`).
    """

    thickness_m: float
    theta_rad: float
    offsets_m: np.ndarray
    equilibrium: Equilibrium
    approach: Equilibrium

    @property
    def worst_margin(self) -> float:
        return float(np.min(ranked_margin(self.equilibrium.traction_margin)))

    @property
    def worst_offset_m(self) -> float:
        return float(self.offsets_m[np.argmin(ranked_margin(self.equilibrium.traction_margin))])

    @property
    def approach_flags(self) -> int:
        """The approach's flags under condition (ii) (:func:`approach_failures`)."""
        return int(approach_failures(self.approach.failures[()]))

    @property
    def drive_away_flags(self) -> NDArray[np.int64]:
        """Each drive-away offset's flags under condition (i) (:func:`drive_away_failures`)."""
        return drive_away_failures(self.equilibrium.failures)

    @property
    def failures(self) -> int:
        """The slot's verdict: the approach's and every drive-away offset's flags, translated
        to Section 3.4 (``SLAVE_NOT_PULLED``, ``CANNOT_DRIVE_AWAY``)."""
        return self.approach_flags | int(np.bitwise_or.reduce(self.drive_away_flags))

    @property
    def slave_pulled(self) -> bool:
        """Condition (ii): before the bumper the slave is pulled along on its surface."""
        return not self.approach_flags & int(Failure.SLAVE_NOT_PULLED)

    @property
    def can_drive_away(self) -> bool:
        """Condition (i): the master breaks free of the parked slave on the whole way."""
        return not self.failures & int(Failure.CANNOT_DRIVE_AWAY)

    @property
    def ok(self) -> bool:
        return self.failures == 0


def parking_profile(
    robot: Robot,
    thickness_m: float | None = None,
    theta_rad: float = -math.pi / 2,
    offsets_m: ArrayLike | None = None,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
    **overrides: ArrayLike,
) -> ParkingResult:
    """Traction margin and forces while the master drives away from the parked slave."""
    t = robot.sheet.park_thickness_m if thickness_m is None else thickness_m
    offsets_m = drive_away_offsets(robot, t) if offsets_m is None else offsets_m
    offsets_m = np.asarray(offsets_m, dtype=float)
    params = make_params(robot, magnet_model, table_spec, **overrides)
    eq = solve_parked(params, t, theta_rad, offsets_m)
    approach = solve_flat(params, t, theta_rad)
    return ParkingResult(t, theta_rad, offsets_m, eq, approach)


def drive_away_offsets(robot: Robot, thickness_m: float) -> np.ndarray:
    """How far ahead of the parked slave the master is checked (m): from 0 to
    :data:`PARK_SEARCH_DISTANCES` magnet distances at the parking gap."""
    span = PARK_SEARCH_DISTANCES * float(_magnet_distance(robot, thickness_m))
    return np.linspace(0.0, span, PARK_SEARCH_POINTS)


def _worst_park_margin(params: Params, robot: Robot, t: float, theta: float) -> float:
    eq = solve_parked(params, t, theta, drive_away_offsets(robot, t))
    # a lifted wheel counts as -1 (not -inf) so that brentq sees a finite function
    margin = np.where(np.isnan(eq.traction_margin), -1.0, eq.traction_margin)
    return float(np.min(margin))


#: Tolerance (m) of the break-free thickness's root in ``t_park``.
BREAK_FREE_XTOL_M = 1e-7

BreakFreeStatus = Literal["root", "free_at_lower_end", "never_free"]


@dataclass(frozen=True)
class BreakFreeThickness:
    """The smallest parking gap at which the master breaks free (Experiment 1), and how the
    root finder got it.

    Attributes
    ----------
    thickness_m : float or None — the break-free gap (m): the root of the worst traction
        margin over the drive-away; ``t_range_m[0]`` when the master is already free there;
        None when it is free nowhere in the range.
    status : "root", "free_at_lower_end" or "never_free" — which of those three.
    converged : bool — ``brentq`` reports convergence (only for a root; False otherwise).
    bracket_m : (float, float) or None — for a root, the narrowest gaps evaluated around
        it, (not free, free) (m); None otherwise.
    iterations, function_calls : int — ``brentq``'s counts (0 without a root search).
    t_range_m : (float, float) — the gaps searched (m).
    xtol_m : float — the root's tolerance (m).
    """

    thickness_m: float | None
    status: BreakFreeStatus
    converged: bool
    bracket_m: tuple[float, float] | None
    iterations: int
    function_calls: int
    t_range_m: tuple[float, float]
    xtol_m: float

    def to_dict(self) -> dict:
        return {
            "thickness_m": self.thickness_m,
            "status": self.status,
            "converged": self.converged,
            "bracket_m": None if self.bracket_m is None else list(self.bracket_m),
            "iterations": self.iterations,
            "function_calls": self.function_calls,
            "t_range_m": list(self.t_range_m),
            "xtol_m": self.xtol_m,
        }


def break_free_thickness(
    robot: Robot,
    theta_rad: float = -math.pi / 2,
    t_range_m: tuple[float, float] = (1e-4, 0.2),
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
    **overrides: float,
) -> BreakFreeThickness:
    """Smallest parking gap (m) at which the master breaks free of the parked slave.

    The root in ``t`` of the worst traction margin over the drive-away (Experiment 1; a lifted
    wheel counts as a margin of -1), by ``brentq`` to :data:`BREAK_FREE_XTOL_M`. When the
    master already breaks free at ``t_range_m[0]`` that value is returned; when it breaks free
    at no gap of the range, ``thickness_m`` is None (``status`` says which).
    """
    params = make_params(robot, magnet_model, table_spec, **overrides)
    lo, hi = (float(x) for x in t_range_m)
    evaluated: list[tuple[float, float]] = []

    def worst(t: float) -> float:
        value = _worst_park_margin(params, robot, t, theta_rad)
        evaluated.append((t, value))
        return value

    f_lo, f_hi = worst(lo), worst(hi)
    common = {"t_range_m": (lo, hi), "xtol_m": BREAK_FREE_XTOL_M}
    if f_lo > 0:
        return BreakFreeThickness(lo, "free_at_lower_end", False, None, 0, 0, **common)
    if f_hi <= 0:
        return BreakFreeThickness(None, "never_free", False, None, 0, 0, **common)
    from scipy.optimize import brentq  # noqa: PLC0415 - SciPy only when a root is sought

    root, info = brentq(worst, lo, hi, xtol=BREAK_FREE_XTOL_M, full_output=True)
    root = float(root)
    below = max(t for t, f in evaluated if f <= 0 and t <= root)
    above = min(t for t, f in evaluated if f > 0 and t >= root)
    return BreakFreeThickness(
        root, "root", bool(info.converged), (below, above), int(info.iterations),
        int(info.function_calls), **common,
    )  # fmt: skip
