"""Verdicts phase by phase (Phases A-F of the paper).

:func:`flat_phases` and :func:`bend_phases` decide whether the design works in each phase and
where it is weakest; the design check (:mod:`.check`) lists the operating conditions of the
same configurations. Everything ``upsidedown check`` and ``upsidedown run`` report is decided
here; the command line only formats it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..conditions import explain, failure_names, ranked_margin
from ..design import Robot
from ..statics import Equilibrium, Params, solve_flat, solve_master_alone
from .climb import climb_profile
from .models import MagnetModelName, make_params
from .parking import APPROACH_LABEL, ParkingResult, parking_profile
from .point import finite_or_none
from .ramp import RampResult, ramp_profile

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "PhaseVerdict",
    "INCLINATIONS_DEG",
    "straight_sheet",
    "flat_phases",
    "ramp_verdict",
    "parking_verdict",
    "bend_phases",
]

#: Inclinations of the straight-sheet phase and of the design check: floor (-90) to ceiling
#: (+90), 1 degree apart.
INCLINATIONS_DEG = np.linspace(-90.0, 90.0, 181)


def straight_sheet(params: Params, thickness_m: float) -> Equilibrium:
    """A straight sheet of thickness ``thickness_m`` (m) at every one of
    :data:`INCLINATIONS_DEG` (Phases A and C): the configurations of the "any inclination"
    phase and of the design check's operating conditions."""
    return solve_flat(params, thickness_m, np.radians(INCLINATIONS_DEG))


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
    verdicts.append(
        _verdict(
            "any inclination",
            f"straight sheet at every inclination from floor to ceiling, t = {t * 1e3:.1f} mm",
            straight_sheet(params, t),
            [f"theta = {a:+.0f} deg" for a in INCLINATIONS_DEG],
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
    ahead = [f"master {s * 1e3:.1f} mm ahead of the slave" for s in park.offsets_m]
    labels = [APPROACH_LABEL, *ahead]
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
