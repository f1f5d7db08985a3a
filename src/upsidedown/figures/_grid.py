"""Response surfaces for the figures, from the sweep engine (:func:`upsidedown.sweep.sweep`).

The figures ask for a grid of operating points as ``{dimension: values}`` in the sweep's own
units (t, rho, travel, park_offset in m; theta, gamma in degrees; master_mass in kg) and get
an :class:`xarray.Dataset` back with the requested quantities, ``failures`` and ``ok``.

When :mod:`upsidedown.sweep` is not importable (it is developed alongside this package) the
same grid is solved here directly with the batched statics, with the same layout and units, so
the figures do not depend on which one ran; ``ds.attrs["engine"]`` records which.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import make_params
from ..design import Robot
from ..statics import solve_cylinder, solve_flat, solve_parked

__all__ = ["response_surface", "UNITS"]

UNITS = {
    "t": "m",
    "theta": "deg",
    "rho": "m",
    "master_mass": "kg",
    "magnet_moment": "A m2",
    "park_offset": "m",
    "travel": "m",
    "gamma": "deg",
}


def response_surface(
    robot: Robot,
    over: dict[str, np.ndarray],
    surface: str = "flat",
    quantities: tuple[str, ...] = ("traction_margin",),
    fixed: dict[str, float] | None = None,
    magnet_model: str = "dipole",
    progress: bool = False,
):
    """Quantities over the grid ``over`` (outer product), other inputs from ``fixed``/design."""
    try:
        from ..sweep import sweep  # noqa: PLC0415 - optional until the sweep engine lands
    except ImportError:
        sweep = None
    if sweep is not None:
        ds = sweep(
            robot,
            over={k: np.asarray(v, dtype=float) for k, v in over.items()},
            surface=surface,
            quantities=list(quantities),
            fixed=fixed,
            magnet_model=magnet_model,
            progress=progress,
        )
        ds.attrs["engine"] = "upsidedown.sweep"
        return ds
    return _direct(robot, over, surface, quantities, fixed or {}, magnet_model)


def _direct(robot, over, surface, quantities, fixed, magnet_model):
    import xarray as xr  # noqa: PLC0415

    known = set(UNITS)
    unknown = (set(over) | set(fixed)) - known
    if unknown:
        raise KeyError(f"unknown sweep dimension(s) {sorted(unknown)}; known: {sorted(known)}")
    names = list(over)
    shape = tuple(len(np.asarray(over[n])) for n in names)

    def value(name, default):
        if name in over:
            axis = names.index(name)
            v = np.asarray(over[name], dtype=float)
            return v.reshape([-1 if i == axis else 1 for i in range(len(names))])
        return np.asarray(fixed.get(name, default), dtype=float)

    sheet = robot.sheet
    overrides = {}
    for name in ("master_mass", "magnet_moment"):
        if name in over or name in fixed:
            overrides[name] = value(name, 0.0)
    params = make_params(robot, magnet_model, **overrides)
    t = value("t", sheet.thickness_m)
    theta = np.radians(value("theta", -90.0))
    if surface == "cylinder":
        eq = solve_cylinder(
            params, t, theta, value("rho", sheet.bend_radius_m), concave=sheet.face == "concave"
        )
    elif "park_offset" in over or "park_offset" in fixed:
        eq = solve_parked(params, t, theta, value("park_offset", 0.0))
    else:
        gamma = np.radians(value("gamma", 0.0))
        eq = solve_flat(params, t, theta, value("travel", 0.0), gamma)
    data = {}
    for q in quantities:
        data[q] = (names, np.broadcast_to(getattr(eq, q), shape).copy())
    flags = np.broadcast_to(eq.failures, shape).copy()
    data["failures"] = (names, flags)
    data["ok"] = (names, flags == 0)
    coords = {n: (n, np.asarray(over[n], dtype=float), {"units": UNITS[n]}) for n in names}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(
        engine="upsidedown.figures._grid (statics)",
        surface=surface,
        magnet_model=magnet_model,
        **{f"fixed_{k}": float(v) for k, v in fixed.items() if math.isfinite(float(v))},
    )
    return ds
