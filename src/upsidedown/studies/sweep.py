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

from collections.abc import Mapping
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
from ..progress import ProgressCallback, task, using
from ..quantities import (
    OVERRIDE,
    SPATIAL,
    cf_unit,
)
from ..statics import solve_cylinder, solve_flat, solve_parked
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


#: Points handed to the core at once inside a chunk: small enough that the solver's
#: temporaries stay in the processor's cache (measured: 1.7x the rate of 200,000 at once).
_BLOCK = 25_000


def _solve_chunk(spec: SweepSpec, start: int, stop: int) -> dict[str, np.ndarray]:
    """Solve the grid points ``start:stop`` (flat C-order indices), block by block."""
    out: dict[str, np.ndarray] = {}
    for a in range(start, stop, _BLOCK):
        b = min(a + _BLOCK, stop)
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


def _run_local(spec: SweepSpec, bounds, outputs) -> None:
    with _chunks_task(bounds) as advance:
        for start, stop in bounds:
            _store(outputs, start, stop, _solve_chunk(spec, start, stop))
            advance()


def _run_dask(spec: SweepSpec, bounds, outputs, address: str) -> None:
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
    spec = prepare_sweep(
        robot, over, surface, quantities, fixed, magnet_model, table_spec, MAX_POINTS
    )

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
