"""The registry of named quantities: every name a person or a program uses for an input or a
result, with its unit, paper symbol, bounds and the words people type for it.

Inputs (:data:`INPUTS`) are design fields (``master_mass`` sets ``master.mass_kg``;
``magnet_moment`` sets both magnets' ``moment_Am2``) or operating inputs that are no design
field (``theta``, ``gamma``, ``travel``, ``park_offset``). Their bounds are read from the
Pydantic fields of :class:`~upsidedown.design.Robot` (SI; a ``_deg`` field in radians) or
stated here once. Outputs (:data:`OUTPUTS`) are the fields of
:class:`~upsidedown.statics.Equilibrium` and the route profile's columns.

Every table of names in the package is derived from these two: the core's array overrides
(:data:`OVERRIDES`, :data:`CART_FIELDS`), the sweep's names (:data:`SWEEP_PARAMETERS`,
:data:`SWEEP_QUANTITIES`), the design variables of the design search and the Monte Carlo
(:data:`DESIGN_VARIABLES`), the keys of operating points and profiles (:data:`POINT_KEYS`,
:data:`CLIMB_PROFILE_KEYS`, :data:`ROUTE_PROFILE_KEYS`), the words people type
(:func:`aliases`), the command line's "did you mean 3mm?" limits (:data:`PLAUSIBLE_MAX_M`) and
the units of design fields (:func:`field_unit`).

The Python API is SI and radians throughout; ``kind`` says how a person types a value at the
command line (a length with a unit, an angle in degrees, a plain number), where it is
converted.

To add a quantity, add an entry to :data:`INPUTS` or :data:`OUTPUTS` and give it the roles of
the tables it belongs to (:data:`OVERRIDE`, :data:`VARY`, :data:`SWEEP`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from .design import Robot

__all__ = [
    "OVERRIDE",
    "VARY",
    "SWEEP",
    "FIT",
    "SPATIAL",
    "SPATIAL_INPUTS",
    "SPATIAL_OUTPUTS",
    "HEADING_POINT_KEYS",
    "Quantity",
    "Output",
    "INPUTS",
    "OUTPUTS",
    "inputs_with",
    "aliases",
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

#: Role: the batched core takes it as an array override (:meth:`Params.from_robot`).
OVERRIDE = "override"
#: Role: the design search (``--vary``) and the Monte Carlo (``--tol``) vary it.
VARY = "vary"
#: Role: a sweep's coordinate or fixed value (:func:`upsidedown.studies.sweep.sweep`).
SWEEP = "sweep"
#: Role: a calibration can fit it to measurements (:mod:`upsidedown.calibration`).
FIT = "fit"
#: Role: only the three-dimensional model uses it (:mod:`upsidedown.spatial`; an array
#: override of :meth:`~upsidedown.spatial.SpatialParams.from_robot` when it is a design field).
SPATIAL = "spatial"

Kind = Literal["length", "angle", "number"]


@dataclass(frozen=True)
class Quantity:
    """A named input (SI; angles in radians).

    Attributes
    ----------
    name : the name people and programs use (``master_mass``).
    long_name : what it is, in words, with the paper's symbol.
    unit : SI unit (``"1"``: dimensionless; ``"rad"`` for angles).
    symbol : the paper's symbol.
    paths : the design fields it sets (the first holds the nominal value); empty for an
        operating input.
    kind : how a person types it: ``"length"`` (m or with a unit: 3mm), ``"angle"`` (degrees)
        or ``"number"`` (in ``unit``).
    low, high, low_open, high_open : the accepted range (SI; an open end is excluded); read
        from the design field unless stated.
    aliases : words people type for it (``mass`` for ``master_mass``).
    roles : the tables it belongs to (:data:`OVERRIDE`, :data:`VARY`, :data:`SWEEP`,
        :data:`FIT`).
    surface : ``"flat"`` or ``"cylinder"`` when it applies to one surface only (sweeps).
    cart_field : the field of :class:`~upsidedown.statics.CartParams` it feeds.
    plausible_max : m, for lengths: the command line reads a larger bare number as
        millimetres typed as metres (``--t 3``: "did you mean 3mm?").
    """

    name: str
    long_name: str
    unit: str
    symbol: str
    paths: tuple[str, ...] = ()
    kind: Kind = "number"
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    aliases: tuple[str, ...] = ()
    roles: frozenset[str] = frozenset()
    surface: str | None = None
    cart_field: str | None = None
    plausible_max: float | None = None
    integer: bool = False  # a count (a design search varies it in whole numbers)
    fallback: str | None = None  # the design field its nominal value is when its own is unset

    @property
    def path(self) -> str | None:
        """The design field holding the nominal value (None for an operating input)."""
        return self.paths[0] if self.paths else None

    @property
    def friction(self) -> bool:
        """A friction coefficient (kept >= 0 when tolerances are drawn)."""
        return "friction" in self.name

    def show(self, value: float, digits: int = 4) -> str:
        """``value`` (SI) as a person reads it: mm, degrees, or the SI unit."""
        if self.kind == "length":
            return f"{value * 1e3:.{digits}g} mm"
        if self.kind == "angle":
            return f"{math.degrees(value):.{digits}g} deg"
        unit = "" if self.unit == "1" else self.unit
        return f"{value:.{digits}g}" + (f" {unit}" if unit else "")

    def accepts(self, value: float) -> bool:
        """Whether ``value`` (SI) lies in the accepted range (and is finite)."""
        if not math.isfinite(value):
            return False
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            return False
        return not (
            self.high is not None and (value > self.high or (self.high_open and value == self.high))
        )

    def accepts_all(self, values: np.ndarray) -> np.ndarray:
        """:meth:`accepts` for every element of an array (SI)."""
        values = np.asarray(values, dtype=float)
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(values)
            if self.low is not None:
                ok &= (values > self.low) if self.low_open else (values >= self.low)
            if self.high is not None:
                ok &= (values < self.high) if self.high_open else (values <= self.high)
        return ok

    def check(self, value: float) -> str | None:
        """Why ``value`` (SI) is not one a design file accepts, or None (words for ``--vary``
        and ``--tol``)."""
        if self.accepts(value):
            return None
        if self.kind == "angle" and self.low_open and self.high_open:
            lo, hi = math.degrees(self.low), math.degrees(self.high)
            return f"the {self.long_name} must lie between {lo:g} and {hi:g} degrees"
        got = f", got {self.show(value)}"
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            op = ">" if self.low_open else ">="
            return f"{self.name} must be {op} {self.show(self.low)}{got}"
        op = "<" if self.high_open else "<="
        return f"{self.name} must be {op} {self.show(self.high)}{got}"

    def range_text(self, scale: float = 1.0) -> str:
        """The accepted range as ``(0, 0.2]`` (values times ``scale``: degrees for angles)."""
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        return f"{lo}{self.low * scale:g}, {self.high * scale:g}{hi}"

    def nominal(self, robot: Robot) -> float:
        """The design's value (SI, radians), read from :attr:`path`."""
        if self.path is None:
            raise ValueError(f"{self.name} is an operating input, not a design field")
        node = robot
        for key in self.path.split("."):
            node = getattr(node, key)
        if node is None and self.fallback is not None:  # unset: what the model takes instead
            node = robot
            for key in self.fallback.split("."):
                node = getattr(node, key)
        value = float(node)
        return math.radians(value) if self.path.endswith("_deg") else value


@dataclass(frozen=True)
class Output:
    """A named result (SI).

    Attributes
    ----------
    name : the field of :class:`~upsidedown.statics.Equilibrium` or the profile column.
    long_name : what it is, in words, with the paper's symbol.
    unit : SI unit (``"1"``: dimensionless).
    symbol : the paper's symbol ("" when it has none).
    label : the command line's table label (default: ``long_name``).
    display_unit, display_scale : the unit the command line shows it in, and the factor from
        SI (``slave_offset_m`` in mm: ``1e3``).
    sweepable : a sweep can record it.
    """

    name: str
    long_name: str
    unit: str
    symbol: str = ""
    label: str = ""
    display_unit: str | None = None
    display_scale: float = 1.0
    sweepable: bool = True

    @property
    def shown_unit(self) -> str:
        """The unit of the command line's table."""
        if self.display_unit is not None:
            return self.display_unit
        return "" if self.unit == "1" else self.unit


def _roles(*names: str) -> frozenset[str]:
    return frozenset(names)


_OVS = _roles(OVERRIDE, VARY, SWEEP)
_OV = _roles(OVERRIDE, VARY)
_OVSF = _roles(OVERRIDE, VARY, SWEEP, FIT)
_OVF = _roles(OVERRIDE, VARY, FIT)


def _cart(cart: str, name: str, long_name: str, unit: str, symbol: str, path: str, **kw):
    """A cart's quantity, ``{cart}_{name}`` setting ``{cart}.{path}``."""
    return Quantity(
        f"{cart}_{name}", f"{cart} {long_name}", unit, symbol, (f"{cart}.{path}",), **kw
    )


#: What an unset side grip is (``upsidedown.spatial.params``): the master's traction
#: coefficient; the slave's is set by the prototype.
_SIDE_FALLBACK = {"master": "master.wheel_friction", "slave": "slave.side_friction"}

#: Every named input, in the order the tables list them.
_DECLARED: tuple[Quantity, ...] = (
    Quantity("t", "sheet thickness t", "m", "t", ("sheet.thickness_m",), "length",
             aliases=("thickness", "sheet_thickness"), roles=_roles(VARY, SWEEP),
             plausible_max=0.2),
    Quantity("t_park", "gap at the park slot t_park", "m", "t_park", ("sheet.park_thickness_m",),
             "length", aliases=("park_thickness",), roles=_roles(VARY), plausible_max=0.5),
    Quantity("ramp_angle", "ramp angle", "rad", "γ", ("sheet.ramp_angle_deg",), "angle",
             roles=_roles(VARY)),
    Quantity("theta", "gravity angle theta (-pi/2 floor, 0 wall, pi/2 ceiling)", "rad", "ϑ",
             kind="angle", low=-math.pi, high=math.pi, aliases=("angle", "gravity_angle"),
             roles=_roles(SWEEP)),
    Quantity("rho", "bend radius rho of the master's face", "m", "ρ", ("sheet.bend_radius_m",),
             "length", aliases=("radius", "bend_radius"), roles=_roles(VARY, SWEEP),
             surface="cylinder", plausible_max=1000.0),
    _cart("master", "mass", "mass", "kg", "m_r", "mass_kg", aliases=("mass",), roles=_OVS,
          cart_field="mass"),
    _cart("slave", "mass", "mass", "kg", "m_f", "mass_kg", roles=_OVS, cart_field="mass"),
    Quantity("magnet_moment", "magnet moment (both magnets)", "A·m²", "m",
             ("master.magnet.moment_Am2", "slave.magnet.moment_Am2"), aliases=("moment",),
             roles=_OVSF),
    _cart("master", "moment", "magnet moment", "A·m²", "m_r", "magnet.moment_Am2", roles=_OVF,
          cart_field="moment"),
    _cart("slave", "moment", "magnet moment", "A·m²", "m_f", "magnet.moment_Am2", roles=_OVF,
          cart_field="moment"),
    # a magnet's polarisation J sets its moment m = J V / mu0 (the calibration's way to fit it)
    Quantity("polarization", "polarisation of both magnets J (sets their moments)", "T", "J",
             ("master.magnet.polarization_T", "slave.magnet.polarization_T"),
             aliases=("polarisation", "remanence"), roles=_roles(FIT)),
    _cart("master", "polarization", "magnet polarisation J_r", "T", "J_r",
          "magnet.polarization_T", roles=_roles(FIT)),
    _cart("slave", "polarization", "magnet polarisation J_f", "T", "J_f",
          "magnet.polarization_T", roles=_roles(FIT)),
    Quantity("gap_offset", "systematic extra gap between the magnets (paint, glue), added to "
             "every measured gap", "m", "δ_g", kind="length", low=-0.01, high=0.05,
             roles=_roles(FIT), plausible_max=0.05),
    Quantity("park_offset", "master ahead of the parked slave", "m", "s", kind="length", low=0.0,
             high=10.0, aliases=("offset",), roles=_roles(SWEEP), surface="flat",
             plausible_max=2.0),
    Quantity("travel", "travel L along the ramp", "m", "L", kind="length", low=0.0, high=10.0,
             aliases=("L",), roles=_roles(SWEEP), surface="flat", plausible_max=5.0),
    Quantity("gamma", "ramp angle gamma", "rad", "γ", kind="angle", low=math.radians(-89.0),
             high=math.radians(89.0), aliases=("ramp_angle",), roles=_roles(SWEEP),
             surface="flat"),
    # the design refuses a master wheel without friction (Robot): 0 is excluded
    _cart("master", "wheel_friction", "wheel friction mu_0r", "1", "μ_0r", "wheel_friction",
          low_open=True, roles=_OVSF, cart_field="wheel_friction"),
    _cart("master", "skid_friction", "skid friction mu_1r", "1", "μ_1r", "skid_friction",
          roles=_OVSF, cart_field="skid_friction"),
    _cart("slave", "wheel_friction", "wheel rolling resistance mu_0f", "1", "μ_0f",
          "wheel_friction", roles=_OVSF, cart_field="wheel_friction"),
    _cart("slave", "skid_friction", "skid friction mu_1f", "1", "μ_1f", "skid_friction",
          roles=_OVSF, cart_field="skid_friction"),
    _cart("master", "magnet_height", "magnet centre height h_r", "m", "h_r", "magnet.height_m",
          kind="length", roles=_OVF, cart_field="height", plausible_max=1.0),
    _cart("slave", "magnet_height", "magnet centre height h_f", "m", "h_f", "magnet.height_m",
          kind="length", roles=_OVF, cart_field="height", plausible_max=1.0),
    _cart("master", "com_x", "centre of mass x", "m", "G_r,x", "com_x_m", kind="length",
          roles=_OV, cart_field="com_x", plausible_max=2.0),
    _cart("master", "com_y", "centre of mass y", "m", "G_r,y", "com_y_m", kind="length",
          roles=_OV, cart_field="com_y", plausible_max=2.0),
    Quantity("gravity", "gravitational acceleration g", "m/s²", "g", ("gravity_m_s2",),
             roles=_roles(OVERRIDE)),
    # the rest of each cart's geometry: named, not varied (yet)
    *(
        _cart(cart, name, words, "m", "", path, kind="length", cart_field=name)
        for cart in ("master", "slave")
        for name, words, path in (
            ("wheel_x", "wheel contact x (own frame)", "wheel_x_m"),
            ("skid_x", "skid contact x (own frame)", "skid_x_m"),
            ("wheel_radius", "wheel radius", "wheel_radius_m"),
        )
    ),
    _cart("slave", "com_x", "centre of mass x", "m", "G_f,x", "com_x_m", kind="length",
          cart_field="com_x"),
    _cart("slave", "com_y", "centre of mass y", "m", "G_f,y", "com_y_m", kind="length",
          cart_field="com_y"),
    # the three-dimensional model (docs/model.md, "Heading and the lateral direction
    # (three-dimensional model)")
    Quantity("heading", "heading psi from the direction of steepest ascent (0 up, 90 across, "
             "180 down)", "rad", "ψ", kind="angle", low=-2 * math.pi, high=2 * math.pi,
             aliases=("psi",), roles=_roles(SWEEP, SPATIAL), surface="flat"),
    *(
        _cart(cart, name, words, unit, symbol, path, kind=kind,
              roles=_roles(VARY, SWEEP, SPATIAL), plausible_max=plausible,
              fallback=_SIDE_FALLBACK[cart] if name == "side_friction" else None)
        for cart in ("master", "slave")
        for name, words, unit, symbol, path, kind, plausible in (
            ("track_width", "distance between the two wheels (track width)", "m", "w",
             "track_width_m", "length", 2.0),
            ("skid_z", "skid lateral position z", "m", "z_s", "skid_z_m", "length", 1.0),
            ("com_z", "centre of mass z", "m", "z_G", "com_z_m", "length", 1.0),
            ("side_friction", "wheels' side grip", "1", "μ_side", "side_friction", "number",
             None),
        )
    ),
    *(
        q
        for cart in ("master", "slave")
        for q in (
            _cart(cart, "magnet_count", "magnets in its row", "1", "n", "magnet_row.count",
                  roles=_roles(VARY), integer=True),
            _cart(cart, "magnet_pitch", "distance between the magnets of its row", "m", "p",
                  "magnet_row.pitch_m", kind="length", roles=_roles(VARY), plausible_max=0.5),
        )
    ),
)  # fmt: skip


def _field_bounds(path: str) -> dict[str, object]:
    """``low``, ``high``, ``low_open``, ``high_open`` of the design field at ``path`` (SI; a
    ``_deg`` field in radians), read from its validation in :mod:`upsidedown.design`."""
    model: type = Robot
    *parents, leaf = path.split(".")
    for key in parents:
        model = model.model_fields[key].annotation
    out: dict[str, object] = {"low": None, "high": None, "low_open": False, "high_open": False}
    for rule in model.model_fields[leaf].metadata:
        for attr, key, is_open in (("gt", "low", True), ("ge", "low", False),
                                   ("lt", "high", True), ("le", "high", False)):  # fmt: skip
            bound = getattr(rule, attr, None)
            if bound is not None:
                out[key] = math.radians(bound) if leaf.endswith("_deg") else float(bound)
                out[f"{key}_open"] = is_open
    return out


def _bounded(q: Quantity) -> Quantity:
    """``q`` with the bounds of its design field (an open end stated in ``q`` is kept)."""
    if q.path is None:
        return q
    bounds = _field_bounds(q.path)
    bounds["low_open"] = bool(bounds["low_open"]) or q.low_open
    bounds["high_open"] = bool(bounds["high_open"]) or q.high_open
    return replace(q, **bounds)


#: Every named input, by name, with the bounds of its design field.
INPUTS: dict[str, Quantity] = {q.name: _bounded(q) for q in _DECLARED}

_N, _NM = "N", "N·m"
_OUTPUTS: tuple[Output, ...] = (
    Output("traction_margin", "traction margin T_mu (Eq. 19)", "1", "T_μ",
           "traction margin T_mu"),
    Output("master_wheel_normal_N", "master wheel normal force R_perp0r", _N, "R_⊥0r",
           "master wheel normal R_perp0r"),
    Output("master_skid_normal_N", "master skid normal force R_perp1r", _N, "R_⊥1r",
           "master skid normal R_perp1r"),
    Output("master_skid_friction_N", "master skid friction F_mu1r", _N, "F_μ1r",
           "master skid friction F_mu1r"),
    Output("wheel_traction_N", "traction the driven wheel transmits R_mu0r", _N, "R_μ0r",
           "wheel traction R_mu0r"),
    Output("wheel_torque_Nm", "torque at the driven wheel", _NM, "", "wheel torque"),
    Output("slave_position", "slave position s (flat, m) or alpha (cylinder, rad)", "m or rad",
           "s, α"),
    Output("slave_offset_m", "slave offset along its track from the aligned pose", "m", "",
           "slave offset (along its track)", "mm", 1e3),
    Output("slave_angle_rad", "slave misalignment angle alpha (cylinder)", "rad", "α",
           "slave misalignment angle alpha", "deg", 180 / math.pi),
    Output("slave_x_m", "slave magnet centre x, master frame", "m", "Q_f,x"),
    Output("slave_y_m", "slave magnet centre y, master frame", "m", "Q_f,y"),
    Output("slave_wheel_normal_N", "slave wheel normal force F_perp0f", _N, "F_⊥0f",
           "slave wheel normal F_perp0f"),
    Output("slave_skid_normal_N", "slave skid normal force F_perp1f", _N, "F_⊥1f",
           "slave skid normal F_perp1f"),
    Output("slave_wheel_friction_N", "slave wheel rolling resistance F_mu0f", _N, "F_μ0f"),
    Output("slave_skid_friction_N", "slave skid friction F_mu1f", _N, "F_μ1f"),
    Output("slave_virtual_force_N", "slave virtual force F_eps_f (the bumper force if parked)",
           _N, "F_εf", "slave virtual force F_eps_f (bumper when parked)"),
    Output("magnetic_force_x_N", "magnetic force on the master, x (master frame)", _N, "F_mr,x",
           "magnetic force on master, x"),
    Output("magnetic_force_y_N", "magnetic force on the master, y (master frame)", _N, "F_mr,y",
           "magnetic force on master, y"),
    Output("magnetic_torque_master_Nm", "magnetic torque on the master", _NM, "τ_mr"),
    Output("magnet_clearance_m", "free gap between the magnets' bodies (<= 0: they touch)", "m",
           "", "free gap between the magnets", "mm", 1e3),
    Output("sheet_clearance_m", "smallest clearance of a magnet's body from its face of the sheet "
           "(<= 0: in the sheet)", "m", "", "magnet clearance from the sheet", "mm", 1e3),
    Output("sheet_min_thickness_m", "thinnest sheet under the robot (<= 0: its faces meet)", "m",
           "", "thinnest sheet under the robot", "mm", 1e3),
    Output("iterations", "equilibrium solver iterations", "1"),
    # the three-dimensional model
    Output("slave_lateral_offset_m", "slave offset across the track (+z)", "m", "s_z",
           "slave offset across the track", "mm", 1e3),
    Output("slave_yaw_couple_Nm", "couple that would hold the slave's yaw (about 0)", _NM, "C",
           "slave yaw couple C (residual)"),
    Output("slave_side_force_N", "side force of the slave's wheels (+z)", _N, "L_f",
           "slave wheels' side force"),
    Output("slave_side_margin", "slave side-grip margin", "1", "", "slave side-grip margin"),
    Output("slave_wheel0_normal_N", "slave wheel normal force, +z side", _N, "",
           "slave wheel normal, +z side"),
    Output("slave_wheel1_normal_N", "slave wheel normal force, -z side", _N, "",
           "slave wheel normal, -z side"),
    Output("slave_course_stiffness_N", "yaw moment about the slave's axle per metre of offset "
           "(> 0 steers back)", "N·m/m", "M_z", "slave course stiffness M_z"),
    Output("slave_course_growth_per_m", "growth of a lateral disturbance per metre (> 0 grows)",
           "1/m", "", "slave course growth rate"),
    Output("magnetic_force_z_N", "magnetic force on the master, z (master frame)", _N, "F_mr,z",
           "magnetic force on master, z"),
    Output("magnetic_torque_master_x_Nm", "magnetic torque on the master about x (roll)", _NM,
           "", "magnetic torque on master, x"),
    Output("magnetic_torque_master_y_Nm", "magnetic torque on the master about y (yaw)", _NM,
           "", "magnetic torque on master, y"),
    Output("master_wheel0_normal_N", "master wheel normal force, +z side", _N, "",
           "master wheel normal, +z side"),
    Output("master_wheel1_normal_N", "master wheel normal force, -z side", _N, "",
           "master wheel normal, -z side"),
    Output("master_wheel0_traction_N", "master wheel traction, +z side", _N, "",
           "master wheel traction, +z side"),
    Output("master_wheel1_traction_N", "master wheel traction, -z side", _N, "",
           "master wheel traction, -z side"),
    Output("master_side_force_N", "side force of the master's wheels (+z)", _N, "L_r",
           "master wheels' side force"),
    Output("master_wheel0_side_force_N", "side force, master wheel on the +z side (most "
           "favourable split)", _N, "", "master side force, +z wheel"),
    Output("master_wheel1_side_force_N", "side force, master wheel on the -z side (most "
           "favourable split)", _N, "", "master side force, -z wheel"),
    Output("master_wheel0_usage", "cone usage, master wheel on the +z side", "1", "",
           "cone usage, +z wheel"),
    Output("master_wheel1_usage", "cone usage, master wheel on the -z side", "1", "",
           "cone usage, -z wheel"),
    Output("traction_only_margin", "traction margin without the side force", "1", "",
           "margin of the traction alone"),
    # columns of a route profile only
    Output("s_m", "path coordinate s: master travel along the route", "m", "s",
           sweepable=False),
    Output("parameter", "theta (deg) on bends and straights, heading (deg) on straights with a "
           "heading, L (m) on ramps, offset (m) in the slot", "", sweepable=False),
    Output("thickness_m", "gap under the master (sheet thickness)", "m", "t", sweepable=False),
    Output("bumper_force_N", "force on the bumper of the park slot (R_hc = F_eps_f)", _N, "R_hc",
           sweepable=False),
)  # fmt: skip

#: Every named result, by name.
OUTPUTS: dict[str, Output] = {o.name: o for o in _OUTPUTS}


def inputs_with(role: str) -> dict[str, Quantity]:
    """The inputs of one role (:data:`OVERRIDE`, :data:`VARY`, :data:`SWEEP`, :data:`FIT`), in
    order."""
    return {name: q for name, q in INPUTS.items() if role in q.roles}


def aliases(names: Iterable[str]) -> dict[str, str]:
    """Words people type for the inputs ``names``: ``{alias: name}`` (for "did you mean")."""
    return {alias: name for name in names for alias in INPUTS[name].aliases}


def _outputs(*names: str) -> tuple[str, ...]:
    unknown = [n for n in names if n not in OUTPUTS]
    if unknown:
        raise KeyError(f"not registered outputs: {unknown}")
    return names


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


def _check_registry(entries: Mapping[str, Quantity]) -> None:
    """Every alias names one input and is no other input's name in the same tables."""
    seen: dict[str, str] = {}
    for q in entries.values():
        for alias in q.aliases:
            if alias in seen:
                raise ValueError(f"alias {alias!r} of both {seen[alias]} and {q.name}")
            seen[alias] = q.name


_check_registry(INPUTS)
