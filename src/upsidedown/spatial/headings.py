"""What a designer asks of the three-dimensional model: one point at a heading, the map of
the traction margin over heading and inclination, and the verdict on a wall.

Every verdict is decided here; the command line, the figure and the report only format it
(docs/model.md, "Heading and the lateral direction (three-dimensional model)"). SI units and
radians in, plain data out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..analysis import finite_or_none, point_dict
from ..conditions import explain, failure_names, ranked_margin
from ..design import Robot
from .params import SpatialParams
from .result import SIDE_SPLIT_MODEL, SLAVE_MODEL, SPATIAL_FIELDS, SpatialEquilibrium
from .solve import solve_heading

__all__ = [
    "MAP_POINTS",
    "WALL_POINTS",
    "HeadingRange",
    "HeadingVerdict",
    "HeadingMap",
    "heading_point",
    "heading_map",
    "wall_verdict",
    "mirror_symmetric",
    "heading_span",
]

Array = NDArray[np.float64]

#: Headings and inclinations of a heading map (each axis).
MAP_POINTS = 37
#: Headings of the verdict on a wall over a half turn (1 degree apart; twice over a full turn).
WALL_POINTS = 181


def mirror_symmetric(params: SpatialParams) -> bool:
    """Whether the design is its own mirror image in ``z -> -z`` (skids, centres of mass and
    magnets): headings ``psi`` and ``-psi`` then mirror each other, and 0 to 180 degrees say
    everything."""
    for cart in (params.master, params.slave):
        if np.any(np.asarray(cart.skid_z) != 0) or np.any(np.asarray(cart.com_z) != 0):
            return False
        pos, mom = np.asarray(cart.magnets.positions), np.asarray(cart.magnets.moments)
        if pos.ndim != 2 or mom.ndim != 2:
            return False
        # the dipole force is bilinear in the moments: mirroring every moment like a position
        # (its z flipped) mirrors the whole system
        mirrored = np.concatenate([pos * [1, 1, -1], mom * [1, 1, -1]], axis=1)
        original = np.concatenate([pos, mom], axis=1)
        key = lambda a: a[np.lexsort(np.round(a, 12).T[::-1])]  # noqa: E731
        if not np.allclose(key(mirrored), key(original), rtol=0, atol=1e-12):
            return False
    return True


def heading_span(params: SpatialParams, points: int) -> Array:
    """Headings to look at, rad: 0 to 180 degrees for a mirror-symmetric design, -180 to 180
    (twice the points, less one) otherwise."""
    if mirror_symmetric(params):
        return np.radians(np.linspace(0.0, 180.0, points))
    return np.radians(np.linspace(-180.0, 180.0, 2 * points - 1))


def _spatial_dict(eq: SpatialEquilibrium, index: tuple[int, ...] = ()) -> dict:
    return {name: finite_or_none(getattr(eq, name)[index]) for name in SPATIAL_FIELDS}


def heading_point(
    robot: Robot, theta_rad: float, heading_rad: float, thickness_m: float | None = None
) -> dict:
    """One operating point of the three-dimensional model as plain data (JSON-ready).

    The planar keys of :func:`upsidedown.analysis.point_dict` (pair sums, the traction margin
    of the worst wheel), ``lateral`` (:data:`~.result.SPATIAL_FIELDS`), the verdict and the
    ``models`` the margin and the slave's position rest on.
    """
    t = robot.sheet.thickness_m if thickness_m is None else thickness_m
    eq = solve_heading(SpatialParams.from_robot(robot), t, theta_rad, heading_rad)
    return {
        "inputs": {
            "surface": "flat",
            "thickness_m": t,
            "theta_deg": math.degrees(theta_rad),
            "heading_deg": math.degrees(heading_rad),
            "magnet_model": "dipole",
        },
        **point_dict(eq),
        "lateral": _spatial_dict(eq),
        "models": {"side_split": SIDE_SPLIT_MODEL, "slave": SLAVE_MODEL},
    }


@dataclass(frozen=True)
class HeadingRange:
    """A range of headings (degrees, inclusive, on the sampled grid) with its failures."""

    start_deg: float
    end_deg: float
    failures: list[str]

    def text(self) -> str:
        span = (
            f"{self.start_deg:g}°"
            if self.start_deg == self.end_deg
            else f"{self.start_deg:g}° to {self.end_deg:g}°"
        )
        return f"{span} ({', '.join(self.failures)})"

    def to_dict(self) -> dict:
        return {"from_deg": self.start_deg, "to_deg": self.end_deg, "failures": self.failures}


@dataclass(frozen=True)
class HeadingVerdict:
    """The design at every heading (degrees) on one sheet (a wall unless told otherwise)."""

    theta_deg: float
    thickness_m: float
    works: bool
    text: str
    failing: list[HeadingRange]
    worst_heading_deg: float
    worst_margin: float | None
    step_deg: float

    def to_dict(self) -> dict:
        return {
            "theta_deg": self.theta_deg,
            "thickness_m": self.thickness_m,
            "works": self.works,
            "verdict": self.text,
            "failing": [r.to_dict() for r in self.failing],
            "worst_heading_deg": self.worst_heading_deg,
            "worst_margin": self.worst_margin,
            "step_deg": self.step_deg,
        }


def _ranges(headings_deg: Array, flags: NDArray[np.int64]) -> list[HeadingRange]:
    out: list[HeadingRange] = []
    start = None
    names: int = 0
    for i, f in enumerate([*flags, 0]):
        if f and start is None:
            start, names = i, int(f)
        elif f:
            names |= int(f)
        elif start is not None:
            out.append(
                HeadingRange(
                    float(round(headings_deg[start], 6)),
                    float(round(headings_deg[i - 1], 6)),
                    failure_names(names),
                )
            )
            start = None
    return out


def _worst(headings: Array, margin: Array) -> tuple[float, float | None]:
    ranked = ranked_margin(margin)
    k = int(np.argmin(ranked))
    return float(round(math.degrees(headings[k]), 6)), finite_or_none(margin[k])


def wall_verdict(
    robot: Robot,
    thickness_m: float | None = None,
    theta_rad: float = 0.0,
    points: int = WALL_POINTS,
) -> HeadingVerdict:
    """Does the design work at every heading (rad) on a sheet of inclination ``theta_rad`` (a wall
    by default)? Headings 1 degree apart (:func:`heading_span`); failing ranges are contiguous
    runs of failing headings on that grid, with the union of their failures' names."""
    t = robot.sheet.thickness_m if thickness_m is None else thickness_m
    params = SpatialParams.from_robot(robot)
    headings = heading_span(params, points)
    eq = solve_heading(params, t, theta_rad, headings)
    flags = np.asarray(eq.failures)
    degrees = np.degrees(headings)
    failing = _ranges(degrees, flags)
    worst_deg, worst_margin = _worst(headings, np.asarray(eq.traction_margin))
    where = "on a wall" if theta_rad == 0 else f"at an inclination of {math.degrees(theta_rad):g}°"
    if not failing:
        text = f"works at every heading {where}"
    elif (
        len(failing) == 1
        and failing[0].start_deg == degrees[0]
        and (failing[0].end_deg == degrees[-1])
    ):
        text = f"fails at every heading {where} ({', '.join(failing[0].failures)})"
    else:
        text = f"fails {where} at headings " + "; ".join(r.text() for r in failing)
    return HeadingVerdict(
        theta_deg=math.degrees(theta_rad),
        thickness_m=t,
        works=not failing,
        text=text,
        failing=failing,
        worst_heading_deg=worst_deg,
        worst_margin=worst_margin,
        step_deg=float(degrees[1] - degrees[0]),
    )


@dataclass(frozen=True)
class HeadingMap:
    """The design over heading x inclination (axes in radians; arrays ``(H, T)``)."""

    headings_rad: Array
    thetas_rad: Array
    thickness_m: float
    equilibrium: SpatialEquilibrium
    symmetric: bool

    @property
    def margin(self) -> Array:
        return np.asarray(self.equilibrium.traction_margin)

    @property
    def failures(self) -> NDArray[np.int64]:
        return np.asarray(self.equilibrium.failures)

    def worst(self) -> dict:
        """Where the traction margin is worst over the whole map (an undefined margin, a wheel
        off its surface, ranks lowest): heading and inclination (degrees), margin, failures."""
        ranked = ranked_margin(self.margin)
        h, j = np.unravel_index(int(np.argmin(ranked)), ranked.shape)
        flags = int(self.failures[h, j])
        return {
            "heading_deg": float(round(math.degrees(self.headings_rad[h]), 6)),
            "theta_deg": float(round(math.degrees(self.thetas_rad[j]), 6)),
            "margin": finite_or_none(self.margin[h, j]),
            "failures": failure_names(flags),
        }

    def worst_by_inclination(self) -> list[dict]:
        """Per inclination: the heading of the worst margin, the margin and its failures."""
        out = []
        ranked = ranked_margin(self.margin)
        for j, theta in enumerate(self.thetas_rad):
            h = int(np.argmin(ranked[:, j]))
            flags = int(self.failures[h, j])
            out.append(
                {
                    "theta_deg": math.degrees(theta),
                    "worst_heading_deg": math.degrees(self.headings_rad[h]),
                    "worst_margin": finite_or_none(self.margin[h, j]),
                    "failures": failure_names(flags),
                    "explanations": explain(flags),
                }
            )
        return out


def heading_map(
    robot: Robot,
    thickness_m: float | None = None,
    headings_rad: Array | None = None,
    thetas_rad: Array | None = None,
    points: int = MAP_POINTS,
) -> HeadingMap:
    """Solve the design over a grid of headings x inclinations (rad, floor to ceiling): ``points``
    of each by default, headings as :func:`heading_span`."""
    t = robot.sheet.thickness_m if thickness_m is None else thickness_m
    params = SpatialParams.from_robot(robot)
    if headings_rad is None:
        headings_rad = heading_span(params, points)
    if thetas_rad is None:
        thetas_rad = np.radians(np.linspace(-90.0, 90.0, points))
    headings_rad = np.asarray(headings_rad, dtype=float)
    thetas_rad = np.asarray(thetas_rad, dtype=float)
    eq = solve_heading(params, t, thetas_rad[None, :], headings_rad[:, None])
    return HeadingMap(headings_rad, thetas_rad, t, eq, mirror_symmetric(params))
