"""Parameter sweeps: the batched core over a grid of inputs, as a labelled xarray Dataset.

:func:`sweep` solves every point of the outer product of the 1-D coordinates in ``over``
(named inputs in SI units and radians, listed in :data:`PARAMETERS`) with the batched statics, in
chunks of ``chunk_size`` points, either in this process or as tasks on a Dask cluster
(``dask="local"``, ``"local:N"`` worker processes, or a scheduler address), and gathers the
results in memory (at most :data:`MAX_POINTS`). The result is the same :class:`xarray.Dataset`
either way: one dimension per swept name, in the order given, coordinates with ``units`` and
``long_name``, the requested quantities, the failure bit flags
(:class:`~upsidedown.conditions.Failure`) and ``ok``.

:func:`~.sweep_files.save` writes it to NetCDF (``.nc``) or to a long-format CSV (``.csv``,
one row per point, with the metadata as ``#`` comment lines), atomically;
:func:`~.sweep_files.load` reads either back (both are importable from here too).
:func:`stream_sweep` writes the same file chunk by chunk as it solves, so that memory holds a
few chunks whatever the grid's size (at most :data:`MAX_STREAMED_POINTS`).

Units: SI throughout. Coordinates and ``fixed`` values are in the units of :data:`PARAMETERS`
(metres, radians, kilograms, A·m²), and so are the coordinates of the result; the command line
converts the degrees and "3mm" a person types.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from ..analysis import (
    PARKED_CONTACT_NOTE,
    SLAVE_CONTACT_KEYS,
    make_params,
)
from ..conditions import Failure
from ..design import Robot
from ..errors import SweepError
from ..io import atomic_path
from ..progress import ProgressCallback, task, using
from ..quantities import (
    OVERRIDE,
    SPATIAL,
    cf_unit,
)
from ..statics import solve_cylinder, solve_flat, solve_parked
from ..statics.compiled import use_compiled
from .sweep_files import load, save
from .sweep_spec import (
    ALIASES,
    PARAMETERS,
    QUANTITIES,
    SweepSpec,
    check_value,
    prepare_sweep,
    too_many_points,
)

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "MAX_POINTS",
    "MAX_STREAMED_POINTS",
    "CHUNK_SIZE",
    "SweepSummary",
    "stream_sweep",
    "PARAMETERS",
    "QUANTITIES",
    "ALIASES",
    "check_value",
    "too_many_points",
    "SweepError",
    "sweep",
    "save",
    "load",
]


#: Largest grid one :func:`sweep` solves. Every result is gathered in memory (149 bytes a
#: point with the default quantities of a flat sweep, :func:`~.sweep_spec.point_bytes`,
#: whether the chunks run here or on Dask; the Dataset's ``ok`` and NetCDF's image in
#: :func:`save` come on top), so this bounds memory to a few GB. A larger grid goes to a file
#: as it runs (:func:`stream_sweep`, up to :data:`MAX_STREAMED_POINTS`). Raise it
#: (``upsidedown.studies.sweep.MAX_POINTS = ...``) on a machine with the memory for it.
MAX_POINTS = 20_000_000

#: Points solved and handed on at once (a chunk: a Dask task, a write to the file).
CHUNK_SIZE = 200_000

#: Points handed to the NumPy core at once inside a chunk: small enough that the solver's
#: temporaries stay in the processor's cache (measured: 1.7x the rate of 200,000 at once).
_BLOCK = 25_000

#: ... and to the compiled core (:mod:`upsidedown.statics.compiled`), whose loops keep few
#: temporaries: bigger blocks spread the per-call work (measured on 1e6 points: 1.01 M/s at
#: 25,000, 1.31 M/s at 200,000).
_COMPILED_BLOCK = 200_000


def _block_size() -> int:
    return _COMPILED_BLOCK if use_compiled(_COMPILED_BLOCK) else _BLOCK


def _solve_chunk(spec: SweepSpec, start: int, stop: int) -> dict[str, np.ndarray]:
    """Solve the grid points ``start:stop`` (flat C-order indices), block by block."""
    out: dict[str, np.ndarray] = {}
    block = _block_size()
    for a in range(start, stop, block):
        b = min(a + block, stop)
        for key, value in _solve_block(spec, a, b).items():
            if key not in out:
                out[key] = np.empty(stop - start, dtype=value.dtype)
            out[key][a - start : b - start] = value
    return out


def _solve_block(spec: SweepSpec, start: int, stop: int) -> dict[str, np.ndarray]:
    """Solve the grid points ``start:stop`` (flat C-order indices) as 1-D arrays."""
    index = np.unravel_index(np.arange(start, stop), spec.shape)
    values: dict[str, Any] = dict(spec.fixed)
    for axis, name in enumerate(spec.names):
        values[name] = spec.coords[axis][index[axis]]

    def si(name: str):
        return np.asarray(values[name], dtype=float)

    overrides = {n: si(n) for n in values if OVERRIDE in PARAMETERS[n].roles}
    if spec.spatial:
        from ..spatial import SpatialParams, solve_heading  # noqa: PLC0415

        lateral = {n: si(n) for n in values if n != "heading" and SPATIAL in PARAMETERS[n].roles}
        params = SpatialParams.from_robot(spec.robot, **overrides, **lateral)
        eq = solve_heading(params, si("t"), si("theta"), si("heading"))
        n = stop - start
        out = {q: np.broadcast_to(getattr(eq, q), (n,)) for q in spec.quantities}
        out["failures"] = np.broadcast_to(eq.failures, (n,))
        return out
    params = make_params(spec.robot, spec.magnet_model, spec.table_spec, **overrides)
    if spec.surface == "cylinder":
        eq = solve_cylinder(params, si("t"), si("theta"), si("rho"), concave=spec.concave)
    elif spec.parking:
        eq = solve_parked(params, si("t"), si("theta"), si("park_offset"))
    else:
        eq = solve_flat(params, si("t"), si("theta"), si("travel"), si("gamma"))
    n = stop - start
    out = {q: np.broadcast_to(getattr(eq, q), (n,)) for q in spec.quantities}
    out["failures"] = np.broadcast_to(eq.failures, (n,))
    return out


def _chunks_task(bounds):
    """The progress step of a sweep: one unit per chunk (:func:`upsidedown.progress.task`)."""
    size = bounds[0][1] - bounds[0][0] if bounds else 0
    return task(f"sweep ({len(bounds)} chunks of {size:,} points)", total=len(bounds))


def _run(spec: SweepSpec, bounds, sink, dask: str | None) -> None:
    """Solve the chunks ``bounds`` here or on Dask; hand each to ``sink(start, stop, chunk)``
    in order, advancing the progress by one chunk each time."""
    with _chunks_task(bounds) as advance:
        if dask is None:
            for start, stop in bounds:
                sink(start, stop, _solve_chunk(spec, start, stop))
                advance()
        else:
            from .sweep_dask import run_on_dask  # noqa: PLC0415  (dask is an optional extra)

            run_on_dask(_solve_chunk, spec, bounds, sink, advance, dask)


def _check_run_options(chunk_size, dask) -> None:
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)):
        raise SweepError(f"chunk_size must be an integer, got {chunk_size!r}")
    if chunk_size < 1:
        raise SweepError(f"chunk_size must be at least 1, got {chunk_size}")
    from .sweep_spec import check_dask_address  # noqa: PLC0415

    check_dask_address(dask)


def _bounds(size: int, chunk_size: int) -> list[tuple[int, int]]:
    return [(a, min(a + chunk_size, size)) for a in range(0, size, chunk_size)]


def _dataset(spec: SweepSpec, variables: Mapping[str, np.ndarray]):
    """The sweep's Dataset: coordinates, attributes and the flat arrays ``variables`` (every
    quantity, ``failures`` and ``ok``) shaped as the grid."""
    import xarray as xr

    dims = spec.names
    shape = spec.shape
    surface = spec.surface
    coords = {
        name: (
            name,
            spec.coords[i],
            {"units": cf_unit(PARAMETERS[name].unit), "long_name": PARAMETERS[name].long_name},
        )
        for i, name in enumerate(dims)
    }
    data = {}
    for q in spec.quantities:
        units, long_name = QUANTITIES[q]
        if q == "slave_position":
            units = "rad" if surface == "cylinder" else "m"
        attrs = {"units": units, "long_name": long_name}
        if spec.parking and q in SLAVE_CONTACT_KEYS:
            attrs["comment"] = PARKED_CONTACT_NOTE  # negative values: the slot presses it
        data[q] = (dims, variables[q].reshape(shape), attrs)
    data["failures"] = (
        dims,
        variables["failures"].reshape(shape),
        {
            "long_name": "failed operating conditions (bit flags)",
            "flag_masks": [int(f) for f in Failure],
            "flag_meanings": " ".join(f.name.lower() for f in Failure),
        },
    )
    data["ok"] = (
        dims,
        variables["ok"].reshape(shape),
        {"long_name": "every operating condition holds"},
    )
    robot = spec.robot
    attrs: dict[str, Any] = {
        "title": "upsidedown sweep",
        "surface": surface,
        "mode": "parking" if spec.parking else "driving",
        "model": "three-dimensional" if spec.spatial else "planar",
        "design": robot.name,
        "magnet_model": spec.magnet_model,
        "design_json": robot.model_dump_json(),
    }
    if spec.spatial:  # the choices the three-dimensional model's results rest on
        from ..spatial import SIDE_SPLIT_MODEL, SLAVE_MODEL  # noqa: PLC0415

        attrs.update(side_split=SIDE_SPLIT_MODEL, slave_model=SLAVE_MODEL)
    if surface == "cylinder":
        attrs["face"] = "concave" if spec.concave else "convex"
    for name, value in spec.fixed:
        attrs[f"fixed_{name}"] = value
        attrs[f"fixed_{name}_units"] = cf_unit(PARAMETERS[name].unit)
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _dtypes(spec: SweepSpec) -> dict[str, np.dtype]:
    """The dtype of each data variable of a sweep, in the Dataset's order."""
    out = {q: np.dtype(np.int64 if q == "iterations" else float) for q in spec.quantities}
    out["failures"] = np.dtype(np.int32)
    out["ok"] = np.dtype(bool)
    return out


def sweep(
    robot: Robot,
    over: Mapping[str, ArrayLike],
    surface: Literal["flat", "cylinder"] = "flat",
    quantities: list[str] | None = None,
    fixed: Mapping[str, float] | None = None,
    magnet_model: str = "dipole",
    table_spec: TableSpec | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: ProgressCallback | None = None,
    dask: str | None = None,
):
    """Solve the outer product of the coordinates in ``over``; return an ``xarray.Dataset``.

    Parameters
    ----------
    robot : Robot
        The design; every input not swept or fixed takes its value.
    over : dict name -> 1-D array
        Swept inputs, in the units of :data:`PARAMETERS` (``t``, ``rho``, ``travel``,
        ``park_offset`` in m; ``theta``, ``gamma`` in radians; masses in kg;
        ``magnet_moment`` in A·m² for both magnets; friction coefficients). The result's
        dimensions are these names, in this order. ``park_offset`` (here or in ``fixed``)
        selects parking: the slave held by the bumper, the master that far ahead.
    surface : "flat" or "cylinder"
    quantities : list of str, optional
        Data variables from :data:`QUANTITIES` (default: ``analysis.POINT_KEYS``, without
        ``slave_angle_rad`` on a flat sheet). ``failures`` and ``ok`` are always included.
    fixed : dict name -> float, optional
        Values for inputs not swept (units as in ``over``); also ``face``: "concave" or
        "convex" on a cylinder. Defaults: the design's sheet thickness (its parking gap when
        parking), ``theta = -pi/2`` (floor), the design's ``rho``, no ramp.
    magnet_model : "dipole" or "finite"
    table_spec : TableSpec, optional
        The finite magnets' force-table grid (default: the full grid).
    chunk_size : int
        Points solved and handed on at once (a Dask task; a write to the file in
        :func:`stream_sweep`). The core solves blocks of at most 200,000 points (compiled) or
        25,000 (NumPy) inside a chunk, at a peak of about 430 bytes a point of the block; a
        chunk's results take 149 bytes a point with the default quantities.
    progress : callable, optional
        Receives the sweep's progress, one unit per chunk (:mod:`upsidedown.progress`;
        default: the callback installed with :func:`upsidedown.progress.reporting`, if any).
    dask : str, optional
        ``"local"`` runs the chunks on a local Dask cluster (one worker, two threads);
        ``"local:N"`` on one of ``N`` worker processes (one thread each); the same results;
        ``"tcp://host:8786"`` submits them to that scheduler (its workers need upsidedown).

    Returns
    -------
    xarray.Dataset
        Dimensions = the ``over`` names; data variables = the quantities (float, SI),
        ``failures`` (int32 :class:`~upsidedown.conditions.Failure` bits; attributes
        ``flag_masks`` and ``flag_meanings``) and ``ok`` (no failure). A quantity is NaN only
        where ``failures`` says why (no slave equilibrium; a lifted master wheel for the
        traction margin).

    Raises
    ------
    SweepError
        Unknown names, values out of range, inputs that do not apply to the surface.
    """
    _check_run_options(chunk_size, dask)
    spec = prepare_sweep(
        robot, over, surface, quantities, fixed, magnet_model, table_spec, MAX_POINTS
    )
    size = spec.size
    outputs = {name: np.empty(size, dtype=dtype) for name, dtype in _dtypes(spec).items()}

    def store(start: int, stop: int, chunk) -> None:
        for key, value in chunk.items():
            outputs[key][start:stop] = value

    with using(progress):
        _run(spec, _bounds(size, chunk_size), store, dask)
    np.equal(outputs["failures"], 0, out=outputs["ok"])
    return _dataset(spec, outputs)


#: Largest grid one :func:`stream_sweep` solves: its results go to a file as it runs, so
#: memory is a few chunks whatever the grid; this only bounds the file (about 150 bytes a
#: point in NetCDF: 300 GB) and the run (hours at a few million points a second).
MAX_STREAMED_POINTS = 2_000_000_000


@dataclass(frozen=True)
class SweepSummary:
    """What :func:`stream_sweep` wrote, summed up chunk by chunk as it went.

    Attributes
    ----------
    path : Path — the file written.
    dims : dict name -> points — the grid's dimensions, in order.
    surface : str — ``"flat"`` or ``"cylinder"``.
    quantities : tuple of str — the quantities recorded (``failures`` and ``ok`` besides).
    points : int — grid points solved.
    ok_points : int — points where every operating condition holds.
    failures : int — the :class:`~upsidedown.conditions.Failure` bits seen anywhere (OR).
    traction_margin_range : (min, max) or None — over the points where it is defined; None
        when it was not recorded or is undefined everywhere.
    """

    path: Path
    dims: dict[str, int]
    surface: str
    quantities: tuple[str, ...]
    points: int
    ok_points: int
    failures: int
    traction_margin_range: tuple[float, float] | None

    @property
    def ok_fraction(self) -> float:
        """The share of the points where every operating condition holds."""
        return self.ok_points / self.points if self.points else 0.0


def stream_sweep(
    robot: Robot,
    over: Mapping[str, ArrayLike],
    out: str | os.PathLike,
    surface: Literal["flat", "cylinder"] = "flat",
    quantities: list[str] | None = None,
    fixed: Mapping[str, float] | None = None,
    magnet_model: str = "dipole",
    table_spec: TableSpec | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: ProgressCallback | None = None,
    dask: str | None = None,
    atomic: bool = True,
) -> SweepSummary:
    """:func:`sweep`, written to the file ``out`` (``.nc`` or ``.csv``) chunk by chunk.

    Memory holds a few chunks (``chunk_size`` points each), not the grid, so the grid may
    have up to :data:`MAX_STREAMED_POINTS` points. The file is the one :func:`save` writes
    from :func:`sweep`'s Dataset (:func:`load` reads it back). The arguments are
    :func:`sweep`'s; with ``atomic`` (the default) the file is written to a temporary beside
    ``out`` and moved into place at the end (an error or Ctrl-C leaves ``out`` as it was);
    ``atomic=False`` writes into ``out`` itself, a temporary the caller owns.

    Returns
    -------
    SweepSummary
        The path and the grid, with the share of points where every condition holds, the
        failures seen and the traction margin's range, gathered as the chunks were written.
    """
    from .sweep_files import streamed  # noqa: PLC0415

    _check_run_options(chunk_size, dask)
    path = Path(out)
    if path.suffix.lower() not in (".nc", ".csv"):
        raise SweepError(f"{path}: unknown output type {path.suffix!r}; use .nc or .csv")
    spec = prepare_sweep(
        robot,
        over,
        surface,
        quantities,
        fixed,
        magnet_model,
        table_spec,
        MAX_STREAMED_POINTS,
        streamed=True,
    )
    template = _dataset(
        spec,
        {
            name: np.broadcast_to(np.zeros((), dtype=dtype), (spec.size,))  # no memory
            for name, dtype in _dtypes(spec).items()
        },
    )
    seen = {"ok": 0, "failures": 0, "low": math.inf, "high": -math.inf}

    def write_into(target) -> None:
        with streamed(template, target) as write:

            def sink(start: int, stop: int, chunk) -> None:
                chunk["ok"] = chunk["failures"] == 0
                write(start, stop, chunk)
                seen["ok"] += int(np.count_nonzero(chunk["ok"]))
                seen["failures"] |= int(np.bitwise_or.reduce(chunk["failures"]))
                if "traction_margin" in chunk:
                    margin = chunk["traction_margin"]
                    finite = margin[np.isfinite(margin)]
                    if finite.size:
                        seen["low"] = min(seen["low"], float(finite.min()))
                        seen["high"] = max(seen["high"], float(finite.max()))

            with using(progress):
                _run(spec, _bounds(spec.size, chunk_size), sink, dask)

    if atomic:
        with atomic_path(path) as tmp:
            write_into(tmp)
    else:
        write_into(path)
    margin = (seen["low"], seen["high"]) if seen["low"] <= seen["high"] else None
    return SweepSummary(
        path=path,
        dims=dict(zip(spec.names, spec.shape, strict=True)),
        surface=surface,
        quantities=spec.quantities,
        points=spec.size,
        ok_points=seen["ok"],
        failures=seen["failures"],
        traction_margin_range=margin,
    )
