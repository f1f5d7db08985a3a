"""Driving up the ramp to the park slot (Phase D, Figure 14b).

The ramp phase runs from ``L = 0`` to the travel at which the gap under the master,
``t + L tan(gamma)`` (Eq. 4-5), reaches the parking gap: ``L = (t_park - t) / tan(gamma)``
(:func:`ramp_length_m`). The paper's Fig. 14b dashed curve prints ``(t_park - t) / sin(gamma)``,
``1 / cos(gamma)`` longer (:func:`ramp_travel_to_park`, kept for that figure); see
docs/model.md, "Departures from the printed paper". Where the ramp first fails is root-found
(:func:`ramp_first_failure`), the same for the phases, ``check``, ``run``, routes and ``robust``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..design import Robot
from ..statics import Equilibrium, solve_flat
from .first_failure import FirstFailure, first_failure_on_grid
from .models import MagnetModelName, make_params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "RAMP_POINTS",
    "RAMP_XTOL_M",
    "ramp_length_m",
    "ramp_travel_to_park",
    "ramp_first_failure",
    "RampResult",
    "ramp_profile",
]

#: Grid points over the ramp's travel that bracket its first failure.
RAMP_POINTS = 201
#: Width (m of travel) to which the first failure's bracket is narrowed.
RAMP_XTOL_M = 1e-9


def ramp_length_m(thickness_m: ArrayLike, end_thickness_m: ArrayLike, ramp_angle_rad: ArrayLike):
    """Ramp travel ``L = (t_end - t) / tan(gamma)`` (m) at which the gap under the master,
    ``t + L tan(gamma)`` (Eq. 4-5), grows from ``t`` to ``t_end`` (m); ``gamma`` in rad."""
    rise = np.asarray(end_thickness_m) - np.asarray(thickness_m)
    return rise / np.tan(ramp_angle_rad)


def ramp_travel_to_park(thickness_m: float, park_thickness_m: float, ramp_angle_rad: float):
    """The paper's travel ``L = (t_park - t) / sin(gamma)`` (m), Fig. 14b's dashed curve.

    It overshoots the parking gap by ``1 / cos(gamma)``; the ramp phase ends at
    :func:`ramp_length_m`.
    """
    return (np.asarray(park_thickness_m) - np.asarray(thickness_m)) / np.sin(ramp_angle_rad)


def ramp_first_failure(
    flags_at: Callable[[NDArray[np.float64]], ArrayLike],
    length_m: float,
    grid_flags: ArrayLike | None = None,
) -> FirstFailure | None:
    """Where a ramp of travel ``length_m`` first fails: the travel ``L`` (m), root-found.

    ``flags_at(L)`` gives the Failure flags at an array of travels (m). :data:`RAMP_POINTS`
    travels from 0 to ``length_m`` bracket the first failure, bisection narrows it to
    :data:`RAMP_XTOL_M`; ``grid_flags`` are the flags at those travels if already solved.
    None when the ramp works all along.
    """
    grid = np.linspace(0.0, float(length_m), RAMP_POINTS)
    return first_failure_on_grid(flags_at, grid, RAMP_XTOL_M, grid_flags)


@dataclass(frozen=True)
class RampResult:
    """The master driving up the ramp (Phase D) from ``L = 0`` to the parking gap.

    ``travel_m`` (m) are the profile's travels, from 0 to ``length_m``
    (:func:`ramp_length_m`); ``first_failure`` is the root-found first failing travel
    (:func:`ramp_first_failure`, ``value`` in m), None when the ramp works.
    """

    ramp_angle_rad: float
    thickness_m: float
    park_thickness_m: float
    length_m: float
    travel_m: np.ndarray
    equilibrium: Equilibrium
    first_failure: FirstFailure | None


def ramp_profile(
    robot: Robot,
    ramp_angle_rad: float | None = None,
    thickness_m: float | None = None,
    theta_rad: float = -math.pi / 2,
    points: int = RAMP_POINTS,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> RampResult:
    """Slave equilibrium and master balance along the ramp, from ``L = 0`` to
    :func:`ramp_length_m` (``points`` travels), and where it first fails (root-found)."""
    sheet = robot.sheet
    gamma = math.radians(sheet.ramp_angle_deg) if ramp_angle_rad is None else ramp_angle_rad
    t = sheet.thickness_m if thickness_m is None else thickness_m
    length = float(ramp_length_m(t, sheet.park_thickness_m, gamma))
    params = make_params(robot, magnet_model, table_spec)
    travel = np.linspace(0.0, length, points)
    eq = solve_flat(params, t, theta_rad, travel, gamma)
    first = ramp_first_failure(
        lambda L: solve_flat(params, t, theta_rad, L, gamma).failures,
        length,
        grid_flags=eq.failures if points == RAMP_POINTS else None,
    )
    return RampResult(gamma, t, sheet.park_thickness_m, length, travel, eq, first)
