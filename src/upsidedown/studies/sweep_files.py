"""Sweep results on disk: NetCDF (``.nc``) or a long-format CSV (``.csv``), written atomically.

The CSV has one row per grid point and the Dataset's metadata as ``#`` comment lines, so
:func:`load` gives back the same :class:`xarray.Dataset` either way.

Two ways to write: :func:`save` writes a Dataset held in memory; :func:`streamed` writes a
sweep chunk by chunk as it is solved (:func:`~upsidedown.studies.sweep.stream_sweep`), so that
memory holds a chunk, not the grid. Both give the same file.

The HDF5 library (NetCDF-4) never writes to the disk itself: on a full disk it crashes the
process (a segmentation fault) instead of reporting the error. :func:`save` builds the file in
memory (it costs its size once more) and writes it with Python; :func:`streamed` hands HDF5 a
Python file object (:class:`_GuardedFile`) that keeps the first error of the disk to itself and
lets HDF5 finish as if nothing happened, then raises it and the file is removed.
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SweepError
from ..io import atomic_path, atomic_write

__all__ = ["save", "load", "streamed", "flat_slabs"]


def _netcdf_engine() -> str:
    try:
        import h5netcdf  # noqa: F401
        import h5py  # noqa: F401  (h5netcdf's backend)
    except ImportError:  # pragma: no cover - both are dependencies
        return "scipy"
    return "h5netcdf"


#: The first bytes of an HDF5 file (NetCDF-4 is HDF5).
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def _netcdf_image(ds) -> memoryview:
    """The NetCDF-4 file of ``ds``, in memory (see the module docstring)."""
    buffer = io.BytesIO()
    ds.to_netcdf(buffer, engine=_netcdf_engine())
    image = buffer.getbuffer()
    if _netcdf_engine() == "h5netcdf" and bytes(image[:8]) != HDF5_SIGNATURE:  # pragma: no cover
        raise SweepError("this xarray cannot write NetCDF-4 in memory; upgrade xarray")
    return image


def _csv_header(ds) -> str:
    """The metadata lines of a sweep CSV (the dims and every attribute of ``ds``)."""
    meta = {
        "dims": list(ds.dims),
        "attrs": ds.attrs,
        "coords": {name: dict(ds[name].attrs) for name in ds.coords},
        "variables": {name: dict(ds[name].attrs) for name in ds.data_vars},
    }
    text = json.dumps(meta, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))
    return f"# upsidedown sweep, long format: one row per grid point\n# meta: {text}\n"


def save(ds, path: str | os.PathLike) -> Path:
    """Write a sweep to NetCDF (``.nc``) or CSV (``.csv``, long format) by suffix, atomically.

    The file appears only once it is complete (a temporary file beside it is renamed into
    place); an error leaves an existing file as it was. Returns the path written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".nc", ".csv"):
        raise SweepError(f"{path}: unknown output type {path.suffix!r}; use .nc or .csv")
    if suffix == ".nc":
        image = _netcdf_image(ds)
        with atomic_write(path, "wb") as fh:
            fh.write(image)
        return path
    frame = ds.to_dataframe().reset_index()
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        fh.write(_csv_header(ds))
        frame.to_csv(fh, index=False, float_format="%.17g")
    return path


def load(path: str | os.PathLike):
    """Read a sweep written by :func:`save` (NetCDF or CSV) back into an ``xarray.Dataset``."""
    import pandas as pd
    import xarray as xr

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".nc":
        return xr.load_dataset(path, engine=_netcdf_engine())
    if suffix != ".csv":
        raise SweepError(f"{path}: unknown file type {path.suffix!r}; expected .nc or .csv")
    meta = None
    skip = 0
    with open(path) as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            skip += 1
            if line.startswith("# meta: "):
                meta = json.loads(line[len("# meta: ") :])
    if meta is None:
        raise SweepError(f"{path}: not a sweep CSV written by upsidedown (no metadata line)")
    frame = pd.read_csv(path, skiprows=skip)
    dims = meta["dims"]
    order = {d: pd.unique(frame[d]) for d in dims}
    ds = xr.Dataset.from_dataframe(frame.set_index(dims)).reindex(order)
    ds = ds.transpose(*dims)
    for name, attrs in meta["coords"].items():
        ds[name].attrs.update(attrs)
    for name, attrs in meta["variables"].items():
        ds[name].attrs.update(attrs)
    ds.attrs.update(meta["attrs"])
    ds["failures"] = ds["failures"].astype(np.int32)
    ds["ok"] = ds["ok"].astype(bool)
    if "iterations" in ds:
        ds["iterations"] = ds["iterations"].astype(np.int64)
    return ds


# ---------------------------------------------------------------- streamed output


def flat_slabs(shape: tuple[int, ...], start: int, stop: int) -> Iterator[tuple[tuple, int, int]]:
    """The grid points ``start:stop`` (flat C-order indices into ``shape``) as rectangular
    pieces: ``(index, a, b)``, where ``index`` (integers and slices) selects the points
    ``a:b`` of an array of ``shape``, in order. At most ``2 * len(shape) - 1`` pieces."""
    if start >= stop:
        return
    if len(shape) == 1:
        yield (slice(start, stop),), start, stop
        return
    inner = int(np.prod(shape[1:], dtype=np.int64))
    first, head = divmod(start, inner)
    last, tail = divmod(stop, inner)
    if first == last:  # within one row of the first axis
        for index, a, b in flat_slabs(shape[1:], head, tail):
            yield (first, *index), first * inner + a, first * inner + b
        return
    if head:
        for index, a, b in flat_slabs(shape[1:], head, inner):
            yield (first, *index), first * inner + a, first * inner + b
        first += 1
    if last > first:
        yield (slice(first, last),), first * inner, last * inner
    if tail:
        for index, a, b in flat_slabs(shape[1:], 0, tail):
            yield (last, *index), last * inner + a, last * inner + b


class _GuardedFile:
    """A binary file for HDF5 (h5py's ``fileobj`` driver) that never reports a failure to it.

    The first error of a write (a full disk, a file size limit) or an exception raised while
    HDF5 calls into Python (Ctrl-C) is kept in :attr:`error`, and every later write is
    skipped as if it had succeeded: HDF5 carries on and closes cleanly, where its own error
    paths crash the process. The writer checks :attr:`error` after every call into HDF5.
    """

    def __init__(self, raw) -> None:
        self.raw = raw
        self.error: BaseException | None = None

    def _guarded(self, call: Callable[[], Any], default: Any) -> Any:
        if self.error is not None:
            return default
        try:
            return call()
        except BaseException as err:  # noqa: BLE001  (kept, raised again by check())
            self.error = err
            return default

    def write(self, data) -> int:
        size = memoryview(data).nbytes
        return self._guarded(lambda: self.raw.write(data), size)

    def truncate(self, size: int | None = None) -> int | None:
        return self._guarded(lambda: self.raw.truncate(size), size)

    def flush(self) -> None:
        self._guarded(self.raw.flush, None)

    def seek(self, offset: int, whence: int = 0) -> int:
        return self.raw.seek(offset, whence)

    def tell(self) -> int:
        return self.raw.tell()

    def readinto(self, buffer) -> int:
        return self.raw.readinto(buffer)

    def read(self, size: int = -1) -> bytes:
        return self.raw.read(size)

    def check(self) -> None:
        """Raise the kept error, if any."""
        if self.error is not None:
            raise self.error


#: A streamed writer: ``write(start, stop, chunk)`` stores the grid points ``start:stop``
#: (flat C-order indices); ``chunk`` maps each data variable of the template to its values.
ChunkWriter = Callable[[int, int, dict[str, np.ndarray]], None]


@contextmanager
def streamed(template, path: str | os.PathLike) -> Iterator[ChunkWriter]:
    """Write a sweep into the existing file ``path`` chunk by chunk, by suffix (.nc or .csv).

    ``template`` is the sweep's Dataset with its coordinates and attributes, whose data
    variables only give their dtypes (zero-strided placeholders cost no memory). Yields the
    writer; chunks must come in order for a CSV. The caller owns ``path`` (a temporary moved
    into place at the end): on an exception it is left incomplete for the caller to remove.
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".nc":
        with _netcdf_streamed(template, path) as write:
            yield write
    elif suffix == ".csv":
        with _csv_streamed(template, path) as write:
            yield write
    else:
        raise SweepError(f"{path}: unknown output type {suffix!r}; use .nc or .csv")


@contextmanager
def _netcdf_streamed(template, path) -> Iterator[ChunkWriter]:
    import h5netcdf
    import xarray as xr

    shape = tuple(template.sizes[d] for d in template.dims)
    with open(path, "r+b", buffering=0) as raw:
        guard = _GuardedFile(raw)
        nc = h5netcdf.File(guard, "w")
        try:
            nc.dimensions = dict(template.sizes)
            variables = {}
            for name in [*template.coords, *template.data_vars]:
                var = template[name].variable
                empty = var if name in template.coords else var[(slice(0, 0),) * var.ndim]
                encoded = xr.conventions.encode_cf_variable(empty, name=name)
                attrs = dict(encoded.attrs)
                fill = attrs.pop("_FillValue", None)
                made = nc.create_variable(name, var.dims, encoded.dtype, fillvalue=fill)
                made.attrs.update(attrs)
                if name in template.coords:
                    made[...] = encoded.values
                else:
                    variables[name] = (made, encoded.dtype)
            nc.attrs.update(template.attrs)
            guard.check()

            def write(start: int, stop: int, chunk: dict[str, np.ndarray]) -> None:
                for name, (made, dtype) in variables.items():
                    values = np.asarray(chunk[name]).astype(dtype, copy=False)
                    for index, a, b in flat_slabs(shape, start, stop):
                        piece = values[a - start : b - start]
                        made[index] = piece.reshape(_shape(shape, index))
                    guard.check()

            yield write
            nc.close()
            guard.check()
        except BaseException:
            guard.error = guard.error or RuntimeError("abandoned")  # HDF5 writes nothing more
            with suppress(Exception):
                nc.close()
            raise


def _shape(shape: tuple[int, ...], index: tuple) -> tuple[int, ...]:
    """The shape ``index`` (from :func:`flat_slabs`) selects in an array of ``shape``."""
    out = []
    for item in index:
        if isinstance(item, slice):
            out.append(item.stop - item.start)
    out.extend(shape[len(index) :])
    return tuple(out)


@contextmanager
def _csv_streamed(template, path) -> Iterator[ChunkWriter]:
    import pandas as pd

    dims = list(template.dims)
    shape = tuple(template.sizes[d] for d in dims)
    coords = [template[d].values for d in dims]
    names = list(template.data_vars)
    expected = {"start": 0}
    with open(path, "w", newline="") as fh:
        fh.write(_csv_header(template))

        def write(start: int, stop: int, chunk: dict[str, np.ndarray]) -> None:
            if start != expected["start"]:
                raise ValueError(
                    f"CSV chunks must come in order: got {start}, expected {expected['start']}"
                )
            index = np.unravel_index(np.arange(start, stop), shape)
            columns = {d: coords[i][index[i]] for i, d in enumerate(dims)}
            columns.update((n, chunk[n]) for n in names)
            pd.DataFrame(columns).to_csv(fh, index=False, header=start == 0, float_format="%.17g")
            expected["start"] = stop

        yield write
