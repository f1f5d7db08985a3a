"""Parameter sweeps: the batched core over a grid of inputs, as a labelled xarray Dataset.

:func:`sweep` solves every point of the outer product of the 1-D coordinates in ``over``
(named inputs in SI units and radians, listed in :data:`PARAMETERS`) with the batched statics, in
chunks of ``chunk_size`` points so that memory stays bounded whatever the grid's size, either
in this process or as tasks on a Dask cluster (``dask="local"`` or a scheduler address). The
result is the same :class:`xarray.Dataset` either way: one dimension per swept name, in the
order given, coordinates with ``units`` and ``long_name``, the requested quantities, the
failure bit flags (:class:`~upsidedown.conditions.Failure`) and ``ok``.

:func:`~.sweep_files.save` writes it to NetCDF (``.nc``) or to a long-format CSV (``.csv``,
one row per point, with the metadata as ``#`` comment lines), atomically;
:func:`~.sweep_files.load` reads either back (both are importable from here too).

Units: SI throughout. Coordinates and ``fixed`` values are in the units of :data:`PARAMETERS`
(metres, radians, kilograms, A·m²), and so are the coordinates of the result; the command line
converts the degrees and "3mm" a person types.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..analysis import (
    PARKED_CONTACT_NOTE,
    POINT_KEYS,
    SLAVE_CONTACT_KEYS,
    check_magnet_model,
    make_params,
)
from ..conditions import Failure
from ..design import Robot
from ..errors import SweepError
from ..io.messages import suggestion
from ..progress import ProgressCallback, task, using
from ..quantities import (
    HEADING_POINT_KEYS,
    OVERRIDE,
    SPATIAL,
    SPATIAL_OUTPUTS,
    SWEEP_PARAMETERS,
    SWEEP_QUANTITIES,
    aliases,
    cf_unit,
)
from ..statics import solve_cylinder, solve_flat, solve_parked
from .sweep_files import load, save

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "MAX_POINTS",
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


#: Largest grid one :func:`sweep` solves. Every result is gathered in memory (about 130 bytes
#: a point with the default quantities, whether the chunks run here or on Dask), so this
#: bounds memory to a few GB and the run to a minute or so; a larger study is several sweeps
#: over parts of a range. Raise it (``upsidedown.studies.sweep.MAX_POINTS = ...``) on a machine
#: with the memory for it.
MAX_POINTS = 20_000_000


def too_many_points(sizes: dict[str, int], limit: int) -> str | None:
    """Why a grid of these axis sizes (``{name: points}``) is refused, or None when it has no
    more than ``limit`` points."""
    total = math.prod(sizes.values())
    if total <= limit:
        return None
    grid = " x ".join(f"{name} {n:,}" for name, n in sizes.items())
    gigabytes = total * 130 / 1e9
    return (
        f"the sweep has {total:,} points ({grid}), more than the limit of {limit:,} "
        f"(the results alone would take about {gigabytes:,.0f} GB of memory); use fewer "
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
class _Spec:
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
        return tuple(len(c) for c in self.coords)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))


#: Points handed to the core at once inside a chunk: small enough that the solver's
#: temporaries stay in the processor's cache (measured: 1.7x the rate of 200,000 at once).
_BLOCK = 25_000


def _solve_chunk(spec: _Spec, start: int, stop: int) -> dict[str, np.ndarray]:
    """Solve the grid points ``start:stop`` (flat C-order indices), block by block."""
    out: dict[str, np.ndarray] = {}
    for a in range(start, stop, _BLOCK):
        b = min(a + _BLOCK, stop)
        for key, value in _solve_block(spec, a, b).items():
            if key not in out:
                out[key] = np.empty(stop - start, dtype=value.dtype)
            out[key][a - start : b - start] = value
    return out


def _solve_block(spec: _Spec, start: int, stop: int) -> dict[str, np.ndarray]:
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


def _default_quantities(surface: str, spatial: bool = False) -> list[str]:
    keys = list(POINT_KEYS)
    if surface != "cylinder":  # undefined on a flat sheet: it would be NaN everywhere
        keys.remove("slave_angle_rad")
    if spatial:
        keys += list(HEADING_POINT_KEYS)
    return keys


def _prepare(robot, over, surface, quantities, fixed, magnet_model, table_spec) -> _Spec:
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
    too_many = too_many_points({n: a.size for n, a in arrays.items()}, MAX_POINTS)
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
    return _Spec(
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


def _chunks_task(bounds):
    """The progress step of a sweep: one unit per chunk (:func:`upsidedown.progress.task`)."""
    size = bounds[0][1] - bounds[0][0] if bounds else 0
    return task(f"sweep ({len(bounds)} chunks of {size:,} points)", total=len(bounds))


def _run_local(spec: _Spec, bounds, outputs) -> None:
    with _chunks_task(bounds) as advance:
        for start, stop in bounds:
            _store(outputs, start, stop, _solve_chunk(spec, start, stop))
            advance()


def _run_dask(spec: _Spec, bounds, outputs, address: str) -> None:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError as err:  # pragma: no cover - dask is an optional extra
        raise SweepError("dask sweeps need the 'dask' extra: pip install upsidedown[dask]") from err
    cluster = None
    if address == "local":
        # threads in this process: the chunks are NumPy work that releases the GIL
        cluster = LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
        )
        client = Client(cluster, set_as_default=False)
    else:
        import dask.config

        # how long to wait for the scheduler: Dask's own setting (30 s unless configured)
        timeout = dask.config.get("distributed.comm.timeouts.connect")
        try:
            # not the default client: a client that fails to connect would otherwise leave
            # Dask's global scheduler set to it, for every later computation in the process
            client = Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError) as err:
            raise SweepError(f"cannot reach the Dask scheduler at {address}: {err}") from err
        except ValueError as err:  # an address Dask cannot read: an unknown scheme
            raise SweepError(f"not a Dask scheduler address: {address!r} ({err})") from err
    try:
        [remote_spec] = client.scatter([spec], broadcast=True)
        futures = {
            client.submit(_solve_chunk, remote_spec, start, stop, pure=False): (start, stop)
            for start, stop in bounds
        }
        with _chunks_task(bounds) as advance:
            for future in as_completed(futures, loop=client.loop):
                start, stop = futures[future]
                _store(outputs, start, stop, future.result())
                future.release()
                advance()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _store(outputs: dict[str, np.ndarray], start: int, stop: int, chunk) -> None:
    for key, value in chunk.items():
        outputs[key][start:stop] = value


def sweep(
    robot: Robot,
    over: Mapping[str, ArrayLike],
    surface: Literal["flat", "cylinder"] = "flat",
    quantities: list[str] | None = None,
    fixed: Mapping[str, float] | None = None,
    magnet_model: str = "dipole",
    table_spec: TableSpec | None = None,
    chunk_size: int = 200_000,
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
        Points solved at once; memory use grows with it (about 2 kB a point in the solver).
    progress : callable, optional
        Receives the sweep's progress, one unit per chunk (:mod:`upsidedown.progress`;
        default: the callback installed with :func:`upsidedown.progress.reporting`, if any).
    dask : str, optional
        ``"local"`` runs the chunks on a local Dask cluster (one worker, two threads);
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
    import xarray as xr

    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)):
        raise SweepError(f"chunk_size must be an integer, got {chunk_size!r}")
    if chunk_size < 1:
        raise SweepError(f"chunk_size must be at least 1, got {chunk_size}")
    if dask is not None and dask != "local" and "://" not in dask:
        raise SweepError(
            f"dask must be 'local' or a scheduler address like tcp://host:8786, got {dask!r}"
        )
    spec = _prepare(robot, over, surface, quantities, fixed, magnet_model, table_spec)

    size = spec.size
    bounds = [(a, min(a + chunk_size, size)) for a in range(0, size, chunk_size)]
    outputs = {q: np.empty(size) for q in spec.quantities}
    if "iterations" in outputs:
        outputs["iterations"] = np.empty(size, dtype=np.int64)
    outputs["failures"] = np.empty(size, dtype=np.int32)
    with using(progress):
        if dask is None:
            _run_local(spec, bounds, outputs)
        else:
            _run_dask(spec, bounds, outputs, dask)

    dims = spec.names
    shape = spec.shape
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
        data[q] = (dims, outputs[q].reshape(shape), attrs)
    flags = outputs["failures"].reshape(shape)
    data["failures"] = (
        dims,
        flags,
        {
            "long_name": "failed operating conditions (bit flags)",
            "flag_masks": [int(f) for f in Failure],
            "flag_meanings": " ".join(f.name.lower() for f in Failure),
        },
    )
    data["ok"] = (dims, flags == 0, {"long_name": "every operating condition holds"})
    attrs: dict[str, Any] = {
        "title": "upsidedown sweep",
        "surface": surface,
        "mode": "parking" if spec.parking else "driving",
        "model": "three-dimensional" if spec.spatial else "planar",
        "design": robot.name,
        "magnet_model": magnet_model,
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
