"""Where the paper's point-dipole model can be trusted: its error against finite magnets.

The design's magnets (cylinders or blocks, see
:class:`upsidedown.magnetics.finite.MagnetBody`) face each other across the sheet, aligned axes
(``phi = pi``); the slave magnet is offset

laterally by ``offset`` along the direction of travel, and the magnets' end faces are ``gap``
apart along the axis. At each pose the force on the slave is computed

* by the paper's point dipoles (:class:`upsidedown.magnetics.DipoleModel`, Eq. 3), and
* by Magpylib directly (:func:`upsidedown.magnetics.finite.direct_slave_force`, no table),

with the same moments, and the ratio dipole / finite of the normal force (``Fy``, across the
sheet) and of the lateral force (``Fx``, along the track) is mapped. A ratio of 1 means the
paper's model is right; the band ``0.9 .. 1.1`` is marked; a negative ratio means the dipoles
get the direction of the force wrong.

The third panel carries the error on to what a designer reads: the traction margin ``T_mu``
(Eq. 19) of the master dragging its slave at a fixed offset (the slave held back, as in
parking, Section 3.4) vs sheet thickness ``t`` and offset, dipole minus finite. There the gap
is the design's: ``gap = t + (h_r - l_r/2) + (h_f - l_f/2)``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..analysis import check_magnet_model, make_params
from ..design import Robot
from ..magnetics import DipoleModel
from ..magnetics.finite import MagnetBody, direct_slave_force
from ..progress import ProgressCallback
from ..statics import solve_parked
from .style import new_figure, styled

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "dipole_error_map",
    "plot_dipole_error_map",
    "trusted_gap",
    "ratio_at_design_gap",
    "split_tables",
]

#: The band in which the dipole model is called trustworthy (ratio dipole / finite).
BAND = 0.10


def _face_clearance(robot: Robot, master: MagnetBody, slave: MagnetBody) -> float:
    """Gap between the magnets' faces at zero sheet thickness, m."""
    return (robot.master.magnet.height_m - master.length_m / 2) + (
        robot.slave.magnet.height_m - slave.length_m / 2
    )


def dipole_error_map(
    robot: Robot,
    points: int | None = None,
    magnet_model: str = "finite",
    progress: ProgressCallback | None = None,
    gap_range_m: tuple[float, float] = (0.5e-3, 60e-3),
    offset_max_m: float = 60e-3,
    theta_rad: float = -math.pi / 2,
    mesh_level: int = 6,
    table_spec: TableSpec | None = None,
):
    """Dipole-model error against finite magnets over gap and lateral offset.

    Parameters
    ----------
    robot : Robot
        Its magnets need dimensions (the prototype records 13.5 mm x 6.7 mm cylinders).
    points : int, optional
        Grid points per axis (default 51).
    magnet_model : str
        Accepted for the figure registry; the map always compares both models.
    progress : unused (the Magpylib calls report their progress themselves).
    gap_range_m : (float, float), m
        Face-to-face gaps mapped (log-spaced).
    offset_max_m : float, m
        Largest lateral offset mapped.
    theta_rad : float, rad
        Gravity angle for the traction-margin panel (default: the floor, as in parking).
    mesh_level : int
        Magpylib mesh level of the direct evaluations (6: within ~0.5 % of converged, far
        inside the ±10 % band this map is about).
    table_spec : TableSpec, optional
        The force-table grid of the finite model's traction margins (default: the full grid).

    Returns
    -------
    xarray.Dataset
        Coordinates ``gap`` (m), ``offset`` (m), ``thickness`` (m); variables
        ``normal_dipole``, ``normal_finite``, ``lateral_dipole``, ``lateral_finite`` (N, force
        on the slave: normal > 0 pulls it towards the master, lateral along +x),
        ``normal_ratio``, ``lateral_ratio`` (dipole / finite; NaN where the finite force
        vanishes), ``margin_dipole``, ``margin_finite``, ``margin_error`` (dipole - finite)
        on (thickness, offset). ``attrs`` hold the units, the magnets and
        ``trusted_gap_on_axis_m`` (smallest gap beyond which the normal force is within the
        band on the axis).
    """
    import xarray as xr  # noqa: PLC0415

    del progress
    check_magnet_model(magnet_model)
    n = 51 if points is None else int(points)
    if n < 5:
        raise ValueError(f"points must be at least 5, got {n}")
    lo, hi = gap_range_m
    if not 0 < lo < hi:
        raise ValueError(f"gap_range_m must be increasing and positive, got {gap_range_m}")
    if offset_max_m <= 0:
        raise ValueError(f"offset_max_m must be > 0, got {offset_max_m}")
    master = MagnetBody.from_magnet(robot.master.magnet)
    slave = MagnetBody.from_magnet(robot.slave.magnet)
    gap = np.geomspace(lo, hi, n)
    offset = np.linspace(0.0, offset_max_m, n)
    G, S = np.meshgrid(gap, offset, indexing="ij")
    rx = S
    ry = -(G + (master.length_m + slave.length_m) / 2)
    fx_f, fy_f, _ = direct_slave_force(
        master, slave, rx, ry, math.pi, mesh_level=mesh_level, mu0=robot.mu0
    )
    fx_d, fy_d, _, _ = DipoleModel(master.moment_Am2, slave.moment_Am2, robot.mu0).interaction(
        rx, ry, math.pi
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        tiny = 1e-9 * np.max(np.abs(fy_f))
        normal_ratio = np.where(np.abs(fy_f) > tiny, fy_d / fy_f, np.nan)
        lateral_ratio = np.where(np.abs(fx_f) > tiny, fx_d / fx_f, np.nan)

    # traction margin of the master dragging the held slave, vs sheet thickness and offset
    clearance = _face_clearance(robot, master, slave)
    thickness = np.geomspace(max(lo, 1e-4), max(hi - clearance, 2 * lo), n)
    margins = {}
    for name in ("dipole", "finite"):
        params = make_params(robot, name, table_spec)
        eq = solve_parked(params, thickness[:, None], theta_rad, offset[None, :])
        margins[name] = eq.traction_margin
    ds = xr.Dataset(
        {
            "normal_dipole": (("gap", "offset"), fy_d),
            "normal_finite": (("gap", "offset"), fy_f),
            "lateral_dipole": (("gap", "offset"), fx_d),
            "lateral_finite": (("gap", "offset"), fx_f),
            "normal_ratio": (("gap", "offset"), normal_ratio),
            "lateral_ratio": (("gap", "offset"), lateral_ratio),
            "margin_dipole": (("thickness", "offset"), margins["dipole"]),
            "margin_finite": (("thickness", "offset"), margins["finite"]),
            "margin_error": (("thickness", "offset"), margins["dipole"] - margins["finite"]),
        },
        coords={"gap": gap, "offset": offset, "thickness": thickness},
        attrs={
            "title": "point-dipole model vs finite magnets (Magpylib)",
            "units": "gap, offset, thickness: m; forces: N; ratios and margins: 1",
            "master_magnet": f"{master.shape} {master.width_m * 1e3:g} x "
            f"{master.length_m * 1e3:g} mm, {master.moment_Am2:g} A m2",
            "slave_magnet": f"{slave.shape} {slave.width_m * 1e3:g} x "
            f"{slave.length_m * 1e3:g} mm, {slave.moment_Am2:g} A m2",
            "face_clearance_m": clearance,
            "design_gap_m": clearance + robot.sheet.thickness_m,
            "theta_rad": theta_rad,
            "band": BAND,
            "mesh_level": mesh_level,
        },
    )
    ds.attrs["trusted_gap_on_axis_m"] = trusted_gap(ds)
    return ds


def split_tables(ds):
    """The map as two datasets for flat files: forces on (gap, offset) and margins on
    (thickness, offset). (One long table of both would repeat every value per thickness.)"""
    forces = ds[[v for v in ds.data_vars if "gap" in ds[v].dims]]
    margins = ds[[v for v in ds.data_vars if "thickness" in ds[v].dims]]
    return forces, margins


def ratio_at_design_gap(ds) -> float:
    """Dipole / finite normal force on the common axis at the design's face gap
    (``ds.attrs["design_gap_m"]``), interpolated in log(gap): the gap axis is log-spaced."""
    on_axis = ds["normal_ratio"].sel(offset=0.0, method="nearest")
    gap = ds.attrs["design_gap_m"]
    return float(np.interp(np.log(gap), np.log(on_axis["gap"].values), on_axis.values))


def trusted_gap(ds) -> float:
    """Smallest mapped gap (m) beyond which the on-axis normal-force ratio stays in the band
    (NaN when it never does within the map)."""
    ratio = np.asarray(ds["normal_ratio"].sel(offset=0.0, method="nearest"))
    good = np.abs(ratio - 1.0) <= BAND
    # the last gap from which on every larger gap is good
    bad = np.flatnonzero(~good)
    if bad.size == 0:
        return float(ds["gap"][0])
    if bad[-1] == ratio.size - 1:
        return float("nan")
    return float(ds["gap"][bad[-1] + 1])


def _ratio_panel(ax, ds, var: str, label: str):
    from matplotlib.colors import LogNorm  # noqa: PLC0415
    from matplotlib.lines import Line2D  # noqa: PLC0415
    from matplotlib.patches import Patch  # noqa: PLC0415

    x = ds["offset"].values * 1e3
    y = ds["gap"].values * 1e3
    ratio = ds[var].values
    positive = np.where(ratio > 0, ratio, np.nan)
    levels = np.geomspace(0.25, 4.0, 25)
    cs = ax.contourf(
        x,
        y,
        np.clip(positive, 0.2501, 3.999),
        levels=levels,
        cmap="PuOr_r",
        norm=LogNorm(vmin=0.25, vmax=4.0),
    )
    cbar = ax.figure.colorbar(cs, ax=ax, ticks=[0.25, 0.5, 0.9, 1.1, 2, 4])
    cbar.ax.set_yticklabels(["≤0.25", "0.5", "0.9", "1.1", "2", "≥4"])
    cbar.set_label(f"{label}: dipole / finite")
    handles = []
    if np.any(np.isfinite(positive)):
        ax.contour(x, y, positive, levels=[1 - BAND, 1 + BAND], colors="k", linewidths=1.6)
        handles.append(Line2D([], [], color="k", lw=1.6, label="±10 % band edge"))
    wrong = ratio < 0
    if np.any(wrong):
        ax.contourf(
            x, y, wrong.astype(float), levels=[0.5, 1.5], colors=["#b0b0b0"], hatches=["xx"]
        )
        handles.append(
            Patch(facecolor="#b0b0b0", edgecolor="k", hatch="xx", label="dipole: wrong sign")
        )
    design = ds.attrs["design_gap_m"] * 1e3
    floor = ds.attrs["face_clearance_m"] * 1e3
    ax.axhline(design, color="tab:red", ls="--", lw=1.4)
    ax.axhline(floor, color="tab:red", ls=":", lw=1.4)
    handles.append(Line2D([], [], color="tab:red", ls="--", label=f"design gap {design:.1f} mm"))
    handles.append(Line2D([], [], color="tab:red", ls=":", label=f"sheet t → 0 ({floor:.1f} mm)"))
    _log_mm_axis(ax)
    ax.set_xlabel("lateral offset of the slave magnet (mm)")
    ax.set_ylabel("gap between the magnet faces (mm)")
    ax.set_title(f"{label} force ratio, dipole / finite")
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, frameon=False
    )


def _log_mm_axis(ax):
    """A logarithmic y axis in mm labelled 0.5, 1, 2, 5, 10, ... (not powers of ten)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter  # noqa: PLC0415

    ax.set_yscale("log")
    lo, hi = ax.get_ylim()
    steps = (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500)
    ax.yaxis.set_major_locator(FixedLocator([v for v in steps if lo <= v <= hi]))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())


def _margin_panel(ax, ds):
    from matplotlib.colors import TwoSlopeNorm  # noqa: PLC0415
    from matplotlib.lines import Line2D  # noqa: PLC0415
    from matplotlib.patches import Patch  # noqa: PLC0415

    x = ds["offset"].values * 1e3
    y = ds["thickness"].values * 1e3
    err = ds["margin_error"].values
    levels = np.linspace(-1.0, 1.0, 21)
    cs = ax.contourf(
        x,
        y,
        np.clip(err, -1, 1),
        levels=levels,
        cmap="RdBu_r",
        norm=TwoSlopeNorm(vmin=-1, vcenter=0, vmax=1),
    )
    cbar = ax.figure.colorbar(cs, ax=ax, ticks=np.linspace(-1, 1, 9))
    cbar.set_label("T_μ(dipole) − T_μ(finite) (clipped at ±1)")
    handles = []
    finite = np.isfinite(err)
    if np.any(finite):
        ax.contour(
            x, y, np.where(finite, np.abs(err), np.nan), levels=[BAND], colors="k", linewidths=1.6
        )
        handles.append(Line2D([], [], color="k", lw=1.6, label="|ΔT_μ| = 0.1"))
    dip, fin = ds["margin_dipole"].values, ds["margin_finite"].values
    verdict = np.isfinite(dip) & np.isfinite(fin) & ((dip > 0) != (fin > 0))
    if np.any(verdict):
        ax.contourf(x, y, verdict.astype(float), levels=[0.5, 1.5], colors="none", hatches=["//"])
        handles.append(
            Patch(facecolor="white", edgecolor="k", hatch="//", label="verdicts differ (slip)")
        )
    undefined = ~finite
    if np.any(undefined):
        ax.contourf(x, y, undefined.astype(float), levels=[0.5, 1.5], colors=["#b0b0b0"])
        handles.append(Patch(facecolor="#b0b0b0", label="undefined (wheel lifts)"))
    ax.axhline(
        ds.attrs["design_gap_m"] * 1e3 - ds.attrs["face_clearance_m"] * 1e3,
        color="tab:red",
        ls="--",
        lw=1.4,
    )
    handles.append(Line2D([], [], color="tab:red", ls="--", label="design thickness"))
    _log_mm_axis(ax)
    ax.set_xlabel("offset of the held slave behind the master (mm)")
    ax.set_ylabel("sheet thickness t (mm)")
    where = {-90: "floor", 0: "wall", 90: "ceiling"}.get(
        round(math.degrees(ds.attrs["theta_rad"])),
        f"ϑ = {math.degrees(ds.attrs['theta_rad']):.0f}°",
    )
    ax.set_title(f"traction margin error, slave held ({where})")
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, frameon=False
    )


@styled
def plot_dipole_error_map(ds, ax=None):
    """Draw :func:`dipole_error_map`: normal and lateral force ratios and the traction-margin
    error. ``ax``: three axes to draw on (default: a new figure). Returns the axes."""
    if ax is None:
        fig, ax = new_figure(ncols=3, width=18.0, height=6.6)
        trusted = ds.attrs["trusted_gap_on_axis_m"]
        text = (
            "nowhere in the map" if not np.isfinite(trusted) else f"beyond {trusted * 1e3:.0f} mm"
        )
        fig.suptitle(
            "Point-dipole model (the paper's) vs finite magnets (Magpylib), aligned axes. "
            f"Master: {ds.attrs['master_magnet']}; slave: {ds.attrs['slave_magnet']}.\n"
            f"On the axis the dipole pull is within ±10 % only for gaps {text}; "
            "orange: the dipoles over-estimate, purple: under-estimate"
        )
    axes = list(ax)
    if len(axes) != 3:
        raise ValueError(f"plot_dipole_error_map draws on 3 axes, got {len(axes)}")
    _ratio_panel(axes[0], ds, "normal_ratio", "normal")
    _ratio_panel(axes[1], ds, "lateral_ratio", "lateral")
    _margin_panel(axes[2], ds)
    return axes
