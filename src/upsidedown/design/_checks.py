"""What a valid design implies and what in it looks like a slip: the magnets' body sizes
(given, or estimated from the moment), the free gap between the magnets, and the warnings for
valid but suspicious values (most likely a unit slip). SI throughout.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..magnetics import MU0
from ._models import NDFEB_POLARIZATION_T, Cart, Magnet, Robot, _volume

__all__ = [
    "MAX_POLARIZATION_T",
    "VERY_THICK_SHEET_M",
    "HIGH_FRICTION",
    "magnet_half_length_m",
    "magnet_half_size_m",
    "magnet_clearance_m",
    "design_warnings",
]


#: The strongest permanent magnets (N55 NdFeB) have a remanent polarisation of about 1.48 T.
MAX_POLARIZATION_T = 1.5


def _dimension_volume_m3(magnet: Magnet) -> float | None:
    """Volume from whatever dimensions are given (a 'dipole' may record its real size)."""
    return _volume(magnet.__dict__)


def magnet_half_size_m(
    magnet: Magnet, mu0: float = MU0, moment_Am2: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Half the width (along the cart's x) and half the length (along the magnet's axis, normal
    to the cart) of the magnet's body in the plane of motion, m, carrying ``moment_Am2``
    (A·m²; default the design's; an array gives arrays).

    A magnet of moment ``m`` holds at least the volume ``m mu0 / J``. Given dimensions are the
    body, unless they cannot hold the moment even at the strongest polarisation
    (:data:`MAX_POLARIZATION_T`): the stated dimensions are then wrong, and each is at least
    the side of the cube that holds it at that polarisation. A dimension not given is
    estimated from the moment at ``polarization_T`` (NdFeB's 1.3 T if not given): the length
    as the cube's side ``(m mu0 / J)^(1/3)``; the width as the cube's side, or, with the
    length given, the side of the square section that holds the moment at that length.
    """
    m = np.asarray(magnet.moment_Am2 if moment_Am2 is None else moment_Am2, dtype=float)
    polarization = magnet.polarization_T or NDFEB_POLARIZATION_T
    volume = _dimension_volume_m3(magnet)
    strongest_side = (m * mu0 / MAX_POLARIZATION_T) ** (1 / 3)
    holds = True if volume is None else m <= 1.05 * MAX_POLARIZATION_T * volume / mu0
    width = magnet.diameter_m if magnet.diameter_m is not None else magnet.width_m

    def given(value: float) -> NDArray[np.float64]:
        return np.where(holds, value, np.maximum(value, strongest_side)) / 2

    length = magnet.length_m
    cube_side = (m * mu0 / polarization) ** (1 / 3)
    half_length = cube_side / 2 if length is None else given(length)
    if width is not None:
        half_width = given(width)
    elif length is not None:
        half_width = np.sqrt(m * mu0 / (polarization * length)) / 2
    else:
        half_width = cube_side / 2
    return half_width, half_length


def magnet_half_length_m(magnet: Magnet, mu0: float = MU0) -> tuple[float, bool]:
    """Half the magnet's length along its axis (normal to the cart), m, and whether it is given
    (:func:`magnet_half_size_m`: a length that cannot hold the moment, or none, is estimated)."""
    half = float(magnet_half_size_m(magnet, mu0)[1])
    return half, bool(magnet.length_m is not None and half == magnet.length_m / 2)


def magnet_clearance_m(robot: Robot, thickness_m: float | None = None) -> float:
    """Free gap between the two magnets across a flat sheet, m (<= 0: they overlap or touch).

    ``(h_r - a_r) + t + (h_f - a_f)`` with ``a`` half a magnet's length along its axis
    (:func:`magnet_half_length_m`; estimated from the moment for a bare point dipole). A
    validated design with given magnet lengths always has a positive gap; a dipole whose
    estimated size exceeds its height can make it negative.
    """
    t = robot.sheet.thickness_m if thickness_m is None else thickness_m
    a_r, _ = magnet_half_length_m(robot.master.magnet, robot.mu0)
    a_f, _ = magnet_half_length_m(robot.slave.magnet, robot.mu0)
    return (robot.master.magnet.height_m - a_r) + t + (robot.slave.magnet.height_m - a_f)


#: A sheet at least this thick (m) is mentioned: most likely millimetres typed as metres.
VERY_THICK_SHEET_M = 0.05

#: A friction coefficient above this is mentioned: rare for a wheel or a skid on a sheet.
HIGH_FRICTION = 1.0

#: Ranges outside which a valid value is unusual enough to mention (SI), by field.
_TYPICAL: dict[str, tuple[float, float]] = {
    "mass_kg": (0.005, 20.0),
    "magnet.moment_Am2": (1e-3, 50.0),
    "magnet.height_m": (5e-4, 0.1),
    "wheel_radius_m": (5e-4, 0.15),
}


def design_warnings(robot: Robot) -> list[tuple[str, str]]:
    """Valid but suspicious values: ``(field path, message)`` pairs, most likely a unit slip.

    These do not stop a run (the design is physically possible); the command line prints
    them as warnings.
    """
    out: list[tuple[str, str]] = []
    sheet = robot.sheet
    if sheet.thickness_m >= VERY_THICK_SHEET_M:
        out.append(
            (
                "sheet.thickness_m",
                f"{sheet.thickness_m:g} m = {sheet.thickness_m * 1e3:g} mm is a very thick "
                "sheet (the paper's are 1-6 mm); lengths are in metres",
            )
        )
    if sheet.ramp_angle_deg < 1.0:
        out.append(
            (
                "sheet.ramp_angle_deg",
                f"{sheet.ramp_angle_deg:g} degrees is a very shallow ramp; if you gave "
                f"radians, that is {math.degrees(sheet.ramp_angle_deg):.3g} degrees",
            )
        )
    for name in ("master", "slave"):
        cart: Cart = getattr(robot, name)
        for key, (lo, hi) in _TYPICAL.items():
            value = cart.magnet.moment_Am2 if key == "magnet.moment_Am2" else None
            if key == "magnet.height_m":
                value = cart.magnet.height_m
            elif value is None:
                value = getattr(cart, key)
            if not lo <= value <= hi:
                out.append(
                    (f"{name}.{key}", f"{value:g} is outside the usual range [{lo:g}, {hi:g}]")
                )
        for key in ("wheel_friction", "skid_friction"):
            value = getattr(cart, key)
            if value > HIGH_FRICTION:
                out.append(
                    (
                        f"{name}.{key}",
                        f"a friction coefficient of {value:g} is above {HIGH_FRICTION:g}, rare for "
                        "a wheel or a skid on a sheet (the prototype's are 0.01 to 0.67); is it "
                        "the right value?",
                    )
                )
        half, given = magnet_half_length_m(cart.magnet, robot.mu0)
        if not given and half >= cart.magnet.height_m:
            out.append(
                (
                    f"{name}.magnet.height_m",
                    f"a magnet of {cart.magnet.moment_Am2:g} A·m² is at least "
                    f"{2 * half * 1e3:.1f} mm long, so its centre cannot be only "
                    f"{cart.magnet.height_m * 1e3:g} mm above the cart's surface: it would "
                    "overlap the sheet; give magnet.length_m or raise height_m",
                )
            )
        volume = _dimension_volume_m3(cart.magnet)
        if volume is not None:
            strongest = MAX_POLARIZATION_T * volume / robot.mu0
            if cart.magnet.moment_Am2 > 1.05 * strongest:
                out.append(
                    (
                        f"{name}.magnet.moment_Am2",
                        f"{cart.magnet.moment_Am2:g} A·m² is more than a magnet of the given "
                        f"size can hold (at most {strongest:.3g} A·m² at {MAX_POLARIZATION_T} T)",
                    )
                )
        lo_x, hi_x = sorted((cart.wheel_x_m, cart.skid_x_m))
        if not lo_x <= cart.com_x_m <= hi_x:
            out.append(
                (
                    f"{name}.com_x_m",
                    f"the centre of mass (x = {cart.com_x_m:g} m) lies outside the wheelbase "
                    f"[{lo_x:g}, {hi_x:g}] m: only the magnets keep the cart from tipping",
                )
            )
    return out
