"""Climbing a bend (Phase B, paper Section 3.3 and Experiment 2, Section 5.2), batched.

The robot drives across a sheet bent with radius ``rho`` from the floor (``theta = -pi/2``)
to the ceiling (``theta = +pi/2``). At every angle the cylinder statics of
:func:`upsidedown.statics.solve_cylinder` (Eq. 14-18, master balance Eq. 11-13, operating
conditions Eq. 19-20) give the traction margin and contact forces; the angle at which an
operating condition first fails is the slip angle ``theta_slip`` of Experiment 2 (Fig. 17).

How ``theta_slip`` is found, every configuration of a batch at once (no loop over points):

1. the whole path is solved on a grid of angles (the last axis of the arrays);
2. the first failing grid angle brackets the crossing with the last working one before it;
3. a vectorised bisection on the failure indicator (``failures != 0``) narrows every
   bracket to ``xtol_rad``. Bisecting the indicator, not one continuous quantity, finds the
   crossing whichever condition fails first (traction, a lifted wheel, a lost slave), and
   the flags at the failing end name it.

A failure found on the grid's first angle is reported at that angle (the robot cannot even
start); a robot that passes every grid angle reaches the top and has no slip angle. A
failure confined between two grid angles is not seen: the grid step bounds what is missed.

Units: SI inside (m, kg, N, rad); the dictionaries meant for people and JSON add degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..conditions import explain, failure_names, ranked_margin
from ..design import Robot
from ..quantities import CLIMB_PROFILE_KEYS
from ..statics import Equilibrium, solve_cylinder
from .models import MagnetModelName, make_params
from .point import finite_or_none

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["ClimbProfile", "climb_profile", "PROFILE_KEYS", "DEFAULT_POINTS", "Face"]

Array = NDArray[np.float64]
Face = Literal["concave", "convex"]

#: Grid angles from floor to ceiling used unless the caller gives its own (1 degree apart).
DEFAULT_POINTS = 181


#: Quantities of a profile point in :meth:`ClimbProfile.profile_dicts` (SI).
PROFILE_KEYS = CLIMB_PROFILE_KEYS


@dataclass(frozen=True)
class ClimbProfile:
    """The robot's way up a bend and where it first fails.

    Batch shape ``B`` is the broadcast shape of ``rho``, ``t`` and the parameter overrides
    given to :func:`climb_profile` (``()`` for one configuration).

    Attributes
    ----------
    face : "concave" or "convex" — the face of the bend the master drives on.
    rho_m, thickness_m : arrays (B), m — bend radius of the master face, sheet thickness.
    theta_rad : array (n,), rad — grid of path angles (-pi/2 floor ... pi/2 ceiling).
    equilibrium : Equilibrium, arrays (B + (n,)) — solved statics on the grid.
    theta_slip_rad : array (B), rad — first angle at which any operating condition fails,
        within ``xtol_rad`` (it is the failing end of the final bracket); NaN where the
        robot reaches the top.
    slip_failures : int array (B) — :class:`~upsidedown.conditions.Failure` flags at
        ``theta_slip_rad`` (0 where the robot reaches the top).
    slip_bracket_rad : array (B), rad — width of the final bracket (<= ``xtol_rad`` when
        converged; 0 when the robot reaches the top or fails at the first grid angle).
    converged : bool array (B) — the bisection narrowed the bracket to ``xtol_rad``.
    iterations : int array (B) — bisection steps taken.
    at_slip : Equilibrium, arrays (B) — the statics solved at ``theta_slip_rad`` (at the
        top of the grid where the robot reaches it).
    """

    face: str
    rho_m: Array
    thickness_m: Array
    theta_rad: Array
    equilibrium: Equilibrium
    theta_slip_rad: Array
    slip_failures: NDArray[np.int64]
    slip_bracket_rad: Array
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int64]
    at_slip: Equilibrium

    @property
    def reaches_top(self) -> NDArray[np.bool_]:
        """True where no operating condition fails on the whole way up."""
        return np.isnan(self.theta_slip_rad)

    @property
    def worst_margin(self) -> Array:
        """Lowest traction margin on the grid (B); ``-inf`` where the wheel lifts somewhere."""
        return np.min(ranked_margin(self.equilibrium.traction_margin), axis=-1)

    def failure(self, index: tuple[int, ...] = ()) -> list[str]:
        """Names of the conditions failing at the slip angle of one configuration."""
        return failure_names(int(self.slip_failures[index]))

    def theta_slip_deg(self, index: tuple[int, ...] = ()) -> float | None:
        """Slip angle of one configuration in degrees, None when it reaches the top."""
        value = finite_or_none(self.theta_slip_rad[index])
        return None if value is None else math.degrees(value)

    def profile_dicts(self, index: tuple[int, ...] = ()) -> list[dict]:
        """One configuration's profile as JSON-ready rows (NaN -> None), with ``theta_deg``."""
        return [
            self._row(self.equilibrium, (*index, k), theta)
            for k, theta in enumerate(self.theta_rad)
        ]

    def _row(self, eq: Equilibrium, at: tuple[int, ...], theta: float | None = None) -> dict:
        theta = self.theta_slip_rad[at] if theta is None else theta
        row = {"theta_deg": math.degrees(float(theta))}
        row.update({key: finite_or_none(getattr(eq, key)[at]) for key in PROFILE_KEYS})
        row["failures"] = failure_names(int(eq.failures[at]))
        return row

    def to_dict(self, index: tuple[int, ...] = ()) -> dict:
        """One configuration: inputs, slip angle and failing condition, and the profile."""
        names = self.failure(index)
        return {
            "face": self.face,
            "rho_m": float(self.rho_m[index]),
            "t_m": float(self.thickness_m[index]),
            "reaches_top": bool(self.reaches_top[index]),
            "theta_slip_deg": self.theta_slip_deg(index),
            "failure": names[0] if names else None,
            "failures": names,
            "explanations": explain(int(self.slip_failures[index])),
            "worst_margin": finite_or_none(self.worst_margin[index]),
            "at_slip": None if self.reaches_top[index] else self._row(self.at_slip, index),
            "profile": self.profile_dicts(index),
        }


def _check_inputs(rho: Array, t: Array, theta: Array, face: str) -> None:
    if face not in ("concave", "convex"):
        raise ValueError(f"face must be 'concave' or 'convex', got {face!r}")
    if not (np.all(np.isfinite(rho)) and np.all(rho > 0)):
        raise ValueError("the bend radius rho must be finite and > 0")
    if not (np.all(np.isfinite(t)) and np.all(t > 0)):
        raise ValueError("the sheet thickness t must be finite and > 0")
    if face == "convex" and np.any(t >= rho):
        raise ValueError("on the convex face the sheet must be thinner than the bend radius")
    if theta.ndim != 1 or theta.size < 2:
        raise ValueError("theta_rad must be a 1-D array of at least two angles")
    if not (np.all(np.isfinite(theta)) and np.all(np.diff(theta) > 0)):
        raise ValueError("theta_rad must be finite and strictly increasing (bottom to top)")


def climb_profile(
    robot: Robot,
    rho: ArrayLike | None = None,
    t: ArrayLike | None = None,
    theta_rad_array: ArrayLike | None = None,
    face: Face | None = None,
    magnet_model: MagnetModelName = "dipole",
    xtol_rad: float = 1e-7,
    table_spec: TableSpec | None = None,
    **overrides: ArrayLike,
) -> ClimbProfile:
    """Traction margin and contact forces up a bend, and the first failing angle.

    Parameters
    ----------
    robot : Robot
    rho : array (B), m — bend radius of the master's face; default the design's sheet.
    t : array (B), m — sheet thickness; default the design's sheet.
    theta_rad_array : array (n,), rad — increasing path angles; default 181 angles from
        ``-pi/2`` (floor) to ``pi/2`` (ceiling), 1 degree apart.
    face : "concave" or "convex" — face the master drives on; default the design's.
    magnet_model : "dipole" or "finite" — see :func:`upsidedown.analysis.make_params`.
    table_spec : TableSpec, optional — the finite-magnet table's grid (default: the full one).
    xtol_rad : float, rad — width to which the slip-angle bracket is narrowed.
    **overrides : arrays (B) — any of :data:`upsidedown.statics.OVERRIDES`, e.g.
        ``master_mass=[0.2, 0.3]`` (kg).

    Returns
    -------
    ClimbProfile
        Arrays over the batch shape ``B`` (broadcast of ``rho``, ``t`` and the overrides),
        the profile over ``B + (n,)``.

    Raises
    ------
    ValueError
        Bad geometry (non-positive ``rho``/``t``, a convex sheet thicker than ``rho``), a
        non-increasing angle grid, an unknown face or override.
    """
    sheet = robot.sheet
    face = sheet.face if face is None else face
    rho_a = np.asarray(sheet.bend_radius_m if rho is None else rho, dtype=float)
    t_a = np.asarray(sheet.thickness_m if t is None else t, dtype=float)
    if theta_rad_array is None:
        theta_rad_array = np.linspace(-math.pi / 2, math.pi / 2, DEFAULT_POINTS)
    theta = np.asarray(theta_rad_array, dtype=float)
    _check_inputs(rho_a, t_a, theta, face)
    if not xtol_rad > 0:
        raise ValueError(f"xtol_rad must be > 0, got {xtol_rad!r}")
    overrides = {k: np.asarray(v, dtype=float) for k, v in overrides.items()}
    batch = np.broadcast_shapes(rho_a.shape, t_a.shape, *(v.shape for v in overrides.values()))
    rho_b = np.broadcast_to(rho_a, batch)
    t_b = np.broadcast_to(t_a, batch)
    # a trailing length-1 axis on every batch array broadcasts it against the angle axis
    params = make_params(
        robot,
        magnet_model,
        table_spec,
        **{k: (v + np.zeros(batch))[..., None] for k, v in overrides.items()},
    )
    concave = face == "concave"
    rho_x, t_x = rho_b[..., None], t_b[..., None]

    eq = solve_cylinder(params, t_x, theta, rho_x, concave=concave)
    failures = np.broadcast_to(eq.failures, batch + theta.shape)
    bad = failures != 0
    fails = bad.any(axis=-1)
    first = np.argmax(bad, axis=-1)
    at_start = fails & (first == 0)
    lo = theta[np.maximum(first - 1, 0)]
    hi = theta[first]
    flags_hi = np.take_along_axis(failures, first[..., None], axis=-1)[..., 0]
    # nothing to refine where the robot reaches the top or fails at the first angle
    active = fails & ~at_start
    lo = np.where(active, lo, hi)
    iterations = np.zeros(batch, dtype=np.int64)
    max_steps = int(math.ceil(math.log2(max(float(np.max(np.diff(theta))), xtol_rad) / xtol_rad)))
    for _ in range(max_steps + 1):
        todo = active & (hi - lo > xtol_rad)
        if not np.any(todo):
            break
        mid = 0.5 * (lo + hi)
        step = solve_cylinder(params, t_x, mid[..., None], rho_x, concave=concave)
        flags_mid = np.broadcast_to(step.failures[..., 0], batch)
        mid_fails = flags_mid != 0
        hi_new = np.where(todo & mid_fails, mid, hi)
        flags_hi = np.where(todo & mid_fails, flags_mid, flags_hi)
        lo = np.where(todo & ~mid_fails, mid, lo)
        hi = hi_new
        iterations = iterations + todo
    width = hi - lo
    converged = ~active | (width <= xtol_rad)
    theta_slip = np.where(fails, hi, np.nan)
    at_slip = solve_cylinder(
        params, t_x, np.where(fails, hi, theta[-1])[..., None], rho_x, concave=concave
    )
    at_slip = at_slip.apply(lambda a: np.broadcast_to(a, batch + (1,))[..., 0])
    return ClimbProfile(
        face=face,
        rho_m=np.array(rho_b),
        thickness_m=np.array(t_b),
        theta_rad=theta,
        equilibrium=eq,
        theta_slip_rad=theta_slip,
        slip_failures=np.where(fails, flags_hi, 0).astype(np.int64),
        slip_bracket_rad=np.where(fails, width, 0.0),
        converged=np.asarray(converged),
        iterations=iterations,
        at_slip=at_slip,
    )
