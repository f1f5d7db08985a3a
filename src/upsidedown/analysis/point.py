"""One operating point: the inputs that define it and its solved equilibrium (SI, radians)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..conditions import explain, failure_names
from ..design import Robot
from ..quantities import POINT_KEYS
from ..statics import Equilibrium
from .limits import configuration, solve_configuration
from .models import MagnetModelName, make_params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "POINT_KEYS",
    "finite_or_none",
    "point_dict",
    "OperatingPoint",
    "operating_point",
    "PARKED_CONTACT_NOTE",
    "SLAVE_CONTACT_KEYS",
]


def finite_or_none(value) -> float | None:
    """``value`` (a number or a 0-d array, in its own unit) as a float, or None when it is not
    finite (JSON has no NaN).
    """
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


#: What a parked slave's negative contact force means, said next to it wherever one is shown
#: (docs/model.md, "Parking and engaging (Section 3.4)").
PARKED_CONTACT_NOTE = (
    "parked, the slot holds the slave: its contact forces are no condition (Section 3.4); a "
    "negative one is the slot's far wall pressing it, and it rubs with mu |N|"
)

#: The slave's contact forces, which a parked slave need not keep positive.
SLAVE_CONTACT_KEYS = ("slave_wheel_normal_N", "slave_skid_normal_N")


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

    @property
    def parked(self) -> bool:
        return "park_offset_m" in self.inputs

    @property
    def pressed_by_the_slot(self) -> list[str]:
        """The slave's contact forces (:data:`SLAVE_CONTACT_KEYS`) that are negative because
        the parked slave is held by the slot (empty unless parked)."""
        if not self.parked:
            return []
        eq = self.equilibrium
        return [key for key in SLAVE_CONTACT_KEYS if float(getattr(eq, key)[()]) < 0]

    @property
    def notes(self) -> list[str]:
        """What the numbers mean beyond the conditions, in words (:data:`PARKED_CONTACT_NOTE`
        where a parked slave's contact force is negative)."""
        return [PARKED_CONTACT_NOTE] if self.pressed_by_the_slot else []

    def to_dict(self) -> dict:
        """JSON-ready: the inputs, :func:`point_dict`, ``pressed_by_the_slot`` and ``notes``."""
        return {
            "inputs": self.inputs,
            **point_dict(self.equilibrium),
            "pressed_by_the_slot": self.pressed_by_the_slot,
            "notes": self.notes,
        }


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
    c = configuration(robot, theta_rad, thickness_m, surface, bend_radius_m, face,
                      ramp_angle_rad, travel_m, park_offset_m)  # fmt: skip
    eq = solve_configuration(make_params(robot, magnet_model, table_spec), c)
    inputs: dict = {"surface": surface, "thickness_m": c.thickness_m,
                    "theta_deg": math.degrees(theta_rad)}  # fmt: skip
    if surface == "cylinder":
        inputs.update(bend_radius_m=c.bend_radius_m, face=c.face)
    elif park_offset_m is not None:
        inputs.update(park_offset_m=park_offset_m)
    else:
        inputs.update(ramp_angle_deg=math.degrees(ramp_angle_rad), travel_m=travel_m)
    inputs["magnet_model"] = magnet_model
    return OperatingPoint(inputs=inputs, equilibrium=eq)
