"""Operating conditions (paper Eq. 19-20, Section 3.4) and named failure modes.

A failure is a result, not an exception: every evaluated configuration carries an integer
bit-set of :class:`Failure` flags, and these helpers turn it into names and plain words
(docs/model.md, "Traction margin and operating conditions (Eq. 19–20)" and "Failure names").
"""

from __future__ import annotations

import enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Failure",
    "traction_margin",
    "ranked_margin",
    "failure_names",
    "explain",
    "EXPLANATIONS",
    "NamedFailures",
    "IMPOSSIBLE_GEOMETRY",
]


class Failure(enum.IntFlag):
    """Why a configuration does not work. Combined as bit flags."""

    NO_SLAVE_EQUILIBRIUM = 1
    SLAVE_WHEEL_LIFTED = 2
    SLAVE_SKID_LIFTED = 4
    MASTER_WHEEL_LIFTED = 8
    MASTER_SKID_LIFTED = 16
    WHEEL_SLIP = 32
    MOTOR_TORQUE = 64
    CANNOT_DRIVE_AWAY = 128
    SLAVE_NOT_PULLED = 256
    NOT_CONVERGED = 512
    MAGNETS_TOUCH = 1024
    # the three-dimensional model's conditions (docs/model.md, "Heading and the lateral
    # direction (three-dimensional model)")
    WHEEL_SIDE_SLIP = 2048
    SLAVE_SIDE_SLIP = 4096
    MASTER_TIPS_SIDEWAYS = 8192
    SLAVE_TIPS_SIDEWAYS = 16384
    SLAVE_YAW_UNSTABLE = 32768
    # configurations that cannot exist (docs/model.md, "Impossible geometry")
    SHEETS_MEET = 65536
    MAGNET_IN_SHEET = 131072


EXPLANATIONS: dict[Failure, str] = {
    Failure.NO_SLAVE_EQUILIBRIUM: "the slave finds no stable position under the master: the "
    "magnetic pull cannot hold it against its friction and weight, so it is left behind (or, "
    "heading downhill, runs ahead)",
    Failure.SLAVE_WHEEL_LIFTED: "the slave's wheel loses contact with the slave surface",
    Failure.SLAVE_SKID_LIFTED: "the slave's skid loses contact with the slave surface",
    Failure.MASTER_WHEEL_LIFTED: "the master's driven wheel lifts off the master surface",
    Failure.MASTER_SKID_LIFTED: "the master's skid lifts off the master surface",
    Failure.WHEEL_SLIP: "the driven wheel slips: the traction it must transmit exceeds "
    "friction times its normal force (traction margin <= 0)",
    Failure.MOTOR_TORQUE: "the wheel torque needed exceeds the motor's limit",
    Failure.CANNOT_DRIVE_AWAY: "in the park slot the master cannot break free of the parked "
    "slave: its wheel slips while the magnets still pull it back",
    Failure.SLAVE_NOT_PULLED: "before the bumper the slave is not pulled along at the parking "
    "gap (no stable equilibrium or it loses its surface)",
    Failure.NOT_CONVERGED: "the equilibrium solver did not converge",
    Failure.MAGNETS_TOUCH: "the magnets would overlap or touch",
    Failure.WHEEL_SIDE_SLIP: "the master's driven wheels slip sideways: traction and side "
    "load together exceed their friction cones, although the traction alone would not",
    Failure.SLAVE_SIDE_SLIP: "the slave's wheels slip sideways: the side load exceeds their "
    "side grip times their normal force",
    Failure.MASTER_TIPS_SIDEWAYS: "the master tips sideways: one of its two driven wheels "
    "lifts off the master surface",
    Failure.SLAVE_TIPS_SIDEWAYS: "the slave tips sideways: one of its two wheels lifts off the "
    "slave surface",
    Failure.SLAVE_YAW_UNSTABLE: "the slave does not hold its course behind the master: a small "
    "sideways offset grows and it turns away (its wheels lead its magnet, or it sways)",
    Failure.SHEETS_MEET: "the two faces of the sheet meet under the robot: the converging ramp "
    "has run out of sheet (no thickness left under a contact or a magnet)",
    Failure.MAGNET_IN_SHEET: "a magnet reaches into the sheet: its body does not clear its "
    "cart's face of the sheet (on a bend, the face curves into it)",
}

#: The configurations that cannot exist: the magnets overlap, the sheet's faces meet, a magnet
#: lies in the sheet. Such a configuration carries only these flags; its forces are undefined
#: (docs/model.md, "Impossible geometry").
IMPOSSIBLE_GEOMETRY = Failure.MAGNETS_TOUCH | Failure.SHEETS_MEET | Failure.MAGNET_IN_SHEET

_NAMES = {flag: (flag.name or "").lower() for flag in Failure}


def traction_margin(
    wheel_traction: ArrayLike, wheel_normal: ArrayLike, wheel_friction: ArrayLike
) -> NDArray[np.float64]:
    """Traction margin ``T_mu = 1 - |R_mu0r| / (mu_0r R_perp0r)``, Eq. 19 (dimensionless; forces
    in N).

    1 means no traction is needed, ``<= 0`` that the wheel slips. Where the wheel carries no
    load (``R_perp0r <= 0``) the margin is undefined and returned as NaN; the caller flags
    those points as ``MASTER_WHEEL_LIFTED``. A loaded wheel without friction (``mu_0r = 0``,
    which designs refuse) that must transmit traction has no finite margin either: NaN, and
    the caller flags ``WHEEL_SLIP`` (never an infinity in a result).
    """
    traction = np.abs(np.asarray(wheel_traction, dtype=float))
    capacity = np.asarray(wheel_friction, dtype=float) * np.asarray(wheel_normal, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        margin = 1.0 - traction / capacity
    margin = np.where(capacity > 0, margin, np.where(traction == 0, 1.0, np.nan))
    return np.where(np.asarray(wheel_normal) > 0, margin, np.nan)


def ranked_margin(margin: ArrayLike) -> NDArray[np.float64]:
    """Traction margins (dimensionless) for finding the worst one: an undefined margin (NaN,
    the wheel lifted off) ranks below every defined value, as ``-inf``."""
    margin = np.asarray(margin, dtype=float)
    return np.where(np.isnan(margin), -np.inf, margin)


def failure_names(flags: int) -> list[str]:
    """Names (snake_case) of the failures in one flag set, most fundamental first."""
    flags = int(flags)
    return [_NAMES[f] for f in Failure if flags & f]


def explain(flags: int) -> list[str]:
    """Plain-word explanations of the failures in one flag set."""
    flags = int(flags)
    return [EXPLANATIONS[f] for f in Failure if flags & f]


class NamedFailures:
    """Mixin for a result holding one flag set as ``flags``: its :attr:`failures` (names) and
    :attr:`explanations` (words)."""

    flags: int

    @property
    def failures(self) -> list[str]:
        """Names of the failures in ``flags``, most fundamental first."""
        return failure_names(self.flags)

    @property
    def explanations(self) -> list[str]:
        """The same in words."""
        return explain(self.flags)
