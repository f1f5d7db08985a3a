"""The design check: every phase, and the operating conditions with their margins.

:func:`check_design` is everything ``upsidedown check`` reports. Its phases are
:func:`~.phases.flat_phases` and :func:`~.phases.bend_phases` (what ``upsidedown run`` reports);
its operating conditions are those of the "any inclination" phase's configurations
(:func:`~.phases.straight_sheet`), each decided by the failure flags the core set there
(:data:`CONDITIONS`), never by a threshold of its own. The margins say how far each condition is
from failing; the one requirement beyond Eq. 20, a smallest traction margin, is its own row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..conditions import EXPLANATIONS, Failure, ranked_margin
from ..design import Robot
from ..statics import Equilibrium
from .models import MagnetModelName, make_params
from .phases import bend_phases, flat_phases, straight_sheet
from .point import finite_or_none

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["DEFAULT_MIN_MARGIN", "Condition", "CONDITIONS", "condition_rows", "check_design"]

#: Default smallest traction margin accepted as "works with a margin".
DEFAULT_MIN_MARGIN = 0.05


@dataclass(frozen=True)
class Condition:
    """An operating condition: its name, its meaning and the failure flags that break it."""

    name: str
    meaning: str
    flags: int


#: The operating conditions the check lists (Eq. 19-20 and the paper's Section 2), in order.
CONDITIONS: tuple[Condition, ...] = (
    Condition("slave_follows", "the slave finds a stable position under the master",
              int(Failure.NO_SLAVE_EQUILIBRIUM | Failure.NOT_CONVERGED)),
    Condition("slave_pressed",
              "slave wheel and skid pressed on their surface (smallest normal force)",
              int(Failure.SLAVE_WHEEL_LIFTED | Failure.SLAVE_SKID_LIFTED)),
    Condition("master_wheel_pressed",
              "master's driven wheel pressed on its surface (R_perp0r > 0)",
              int(Failure.MASTER_WHEEL_LIFTED)),
    Condition("master_skid_pressed", "master's skid pressed on its surface (R_perp1r > 0)",
              int(Failure.MASTER_SKID_LIFTED)),
    Condition("traction", "the wheel does not slip: traction margin T_mu > 0 (Eq. 19-20)",
              int(Failure.WHEEL_SLIP)),
    Condition("motor_torque", "wheel torque within the motor's limit (spare fraction)",
              int(Failure.MOTOR_TORQUE)),
    Condition("magnets_clear", "the magnets stay clear of each other (free gap between them)",
              int(Failure.MAGNETS_TOUCH)),
    Condition("magnets_clear_of_sheet",
              "each magnet clears its face of the sheet (smallest clearance)",
              int(Failure.MAGNET_IN_SHEET)),
)  # fmt: skip

#: The conditions that say whether the configuration can exist at all (docs/model.md,
#: "Impossible geometry"): a problem is worded by the failure's explanation.
_GEOMETRY = {
    "magnets_clear": Failure.MAGNETS_TOUCH,
    "magnets_clear_of_sheet": Failure.MAGNET_IN_SHEET,
}


def _smallest(values) -> float | None:
    """The smallest value where it is defined (NaN: undefined there), None if nowhere."""
    values = np.asarray(values, dtype=float)
    if not np.any(np.isfinite(values)):
        return None
    return finite_or_none(np.nanmin(values))


def condition_rows(robot: Robot, eq: Equilibrium, flags: int, min_margin: float) -> list[dict]:
    """One row per condition of :data:`CONDITIONS` over the configurations ``eq``: ``holds``
    (none of its flags in ``flags``, the union of the configurations' flags), the worst
    ``margin`` in the condition's ``unit`` and its ``meaning``; then ``traction_reserve``, the
    requirement ``T_mu >= min_margin`` everywhere.

    Margins: contact forces in N (smallest where defined), the traction margin T_mu (worst,
    None where undefined at its worst, as a phase's worst margin), the motor's spare torque as a
    fraction of its limit, the magnets' smallest free gap and the smallest clearance of a
    magnet from the sheet in m (the core's ``magnet_clearance_m``, ``sheet_clearance_m``).
    """
    limit = robot.motor_torque_limit_Nm
    traction = ranked_margin(eq.traction_margin)
    worst_traction = finite_or_none(np.min(traction)) if traction.size else None
    torque = _smallest(-np.asarray(eq.wheel_torque_Nm))
    margins = {
        "slave_follows": (None, ""),
        "slave_pressed": (
            _smallest(np.minimum(eq.slave_wheel_normal_N, eq.slave_skid_normal_N)),
            "N",
        ),
        "master_wheel_pressed": (_smallest(eq.master_wheel_normal_N), "N"),
        "master_skid_pressed": (_smallest(eq.master_skid_normal_N), "N"),
        "traction": (worst_traction, ""),
        "motor_torque": (None if torque is None or limit is None else 1.0 + torque / limit, ""),
        "magnets_clear": (_smallest(eq.magnet_clearance_m), "m"),
        "magnets_clear_of_sheet": (_smallest(eq.sheet_clearance_m), "m"),
    }
    rows = []

    def row(name: str, meaning: str, holds: bool) -> None:
        margin, unit = margins[name]
        rows.append(
            {"condition": name, "meaning": meaning, "holds": holds, "margin": margin, "unit": unit}
        )

    for condition in CONDITIONS:
        meaning = condition.meaning
        if condition.name == "motor_torque":
            if limit is None:
                continue
            meaning = f"wheel torque within the motor's {limit:g} N·m (spare fraction)"
        row(condition.name, meaning, not flags & condition.flags)
    margins["traction_reserve"] = (worst_traction, "")
    row(
        "traction_reserve",
        f"traction margin T_mu at least {min_margin:g} everywhere (a design requirement on top "
        "of Eq. 20)",
        worst_traction is not None and worst_traction >= min_margin,
    )
    return rows


def check_design(
    robot: Robot,
    magnet_model: MagnetModelName = "dipole",
    min_margin: float = DEFAULT_MIN_MARGIN,
    table_spec: TableSpec | None = None,
) -> dict:
    """Does the design work in every phase, with at least ``min_margin`` of traction margin?

    Everything ``upsidedown check`` reports, as plain data (NaN already None): the phases
    (:func:`~.phases.flat_phases`, :func:`~.phases.bend_phases`), the operating conditions on a
    straight sheet from floor to ceiling with their margins (:func:`condition_rows`), the
    problems in words and ``ok``. ``min_margin`` is dimensionless (0 to below 1);
    ``table_spec`` the finite magnets' table.
    """
    if not (math.isfinite(min_margin) and 0 <= min_margin < 1):
        raise ValueError(f"min_margin: expected 0 to below 1, got {min_margin!r}")
    verdicts = flat_phases(robot, magnet_model, table_spec) + bend_phases(
        robot, magnet_model, table_spec
    )
    phases = [v.to_dict() for v in verdicts]
    t = robot.sheet.thickness_m
    eq = straight_sheet(make_params(robot, magnet_model, table_spec), t)
    flags = int(np.bitwise_or.reduce(np.asarray(eq.failures).ravel()))
    conditions = condition_rows(robot, eq, flags, min_margin)
    problems: list[str] = []
    for p in phases:
        if not p["works"]:
            words = "; ".join(p["explanations"]) or "fails"
            problems.append(f"{p['phase']} ({p['where']}): {words}")
        elif p["worst_margin"] is not None and p["worst_margin"] < min_margin:
            problems.append(
                f"{p['phase']}: works, but its worst traction margin {p['worst_margin']:.3f} "
                f"({p['where']}) is below the required {min_margin:g}"
            )
    for c in conditions:
        if not c["holds"]:
            if c["condition"] in _GEOMETRY:
                text = EXPLANATIONS[_GEOMETRY[c["condition"]]]
                problems.append(f"on a straight sheet: {text}")
            else:
                problems.append(f"on a straight sheet: {c['meaning']} does not hold")
    return {
        "design": robot.name,
        "magnet_model": magnet_model,
        "min_margin": min_margin,
        "ok": not problems,
        "phases": phases,
        "conditions": conditions,
        "problems": problems,
    }
