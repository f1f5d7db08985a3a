"""Driving up the ramp to the park slot (Phase D, Figure 14b)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..design import Robot
from ..statics import Equilibrium, solve_flat
from .models import MagnetModelName, make_params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["ramp_travel_to_park", "RampResult", "ramp_profile"]


def ramp_travel_to_park(thickness_m: float, park_thickness_m: float, ramp_angle_rad: float):
    """Travel ``L = (t_park - t) / sin(gamma)`` that reaches the parking gap (Fig. 14b)."""
    return (np.asarray(park_thickness_m) - np.asarray(thickness_m)) / np.sin(ramp_angle_rad)


@dataclass(frozen=True)
class RampResult:
    """The master driving up the ramp (Phase D) from ``L = 0`` to the parking gap."""

    ramp_angle_rad: float
    travel_m: np.ndarray
    equilibrium: Equilibrium

    @property
    def first_failure(self) -> tuple[float, int] | None:
        bad = np.nonzero(self.equilibrium.failures)[0]
        if bad.size == 0:
            return None
        return float(self.travel_m[bad[0]]), int(self.equilibrium.failures[bad[0]])


def ramp_profile(
    robot: Robot,
    ramp_angle_rad: float | None = None,
    thickness_m: float | None = None,
    theta_rad: float = -math.pi / 2,
    points: int = 201,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> RampResult:
    """Slave equilibrium and master balance along the ramp, up to ``L(t_park)``."""
    sheet = robot.sheet
    gamma = math.radians(sheet.ramp_angle_deg) if ramp_angle_rad is None else ramp_angle_rad
    t = sheet.thickness_m if thickness_m is None else thickness_m
    length = float(ramp_travel_to_park(t, sheet.park_thickness_m, gamma))
    travel = np.linspace(0.0, length, points)
    eq = solve_flat(make_params(robot, magnet_model, table_spec), t, theta_rad, travel, gamma)
    return RampResult(gamma, travel, eq)
