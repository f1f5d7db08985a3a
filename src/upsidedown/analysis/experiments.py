"""The model side of the paper's two experiments (Section 5).

* Experiment 1 (Section 5.1, Fig. 16): the parking gap at which the master breaks free of the
  parked slave, per master mass;
* Experiment 2 (Section 5.2, Fig. 17): the slip angle climbing a bend, per master mass and
  sheet thickness.

See docs/model.md, "Experiments (Eq. 21)".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..design import Robot
from .climb import ClimbProfile, Face, climb_profile
from .models import MagnetModelName
from .parking import BreakFreeThickness, break_free_thickness

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr

    from ..magnetics.finite import TableSpec

__all__ = [
    "ParkExperiment",
    "experiment_park",
    "SlipExperiment",
    "experiment_slip",
    "EXPERIMENT1_MASSES_KG",
    "EXPERIMENT2_RHO_M",
    "EXPERIMENT2_MASSES_KG",
    "EXPERIMENT2_THICKNESSES_M",
]

#: Experiment 1 (Section 5.1): master masses.
EXPERIMENT1_MASSES_KG = (0.2, 0.4, 0.6, 1.2)
#: Experiment 2 (Section 5.2): bend radius, master masses and sheet thicknesses.
EXPERIMENT2_RHO_M = 0.3
EXPERIMENT2_MASSES_KG = (0.2, 0.3, 0.4, 0.5)
EXPERIMENT2_THICKNESSES_M = (0.002, 0.003, 0.004, 0.005)


def _nan(value: float | None) -> float:
    return math.nan if value is None else value


@dataclass(frozen=True)
class ParkExperiment:
    """Experiment 1, model side (Section 5.1, Fig. 16): the break-free thickness per master mass.

    Attributes
    ----------
    master_masses_kg : array (M,), kg.
    master_wheel_friction : float — ``mu_0r`` of the index ``t_min / mu_0r``.
    break_free : tuple of M :class:`~.parking.BreakFreeThickness` — each root and how it was
        found (converged, bracket, iterations).
    magnet_model : "dipole" or "finite".
    """

    master_masses_kg: np.ndarray
    master_wheel_friction: float
    break_free: tuple[BreakFreeThickness, ...]
    magnet_model: str = "dipole"

    @property
    def t_min_m(self) -> np.ndarray:
        """Break-free thickness per mass (M,), m; NaN where the master never breaks free."""
        return np.array([_nan(b.thickness_m) for b in self.break_free], dtype=float)

    @property
    def index_m(self) -> np.ndarray:
        """The paper's index ``t_min / mu_0r`` per mass (M,), m; NaN where never free."""
        return self.t_min_m / self.master_wheel_friction

    def points(self) -> list[dict]:
        """One JSON-ready dict per mass: ``master_mass_kg``, ``t_min_m`` and ``index`` (m,
        None where never free), and the root finder's ``status``, ``converged``,
        ``bracket_m`` and ``iterations``."""
        mu = self.master_wheel_friction
        return [
            {
                "master_mass_kg": float(mass),
                "t_min_m": b.thickness_m,
                "index": None if b.thickness_m is None else b.thickness_m / mu,
                "status": b.status,
                "converged": b.converged,
                "bracket_m": None if b.bracket_m is None else list(b.bracket_m),
                "iterations": b.iterations,
            }
            for mass, b in zip(self.master_masses_kg, self.break_free, strict=True)
        ]

    def to_dict(self) -> dict:
        """``points``, ``master_wheel_friction`` and ``magnet_model`` (JSON-ready)."""
        return {
            "points": self.points(),
            "master_wheel_friction": self.master_wheel_friction,
            "magnet_model": self.magnet_model,
        }

    def to_xarray(self) -> xr.Dataset:
        """A Dataset over ``master_mass`` (kg): ``t_min`` and ``index`` (m, NaN where never
        free), ``converged`` and ``iterations`` of each root."""
        import xarray as xr  # noqa: PLC0415

        dim = ("master_mass",)
        return xr.Dataset(
            {
                "t_min": (dim, self.t_min_m, {"units": "m"}),
                "index": (
                    dim,
                    self.index_m,
                    {"units": "m", "long_name": "normalised thickness index t_min / mu_0r"},
                ),
                "converged": (dim, np.array([b.converged for b in self.break_free])),
                "iterations": (dim, np.array([b.iterations for b in self.break_free])),
            },
            coords={"master_mass": ("master_mass", self.master_masses_kg, {"units": "kg"})},
            attrs={
                "master_wheel_friction": self.master_wheel_friction,
                "magnet_model": self.magnet_model,
            },
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per master mass (index ``master_mass``, kg), the columns of
        :meth:`to_xarray`."""
        return self.to_xarray().to_dataframe()


def experiment_park(
    robot: Robot,
    master_masses_kg: ArrayLike = EXPERIMENT1_MASSES_KG,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> ParkExperiment:
    """Experiment 1, model side: break-free thickness and index ``t / mu_0r`` per master mass
    (kg), each a :func:`~.parking.break_free_thickness` root."""
    masses = np.asarray(master_masses_kg, dtype=float).ravel()
    roots = tuple(
        break_free_thickness(
            robot, magnet_model=magnet_model, table_spec=table_spec, master_mass=float(mass)
        )
        for mass in masses
    )
    return ParkExperiment(masses, robot.master.wheel_friction, roots, magnet_model)


@dataclass(frozen=True)
class SlipExperiment:
    """Experiment 2, model side (Section 5.2, Fig. 17): the slip angle over master mass x sheet
    thickness, climbing a bend from the floor.

    Attributes
    ----------
    rho_m : float, m — the bend radius.
    master_masses_kg : array (M,), kg; thicknesses_m : array (T,), m.
    climb : :class:`~.climb.ClimbProfile` over the batch (M, T) — the profiles, the slip
        angles (rad), their flags, brackets and convergence.
    magnet_model : "dipole" or "finite".
    """

    rho_m: float
    master_masses_kg: np.ndarray
    thicknesses_m: np.ndarray
    climb: ClimbProfile
    magnet_model: str = "dipole"

    @property
    def face(self) -> str:
        return self.climb.face

    @property
    def theta_slip_deg(self) -> np.ndarray:
        """Slip angle (M, T), degrees; NaN where the robot reaches the ceiling."""
        slip = np.full(self.climb.theta_slip_rad.shape, math.nan)
        for index in np.ndindex(slip.shape):
            slip[index] = _nan(self.climb.theta_slip_deg(index))
        return slip

    def points(self) -> list[dict]:
        """M*T JSON-ready dicts, mass-major: ``master_mass_kg``, ``t_m``, ``theta_slip_deg``
        (None when the robot reaches the top), ``failure`` (the most fundamental condition
        failing there, None when it reaches the top) and ``failures`` (all names)."""
        points = []
        for i, mass in enumerate(self.master_masses_kg):
            for j, thickness in enumerate(self.thicknesses_m):
                names = self.climb.failure((i, j))
                points.append(
                    {
                        "master_mass_kg": float(mass),
                        "t_m": float(thickness),
                        "theta_slip_deg": self.climb.theta_slip_deg((i, j)),
                        "failure": names[0] if names else None,
                        "failures": names,
                    }
                )
        return points

    def to_dict(self) -> dict:
        """``rho_m``, ``face``, ``magnet_model`` and the :meth:`points` (JSON-ready)."""
        return {
            "rho_m": self.rho_m,
            "face": self.face,
            "magnet_model": self.magnet_model,
            "points": self.points(),
        }

    def to_xarray(self) -> xr.Dataset:
        """A Dataset over ``master_mass`` (kg) x ``t`` (m): ``theta_slip`` (deg, NaN where the
        robot reaches the ceiling), ``failure`` (the condition's name, "" when none),
        ``converged`` and ``slip_bracket`` (deg) of the bisection."""
        import xarray as xr  # noqa: PLC0415

        dims = ("master_mass", "t")
        failure = np.full(self.climb.slip_failures.shape, "", dtype=object)
        for index in np.ndindex(failure.shape):
            names = self.climb.failure(index)
            failure[index] = names[0] if names else ""
        return xr.Dataset(
            {
                "theta_slip": (dims, self.theta_slip_deg, {"units": "deg"}),
                "failure": (dims, failure.astype(str)),
                "converged": (dims, np.asarray(self.climb.converged)),
                "slip_bracket": (dims, np.degrees(self.climb.slip_bracket_rad), {"units": "deg"}),
            },
            coords={
                "master_mass": ("master_mass", self.master_masses_kg, {"units": "kg"}),
                "t": ("t", self.thicknesses_m, {"units": "m"}),
            },
            attrs={"radius_m": self.rho_m, "face": self.face, "magnet_model": self.magnet_model},
        )

    def to_dataframe(self) -> pd.DataFrame:
        """Long format: one row per (master mass, thickness), the columns of :meth:`to_xarray`."""
        return self.to_xarray().to_dataframe()


def experiment_slip(
    robot: Robot,
    masses: ArrayLike = EXPERIMENT2_MASSES_KG,
    thicknesses: ArrayLike = EXPERIMENT2_THICKNESSES_M,
    rho: float = EXPERIMENT2_RHO_M,
    face: Face | None = None,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> SlipExperiment:
    """Experiment 2, model side (Section 5.2, Fig. 17): slip angle climbing a bend.

    Every (master mass, sheet thickness) pair is solved in one batched call, the master mass
    as an array override.

    Parameters
    ----------
    masses : array (M,), kg — master masses.
    thicknesses : array (T,), m — sheet thicknesses.
    rho : float, m — bend radius (0.3 m in the paper).

    Returns
    -------
    SlipExperiment
        The slip angle and failing condition of each pair (:meth:`SlipExperiment.points`,
        mass-major; :meth:`SlipExperiment.to_xarray`) and the climbs themselves.
    """
    m = np.asarray(masses, dtype=float).ravel()
    t = np.asarray(thicknesses, dtype=float).ravel()
    if m.size == 0 or t.size == 0:
        raise ValueError("give at least one master mass and one sheet thickness")
    if np.any(m <= 0):
        raise ValueError("master masses must be > 0")
    climb = climb_profile(
        robot,
        rho=rho,
        t=t[None, :],
        face=face,
        magnet_model=magnet_model,
        table_spec=table_spec,
        master_mass=m[:, None],
    )
    return SlipExperiment(float(rho), m, t, climb, magnet_model)
