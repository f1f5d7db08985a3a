"""The tables of names derived from the registry (``_inputs.py``, ``_outputs.py``): the
core's array overrides, the sweep's and the design search's names, the keys of operating
points and profiles, the command line's plausible lengths and the units of design fields.
"""

from __future__ import annotations

import numpy as np

from ..design import Robot
from ._inputs import FIT, INPUTS, OVERRIDE, SPATIAL, SWEEP, VARY, Quantity, inputs_with
from ._outputs import OUTPUTS, Output, _outputs

__all__ = [
    "SPATIAL_INPUTS",
    "SPATIAL_OUTPUTS",
    "HEADING_POINT_KEYS",
    "OVERRIDES",
    "CART_FIELDS",
    "DESIGN_VARIABLES",
    "SWEEP_PARAMETERS",
    "FIT_PARAMETERS",
    "SWEEP_QUANTITIES",
    "POINT_KEYS",
    "CLIMB_PROFILE_KEYS",
    "ROUTE_PROFILE_KEYS",
    "PLAUSIBLE_MAX_M",
    "FIELD_UNITS",
    "field_unit",
    "cf_unit",
    "nominal_value",
    "check_seed",
]


#: The names :meth:`Params.from_robot` accepts as array overrides, with the design field(s).
OVERRIDES: dict[str, tuple[str, ...]] = {n: q.paths for n, q in inputs_with(OVERRIDE).items()}

#: Each cart parameter of the solvers and the design field it comes from (path in a Cart).
CART_FIELDS: dict[str, str] = {
    q.cart_field: q.path.removeprefix("master.")
    for q in INPUTS.values()
    if q.cart_field is not None and q.path.startswith("master.")
}

#: Everything ``--vary`` and ``--tol`` accept, by name (SI, radians).
DESIGN_VARIABLES: dict[str, Quantity] = inputs_with(VARY)

#: The names a sweep accepts as coordinates and fixed values (SI, radians).
SWEEP_PARAMETERS: dict[str, Quantity] = inputs_with(SWEEP)

#: The names a calibration can fit (``upsidedown calibrate --fit``), SI.
FIT_PARAMETERS: dict[str, Quantity] = inputs_with(FIT)

#: The quantities a sweep can record (the default is :data:`POINT_KEYS`).
SWEEP_QUANTITIES: dict[str, Output] = {n: o for n, o in OUTPUTS.items() if o.sweepable}

#: The master's condition quantities every table starts with.
_MASTER_KEYS = ("traction_margin", "master_wheel_normal_N", "master_skid_normal_N")
#: What a profile along a path (a climb, a route) shows of both carts.
_PROFILE_KEYS = (
    *_MASTER_KEYS,
    "wheel_traction_N",
    "wheel_torque_Nm",
    "slave_wheel_normal_N",
    "slave_skid_normal_N",
)

#: Keys of an operating point's JSON (and the quantities a sweep records by default).
POINT_KEYS = _outputs(
    *_MASTER_KEYS,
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
    "magnet_clearance_m",
    "sheet_clearance_m",
    "sheet_min_thickness_m",
)

#: Quantities of a point of a climb up a bend (SI).
CLIMB_PROFILE_KEYS = _outputs(*_PROFILE_KEYS, "slave_angle_rad", "slave_offset_m")

#: Per-point quantities of a route profile (arrays along the path).
ROUTE_PROFILE_KEYS = _outputs(
    "s_m", "parameter", "thickness_m", *_PROFILE_KEYS, "slave_offset_m", "bumper_force_N"
)

#: The inputs only the three-dimensional model uses.
SPATIAL_INPUTS: dict[str, Quantity] = inputs_with(SPATIAL)

#: The results only the three-dimensional model gives (its
#: :data:`upsidedown.spatial.SPATIAL_FIELDS`), in order.
SPATIAL_OUTPUTS = _outputs(
    "slave_lateral_offset_m",
    "slave_yaw_couple_Nm",
    "slave_side_force_N",
    "slave_side_margin",
    "slave_wheel0_normal_N",
    "slave_wheel1_normal_N",
    "slave_course_stiffness_N",
    "slave_course_growth_per_m",
    "magnetic_force_z_N",
    "magnetic_torque_master_x_Nm",
    "magnetic_torque_master_y_Nm",
    "master_wheel0_normal_N",
    "master_wheel1_normal_N",
    "master_wheel0_traction_N",
    "master_wheel1_traction_N",
    "master_side_force_N",
    "master_wheel0_side_force_N",
    "master_wheel1_side_force_N",
    "master_wheel0_usage",
    "master_wheel1_usage",
    "traction_only_margin",
)

#: What a point at a heading shows beyond :data:`POINT_KEYS`.
HEADING_POINT_KEYS = _outputs(
    "traction_only_margin",
    "slave_lateral_offset_m",
    "slave_side_force_N",
    "slave_side_margin",
    "slave_course_stiffness_N",
    "slave_course_growth_per_m",
    "master_side_force_N",
    "master_wheel0_normal_N",
    "master_wheel1_normal_N",
    "master_wheel0_traction_N",
    "master_wheel1_traction_N",
    "master_wheel0_side_force_N",
    "master_wheel1_side_force_N",
    "master_wheel0_usage",
    "master_wheel1_usage",
    "slave_wheel0_normal_N",
    "slave_wheel1_normal_N",
    "magnetic_force_z_N",
)

#: Plausible largest value (m) of a length, by name and alias (``--t``, ``--vary t=..``,
#: ``--over t``); a larger bare number is almost always millimetres typed as metres.
PLAUSIBLE_MAX_M: dict[str, float] = {
    name: q.plausible_max
    for q in INPUTS.values()
    if q.plausible_max is not None
    for name in (q.name, *q.aliases)
}

#: Unit of a design field, from the suffix of its name (longest suffix first).
FIELD_UNITS: tuple[tuple[str, str], ...] = (
    ("_m_s2", "m/s²"),
    ("_Am2", "A·m²"),
    ("_Nm", "N·m"),
    ("_kg", "kg"),
    ("_deg", "deg"),
    ("_T", "T"),
    ("_m", "m"),
)


def field_unit(path: str) -> str:
    """The unit of a design field (``sheet.thickness_m`` -> ``m``), "" when its name has none."""
    leaf = path.rsplit(".", 1)[-1]
    return next((unit for suffix, unit in FIELD_UNITS if leaf.endswith(suffix)), "")


def cf_unit(unit: str) -> str:
    """``unit`` as NetCDF ``units`` attributes spell it (UDUNITS): ``A·m²`` -> ``A m2``."""
    return unit.replace("·", " ").replace("²", "2") or "1"


def nominal_value(robot: Robot, name: str) -> float:
    """The design's value of a :data:`DESIGN_VARIABLES` entry, SI (angles in radians)."""
    return DESIGN_VARIABLES[name].nominal(robot)


def check_seed(seed: object, what: str = "the seed") -> None:
    """Refuse a seed NumPy cannot use (negative, not a whole number); None is no seed.

    ``what`` names it in the ``ValueError``: ``"--seed:"`` gives "--seed: must be a whole
    number >= 0, got -1".
    """
    if seed is None:
        return
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"{what} must be a whole number >= 0, got {seed!r}")
