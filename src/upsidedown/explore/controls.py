"""The page's controls: every design field and the operating point, with units and ranges,
and the headline numbers it shows.

Design fields come from the report's table of them (:func:`upsidedown.report.design_rows`:
order, units, descriptions, assumptions), grouped by the tables of the design file, with the
symbols and bounds of the registry of named quantities (:mod:`upsidedown.quantities`) where a
field is one of its inputs, and the bounds of the design model
(:class:`~upsidedown.design.Robot`) otherwise. The operating point's controls are the
registry's operating inputs; the headline numbers its outputs, labelled as the command line's
table labels them. Nothing here is physics: only what a slider needs to be drawn.

A slider spans a range around the prototype's value (a quarter to four times it, on a log
scale, for a positive quantity; a fixed span for positions and friction coefficients), inside
the bounds the design accepts; the typed entry takes any value, and the design decides
whether it is valid.
"""

from __future__ import annotations

import math
import typing
from typing import Any

from pydantic import BaseModel

from ..cli.options import POINT_HELP as HELP
from ..design import Robot, prototype
from ..quantities import HEADING_POINT_KEYS, INPUTS, OUTPUTS, POINT_KEYS, Quantity
from .state import POINT_OPTIONS

__all__ = [
    "design_controls",
    "is_control",
    "point_controls",
    "output_controls",
    "lateral_controls",
    "GROUP_TITLES",
]

#: Titles of the design file's tables, in the order the file lists them.
GROUP_TITLES: dict[str, str] = {
    "": "design",
    "master": "master cart",
    "master.magnet": "master magnet",
    "master.magnet_row": "master magnet row",
    "slave": "slave cart",
    "slave.magnet": "slave magnet",
    "slave.magnet_row": "slave magnet row",
    "sheet": "sheet and track",
}

#: Slider spans (SI) of fields whose value may be zero or negative, by the field's name.
_LINEAR_SPANS: dict[str, tuple[float, float]] = {
    "wheel_x_m": (-0.1, 0.1),
    "skid_x_m": (-0.1, 0.1),
    "com_x_m": (-0.05, 0.05),
    "com_y_m": (-0.01, 0.05),
    "wheel_friction": (0.0, 1.5),
    "skid_friction": (0.0, 1.5),
    "side_friction": (0.0, 1.5),
    "skid_z_m": (-0.03, 0.03),
    "com_z_m": (-0.03, 0.03),
    "ramp_angle_deg": (1.0, 45.0),
    "mu0": (1.2e-6, 1.3e-6),
}

#: Slider centre of an optional field the prototype leaves unset, by unit.
_UNSET_CENTRE = {"m": 0.01, "T": 1.3, "N·m": 1.0}


def _registry_bounds(q: Quantity, scale: float = 1.0) -> dict[str, float]:
    """A registered quantity's range as ``gt``/``ge``/``lt``/``le`` (times ``scale``)."""
    out = {}
    if q.low is not None:
        out["gt" if q.low_open else "ge"] = q.low * scale
    if q.high is not None:
        out["lt" if q.high_open else "le"] = q.high * scale
    return out


def _named_fields() -> dict[str, Quantity]:
    """The registry's inputs that set one design field, by the field's path."""
    return {q.path: q for q in INPUTS.values() if len(q.paths) == 1}


def _bounds(info) -> dict[str, float]:
    out = {}
    for item in info.metadata:
        for name in ("gt", "ge", "lt", "le"):
            value = getattr(item, name, None)
            if value is not None:
                out[name] = float(value)
    return out


def _fields(model: type[BaseModel], prefix: str = "") -> dict[str, Any]:
    """Every leaf field of the design model by its path: (pydantic FieldInfo, annotation)."""
    out: dict[str, Any] = {}
    for name, info in model.model_fields.items():
        ann = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            out.update(_fields(ann, f"{prefix}{name}."))
        else:
            out[prefix + name] = info
    return out


def _slider(leaf: str, value: float | None, unit: str, bounds: dict[str, float]) -> dict:
    if leaf in _LINEAR_SPANS:
        lo, hi = _LINEAR_SPANS[leaf]
        scale = "linear"
    else:
        centre = value if value else _UNSET_CENTRE.get(unit, 1.0)
        lo, hi, scale = centre / 4, centre * 4, "log"
    lo = max(lo, bounds.get("ge", lo), bounds.get("gt", lo))
    hi = min(hi, bounds.get("le", hi), bounds.get("lt", hi))
    return {"min": lo, "max": hi, "scale": scale}


def _kind(annotation) -> tuple[str, list[str] | None, bool]:
    """``(kind, choices, optional)`` of a field's annotation."""
    args = typing.get_args(annotation)
    optional = type(None) in args
    if typing.get_origin(annotation) is typing.Literal:
        return "choice", [str(a) for a in args], False
    if annotation is str:
        return "text", None, False
    return "number", None, optional


def is_control(annotation) -> bool:
    """Whether a design field is a control of the page: not a list of tables (a magnet
    array, ``[[master.magnets]]``) nor a switch (a magnet row's ``alternate``); those are set
    in the design file."""
    if annotation is bool:
        return False
    return not any(
        isinstance(arg, type) and issubclass(arg, BaseModel)
        for inner in typing.get_args(annotation)
        for arg in typing.get_args(inner)
    )


def design_controls() -> list[dict]:
    """The design's fields grouped by table: ``[{group, title, fields: [...]}, ...]``.

    A field: ``path``, ``label`` (its description without the unit), ``symbol`` (the paper's,
    where the field is a named quantity), ``unit``, ``kind``
    (``number``, ``choice`` or ``text``), ``choices``, ``optional`` (may be ``none``), the
    prototype's ``default``, the ``bounds`` the design accepts, a ``slider`` span, the
    ``assumption`` made for it by the prototype (None where the paper gives the value) and
    ``subgroup`` (``friction`` for the friction coefficients).
    """
    from ..design import ASSUMPTIONS
    from ..report import design_rows

    infos = _fields(Robot)
    named = _named_fields()
    groups: dict[str, dict] = {
        key: {"group": key, "title": title, "fields": []} for key, title in GROUP_TITLES.items()
    }
    for row in design_rows(prototype()):
        path = row["path"]
        table, _, leaf = path.rpartition(".")
        info = infos[path]
        if not is_control(info.annotation):
            continue
        kind, choices, optional = _kind(info.annotation)
        unit = row["unit"] if kind == "number" else ""
        unit = "" if unit.startswith("–") else unit
        label = row["description"] or leaf
        if unit and label.endswith(f", {unit}"):
            label = label[: -len(unit) - 2]
        quantity = named.get(path)
        control = {
            "path": path,
            "label": label,
            "symbol": quantity.symbol if quantity is not None else "",
            "description": f"{path}: {row['description']}",
            "unit": unit,
            "kind": kind,
            "choices": choices,
            "optional": optional,
            "default": row["value"],
            "assumption": ASSUMPTIONS.get(path),
            "subgroup": "friction" if "friction" in leaf else "",
        }
        if kind == "number":
            degrees = 180 / math.pi if leaf.endswith("_deg") else 1.0  # the registry: radians
            bounds = _registry_bounds(quantity, degrees) if quantity else _bounds(info)
            control["bounds"] = bounds
            control["slider"] = _slider(leaf, row["value"], unit, bounds)
        groups[table]["fields"].append(control)
    return [g for g in groups.values() if g["fields"]]


#: The operating point's controls: label, slider span (m or degrees, as typed) and scale,
#: and the mode it belongs to; units, symbols and bounds come from the registry.
_POINT = {
    "t": ("sheet thickness", 0.0005, 0.03, "log", "any"),
    "theta": ("inclination", -90.0, 90.0, "linear", "any"),
    "rho": ("bend radius", 0.05, 3.0, "log", "cylinder"),
    "gamma": ("ramp angle", -30.0, 30.0, "linear", "ramp"),
    "travel": ("travel along the ramp", 0.0, 0.3, "linear", "ramp"),
    "park_offset": ("master ahead of slave", 0.0, 0.15, "linear", "parking"),
    "heading": ("heading (3-D model)", -180.0, 180.0, "linear", "driving"),
}


def point_controls() -> list[dict]:
    """The operating point's controls, the options of ``upsidedown point`` (lengths in m,
    angles in degrees): ``key``, ``option``, ``label``, ``symbol``, ``unit``, ``kind``,
    ``bounds``, ``slider``, ``choices``, ``applies`` (the mode it belongs to: any, cylinder,
    ramp, parking, driving: the heading, unset for the planar model)."""

    def common(key: str, label: str, applies: str) -> dict:
        return {
            "key": key,
            "option": POINT_OPTIONS[key],
            "label": label,
            "description": f"{POINT_OPTIONS[key]}: {HELP[key]}",
            "applies": applies,
        }

    def number(key: str) -> dict:
        label, lo, hi, scale, applies = _POINT[key]
        q = INPUTS[key]
        angle = q.kind == "angle"
        bounds = _registry_bounds(q, 180 / math.pi if angle else 1.0)
        lo = max(lo, bounds.get("ge", lo), bounds.get("gt", lo))
        hi = min(hi, bounds.get("le", hi), bounds.get("lt", hi))
        return {
            **common(key, label, applies),
            "symbol": q.symbol,
            "unit": "deg" if angle else q.unit,
            "kind": "number",
            "bounds": bounds,
            "slider": {"min": lo, "max": hi, "scale": scale},
        }

    def choice(key: str, label: str, choices: list[str], applies: str) -> dict:
        return {**common(key, label, applies), "symbol": "", "unit": "", "kind": "choice",
                "choices": choices}  # fmt: skip

    return [
        choice("surface", "surface", ["flat", "cylinder"], "any"),
        number("t"),
        number("theta"),
        number("rho"),
        choice("face", "face of the bend", ["concave", "convex"], "cylinder"),
        number("gamma"),
        number("travel"),
        number("park_offset"),
        number("heading"),
    ]


def _number_row(key: str) -> dict:
    """A result the page shows, described by the registry of named quantities."""
    o = OUTPUTS[key]
    return {
        "key": key,
        "label": o.label or o.long_name,
        "unit": o.shown_unit,
        "scale": o.display_scale,
        "symbol": o.symbol,
        "description": o.long_name,
        "in_table": bool(o.label),
    }


def output_controls() -> list[dict]:
    """The headline numbers: every key of ``upsidedown point --json`` (``key``, ``label`` as
    the command line's table labels it, else the registry's long name, ``unit`` and ``scale``
    from SI as the table shows them, ``symbol``, ``description``, ``in_table``), the
    clearances of the magnets and the sheet among them."""
    return [_number_row(key) for key in POINT_KEYS]


def lateral_controls() -> list[dict]:
    """The numbers a point at a heading shows beyond the headline ones, as
    :func:`output_controls` describes them: the rows ``upsidedown point --heading`` prints,
    then the rest of its ``lateral`` dict (the residual couple on the slave's yaw, the
    magnetic torques on the master: ``in_table`` false)."""
    from ..spatial.result import SPATIAL_FIELDS

    rest = [key for key in SPATIAL_FIELDS if key not in HEADING_POINT_KEYS]
    return [
        *(_number_row(key) for key in HEADING_POINT_KEYS),
        *({**_number_row(key), "in_table": False} for key in rest),
    ]
