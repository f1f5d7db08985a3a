"""Figure 3: the magnetic force around the master magnet (paper Section 3.1, Eq. 3).

The master's moment sits at the origin of the master frame; a second moment like the slave's,
parallel to it ("vertically aligned", docs/model.md, "Magnetic model (Eq. 1–3)"), is placed at
every point of a grid in the
plane of motion. Arrows give the direction of the force on it, colour its vertical component
``F_y`` (along the master's surface normal, N), and the hatched region is where that vertical
component pushes the second magnet away from the master's plane (``F_y y > 0``): the paper's
"repulsive" region (white in the paper). The force is that of the model in use (point dipoles
by default) with the design's moments.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..analysis import make_params
from ..design import Robot
from ..progress import ProgressCallback
from .style import model_label, new_figure, styled

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["dipole_force_map", "plot_dipole_force_map"]


def dipole_force_map(
    robot: Robot,
    points: int | None = None,
    span_m: float | None = None,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Force on a slave-like dipole at each point around the master dipole (Figure 3).

    Parameters
    ----------
    robot : Robot — the moments (A·m²) and heights (m) come from it.
    points : int — grid points per axis (default 160; odd counts are rounded up).
    span_m : float, m — half-width of the square map (default 2.5 magnet distances at the
        design's sheet thickness).
    magnet_model : ``"dipole"`` or ``"finite"``.
    progress : unused (the map is one vectorised evaluation); kept for the registry.

    Returns
    -------
    xarray.Dataset with coordinates ``x``, ``y`` (m, master frame) and variables ``Fx``,
    ``Fy`` (N, force on the second dipole), ``repulsive`` (bool, ``Fy * y > 0``) and
    ``excluded`` (bool, points closer than ``r_min`` where the point-dipole force diverges).
    """
    import xarray as xr  # noqa: PLC0415

    del progress
    n = 160 if points is None else int(points)
    if n < 6:
        raise ValueError(f"points must be at least 6, got {n}")
    n += n % 2  # an even count keeps the grid off the plane y = 0, where F_y y = 0
    distance = robot.master.magnet.height_m + robot.sheet.thickness_m + robot.slave.magnet.height_m
    span = 2.5 * distance if span_m is None else float(span_m)
    x = np.linspace(-span, span, n)
    y = np.linspace(-span, span, n)
    X, Y = np.meshgrid(x, y)  # (ny, nx)
    r_min = 0.35 * distance
    excluded = np.hypot(X, Y) < r_min
    Xs = np.where(excluded, r_min, X)
    Ys = np.where(excluded, r_min, Y)
    magnets = make_params(robot, magnet_model, table_spec).magnets()

    # slave frame turned by pi: the second moment is parallel to the master's (attracting)
    fx, fy, _, _ = magnets.interaction(Xs, Ys, np.full(X.shape, np.pi))
    fx = np.where(excluded, np.nan, fx)
    fy = np.where(excluded, np.nan, fy)
    dims = ("y", "x")
    ds = xr.Dataset(
        {
            "Fx": (dims, fx, {"units": "N", "long_name": "force on the second dipole, x"}),
            "Fy": (dims, fy, {"units": "N", "long_name": "force on the second dipole, y"}),
            "repulsive": (dims, np.nan_to_num(fy * Y) > 0, {"long_name": "Fy * y > 0"}),
            "excluded": (dims, excluded, {"long_name": f"|r| < {r_min:.4g} m (not shown)"}),
        },
        coords={"x": ("x", x, {"units": "m"}), "y": ("y", y, {"units": "m"})},
        attrs={
            "title": "Fig. 3 - magnetic force around the master magnet, "
            + model_label(magnet_model),
            "master_moment_Am2": robot.master.magnet.moment_Am2,
            "slave_moment_Am2": robot.slave.magnet.moment_Am2,
            "r_min_m": r_min,
            "slave_track_y_m": -distance,
            "sheet_top_y_m": -robot.master.magnet.height_m,
            "sheet_bottom_y_m": -(robot.master.magnet.height_m + robot.sheet.thickness_m),
            "magnet_model": magnet_model,
        },
    )
    return ds


@styled
def plot_dipole_force_map(ds, ax=None):
    """Draw :func:`dipole_force_map`: arrows, colour of ``F_y`` (symlog), repulsive hatched."""
    from matplotlib.colors import SymLogNorm  # noqa: PLC0415
    from matplotlib.lines import Line2D  # noqa: PLC0415
    from matplotlib.patches import Circle, Patch  # noqa: PLC0415

    if ax is None:
        _, ax = new_figure(width=7.2, height=6.2)
    x_mm = ds.x.values * 1e3
    y_mm = ds.y.values * 1e3
    fx, fy = ds.Fx.values, ds.Fy.values
    limit = float(np.nanmax(np.abs(fy)))
    norm = SymLogNorm(linthresh=1e-2, vmin=-limit, vmax=limit, base=10)
    mesh = ax.pcolormesh(x_mm, y_mm, fy, cmap="PuOr_r", norm=norm, shading="auto", rasterized=True)
    cbar = ax.figure.colorbar(mesh, ax=ax)
    cbar.set_label("vertical force component F_y on the second dipole, N (symlog)")
    rep = ds.repulsive.values & ~ds.excluded.values
    ax.contourf(x_mm, y_mm, rep.astype(float), levels=[0.5, 1.5], colors="none", hatches=["///"])
    ax.contour(x_mm, y_mm, rep.astype(float), levels=[0.5], colors="k", linewidths=0.8)
    step = max(1, len(x_mm) // 21)
    sl = (slice(step // 2, None, step), slice(step // 2, None, step))
    mag = np.hypot(fx, fy)
    ax.quiver(
        x_mm[sl[1]],
        y_mm[sl[0]],
        (fx / mag)[sl],
        (fy / mag)[sl],
        angles="xy",
        pivot="mid",
        scale=28,
        width=0.003,
        color="k",
    )
    r_min = float(ds.attrs["r_min_m"]) * 1e3
    ax.add_patch(Circle((0, 0), r_min, facecolor="white", edgecolor="k", zorder=4))
    ax.annotate(
        "",
        xy=(0, -0.7 * r_min),
        xytext=(0, 0.7 * r_min),
        zorder=5,
        arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.5},
    )
    track = float(ds.attrs["slave_track_y_m"]) * 1e3
    ax.axhline(track, color="tab:red", ls="--", lw=1.5)
    top, bottom = (float(ds.attrs[k]) * 1e3 for k in ("sheet_top_y_m", "sheet_bottom_y_m"))
    ax.axhspan(bottom, top, facecolor="0.55", alpha=0.55, edgecolor="k", lw=0.8, zorder=3)
    ax.set_aspect("equal")
    ax.set_xlabel("x, along the travel (mm)")
    ax.set_ylabel("y, normal to the master surface (mm)")
    ax.set_title(ds.attrs["title"].replace(", model", "\nmodel"))
    handles = [
        Patch(facecolor="white", edgecolor="k", hatch="///", label="repulsive: F_y pushes it away"),
        Line2D([], [], color="k", marker=r"$\rightarrow$", ls="", ms=10, label="force direction"),
        Line2D([], [], color="tab:red", ls="--", label="slave magnet track (design t)"),
        Patch(facecolor="0.55", alpha=0.55, edgecolor="k", label="the sheet (design t)"),
        Patch(
            facecolor="white", edgecolor="k", label=f"master dipole; |r| < {r_min:.0f} mm not shown"
        ),
    ]
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False
    )
    return ax
