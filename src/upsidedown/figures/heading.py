"""The heading figure: the traction margin and the failing condition over heading x
inclination (the three-dimensional model; docs/model.md, "Heading and the lateral direction
(three-dimensional model)").

``heading_surface(robot)`` computes the map (:func:`upsidedown.spatial.heading_map`) and the
verdict on a wall (:func:`upsidedown.spatial.wall_verdict`) as an :class:`xarray.Dataset`
(SI: radians); ``plot_heading_surface(ds)`` draws it with headings and inclinations in degrees,
the wall marked and the worst heading named.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..conditions import Failure
from ..design import Robot
from .style import model_label, new_figure, styled, surface_panel

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["heading_surface", "plot_heading_surface"]


def heading_surface(
    robot: Robot,
    points: int | None = None,
    magnet_model: str = "dipole",
    progress: bool = False,
    table_spec: TableSpec | None = None,
):
    """Traction margin and failures over heading x inclination at the design's thickness.

    ``points`` per axis (default 37; a design that is not its own mirror image gets twice the
    headings, -180 to 180 degrees). The three-dimensional model uses point dipoles whatever
    ``magnet_model`` says (``progress`` and ``table_spec`` are accepted for the figure
    registry's signature). Returns a Dataset with dimensions ``heading`` and ``theta`` (rad).
    """
    import xarray as xr  # noqa: PLC0415

    from ..spatial import heading_map, wall_verdict  # noqa: PLC0415

    del progress, table_spec
    points = 37 if points is None else int(points)
    hmap = heading_map(robot, points=points)
    wall = wall_verdict(robot)
    worst = hmap.worst()
    flags = hmap.failures.astype(np.int32)
    ds = xr.Dataset(
        {
            "traction_margin": (
                ("heading", "theta"),
                hmap.margin,
                {"units": "1", "long_name": "traction margin T_mu of the worst wheel"},
            ),
            "traction_only_margin": (
                ("heading", "theta"),
                np.asarray(hmap.equilibrium.traction_only_margin),
                {"units": "1", "long_name": "traction margin without the side force"},
            ),
            "failures": (
                ("heading", "theta"),
                flags,
                {
                    "long_name": "failed operating conditions (bit flags)",
                    "flag_masks": [int(f) for f in Failure],
                    "flag_meanings": " ".join(f.name.lower() for f in Failure),
                },
            ),
        },
        coords={
            "heading": ("heading", hmap.headings_rad, {"units": "rad", "long_name": "heading ψ"}),
            "theta": ("theta", hmap.thetas_rad, {"units": "rad", "long_name": "inclination ϑ"}),
        },
        attrs={
            "title": f"Heading map - T_μ over heading and inclination, {model_label('dipole')}",
            "design": robot.name,
            "thickness_m": hmap.thickness_m,
            "magnet_model": "dipole",
            "requested_magnet_model": magnet_model,
            "wall_verdict": wall.text,
            "wall_works": int(wall.works),
            "wall_worst_heading_deg": wall.worst_heading_deg,
            "worst_heading_deg": worst["heading_deg"],
            "worst_theta_deg": worst["theta_deg"],
            "worst_margin": np.nan if worst["margin"] is None else worst["margin"],
            "worst_failures": " ".join(worst["failures"]),
        },
    )
    return ds


@styled
def plot_heading_surface(ds, ax=None):
    """Draw :func:`heading_surface`'s data: margin colours, failing regions named, the wall
    (ϑ = 0) dashed, the worst point marked. Returns the axes."""
    from matplotlib.lines import Line2D  # noqa: PLC0415

    if ax is None:
        _, ax = new_figure(width=7.6, height=6.2)
    headings = np.degrees(ds["heading"].values)
    thetas = np.degrees(ds["theta"].values)
    margin = ds["traction_margin"].values.T  # (theta, heading)
    flags = ds["failures"].values.T
    t_mm = float(ds.attrs["thickness_m"]) * 1e3
    handles = surface_panel(
        ax,
        headings,
        thetas,
        margin,
        flags,
        kind="margin",
        xlabel="heading ψ (deg): 0 up, 90 across, 180 down",
        ylabel="inclination ϑ (deg): −90 floor, 0 wall, 90 ceiling",
        zlabel="traction margin T_μ, worst wheel (–)",
        title=f"{ds.attrs['design']}: traction margin over heading, t = {t_mm:g} mm\n"
        f"wall: {ds.attrs['wall_verdict']}",
        legend=False,
        own_flags=int(Failure.WHEEL_SLIP | Failure.WHEEL_SIDE_SLIP),
    )
    alone = ds["traction_only_margin"].values.T
    if np.any(alone > 0) and np.any(alone <= 0):
        ax.contour(headings, thetas, alone, levels=[0.0], colors="k", linewidths=1,
                   linestyles="dashdot")  # fmt: skip
        handles.append(
            Line2D([], [], color="k", ls="-.", lw=1,
                   label="traction alone at its limit: inside, wheel_slip; between, side slip")
        )  # fmt: skip
    ax.axhline(0.0, color="k", ls="--", lw=1)
    handles.append(Line2D([], [], color="k", ls="--", lw=1, label="wall (ϑ = 0)"))
    wh, wt = float(ds.attrs["worst_heading_deg"]), float(ds.attrs["worst_theta_deg"])
    wm = float(ds.attrs["worst_margin"])
    shown = "undefined" if math.isnan(wm) else f"{wm:.2f}"
    ax.plot([wh], [wt], marker="*", ms=16, color="gold", mec="k", zorder=6, ls="none")
    handles.append(
        Line2D([], [], marker="*", ms=12, color="gold", mec="k", ls="none",
               label=f"worst: ψ = {wh:g}°, ϑ = {wt:g}°, T_μ = {shown}")
    )  # fmt: skip
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)
    ax.set_xticks(np.arange(math.ceil(headings.min() / 30) * 30, headings.max() + 1, 30))
    ax.set_yticks(np.arange(-90, 91, 30))
    return ax
