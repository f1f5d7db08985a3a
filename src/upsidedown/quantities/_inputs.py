"""The named inputs: for each, its unit, paper symbol, bounds (read from the design's
Pydantic fields), the words people type for it and the tables (roles) it belongs to.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from ..design import Robot

__all__ = [
    "OVERRIDE",
    "VARY",
    "SWEEP",
    "FIT",
    "SPATIAL",
    "Quantity",
    "INPUTS",
    "inputs_with",
    "aliases",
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


def inputs_with(role: str) -> dict[str, Quantity]:
    """The inputs of one role (:data:`OVERRIDE`, :data:`VARY`, :data:`SWEEP`, :data:`FIT`), in
    order."""
    return {name: q for name, q in INPUTS.items() if role in q.roles}


def aliases(names: Iterable[str]) -> dict[str, str]:
    """Words people type for the inputs ``names``: ``{alias: name}`` (for "did you mean")."""
    return {alias: name for name in names for alias in INPUTS[name].aliases}


def _check_registry(entries: Mapping[str, Quantity]) -> None:
    """Every alias names one input and is no other input's name in the same tables."""
    seen: dict[str, str] = {}
    for q in entries.values():
        for alias in q.aliases:
            if alias in seen:
                raise ValueError(f"alias {alias!r} of both {seen[alias]} and {q.name}")
            seen[alias] = q.name


_check_registry(INPUTS)
