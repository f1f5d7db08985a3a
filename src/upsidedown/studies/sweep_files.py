"""Sweep results on disk: NetCDF (``.nc``) or a long-format CSV (``.csv``), written atomically.

The CSV has one row per grid point and the Dataset's metadata as ``#`` comment lines, so
:func:`load` gives back the same :class:`xarray.Dataset` either way.

The NetCDF file (NetCDF-4, HDF5) is built in memory and written by Python: the HDF5 library
never writes to the disk itself, because on a full disk it crashes the process (a segmentation
fault) instead of reporting the error. The file on disk costs its size once more in memory.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np

from ..errors import SweepError
from ..io import atomic_path, atomic_write

__all__ = ["save", "load"]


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
