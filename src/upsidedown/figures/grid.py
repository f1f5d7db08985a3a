"""Response surfaces for the figures, from the sweep engine (:mod:`upsidedown.studies.sweep`).

The figures ask for a grid of operating points as ``{dimension: values}`` in SI units (t, rho,
travel, park_offset in m; theta, gamma in radians; master_mass in kg) and get
the sweep's :class:`xarray.Dataset` back with the requested quantities, ``failures`` and
``ok``; ``ds.attrs["engine"]`` records where it came from.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..design import Robot
from ..progress import ProgressCallback

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["response_surface"]


def response_surface(
    robot: Robot,
    over: dict[str, np.ndarray],
    surface: str = "flat",
    quantities: tuple[str, ...] = ("traction_margin",),
    fixed: dict[str, float] | None = None,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Quantities over the grid ``over`` (outer product); other inputs from ``fixed``/design."""
    from ..studies.sweep import sweep  # noqa: PLC0415 - xarray only when a figure is made

    ds = sweep(
        robot,
        over={k: np.asarray(v, dtype=float) for k, v in over.items()},
        surface=surface,
        quantities=list(quantities),
        fixed=fixed,
        magnet_model=magnet_model,
        table_spec=table_spec,
        progress=progress,
    )
    ds.attrs["engine"] = "upsidedown.studies.sweep"
    return ds
