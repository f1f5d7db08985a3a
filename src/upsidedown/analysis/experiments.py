"""The model side of the paper's two experiments (Section 5).

* Experiment 1 (Section 5.1, Fig. 16): the parking gap at which the master breaks free of the
  parked slave, per master mass;
* Experiment 2 (Section 5.2, Fig. 17): the slip angle climbing a bend, per master mass and
  sheet thickness.

See docs/model.md, "Experiments (Eq. 21)".
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..design import Robot
from .climb import Face, climb_profile
from .models import MagnetModelName
from .parking import break_free_thickness

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "experiment_park",
    "experiment_slip",
    "EXPERIMENT2_RHO_M",
    "EXPERIMENT2_MASSES_KG",
    "EXPERIMENT2_THICKNESSES_M",
]

#: Experiment 2 (Section 5.2): bend radius, master masses and sheet thicknesses.
EXPERIMENT2_RHO_M = 0.3
EXPERIMENT2_MASSES_KG = (0.2, 0.3, 0.4, 0.5)
EXPERIMENT2_THICKNESSES_M = (0.002, 0.003, 0.004, 0.005)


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


def experiment_slip(
    robot: Robot,
    masses: ArrayLike = EXPERIMENT2_MASSES_KG,
    thicknesses: ArrayLike = EXPERIMENT2_THICKNESSES_M,
    rho: float = EXPERIMENT2_RHO_M,
    face: Face | None = None,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> list[dict]:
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
    list of M*T dicts, mass-major: ``master_mass_kg``, ``t_m``, ``theta_slip_deg`` (None when
    the robot reaches the top), ``failure`` (name of the condition failing there, the most
    fundamental first if several, None when it reaches the top) and ``failures`` (all names).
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
    points = []
    for i, mass in enumerate(m):
        for j, thickness in enumerate(t):
            names = climb.failure((i, j))
            points.append(
                {
                    "master_mass_kg": float(mass),
                    "t_m": float(thickness),
                    "theta_slip_deg": climb.theta_slip_deg((i, j)),
                    "failure": names[0] if names else None,
                    "failures": names,
                }
            )
    return points
