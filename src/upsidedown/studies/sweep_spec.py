"""A sweep's specification, checked: the names it accepts (:data:`PARAMETERS`) and records
(:data:`QUANTITIES`), their ranges, and :func:`prepare_sweep`, which turns the arguments of
:func:`~upsidedown.studies.sweep.sweep` into a :class:`SweepSpec` or refuses them with a
:class:`~upsidedown.errors.SweepError` naming the name and the value. SI and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..analysis import POINT_KEYS, check_magnet_model
from ..design import Robot
from ..errors import SweepError
from ..io.messages import suggestion
from ..quantities import (
    HEADING_POINT_KEYS,
    SPATIAL,
    SPATIAL_OUTPUTS,
    SWEEP_PARAMETERS,
    SWEEP_QUANTITIES,
    aliases,
    cf_unit,
)

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "PARAMETERS",
    "QUANTITIES",
    "ALIASES",
    "SweepSpec",
    "check_value",
    "prepare_sweep",
    "too_many_points",
    "check_dask_address",
    "POINT_BYTES",
]


def check_dask_address(dask: str | None) -> None:
    """Refuse (:class:`~upsidedown.errors.SweepError`) a ``dask`` value that is neither
    None, ``"local"``, ``"local:N"`` (N >= 1 worker processes) nor a scheduler address."""
    if dask is None or dask == "local" or "://" in dask:
        return
    if dask.startswith("local:"):
        count = dask.removeprefix("local:")
        if count.isdigit() and int(count) >= 1:
            return
        raise SweepError(f"dask 'local:N' needs a whole number N >= 1 of workers, got {dask!r}")
    raise SweepError(
        f"dask must be 'local', 'local:N' (N worker processes) or a scheduler address like "
        f"tcp://host:8786, got {dask!r}"
    )


def point_bytes(n_quantities: int) -> int:
    """Bytes a grid point's results take in memory: 8 per quantity (float64, or int64 for
    ``iterations``), 4 for ``failures`` (int32) and 1 for ``ok``."""
    return 8 * n_quantities + 4 + 1


#: A point's results in memory with the default quantities of a flat sweep (18): 149 bytes.
POINT_BYTES = point_bytes(18)


def too_many_points(
    sizes: dict[str, int],
    limit: int,
    bytes_per_point: int | None = None,
    streamed: bool = False,
) -> str | None:
    """Why a grid of these axis sizes (``{name: points}``) is refused, or None when it has no
    more than ``limit`` points (``bytes_per_point``: its results, default
    :data:`POINT_BYTES`; ``streamed``: a sweep written to a file as it runs)."""
    total = math.prod(sizes.values())
    if total <= limit:
        return None
    grid = " x ".join(f"{name} {n:,}" for name, n in sizes.items())
    gigabytes = total * (bytes_per_point or POINT_BYTES) / 1e9
    where = "its file" if streamed else "memory"
    return (
        f"the sweep has {total:,} points ({grid}), more than the limit of {limit:,} "
        f"(the results alone would take about {gigabytes:,.0f} GB of {where}); use fewer "
        "points, or split it into several sweeps over parts of a range"
    )


#: Names a sweep accepts in ``over`` and ``fixed`` (SI, radians), with units and ranges: the
#: registry's (:data:`upsidedown.quantities.SWEEP_PARAMETERS`).
PARAMETERS = SWEEP_PARAMETERS

#: Quantities a sweep can report: (units, long name). The default is analysis.POINT_KEYS.
QUANTITIES: dict[str, tuple[str, str]] = {
    name: (cf_unit(out.unit), out.long_name) for name, out in SWEEP_QUANTITIES.items()
}

_RESERVED = ("failures", "ok")

#: Words people type for the sweep's names, for "did you mean" hints.
ALIASES = aliases(PARAMETERS)


def _suggest(name: str, known) -> str:
    """`` (did you mean 'x'?)`` for a mistyped sweep name or quantity, or an empty string."""
    return suggestion(name, known, ALIASES, cutoff=0.5)


def check_value(name: str, value: float) -> None:
    """Refuse (:class:`~upsidedown.errors.SweepError`) a value of the sweep parameter ``name``
    (SI, radians) that is not finite or out of its range."""
    q = PARAMETERS[name]
    if not math.isfinite(value):
        raise SweepError(f"{name}: {value!r} is not a finite number")
    if not q.accepts(value):
        unit = "" if q.unit == "1" else f" {q.unit}"
        raise SweepError(f"{name} = {value:g}{unit} is out of range {q.range_text()}")


@dataclass(frozen=True)
class SweepSpec:
    """Everything a chunk needs (picklable: it travels to Dask workers)."""

    robot: Robot
    names: tuple[str, ...]
    coords: tuple[NDArray[np.float64], ...]
    fixed: tuple[tuple[str, float], ...]  # parameter values not swept, own units
    surface: str
    concave: bool
    parking: bool
    quantities: tuple[str, ...]
    magnet_model: str
    table_spec: TableSpec | None = None
    spatial: bool = False  # the three-dimensional model (a heading or a lateral quantity)

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid's shape: one axis per swept name, in order."""
        return tuple(len(c) for c in self.coords)

    @property
    def size(self) -> int:
        """The number of grid points."""
        return int(np.prod(self.shape, dtype=np.int64))


def _default_quantities(surface: str, spatial: bool = False) -> list[str]:
    keys = list(POINT_KEYS)
    if surface != "cylinder":  # undefined on a flat sheet: it would be NaN everywhere
        keys.remove("slave_angle_rad")
    if spatial:
        keys += list(HEADING_POINT_KEYS)
    return keys


def prepare_sweep(
    robot, over, surface, quantities, fixed, magnet_model, table_spec, max_points, streamed=False
) -> SweepSpec:
    """The checked specification of a :func:`~upsidedown.studies.sweep.sweep` (its arguments,
    SI and radians; at most ``max_points`` grid points; ``streamed``: written to a file as
    it runs, :func:`~upsidedown.studies.sweep.stream_sweep`); bad input raises
    :class:`~upsidedown.errors.SweepError` naming the name and the value."""
    if surface not in ("flat", "cylinder"):
        raise SweepError(f"surface must be 'flat' or 'cylinder', got {surface!r}")
    try:
        check_magnet_model(magnet_model)
    except ValueError as err:
        raise SweepError(str(err)) from None
    if not over:
        raise SweepError("nothing to sweep: give at least one name in 'over'")
    fixed = dict(fixed or {})
    face = fixed.pop("face", robot.sheet.face)
    if face not in ("concave", "convex"):
        raise SweepError(f"face must be 'concave' or 'convex', got {face!r}")
    for name in list(over) + list(fixed):
        if name not in PARAMETERS:
            raise SweepError(
                f"unknown sweep parameter {name!r}{_suggest(name, PARAMETERS)}; "
                f"known: {', '.join(PARAMETERS)}"
            )
    both = set(over) & set(fixed)
    if both:
        raise SweepError(f"{sorted(both)} given both in 'over' and in 'fixed'")
    given = set(over) | set(fixed)
    for name in sorted(given):
        only = PARAMETERS[name].surface
        if only is not None and only != surface:
            raise SweepError(f"{name} applies to surface={only!r} sweeps only")
    parking = "park_offset" in given
    if parking and ({"travel", "gamma"} & given):
        raise SweepError("park_offset (parking) cannot be combined with travel or gamma")
    lateral = sorted(n for n in given if SPATIAL in PARAMETERS[n].roles)
    spatial = bool(lateral) or any(q in SPATIAL_OUTPUTS for q in quantities or ())
    if spatial:  # the three-dimensional model: a flat sheet at a heading
        if surface != "flat" or parking or ({"travel", "gamma"} & given):
            raise SweepError(
                f"{(lateral or ['the lateral quantities'])[0]}: the three-dimensional model "
                "(a heading) covers flat sheets only; drop rho, park_offset, travel and gamma"
            )
        if magnet_model != "dipole":
            raise SweepError(
                "a heading sweep uses point dipoles; the finite magnets are not available in "
                "the three-dimensional model's sweeps (use magnet_model='dipole')"
            )

    arrays = {}
    for name, values in over.items():
        try:
            arr = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise SweepError(f"{name}: expected numbers, got {values!r:.60}") from None
        if arr.ndim != 1 or arr.size < 1:
            raise SweepError(f"{name}: expected a 1-D array of at least one value")
        arrays[name] = arr
    n_quantities = (
        len(quantities) if quantities is not None else len(_default_quantities(surface, spatial))
    )
    too_many = too_many_points(
        {n: a.size for n, a in arrays.items()}, max_points, point_bytes(n_quantities), streamed
    )
    if too_many:
        raise SweepError(too_many)
    coords = []
    for name, arr in arrays.items():
        bad = ~PARAMETERS[name].accepts_all(arr)
        if bad.any():
            check_value(name, float(arr[np.argmax(bad)]))
        if np.unique(arr).size != arr.size:
            raise SweepError(f"{name}: coordinate values must be distinct")
        coords.append(arr.copy())
    for name, value in fixed.items():
        try:
            fixed[name] = float(value)
        except (TypeError, ValueError):
            raise SweepError(f"fixed {name}: {value!r} is not a number") from None
        check_value(name, fixed[name])

    sheet = robot.sheet
    defaults = {
        "t": sheet.park_thickness_m if parking else sheet.thickness_m,
        "theta": math.radians(-90.0),  # the floor
    }
    if surface == "cylinder":
        defaults["rho"] = sheet.bend_radius_m
    elif spatial:
        defaults["heading"] = 0.0
    elif not parking:
        defaults.update(travel=0.0, gamma=0.0)
    for name, value in defaults.items():
        if name not in given:
            fixed[name] = float(value)
    if surface == "cylinder" and face == "convex":
        t = coords[list(over).index("t")] if "t" in over else np.array([fixed["t"]])
        rho = coords[list(over).index("rho")] if "rho" in over else np.array([fixed["rho"]])
        if t.max() >= rho.min():
            raise SweepError("on a convex face the sheet must be thinner than rho everywhere")

    if quantities is None:
        quantities = _default_quantities(surface, spatial)
    quantities = list(quantities)
    for q in quantities:
        if q in _RESERVED:
            raise SweepError(f"{q!r} is always in the result; do not ask for it")
        if q not in QUANTITIES:
            raise SweepError(
                f"unknown quantity {q!r}{_suggest(q, QUANTITIES)}; known: {', '.join(QUANTITIES)}"
            )
        if q == "slave_angle_rad" and surface != "cylinder":
            raise SweepError("slave_angle_rad is defined on cylinder sweeps only")
    if len(set(quantities)) != len(quantities):
        raise SweepError("a quantity is asked for twice")
    return SweepSpec(
        robot=robot,
        names=tuple(over),
        coords=tuple(coords),
        fixed=tuple(sorted(fixed.items())),
        surface=surface,
        concave=face == "concave",
        parking=parking,
        quantities=tuple(quantities),
        magnet_model=magnet_model,
        table_spec=table_spec,
        spatial=spatial,
    )
