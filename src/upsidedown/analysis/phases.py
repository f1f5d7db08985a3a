"""Verdicts phase by phase (Phases A-F of the paper) and the design check.

:func:`flat_phases` and :func:`bend_phases` decide whether the design works in each phase and
where it is weakest; :func:`check_design` adds the operating conditions (Eq. 19-20) on a
straight sheet at every inclination with their margins. Everything ``upsidedown check`` and
``upsidedown run`` report is decided here; the command line only formats it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..conditions import EXPLANATIONS, Failure, explain, failure_names, ranked_margin
from ..design import Robot, magnet_clearance_m
from ..statics import Equilibrium, solve_flat, solve_master_alone
from .climb import climb_profile
from .models import MagnetModelName, make_params
from .parking import APPROACH_LABEL, ParkingResult, parking_profile
from .point import finite_or_none
from .ramp import RampResult, ramp_profile

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "PhaseVerdict",
    "flat_phases",
    "ramp_verdict",
    "parking_verdict",
    "bend_phases",
    "DEFAULT_MIN_MARGIN",
    "check_design",
]


@dataclass(frozen=True)
class PhaseVerdict:
    """Whether the design works in one phase, the worst margin and what fails where."""

    phase: str
    description: str
    works: bool
    worst_margin: float | None
    where: str
    failures: list[str] = field(default_factory=list)
    explanations: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def _verdict(phase, description, eq: Equilibrium, labels: list[str]):
    return _verdict_of(phase, description, eq.failures, eq.traction_margin, labels)


def _verdict_of(
    phase, description, flags, margin, labels: list[str], first: tuple[str, int] | None = None
) -> PhaseVerdict:
    """A phase's verdict from its configurations' flags and traction margins (one label each).

    ``first`` is the root-found first failure, (where in words, its flags), when the phase has
    one; else the first failing configuration is named.
    """
    flags_each = np.asarray(flags).ravel()
    margin = np.asarray(margin, dtype=float).ravel()
    all_flags = int(np.bitwise_or.reduce(flags_each)) | (0 if first is None else first[1])
    safe = ranked_margin(margin)
    k = int(np.argmin(safe))
    first_bad = np.nonzero(flags_each)[0]
    if first is not None:
        where = f"first fails at {first[0]}"
    elif first_bad.size:
        where = f"first fails at {labels[first_bad[0]]}"
    else:
        where = f"weakest at {labels[k]}"
    return PhaseVerdict(
        phase=phase,
        description=description,
        works=all_flags == 0,
        worst_margin=finite_or_none(margin[k]) if np.isfinite(safe[k]) else None,
        where=where,
        failures=failure_names(all_flags),
        explanations=explain(all_flags),
    )


def flat_phases(
    robot: Robot, magnet_model: MagnetModelName = "dipole", table_spec: TableSpec | None = None
) -> list[PhaseVerdict]:
    """Verdicts on every flat-sheet phase: floor, wall, ceiling, inclined, ramp, parking,
    and the master alone on the floor (Phases A, C, D, E, F of the paper)."""
    params = make_params(robot, magnet_model, table_spec)
    t = robot.sheet.thickness_m
    verdicts = []
    for name, deg, text in (
        ("floor", -90.0, "master upright on a horizontal sheet (Phase C)"),
        ("wall", 0.0, "climbing a vertical sheet (Phase C)"),
        ("ceiling", 90.0, "upside down under a horizontal sheet (Phase A)"),
    ):
        eq = solve_flat(params, t, math.radians(deg))
        verdicts.append(_verdict(name, f"{text}, t = {t * 1e3:.1f} mm", eq, [f"{deg:+.0f} deg"]))
    angles = np.linspace(-90.0, 90.0, 181)
    eq = solve_flat(params, t, np.radians(angles))
    verdicts.append(
        _verdict(
            "any inclination",
            f"straight sheet at every inclination from floor to ceiling, t = {t * 1e3:.1f} mm",
            eq,
            [f"theta = {a:+.0f} deg" for a in angles],
        )
    )
    ramp = ramp_profile(robot, magnet_model=magnet_model, table_spec=table_spec)
    verdicts.append(ramp_verdict(ramp))
    park = parking_profile(robot, magnet_model=magnet_model, table_spec=table_spec)
    verdicts.append(parking_verdict(park))
    alone = solve_master_alone(params, -math.pi / 2)
    verdicts.append(
        _verdict("free floor", "master alone on the floor (Phase F)", alone, ["the floor"])
    )
    return verdicts


def ramp_verdict(ramp: RampResult) -> PhaseVerdict:
    """The ramp phase's verdict (Phase D): the worst margin over its profile, and where it first
    fails, root-found (:func:`.ramp.ramp_first_failure`)."""
    first = ramp.first_failure
    return _verdict_of(
        "ramp",
        f"ramp at {math.degrees(ramp.ramp_angle_rad):g} deg from t = {ramp.thickness_m * 1e3:.1f} "
        f"mm to t_park = {ramp.park_thickness_m * 1e3:.1f} mm "
        f"(L = {ramp.length_m * 1e3:.1f} mm, Phase D)",
        ramp.equilibrium.failures,
        ramp.equilibrium.traction_margin,
        [f"L = {x * 1e3:.1f} mm" for x in ramp.travel_m],
        None if first is None else (f"L = {first.value * 1e3:.1f} mm", first.flags),
    )


def parking_verdict(park: ParkingResult) -> PhaseVerdict:
    """The parking phase's verdict (Section 3.4): the approach before the bumper, then the
    drive-away, each configuration's flags translated by :mod:`.parking`."""
    flags = np.concatenate([[park.approach_flags], park.drive_away_flags])
    margin = np.concatenate(
        [[park.approach.traction_margin[()]], np.ravel(park.equilibrium.traction_margin)]
    )
    labels = [APPROACH_LABEL] + [f"master {s * 1e3:.1f} mm ahead of the slave"
                                 for s in park.offsets_m]  # fmt: skip
    return _verdict_of(
        "parking",
        f"master drives away from the parked slave at t_park = "
        f"{park.thickness_m * 1e3:.1f} mm (Phase E)",
        flags,
        margin,
        labels,
    )


def bend_phases(
    robot: Robot, magnet_model: MagnetModelName = "dipole", table_spec: TableSpec | None = None
) -> list[PhaseVerdict]:
    """Verdict on the design's bend (Phase B): its ``rho``, ``t`` and face, floor to ceiling.

    ``worst_margin`` is the lowest traction margin on the 1-degree grid; ``where`` gives the
    slip angle (to 1e-7 rad) when a condition fails, else the weakest angle; ``failures``
    lists every condition failing anywhere on the way up.
    """
    sheet = robot.sheet
    climb = climb_profile(robot, magnet_model=magnet_model, table_spec=table_spec)

    eq = climb.equilibrium
    all_flags = int(np.bitwise_or.reduce(np.asarray(eq.failures).ravel()))
    margin = ranked_margin(eq.traction_margin)
    k = int(np.argmin(margin))
    if climb.reaches_top[()]:
        where = (
            f"reaches the ceiling; weakest at theta = {math.degrees(climb.theta_rad[k]):+.0f} deg"
        )
    else:
        where = f"first fails at theta = {climb.theta_slip_deg():+.2f} deg"
    worst = float(margin[k])
    return [
        PhaseVerdict(
            phase="bend",
            description=(
                f"climbing a bend of rho = {sheet.bend_radius_m * 1e3:.0f} mm on its "
                f"{climb.face} face from floor to ceiling, t = {sheet.thickness_m * 1e3:.1f} mm "
                "(Phase B)"
            ),
            works=all_flags == 0,
            worst_margin=worst if math.isfinite(worst) else None,
            where=where,
            failures=failure_names(all_flags),
            explanations=explain(all_flags),
        )
    ]


#: Default smallest traction margin accepted as "works with a margin".
DEFAULT_MIN_MARGIN = 0.05


def _conditions(
    robot: Robot, magnet_model: MagnetModelName, min_margin: float, table_spec: TableSpec | None
) -> list[dict]:
    """Operating conditions (Eq. 19-20) on a straight sheet at every inclination, with margins.

    Margins are in the condition's own unit: the traction margin T_mu (dimensionless, must
    reach ``min_margin``), contact forces in N (must stay > 0), the motor's spare torque as a
    fraction of its limit, and the free gap between the magnets in m.
    """
    t = robot.sheet.thickness_m
    theta = np.radians(np.linspace(-90.0, 90.0, 181))
    eq = solve_flat(make_params(robot, magnet_model, table_spec), t, theta)
    flags = int(np.bitwise_or.reduce(np.asarray(eq.failures).ravel()))
    found = ~(np.asarray(eq.failures) & int(Failure.NO_SLAVE_EQUILIBRIUM)).astype(bool)

    def worst(values) -> float | None:
        values = np.asarray(values, dtype=float)
        if not np.all(found) or np.any(np.isnan(values)):
            return None
        return finite_or_none(np.min(values))

    rows = []

    def row(name: str, text: str, margin: float | None, unit: str, holds: bool) -> None:
        rows.append(
            {"condition": name, "meaning": text, "holds": bool(holds), "margin": margin,
             "unit": unit}
        )  # fmt: skip

    row(
        "slave_follows",
        "the slave finds a stable position under the master",
        None,
        "",
        not flags & int(Failure.NO_SLAVE_EQUILIBRIUM | Failure.NOT_CONVERGED),
    )
    slave_min = worst(np.minimum(eq.slave_wheel_normal_N, eq.slave_skid_normal_N))
    row("slave_pressed", "slave wheel and skid pressed on their surface (smallest normal force)",
        slave_min, "N", slave_min is not None and slave_min > 0)  # fmt: skip
    wheel_min = worst(eq.master_wheel_normal_N)
    row("master_wheel_pressed", "master's driven wheel pressed on its surface (R_perp0r > 0)",
        wheel_min, "N", wheel_min is not None and wheel_min > 0)  # fmt: skip
    skid_min = worst(eq.master_skid_normal_N)
    row("master_skid_pressed", "master's skid pressed on its surface (R_perp1r > 0)",
        skid_min, "N", skid_min is not None and skid_min > 0)  # fmt: skip
    traction = worst(eq.traction_margin)
    row("traction", f"traction margin T_mu at least {min_margin:g} (the wheel does not slip)",
        traction, "", traction is not None and traction >= min_margin)  # fmt: skip
    limit = robot.motor_torque_limit_Nm
    if limit is not None:
        torque = worst(-np.asarray(eq.wheel_torque_Nm))
        spare = None if torque is None else 1.0 + torque / limit
        row("motor_torque", f"wheel torque within the motor's {limit:g} N·m (spare fraction)",
            spare, "", spare is not None and spare >= 0)  # fmt: skip
    clearance = magnet_clearance_m(robot, t)
    row("magnets_clear", "the magnets stay clear of each other (free gap between them)",
        clearance, "m", clearance > 0)  # fmt: skip
    return rows


def check_design(
    robot: Robot,
    magnet_model: MagnetModelName = "dipole",
    min_margin: float = DEFAULT_MIN_MARGIN,
    table_spec: TableSpec | None = None,
) -> dict:
    """Does the design work in every phase, with at least ``min_margin`` of traction margin?

    Everything ``upsidedown check`` reports, as plain data (NaN already None): the phases
    (:func:`flat_phases`, :func:`bend_phases`), the operating conditions on a straight sheet
    from floor to ceiling with their margins (Eq. 19-20), the problems in words and ``ok``.
    ``min_margin`` is dimensionless (0 to below 1); ``table_spec`` the finite magnets' table.
    """
    if not (math.isfinite(min_margin) and 0 <= min_margin < 1):
        raise ValueError(f"min_margin: expected 0 to below 1, got {min_margin!r}")
    verdicts = flat_phases(robot, magnet_model, table_spec) + bend_phases(
        robot, magnet_model, table_spec
    )
    phases = [v.to_dict() for v in verdicts]
    conditions = _conditions(robot, magnet_model, min_margin, table_spec)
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
            if c["condition"] == "magnets_clear":
                problems.append(f"on a straight sheet: {EXPLANATIONS[Failure.MAGNETS_TOUCH]}")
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
