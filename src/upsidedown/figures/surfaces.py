"""Figures 11-14: response surfaces of the traction margin and contact forces (Section 4).

Every surface comes from the sweep engine (:mod:`upsidedown.studies.sweep`, through
:func:`.grid.response_surface`) as an :class:`xarray.Dataset` whose dimensions are the two
swept inputs in SI units (m, rad, kg). Plots show thickness, offsets and travel in mm and
angles in degrees; the data files keep SI (angles in radians).

- Fig. 11 a-c: ``T_mu``, ``R_perp0r``, ``R_perp1r`` on the bent sheet vs ``t`` and ``theta``.
- Fig. 12 a-c: the same vs ``rho`` and ``theta`` at the design's ``t``.
- Fig. 13 a-c: on the ceiling (``theta = +90 deg``, flat) vs master mass and ``t``.
- Fig. 14a: ``T_mu`` driving away from the parked slave vs offset ``s`` and gap ``t``.
- Fig. 14b: ``T_mu`` on the ramp vs travel ``L`` and ramp angle ``gamma``, with the paper's
  dashed curve ``L = (t_park - t) / sin(gamma)``, its travel to the parking gap (the gap under
  the master reaches it at ``(t_park - t) / tan(gamma)``, :func:`upsidedown.analysis.
  ramp_length_m`; docs/model.md, "Departures from the printed paper").
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..analysis import ramp_travel_to_park
from ..conditions import Failure
from ..design import Robot
from ..progress import ProgressCallback
from .grid import response_surface
from .style import model_label, new_figure, styled, surface_panel

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "curved_thickness_surface",
    "curved_radius_surface",
    "ceiling_mass_surface",
    "parking_surface",
    "ramp_surface",
    "plot_response_surface",
    "PANELS",
]

#: Quantities of the three-panel figures: (variable, kind, colour-bar label, the failure the
#: panel's zero line shows).
PANELS = (
    ("traction_margin", "margin", "traction margin T_μ (–)", Failure.WHEEL_SLIP),
    (
        "master_wheel_normal_N",
        "force",
        "master wheel normal force R⊥0r (N)",
        Failure.MASTER_WHEEL_LIFTED,
    ),
    (
        "master_skid_normal_N",
        "force",
        "master skid normal force R⊥1r (N)",
        Failure.MASTER_SKID_LIFTED,
    ),
)

#: How each swept dimension is shown: (scale from SI, axis label).
_AXES = {
    "t": (1e3, "sheet thickness t (mm)"),
    "theta": (180 / np.pi, "gravity orientation ϑ (deg): −90 floor, 0 wall, +90 ceiling"),
    "rho": (1.0, "bend radius ρ (m)"),
    "master_mass": (1.0, "master mass m_r (kg)"),
    "park_offset": (1e3, "master ahead of the parked slave, s (mm)"),
    "travel": (1e3, "travel along the ramp L (mm)"),
    "gamma": (180 / np.pi, "ramp angle γ (deg)"),
}


def _n(points, default):
    n = default if points is None else int(points)
    if n < 3:
        raise ValueError(f"points must be at least 3, got {n}")
    return n


#: The quantities of the three-panel figures (Fig. 11-13).
_THREE = tuple(p[0] for p in PANELS)


def _surface(robot, name, title, over, x_dim, y_dim, quantities, models, progress, **kw):
    """One figure's surface from the sweep engine, labelled for :func:`plot_response_surface`.

    ``over`` is the grid (``{dimension: values}``, SI: radians for angles); ``models`` is the pair
    ``(magnet_model, table_spec)``; ``kw`` holds the sweep's ``surface`` and ``fixed`` inputs,
    the rest are attributes of the Dataset.
    """
    magnet_model, table_spec = models
    ds = response_surface(
        robot,
        over,
        surface=kw.pop("surface"),
        quantities=quantities,
        fixed=kw.pop("fixed"),
        magnet_model=magnet_model,
        table_spec=table_spec,
        progress=progress,
    )
    ds.attrs.update(
        title=f"{name} - {title}, {model_label(magnet_model)}",
        x_dim=x_dim,
        y_dim=y_dim,
        panels=",".join(quantities),
        magnet_model=magnet_model,
        **kw,
    )
    return ds


def curved_thickness_surface(
    robot: Robot,
    points: int | None = None,
    t_range_m: tuple[float, float] = (0.001, 0.006),
    radius_m: float | None = None,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Fig. 11: the bent sheet (design ``rho``, default 0.3 m) over ``t`` x ``theta``.

    ``points`` per axis (default 61); ``t_range_m`` in m; ``theta`` spans -pi/2..+pi/2 rad.
    Returns the sweep's Dataset (``traction_margin``, ``master_wheel_normal_N``,
    ``master_skid_normal_N``, ``failures``, ``ok``).
    """
    n = _n(points, 61)
    rho = robot.sheet.bend_radius_m if radius_m is None else float(radius_m)
    return _surface(
        robot,
        "Fig. 11",
        f"bent sheet, ρ = {rho:g} m ({robot.sheet.face})",
        {"t": np.linspace(*t_range_m, n), "theta": np.radians(np.linspace(-90.0, 90.0, n))},
        "theta",
        "t",
        _THREE,
        (magnet_model, table_spec),
        progress,
        surface="cylinder",
        fixed={"rho": rho},
        radius_m=rho,
    )


def curved_radius_surface(
    robot: Robot,
    points: int | None = None,
    rho_range_m: tuple[float, float] = (0.1, 1.0),
    thickness_m: float | None = None,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Fig. 12: the bent sheet at the design's ``t`` over ``rho`` (m) x ``theta`` (rad)."""
    n = _n(points, 61)
    t = robot.sheet.thickness_m if thickness_m is None else float(thickness_m)
    return _surface(
        robot,
        "Fig. 12",
        f"bent sheet, t = {t * 1e3:g} mm ({robot.sheet.face})",
        {"rho": np.linspace(*rho_range_m, n), "theta": np.radians(np.linspace(-90.0, 90.0, n))},
        "theta",
        "rho",
        _THREE,
        (magnet_model, table_spec),
        progress,
        surface="cylinder",
        fixed={"t": t},
        thickness_m=t,
    )


def ceiling_mass_surface(
    robot: Robot,
    points: int | None = None,
    mass_range_kg: tuple[float, float] = (0.1, 1.2),
    t_range_m: tuple[float, float] = (0.001, 0.006),
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Fig. 13: upside down on a flat ceiling (``theta = +90 deg``) over master mass x ``t``."""
    n = _n(points, 61)
    return _surface(
        robot,
        "Fig. 13",
        "ceiling (ϑ = +90°, flat sheet)",
        {"t": np.linspace(*t_range_m, n), "master_mass": np.linspace(*mass_range_kg, n)},
        "master_mass",
        "t",
        _THREE,
        (magnet_model, table_spec),
        progress,
        surface="flat",
        fixed={"theta": math.radians(90.0)},
    )


def parking_surface(
    robot: Robot,
    points: int | None = None,
    offset_range_m: tuple[float, float] = (0.0, 0.08),
    t_range_m: tuple[float, float] = (0.002, 0.025),
    theta_deg: float = -90.0,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Fig. 14a: ``T_mu`` driving away from the parked slave over offset ``s`` x gap ``t``."""
    n = _n(points, 61)
    return _surface(
        robot,
        "Fig. 14a",
        f"parking (slave at the bumper), ϑ = {theta_deg:+g}°",
        {"t": np.linspace(*t_range_m, n), "park_offset": np.linspace(*offset_range_m, n)},
        "park_offset",
        "t",
        ("traction_margin",),
        (magnet_model, table_spec),
        progress,
        surface="flat",
        fixed={"theta": math.radians(theta_deg)},
        theta_deg=float(theta_deg),
    )


def ramp_surface(
    robot: Robot,
    points: int | None = None,
    travel_range_m: tuple[float, float] = (0.0, 0.25),
    gamma_range_deg: tuple[float, float] = (4.0, 30.0),
    thickness_m: float | None = None,
    theta_deg: float = -90.0,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Fig. 14b: ``T_mu`` on the ramp over travel ``L`` (m) x angle ``gamma`` (rad).

    The attributes carry ``park_thickness_m`` for the dashed curve
    ``L = (t_park - t) / sin(gamma)`` (variable ``L_park`` over ``gamma``, m).
    """
    n = _n(points, 61)
    t = robot.sheet.thickness_m if thickness_m is None else float(thickness_m)
    t_park = robot.sheet.park_thickness_m
    ds = _surface(
        robot,
        "Fig. 14b",
        f"ramp from t = {t * 1e3:g} mm, ϑ = {theta_deg:+g}°",
        {
            "gamma": np.radians(np.linspace(*gamma_range_deg, n)),
            "travel": np.linspace(*travel_range_m, n),
        },
        "travel",
        "gamma",
        ("traction_margin",),
        (magnet_model, table_spec),
        progress,
        surface="flat",
        fixed={"t": t, "theta": math.radians(theta_deg)},
        thickness_m=t,
        park_thickness_m=t_park,
        theta_deg=float(theta_deg),
    )
    ds["L_park"] = (
        ("gamma",),
        ramp_travel_to_park(t, t_park, ds.gamma.values),
        {"units": "m", "long_name": "the paper's travel to t_park, (t_park - t) / sin(gamma)"},
    )
    return ds


@styled
def plot_response_surface(ds, axes=None):
    """Draw a response-surface Dataset of this module: one panel per quantity.

    ``axes``: a sequence of Axes (one per panel) or None to make a figure. Returns the axes.
    """
    import matplotlib.pyplot as plt  # noqa: PLC0415

    panels = ds.attrs["panels"].split(",")
    # side-by-side panels are shrunk to page width in reports: larger type keeps them legible
    big = {
        "font.size": 14,
        "axes.titlesize": 14,
        "axes.labelsize": 14,
        "legend.fontsize": 12,
        "xtick.labelsize": 12,
        "ytick.labelsize": 12,
    }
    with plt.rc_context(big if len(panels) > 1 else {}):
        return _draw_surface(ds, panels, axes)


def _draw_surface(ds, panels, axes):
    from matplotlib.lines import Line2D  # noqa: PLC0415

    if axes is None:
        n = len(panels)
        _, axes = new_figure(ncols=n, width=6.4 * n if n > 1 else 7.6, height=6.8 if n > 1 else 6.2)
    axes = list(np.atleast_1d(axes))
    if len(axes) != len(panels):
        raise ValueError(f"need {len(panels)} axes for {ds.attrs['title']}, got {len(axes)}")
    x_dim, y_dim = ds.attrs["x_dim"], ds.attrs["y_dim"]
    sx, xlabel = _AXES[x_dim]
    sy, ylabel = _AXES[y_dim]
    x = ds[x_dim].values * sx
    y = ds[y_dim].values * sy
    flags = ds["failures"].transpose(y_dim, x_dim).values
    info = {p[0]: p for p in PANELS}
    letters = "abc"
    for i, (ax, var) in enumerate(zip(axes, panels, strict=True)):
        _, kind, zlabel, own = info[var]
        z = ds[var].transpose(y_dim, x_dim).values
        prefix = f"({letters[i]}) " if len(panels) > 1 else ""
        handles = surface_panel(
            ax,
            x,
            y,
            z,
            flags,
            kind=kind,
            xlabel=xlabel,
            ylabel=ylabel,
            zlabel=zlabel,
            title=prefix + zlabel.split(" (")[0],
            legend=False,
            own_flags=own,
        )
        if "L_park" in ds:
            ax.plot(ds.L_park.values * sx, ds.gamma.values * sy, "k--", lw=2.5)
            t_park = float(ds.attrs["park_thickness_m"]) * 1e3
            handles.append(
                Line2D(
                    [],
                    [],
                    color="k",
                    ls="--",
                    lw=2.5,
                    label=f"L(t_park = {t_park:g} mm) = (t_park − t)/sin γ",
                )
            )
        if handles:
            ax.legend(
                handles=handles,
                loc="upper center",
                bbox_to_anchor=(0.5, -0.14),
                ncol=1,
                frameon=False,
            )
    fig = axes[0].figure
    fig.suptitle(ds.attrs["title"], fontsize="large")
    return axes
