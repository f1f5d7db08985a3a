"""One operating point: the inputs that define it and its solved equilibrium (SI, radians)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..conditions import EXPLANATIONS, Failure, explain, failure_names
from ..design import Robot, magnet_clearance_m
from ..quantities import POINT_KEYS
from ..statics import Equilibrium, solve_cylinder, solve_flat, solve_parked
from .models import MagnetModelName, make_params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "POINT_KEYS",
    "finite_or_none",
    "point_dict",
    "OperatingPoint",
    "operating_point",
    "magnet_check",
]


def finite_or_none(value) -> float | None:
    value = float(np.asarray(value))
    return value if math.isfinite(value) else None


def point_dict(eq: Equilibrium, index: tuple[int, ...] = ()) -> dict:
    """One configuration of an :class:`Equilibrium` as a JSON-ready dict (NaN -> None)."""
    out = {key: finite_or_none(getattr(eq, key)[index]) for key in POINT_KEYS}
    flags = int(eq.failures[index])
    out["ok"] = flags == 0
    out["failures"] = failure_names(flags)
    out["explanations"] = explain(flags)
    out["converged"] = bool(eq.converged[index])
    return out


@dataclass(frozen=True)
class OperatingPoint:
    """One operating point: the inputs that defined it and its solved equilibrium."""

    inputs: dict
    equilibrium: Equilibrium

    @property
    def ok(self) -> bool:
        return bool(self.equilibrium.failures[()] == 0)

    @property
    def failures(self) -> list[str]:
        return failure_names(int(self.equilibrium.failures[()]))

    def to_dict(self) -> dict:
        return {"inputs": self.inputs, **point_dict(self.equilibrium)}


def operating_point(
    robot: Robot,
    theta_rad: float,
    thickness_m: float | None = None,
    surface: Literal["flat", "cylinder"] = "flat",
    bend_radius_m: float | None = None,
    face: Literal["concave", "convex"] | None = None,
    ramp_angle_rad: float = 0.0,
    travel_m: float = 0.0,
    park_offset_m: float | None = None,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> OperatingPoint:
    """Solve one configuration. Thickness, radius and face default to the design's sheet.

    With ``park_offset_m`` the slave is parked against the bumper and the master is that far
    ahead of it (Section 3.4) and the thickness defaults to the parking gap ``t_park``;
    otherwise the slave rides at its equilibrium.
    """
    sheet = robot.sheet
    parked = park_offset_m is not None and surface == "flat"
    default_t = sheet.park_thickness_m if parked else sheet.thickness_m
    t = default_t if thickness_m is None else thickness_m
    params = make_params(robot, magnet_model, table_spec)
    inputs: dict = {"surface": surface, "thickness_m": t, "theta_deg": math.degrees(theta_rad)}
    if surface == "cylinder":
        rho = sheet.bend_radius_m if bend_radius_m is None else bend_radius_m
        face = face or sheet.face
        eq = solve_cylinder(params, t, theta_rad, rho, concave=face == "concave")
        inputs.update(bend_radius_m=rho, face=face)
    elif park_offset_m is not None:
        eq = solve_parked(params, t, theta_rad, park_offset_m)
        inputs.update(park_offset_m=park_offset_m)
    else:
        eq = solve_flat(params, t, theta_rad, travel_m, ramp_angle_rad)
        inputs.update(ramp_angle_deg=math.degrees(ramp_angle_rad), travel_m=travel_m)
    inputs["magnet_model"] = magnet_model
    return OperatingPoint(inputs=inputs, equilibrium=eq)


def magnet_check(result: dict, robot: Robot, thickness_m: float | None) -> dict:
    """Add the free gap between the magnets (``magnet_clearance_m``, m) to a point's result
    dict (:meth:`OperatingPoint.to_dict`), and the ``magnets_touch`` failure when the magnets
    overlap across a flat sheet of ``thickness_m`` (None: the design's); returns the dict.
    """
    clearance = magnet_clearance_m(robot, thickness_m)
    result["magnet_clearance_m"] = clearance
    name = Failure.MAGNETS_TOUCH.name.lower()
    if clearance <= 0 and name not in result.get("failures", []):
        result["ok"] = False
        result.setdefault("failures", []).append(name)
        result.setdefault("explanations", []).append(
            f"{EXPLANATIONS[Failure.MAGNETS_TOUCH]} (free gap {clearance * 1e3:.2f} mm)"
        )
    return result
