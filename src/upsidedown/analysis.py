"""Analyses a designer asks for, on top of the batched core: operating points, phases,
parking and ramp profiles, Experiment 1 (paper Section 5.1).

Inputs are SI (angles in radians); results are dataclasses that keep the solver's arrays
and say in words which operating condition fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from .conditions import Failure, explain, failure_names, ranked_margin
from .design import Robot
from .statics import (
    Equilibrium,
    Params,
    solve_cylinder,
    solve_flat,
    solve_master_alone,
    solve_parked,
)

if TYPE_CHECKING:
    from .magnetics.finite import TableSpec

__all__ = [
    "MagnetModelName",
    "make_params",
    "OperatingPoint",
    "operating_point",
    "ParkingResult",
    "parking_profile",
    "drive_away_offsets",
    "RampResult",
    "ramp_profile",
    "ramp_travel_to_park",
    "break_free_thickness",
    "experiment_park",
    "PhaseVerdict",
    "flat_phases",
    "point_dict",
    "POINT_KEYS",
]

MagnetModelName = Literal["dipole", "finite"]

#: Keys of an operating point's JSON (and the quantities a sweep can report).
POINT_KEYS = (
    "traction_margin",
    "master_wheel_normal_N",
    "master_skid_normal_N",
    "master_skid_friction_N",
    "wheel_traction_N",
    "wheel_torque_Nm",
    "slave_offset_m",
    "slave_angle_rad",
    "slave_wheel_normal_N",
    "slave_skid_normal_N",
    "slave_wheel_friction_N",
    "slave_skid_friction_N",
    "slave_virtual_force_N",
    "magnetic_force_x_N",
    "magnetic_force_y_N",
    "magnetic_torque_master_Nm",
)

#: Where the master breaks free is searched up to this many magnet distances from the slave.
PARK_SEARCH_DISTANCES = 12.0
PARK_SEARCH_POINTS = 1201


def make_params(
    robot: Robot,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
    **overrides: ArrayLike,
) -> Params:
    """Array parameters of ``robot`` for the batched core, with the chosen magnet model.

    ``magnet_model="finite"`` uses real cylinder/block magnets through Magpylib
    (:mod:`upsidedown.magnetics.finite`, the ``upsidedown[finite]`` extra), with the force
    table on the grid ``table_spec`` (default: the full grid).
    """
    params = Params.from_robot(robot, **overrides)
    if magnet_model == "dipole":
        return params
    if magnet_model == "finite":
        from .magnetics.finite import finite_model  # noqa: PLC0415 - optional, heavy

        return params.with_magnetic_model(finite_model(robot, params, table_spec))
    raise ValueError(f"magnet_model must be 'dipole' or 'finite', got {magnet_model!r}")


def _scalar(value) -> float | None:
    value = float(np.asarray(value))
    return value if math.isfinite(value) else None


def point_dict(eq: Equilibrium, index: tuple[int, ...] = ()) -> dict:
    """One configuration of an :class:`Equilibrium` as a JSON-ready dict (NaN -> None)."""
    out = {key: _scalar(getattr(eq, key)[index]) for key in POINT_KEYS}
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


# --------------------------------------------------------------------------- parking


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


def experiment_park(
    robot: Robot,
    master_masses_kg: ArrayLike = (0.2, 0.4, 0.6, 1.2),
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> list[dict]:
    """Experiment 1, model side: break-free thickness and index ``t / mu_0r`` per master mass."""
    mu = robot.master.wheel_friction
    points = []
    for mass in np.asarray(master_masses_kg, dtype=float):
        t_min = break_free_thickness(
            robot, magnet_model=magnet_model, table_spec=table_spec, master_mass=float(mass)
        )
        points.append(
            {
                "master_mass_kg": float(mass),
                "t_min_m": t_min,
                "index": None if t_min is None else t_min / mu,
            }
        )
    return points


# --------------------------------------------------------------------------- ramp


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


# --------------------------------------------------------------------------- phases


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


def _verdict(phase, description, eq: Equilibrium, labels: list[str], extra_flags=0):
    flags_each = np.asarray(eq.failures).ravel()
    margin = np.asarray(eq.traction_margin, dtype=float).ravel()
    all_flags = int(np.bitwise_or.reduce(flags_each)) | extra_flags
    safe = ranked_margin(margin)
    k = int(np.argmin(safe))
    first_bad = np.nonzero(flags_each)[0]
    if first_bad.size:
        where = f"first fails at {labels[first_bad[0]]}"
    else:
        where = f"weakest at {labels[k]}"
    return PhaseVerdict(
        phase=phase,
        description=description,
        works=all_flags == 0,
        worst_margin=_scalar(margin[k]) if np.isfinite(safe[k]) else None,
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
    verdicts.append(
        _verdict(
            "ramp",
            f"ramp at {robot.sheet.ramp_angle_deg:g} deg from t = {t * 1e3:.1f} mm to "
            f"t_park = {robot.sheet.park_thickness_m * 1e3:.1f} mm "
            f"(L = {ramp.travel_m[-1] * 1e3:.0f} mm, Phase D)",
            ramp.equilibrium,
            [f"L = {x * 1e3:.1f} mm" for x in ramp.travel_m],
        )
    )
    park = parking_profile(robot, magnet_model=magnet_model, table_spec=table_spec)

    verdict = _verdict(
        "parking",
        f"master drives away from the parked slave at t_park = "
        f"{park.thickness_m * 1e3:.1f} mm (Phase E)",
        park.equilibrium,
        [f"master {s * 1e3:.1f} mm ahead of the slave" for s in park.offsets_m],
        extra_flags=park.failures,
    )
    verdicts.append(verdict)
    alone = solve_master_alone(params, -math.pi / 2)
    verdicts.append(
        _verdict("free floor", "master alone on the floor (Phase F)", alone, ["the floor"])
    )
    return verdicts
