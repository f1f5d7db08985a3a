"""Figures 16 and 17: the model's side of the paper's two experiments (Section 5).

The paper publishes its measured points only as plots, so these figures show the model alone
and say so; no measured value is drawn or invented. A user's own measurements (``measured``,
from measurement files: ``upsidedown run --measurements``) are drawn beside the model and
named by their file.

- Fig. 16 (Experiment 1): the normalised break-free thickness index ``t_min / mu_0r`` at which
  the master breaks free of the parked slave, vs master mass
  (:func:`upsidedown.analysis.experiment_park`).
- Fig. 17 (Experiment 2): the slip angle ``theta_slip`` climbing the bend ``rho = 0.3 m`` from
  the floor, over master mass x sheet thickness (:func:`upsidedown.analysis.experiment_slip`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..analysis import experiment_park, experiment_slip
from ..design import Robot
from ..progress import ProgressCallback
from .style import model_label, new_figure, styled

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "experiment1",
    "plot_experiment1",
    "experiment2",
    "plot_experiment2",
    "MEASURED_NOTE",
]

MEASURED_NOTE = "model only: the paper's measured points are published as plots, not numbers"


def _attrs(title, magnet_model, **extra):
    """An experiment Dataset's attributes: its title with the magnet model, and the note."""
    title = f"{title}, {model_label(magnet_model)}"
    return {"title": title, **extra, "note": MEASURED_NOTE, "magnet_model": magnet_model}


def _set_title(ax, ds, detail="", measured=None):
    """The Dataset's title on two lines (the model on its own), ``detail`` and the note (or
    the measurement files drawn)."""
    title = ds.attrs["title"].replace(", model", "\nmodel")
    note = MEASURED_NOTE
    if measured:
        note = "measured: " + ", ".join(str(m["label"]) for m in measured)
    ax.set_title(f"{title}{detail}\n{note}", fontsize=10)


def experiment1(
    robot: Robot,
    points: int | None = None,
    masses_kg=(0.2, 0.4, 0.6, 1.2),
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Experiment 1, model side (Fig. 16): break-free thickness per master mass.

    ``points`` is unused (the experiment's four masses are the points); ``masses_kg`` in kg.
    Returns an xarray.Dataset over ``master_mass`` (kg) with ``t_min`` (m, NaN where the
    master never breaks free up to 0.2 m) and ``index`` (``t_min / mu_0r``, m).
    """

    del points, progress
    result = experiment_park(robot, masses_kg, magnet_model=magnet_model, table_spec=table_spec)
    ds = result.to_xarray()[["t_min", "index"]]
    ds.attrs = _attrs(
        "Fig. 16 - Experiment 1, break-free sheet thickness in parking",
        magnet_model,
        master_wheel_friction=robot.master.wheel_friction,
    )
    return ds


@styled
def plot_experiment1(ds, ax=None, measured=None):
    """Draw :func:`experiment1`: the index (mm) vs master mass, with ``t_min`` on the right.

    ``measured``: optional list of dicts with ``label`` (the file), ``master_mass_kg`` and
    ``t_min_m`` arrays (kg, m), drawn as the index ``t_min / mu_0r`` with the design's
    ``mu_0r``, as the paper normalises its measurements.
    """
    if ax is None:
        _, ax = new_figure(width=7.0, height=5.0)
    mu = float(ds.attrs["master_wheel_friction"])
    mass = ds.master_mass.values
    index = ds["index"].values * 1e3
    ax.plot(
        mass, index, "o-", color="tab:blue", lw=2, ms=8, label=f"model: t_min / μ0r (μ0r = {mu:g})"
    )
    for m, v, t in zip(mass, index, ds.t_min.values * 1e3, strict=True):
        if math.isfinite(v):
            ax.annotate(
                f"t_min = {t:.2f} mm", (m, v), textcoords="offset points", xytext=(6, 6), fontsize=9
            )
    never = ~np.isfinite(index)
    if np.any(never):
        top = np.nanmax(index) if np.any(~never) else 1.0
        ax.plot(
            mass[never],
            np.full(never.sum(), top),
            "v",
            color="tab:red",
            ms=9,
            label="never breaks free (t ≤ 200 mm)",
        )
    for k, m in enumerate(measured or ()):
        ax.plot(
            np.asarray(m["master_mass_kg"]),
            np.asarray(m["t_min_m"]) / mu * 1e3,
            "sD^v"[k % 4],
            mfc="none",
            mec=f"C{(k + 3) % 10}",
            mew=2,
            ms=9,
            label=f"measured: {m['label']}",
        )
    ax.set_xlabel("master mass m_r (kg)")
    ax.set_ylabel("break-free thickness index t_min / μ0r (mm)")
    ax.set_ylim(bottom=0)
    if mass.size:  # room on the right for the heaviest master's t_min label
        ax.set_xlim(right=float(mass.max()) + 0.3 * max(float(np.ptp(mass)), 0.1))
    _set_title(ax, ds, measured=measured)
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    return ax


def experiment2(
    robot: Robot,
    points: int | None = None,
    masses_kg=(0.2, 0.3, 0.4, 0.5),
    thicknesses_m=(0.002, 0.003, 0.004, 0.005),
    radius_m: float = 0.3,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Experiment 2, model side (Fig. 17): ``theta_slip`` over master mass x thickness.

    ``points`` is unused (the experiment's 16 points); masses in kg, thicknesses and
    ``radius_m`` in m. Returns an xarray.Dataset over ``master_mass`` (kg) x ``t`` (m) with
    ``theta_slip`` (deg, NaN where the robot reaches the ceiling) and ``failure`` (the name of
    the condition that fails there, "" when none).
    """

    del points, progress
    result = experiment_slip(
        robot, masses_kg, thicknesses_m, rho=radius_m, magnet_model=magnet_model,
        table_spec=table_spec,
    )  # fmt: skip
    ds = result.to_xarray()[["theta_slip", "failure"]]
    ds.attrs = _attrs(
        f"Fig. 17 - Experiment 2, slip angle climbing the bend ρ = {radius_m:g} m",
        magnet_model,
        radius_m=radius_m,
    )
    return ds


@styled
def plot_experiment2(ds, ax=None, measured=None):
    """Draw :func:`experiment2`: ``theta_slip`` vs thickness, one line per master mass.

    ``measured``: optional list of dicts with ``label`` (the file), ``master_mass_kg``,
    ``t_m`` and ``theta_slip_deg`` arrays (kg, m, deg), drawn as hollow squares in the colour
    of their master mass's line (black for a mass the model has no line for).
    """
    from matplotlib.lines import Line2D  # noqa: PLC0415

    if ax is None:
        _, ax = new_figure(width=7.0, height=5.2)
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    t_mm = ds.t.values * 1e3
    others = set()
    for i, mass in enumerate(ds.master_mass.values):
        color = colors[i % len(colors)]
        slip = ds.theta_slip.values[i]
        ax.plot(t_mm, slip, "o-", color=color, lw=2, ms=7, label=f"m_r = {mass:g} kg")
        top = ~np.isfinite(slip)
        if np.any(top):
            ax.plot(t_mm[top], np.full(top.sum(), 90.0), "^", mfc="none", mec=color, ms=10)
        for j, name in enumerate(ds.failure.values[i]):
            if name and name != "wheel_slip":
                others.add(name)
                ax.annotate(
                    name.replace("_", " "),
                    (t_mm[j], slip[j]),
                    fontsize=8,
                    textcoords="offset points",
                    xytext=(4, -10),
                )
    masses = list(ds.master_mass.values)
    for m in measured or ():
        for mass, t, theta in zip(
            np.asarray(m["master_mass_kg"]),
            np.asarray(m["t_m"]),
            np.asarray(m["theta_slip_deg"]),
            strict=True,
        ):
            i = next((k for k, v in enumerate(masses) if abs(v - mass) < 1e-9), None)
            color = "k" if i is None else colors[i % len(colors)]
            ax.plot(t * 1e3, theta, "s", mfc="none", mec=color, mew=2, ms=10)
    handles, labels = ax.get_legend_handles_labels()
    for m in measured or ():
        handles.append(Line2D([], [], marker="s", mfc="none", mec="k", mew=2, ls="", ms=10))
        labels.append(f"measured: {m['label']}")
    if np.any(~np.isfinite(ds.theta_slip.values)):
        handles.append(Line2D([], [], marker="^", mfc="none", mec="k", ls="", ms=10))
        labels.append("reaches the ceiling (no slip)")
    ax.axhline(-90, color="0.5", lw=1, ls=":")
    ax.axhline(90, color="0.5", lw=1, ls=":")
    ax.set_ylim(-95, 95)
    ax.set_yticks(np.arange(-90, 91, 30))
    ax.set_xlabel("sheet thickness t (mm)")
    ax.set_ylabel("slip angle ϑ_slip (deg): −90 floor, 0 wall, +90 ceiling")
    found = sorted({str(n) for n in ds.failure.values.ravel() if n})
    cause = ", ".join(n.replace("_", " ") for n in found) or "none (reaches the ceiling)"
    _set_title(ax, ds, f"; first failure: {cause}", measured)
    ax.legend(handles, labels, loc="best", framealpha=0.9)
    ax.grid(alpha=0.3)
    return ax
