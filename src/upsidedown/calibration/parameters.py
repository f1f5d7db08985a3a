"""The quantities a calibration may fit: the registry's names with the role ``fit``.

The names, their design fields, units, symbols and bounds are the registry's
(:data:`upsidedown.quantities.FIT_PARAMETERS`, bounds read from the design's Pydantic fields);
this module adds what a fit needs beyond them and how the batched core sees each:

* a friction coefficient, a magnet height or a single magnet moment is one of the statics'
  array overrides (:data:`upsidedown.quantities.OVERRIDES`) of the same name;
* a polarisation ``J`` sets a magnet's moment ``m = J V / mu0`` (``V`` its volume: the
  moment scales with ``J / J_design``), ``polarization`` both magnets with one value;
* ``magnet_moment`` sets both moments to one value (point dipoles without dimensions);
* ``gap_offset`` is a systematic extra gap between the magnets (paint, glue, plating, a
  zero error of the gauge) added to every measured gap: to the face gap of a pull
  measurement and to the sheet thickness of every robot measurement. The design has no
  field for it.

:func:`resolve` turns values of these names (arrays over a batch of parameter sets) into the
statics' overrides; :func:`apply` writes values into a design. Everything is SI.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from operator import attrgetter

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..design import Magnet, Robot
from ..io import suggestion
from ..quantities import FIT_PARAMETERS, Quantity, aliases

__all__ = [
    "FITTABLE",
    "UnknownParameterError",
    "check_names",
    "design_value",
    "bounds",
    "typical",
    "resolve",
    "apply",
    "Resolved",
    "changed_paths",
]

Array = NDArray[np.float64]


class UnknownParameterError(ValueError):
    """A name that is not fittable, or two names that set the same design field."""


#: Every name a calibration can fit (the registry's ``fit`` role), with its registry entry.
FITTABLE: dict[str, Quantity] = FIT_PARAMETERS

#: A typical size of each unit (SI): the fit's finite-difference steps and scaling use
#: ``max(|value|, typical)``.
_TYPICAL = {"T": 1.0, "A·m²": 1e-3, "1": 1.0, "m": 0.01}


def typical(name: str) -> float:
    """A typical size of the quantity ``name``, SI (by its unit)."""
    return _TYPICAL[FITTABLE[name].unit]


#: The magnets a polarisation or moment name sets (others set one field each).
_MAGNETS = {
    "polarization": ("master", "slave"),
    "master_polarization": ("master",),
    "slave_polarization": ("slave",),
    "magnet_moment": ("master", "slave"),
    "master_moment": ("master",),
    "slave_moment": ("slave",),
}


def check_names(names: list[str] | tuple[str, ...]) -> tuple[str, ...]:
    """The names, checked: each known, none twice, no two setting the same design field.

    Raises :class:`UnknownParameterError` naming the culprit (with a suggestion for a typo).
    """
    seen: dict[str, str] = {}
    for name in names:
        if name not in FITTABLE:
            hint = suggestion(name, FITTABLE, aliases(FITTABLE))
            raise UnknownParameterError(
                f"unknown parameter {name!r}{hint}; fittable: {', '.join(FITTABLE)}"
            )
        if name in seen.values():
            raise UnknownParameterError(f"{name!r} is given twice")
        targets = [f"{m}.magnet" for m in _MAGNETS.get(name, ())] or list(FITTABLE[name].paths)
        if name == "gap_offset":
            targets = ["gap_offset"]
        for target in targets:
            if target in seen:
                raise UnknownParameterError(
                    f"{seen[target]!r} and {name!r} both set {target}; fit one of them"
                )
            seen[target] = name
    return tuple(names)


def _polarization(magnet: Magnet, where: str) -> float:
    value = magnet.polarization
    if value is None:
        raise UnknownParameterError(
            f"a polarisation needs the magnet's dimensions: {where} has none (give diameter_m "
            "and length_m, or width_m, depth_m and length_m); fit the moment instead"
        )
    return value


def design_value(robot: Robot, name: str) -> float:
    """The design's value of a fittable name, SI.

    ``polarization`` and ``magnet_moment`` set both magnets with one value: the design's is
    the geometric mean of the two (which keeps the product, hence the force, unchanged).
    """
    check_names([name])
    if name == "gap_offset":
        return 0.0
    carts = _MAGNETS.get(name)
    if carts is not None:
        polar = "polarization" in name
        values = [
            _polarization(getattr(robot, c).magnet, f"{c}.magnet")
            if polar
            else getattr(robot, c).magnet.moment_Am2
            for c in carts
        ]
        return float(math.prod(values) ** (1.0 / len(values)))
    return float(attrgetter(FITTABLE[name].paths[0])(robot))


def bounds(robot: Robot, name: str) -> tuple[float, float]:
    """Bounds of a name for this design, SI: the field's, narrowed where the design needs it
    (a magnet's centre stays more than half its length above its cart's surface; the
    master's wheel keeps some friction)."""
    entry = FITTABLE[name]
    lower, upper = entry.low, entry.high
    if name.endswith("_magnet_height"):
        magnet = getattr(robot, name.split("_")[0]).magnet
        if magnet.length_m is not None:
            lower = max(lower, magnet.length_m / 2)
    if entry.low_open:  # the fit's bounds are closed: keep it off the excluded end
        lower = max(lower, 1e-3 * typical(name))
    return lower, upper


@dataclass(frozen=True)
class Resolved:
    """Values of fittable names as the batched core uses them.

    Attributes
    ----------
    overrides : dict of str to array - statics overrides (:data:`upsidedown.statics.OVERRIDES`)
        over the batch shape of the values.
    gap_offset : array, m - extra gap added to every measured gap (0 when not given).
    """

    overrides: dict[str, Array]
    gap_offset: Array


def resolve(robot: Robot, values: Mapping[str, ArrayLike]) -> Resolved:
    """The statics' overrides for ``values`` (name -> array over a batch of parameter sets).

    Names not given keep the design's value (and are not overridden).
    """
    check_names(list(values))
    arrays = {k: np.asarray(v, dtype=float) for k, v in values.items()}
    overrides: dict[str, Array] = {}
    gap = np.zeros(())
    for name, value in arrays.items():
        if name == "gap_offset":
            gap = value
            continue
        carts = _MAGNETS.get(name)
        if carts is None:
            overrides[name] = value
            continue
        for cart in carts:
            magnet = getattr(robot, cart).magnet
            if "polarization" in name:
                moment = magnet.moment_Am2 * value / _polarization(magnet, f"{cart}.magnet")
            else:
                moment = value
            overrides[f"{cart}_moment"] = moment
    return Resolved(overrides=overrides, gap_offset=gap)


def apply(robot: Robot, values: Mapping[str, float]) -> Robot:
    """A copy of the design with ``values`` (name -> float, SI) written into its fields.

    A polarisation sets ``polarization_T`` and the moment ``m = J V / mu0`` that both models
    use. ``gap_offset`` has no design field and is left out (the caller records it).
    """
    check_names(list(values))
    changes: dict[str, float] = {}
    for name, value in values.items():
        value = float(value)
        if name == "gap_offset":
            continue
        carts = _MAGNETS.get(name)
        if carts is None:
            changes[FITTABLE[name].paths[0]] = value
            continue
        for cart in carts:
            magnet = getattr(robot, cart).magnet
            if "polarization" in name:
                old = _polarization(magnet, f"{cart}.magnet")
                changes[f"{cart}.magnet.polarization_T"] = value
                changes[f"{cart}.magnet.moment_Am2"] = magnet.moment_Am2 * value / old
            else:
                changes[f"{cart}.magnet.moment_Am2"] = value
    return robot.replace(**changes)


def changed_paths(name: str) -> tuple[str, ...]:
    """Design fields :func:`apply` writes for a name (a polarisation also sets the moment)."""
    carts = _MAGNETS.get(name)
    if carts is None:
        return FITTABLE[name].paths
    if "polarization" in name:
        return tuple(f"{c}.magnet.{f}" for c in carts for f in ("polarization_T", "moment_Am2"))
    return tuple(f"{c}.magnet.moment_Am2" for c in carts)
