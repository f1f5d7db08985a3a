"""Parking (Phase E, Section 3.4, Figures 9 and 14a) and the break-free thickness (Exp. 1).

The conditions of the slot: docs/model.md, "Parking and engaging (Section 3.4)".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from ..conditions import Failure, ranked_margin
from ..design import Robot
from ..statics import Equilibrium, Params, solve_flat, solve_parked
from .models import MagnetModelName, make_params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "PARK_SEARCH_DISTANCES",
    "PARK_SEARCH_POINTS",
    "ParkingResult",
    "parking_profile",
    "drive_away_offsets",
    "break_free_thickness",
]

#: Where the master breaks free is searched up to this many magnet distances from the slave.
PARK_SEARCH_DISTANCES = 12.0
PARK_SEARCH_POINTS = 1201


def _magnet_distance(robot: Robot, thickness) -> np.ndarray:
    return robot.master.magnet.height_m + np.asarray(thickness) + robot.slave.magnet.height_m


@dataclass(frozen=True)
class ParkingResult:
    """The master driving away from the parked slave (Phase E, Figure 9 and 14a).

    ``offsets_m`` is how far the master is ahead of the parked slave; ``approach`` is the
    slave riding at its equilibrium at the parking gap just before the bumper (condition ii).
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
    def failures(self) -> int:
        """Flags: CANNOT_DRIVE_AWAY, SLAVE_NOT_PULLED, plus the master's own failures."""
        drive = int(np.bitwise_or.reduce(self.equilibrium.failures))
        flags = drive & ~int(Failure.WHEEL_SLIP)
        if drive & int(Failure.WHEEL_SLIP | Failure.MASTER_WHEEL_LIFTED):
            flags |= int(Failure.CANNOT_DRIVE_AWAY)
        if int(self.approach.failures[()]) != 0:
            flags |= int(Failure.SLAVE_NOT_PULLED)
        return flags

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


def break_free_thickness(
    robot: Robot,
    theta_rad: float = -math.pi / 2,
    t_range_m: tuple[float, float] = (1e-4, 0.2),
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
    **overrides: float,
) -> float | None:
    """Smallest parking gap (m) at which the master breaks free of the parked slave.

    The root in ``t`` of the worst traction margin over the drive-away (Experiment 1).
    When the master already breaks free at ``t_range_m[0]`` that value is returned; None
    when it breaks free at no gap of the range.
    """
    params = make_params(robot, magnet_model, table_spec, **overrides)
    lo, hi = t_range_m
    f_lo = _worst_park_margin(params, robot, lo, theta_rad)
    f_hi = _worst_park_margin(params, robot, hi, theta_rad)
    if f_lo > 0:
        return lo
    if f_hi <= 0:
        return None
    return float(
        brentq(lambda t: _worst_park_margin(params, robot, t, theta_rad), lo, hi, xtol=1e-7)
    )
