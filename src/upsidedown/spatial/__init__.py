"""The three-dimensional model: any heading on a flat sheet, carts with magnet arrays.

docs/model.md, "Heading and the lateral direction (three-dimensional model)" states the
model. Layers, from the bottom up:

* :mod:`.frames` (gravity at a heading, the slave's rotation), :mod:`.magnets` (point-dipole
  arrays summed pair by pair), :mod:`.params` (the planar parameters plus the lateral
  geometry), :mod:`.balances` (each cart's 6x6 balance), :mod:`.friction` (the wheels'
  friction cones and the most favourable side-force split);
* :mod:`.system` (a flattened batch), :mod:`.search` (the slave's two-dimensional root and its
  stability), :mod:`.solve` (:func:`solve_heading`), :mod:`.result`;
* :mod:`.headings`: a point at a heading, the heading x inclination map, the verdict on a
  wall;
* :mod:`.reference`: an independent one-point-at-a-time solver (SciPy ``root`` and
  ``linprog``) the tests compare with.

Pure NumPy and SciPy, batched over designs and operating points; SI units and radians.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names below, for type checkers and readers
    from .frames import gravity_vector, slave_rotation
    from .friction import most_favourable_split
    from .headings import (
        HeadingMap,
        HeadingRange,
        HeadingVerdict,
        heading_map,
        heading_point,
        heading_span,
        mirror_symmetric,
        wall_verdict,
    )
    from .magnets import MagnetSet, array_energy, array_interaction, single_magnet
    from .params import DEFAULT_SLAVE_SIDE_FRICTION, DEFAULT_TRACK_WIDTH_M, SpatialParams
    from .result import SIDE_SPLIT_MODEL, SLAVE_MODEL, SPATIAL_FIELDS, SpatialEquilibrium
    from .solve import solve_heading

#: Where each public name lives. The submodules are imported on first use of a name: the
#: planar commands import :mod:`.params` (does a cart carry an array?) and nothing else.
_SOURCES = {
    "gravity_vector": "frames",
    "slave_rotation": "frames",
    "most_favourable_split": "friction",
    "HeadingMap": "headings",
    "HeadingRange": "headings",
    "HeadingVerdict": "headings",
    "heading_map": "headings",
    "heading_point": "headings",
    "heading_span": "headings",
    "mirror_symmetric": "headings",
    "wall_verdict": "headings",
    "MagnetSet": "magnets",
    "array_energy": "magnets",
    "array_interaction": "magnets",
    "single_magnet": "magnets",
    "DEFAULT_SLAVE_SIDE_FRICTION": "params",
    "DEFAULT_TRACK_WIDTH_M": "params",
    "SpatialParams": "params",
    "SIDE_SPLIT_MODEL": "result",
    "SLAVE_MODEL": "result",
    "SPATIAL_FIELDS": "result",
    "SpatialEquilibrium": "result",
    "solve_heading": "solve",
}


def __getattr__(name: str) -> Any:
    if name not in _SOURCES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_SOURCES[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


__all__ = [
    "gravity_vector",
    "slave_rotation",
    "most_favourable_split",
    "MagnetSet",
    "array_interaction",
    "array_energy",
    "single_magnet",
    "SpatialParams",
    "DEFAULT_TRACK_WIDTH_M",
    "DEFAULT_SLAVE_SIDE_FRICTION",
    "SpatialEquilibrium",
    "SPATIAL_FIELDS",
    "SIDE_SPLIT_MODEL",
    "SLAVE_MODEL",
    "solve_heading",
    "HeadingMap",
    "HeadingRange",
    "HeadingVerdict",
    "heading_map",
    "heading_point",
    "heading_span",
    "mirror_symmetric",
    "wall_verdict",
]
