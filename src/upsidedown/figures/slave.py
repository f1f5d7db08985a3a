"""Figures 5, 7 and 9: the slave's virtual force and the parking forces (Sections 3.2-3.4).

- Figure 5: ``F_eps_f(s)`` on a flat sheet (Eq. 8-10) at the design's thickness, for the floor,
  the wall and the ceiling, with the stable equilibrium ``s_eq`` of :func:`statics.solve_flat`.
- Figure 7: ``F_eps_f(alpha)`` on the bent sheet (Eq. 15-18) with ``alpha_eq`` of
  :func:`statics.solve_cylinder`.
- Figure 9: forces while the master drives away from the parked slave (``t = t_park``):
  the master's wheel and skid normal forces, the traction the wheel must transmit against the
  traction friction can give, and the bumper force ``R_hc = F_eps_f``; the dashed line is the
  lower limit (0 N) the contact forces must stay above.

``F_eps_f`` is the net force along the slave's track with friction opposing its being dragged
forward; positive pushes the slave forward. The stable equilibrium is where it crosses zero
downwards (the root nearest the aligned pose).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..analysis import make_params, parking_profile
from ..design import Robot
from ..progress import ProgressCallback
from ..statics import cylinder_track, flat_track, solve_cylinder, solve_flat, virtual_force
from .style import failure_label, model_label, new_figure, styled

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "virtual_force_flat",
    "plot_virtual_force_flat",
    "virtual_force_cylinder",
    "plot_virtual_force_cylinder",
    "parking_forces",
    "plot_parking_forces",
    "ORIENTATIONS_DEG",
]

#: Gravity orientations drawn on Figures 5 and 7: floor, wall, ceiling (degrees).
ORIENTATIONS_DEG = (-90.0, 0.0, 90.0)
_ORIENT_NAMES = {-90.0: "floor", 0.0: "wall", 90.0: "ceiling"}


def _curves_dataset(q_name, q, q_units, theta_deg, f, eq, attrs):
    import xarray as xr  # noqa: PLC0415

    flags = np.asarray(eq.failures)
    return xr.Dataset(
        {
            "F_eps": (("theta", q_name), f, {"units": "N", "long_name": "slave virtual force"}),
            f"{q_name}_eq": (
                ("theta",),
                np.asarray(eq.slave_position, dtype=float),
                {"units": q_units, "long_name": "stable equilibrium (NaN: none)"},
            ),
            "failures": (("theta",), flags),
            "ok": (("theta",), flags == 0),
        },
        coords={
            "theta": ("theta", np.asarray(theta_deg, float), {"units": "deg"}),
            q_name: (q_name, q, {"units": q_units}),
        },
        attrs=attrs,
    )


def virtual_force_flat(
    robot: Robot,
    points: int | None = None,
    thickness_m: float | None = None,
    theta_deg=ORIENTATIONS_DEG,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """``F_eps_f(s)`` on a flat sheet (Figure 5) and the stable ``s_eq`` per orientation.

    Parameters
    ----------
    robot : Robot
    points : int — samples of ``s`` (default 401), over +-2 magnet distances.
    thickness_m : float, m — sheet thickness (default: the design's).
    theta_deg : sequence of float, deg — gravity orientations (one curve each).
    magnet_model : ``"dipole"`` or ``"finite"``.
    progress : unused, kept for the registry.

    Returns an xarray.Dataset: ``F_eps`` (N) over ``theta`` (deg) x ``s`` (m), ``s_eq`` (m),
    ``failures`` and ``ok`` of the equilibrium at each orientation.
    """
    del progress
    n = 401 if points is None else int(points)
    t = robot.sheet.thickness_m if thickness_m is None else float(thickness_m)
    theta = np.radians(np.asarray(theta_deg, dtype=float))
    params = make_params(robot, magnet_model, table_spec)
    track = flat_track(params, t, 0.0, 0.0)
    distance = robot.master.magnet.height_m + t + robot.slave.magnet.height_m
    s = np.linspace(-2 * distance, 2 * distance, n)
    f = virtual_force(params, track, theta[:, None], s[None, :])
    eq = solve_flat(params, t, theta)
    attrs = {
        "title": f"Fig. 5 - slave virtual force on a flat sheet, {model_label(magnet_model)}",
        "thickness_m": t,
        "magnet_model": magnet_model,
    }
    return _curves_dataset("s", s, "m", np.degrees(theta), f, eq, attrs)


def virtual_force_cylinder(
    robot: Robot,
    points: int | None = None,
    thickness_m: float | None = None,
    radius_m: float | None = None,
    theta_deg=ORIENTATIONS_DEG,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """``F_eps_f(alpha)`` on the bent sheet (Figure 7) and the stable ``alpha_eq``.

    ``radius_m`` is the master face's radius ``rho`` (default: the design's, face from the
    design). ``alpha`` is in radians in the data, over the solver's search window. Other
    parameters as :func:`virtual_force_flat`.
    """
    del progress
    n = 401 if points is None else int(points)
    sheet = robot.sheet
    t = sheet.thickness_m if thickness_m is None else float(thickness_m)
    rho = sheet.bend_radius_m if radius_m is None else float(radius_m)
    concave = sheet.face == "concave"
    theta = np.radians(np.asarray(theta_deg, dtype=float))
    params = make_params(robot, magnet_model, table_spec)
    track = cylinder_track(params, t, rho, concave)
    aligned = float(track.aligned)
    half = 4.0 / 3.0 * float(track.half_window)
    alpha = np.linspace(aligned - half, aligned + half, n)
    f = virtual_force(params, track, theta[:, None], alpha[None, :])
    eq = solve_cylinder(params, t, theta, rho, concave=concave)
    attrs = {
        "title": f"Fig. 7 - slave virtual force on the bent sheet, {model_label(magnet_model)}",
        "thickness_m": t,
        "radius_m": rho,
        "face": sheet.face,
        "magnet_model": magnet_model,
    }
    return _curves_dataset("alpha", alpha, "rad", np.degrees(theta), f, eq, attrs)


def _plot_curves(ds, q_name, scale, xlabel, eq_symbol, ax):
    from matplotlib.lines import Line2D  # noqa: PLC0415

    if ax is None:
        _, ax = new_figure(width=9.0, height=6.0)
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
    q = ds[q_name].values * scale
    handles = []
    for i, th in enumerate(ds.theta.values):
        color = colors[i % len(colors)]
        name = _ORIENT_NAMES.get(float(th), "")
        ax.plot(q, ds.F_eps.values[i], color=color, lw=2)
        q_eq = float(ds[f"{q_name}_eq"].values[i])
        flags = int(ds.failures.values[i])
        label = f"ϑ = {th:+.0f}° {name}".strip() + ": "
        if math.isfinite(q_eq):
            ax.plot(q_eq * scale, 0.0, "o", color=color, ms=9, mec="k", zorder=5)
            label += f"stable {eq_symbol} = {q_eq * scale:+.2f}"
            if flags:
                label += f"\n    (slave rides; the design fails: {failure_label(flags)})"
        else:
            label += failure_label(flags)
        handles.append(Line2D([], [], color=color, lw=2, marker="o", ms=8, mec="k", label=label))
    ax.axhline(0.0, color="k", ls="--", lw=1)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("slave virtual force F_εf (N), + pushes it forward")
    ax.set_title(ds.attrs["title"].replace(", model", "\nmodel"))
    handles.append(Line2D([], [], color="k", ls="--", lw=1, label="F_εf = 0 (equilibrium)"))
    ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False
    )
    ax.grid(alpha=0.3)
    return ax


@styled
def plot_virtual_force_flat(ds, ax=None):
    """Draw :func:`virtual_force_flat`: one curve per orientation, ``s_eq`` marked."""
    t_mm = float(ds.attrs["thickness_m"]) * 1e3
    ax = _plot_curves(
        ds,
        "s",
        1e3,
        f"slave position s behind/ahead of the master (mm), t = {t_mm:g} mm",
        "s_eq (mm)",
        ax,
    )
    return ax


@styled
def plot_virtual_force_cylinder(ds, ax=None):
    """Draw :func:`virtual_force_cylinder`: one curve per orientation, ``alpha_eq`` marked."""
    t_mm = float(ds.attrs["thickness_m"]) * 1e3
    rho = float(ds.attrs["radius_m"])
    return _plot_curves(
        ds,
        "alpha",
        180 / math.pi,
        f"misalignment angle α (deg), ρ = {rho:g} m ({ds.attrs['face']}), t = {t_mm:g} mm",
        "α_eq (deg)",
        ax,
    )


def parking_forces(
    robot: Robot,
    points: int | None = None,
    thickness_m: float | None = None,
    theta_deg: float = -90.0,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
):
    """Forces vs the master's offset ``s`` ahead of the parked slave (Figure 9).

    Parameters
    ----------
    robot : Robot
    points : int — samples of ``s`` (default 301) from 0 to 4 magnet distances.
    thickness_m : float, m — parking gap (default: the design's ``t_park``).
    theta_deg : float, deg — gravity orientation (default -90, the floor).
    magnet_model, progress : as the other figures.

    Returns an xarray.Dataset over ``s`` (m) with the master's ``wheel_normal``,
    ``skid_normal``, ``traction_needed`` (``|R_mu0r|``), ``traction_available``
    (``mu_0r R_perp0r``), ``bumper_force`` (``F_eps_f``), all N, ``traction_margin``,
    ``failures``, and the attribute ``slave_pulled`` (condition ii before the bumper).
    """
    import xarray as xr  # noqa: PLC0415

    del progress
    n = 301 if points is None else int(points)
    t = robot.sheet.park_thickness_m if thickness_m is None else float(thickness_m)
    distance = robot.master.magnet.height_m + t + robot.slave.magnet.height_m
    offsets = np.linspace(0.0, 4 * distance, n)
    res = parking_profile(
        robot,
        thickness_m=t,
        theta_rad=math.radians(theta_deg),
        offsets_m=offsets,
        magnet_model=magnet_model,
        table_spec=table_spec,
    )
    eq = res.equilibrium
    mu = robot.master.wheel_friction
    n0 = np.asarray(eq.master_wheel_normal_N)
    flags = np.asarray(eq.failures)
    var = lambda a, long: (("s",), np.asarray(a, dtype=float), {"units": "N", "long_name": long})  # noqa: E731
    return xr.Dataset(
        {
            "wheel_normal": var(n0, "master wheel normal force R_perp0r"),
            "skid_normal": var(eq.master_skid_normal_N, "master skid normal force R_perp1r"),
            "traction_needed": var(np.abs(eq.wheel_traction_N), "|R_mu0r|, traction needed"),
            "traction_available": var(mu * n0, "mu_0r R_perp0r, traction available"),
            "bumper_force": var(eq.slave_virtual_force_N, "bumper force R_hc = F_eps_f"),
            "traction_margin": (("s",), np.asarray(eq.traction_margin, float), {"units": "1"}),
            "failures": (("s",), flags),
            "ok": (("s",), flags == 0),
        },
        coords={"s": ("s", offsets, {"units": "m", "long_name": "master ahead of the slave"})},
        attrs={
            "title": f"Fig. 9 - forces while leaving the parked slave, {model_label(magnet_model)}",
            "thickness_m": t,
            "theta_deg": float(theta_deg),
            "slave_pulled": int(res.slave_pulled),
            "can_drive_away": int(res.can_drive_away),
            "magnet_model": magnet_model,
        },
    )


@styled
def plot_parking_forces(ds, ax=None):
    """Draw :func:`parking_forces`: the curves, the 0 N lower limit, slip stretches hatched."""
    from matplotlib.patches import Patch  # noqa: PLC0415

    if ax is None:
        _, ax = new_figure(width=7.4, height=6.0)
    s = ds.s.values * 1e3
    ax.plot(s, ds.wheel_normal, color="tab:blue", lw=2, label="wheel normal R⊥0r")
    ax.plot(s, ds.skid_normal, color="tab:green", lw=2, label="skid normal R⊥1r")
    ax.plot(s, ds.traction_available, color="tab:purple", lw=2, label="traction available μ0r·R⊥0r")
    ax.plot(s, ds.traction_needed, color="tab:red", lw=2, label="traction needed |Rμ0r|")
    ax.plot(s, ds.bumper_force, color="tab:brown", lw=2, ls="-.",
            label="bumper force R_hc = F_εf (< 0: friction alone holds the slave)")  # fmt: skip
    ax.axhline(0.0, color="k", ls="--", lw=1.2, label="lower limit of the curves (0 N)")
    slip = ~np.asarray(ds.ok.values, bool)
    if np.any(slip):
        lo, hi = ax.get_ylim()
        ax.fill_between(
            s, lo, hi, where=slip, facecolor="none", edgecolor="0.4", hatch="//", lw=0, step="mid"
        )
        ax.set_ylim(lo, hi)
        names = sorted({failure_label(int(f)) for f in ds.failures.values if int(f)})
        ax.plot([], [], " ")  # keeps the colour cycle; the patch below names the failure
        handles, labels = ax.get_legend_handles_labels()
        handles.append(Patch(facecolor="none", edgecolor="0.4", hatch="//"))
        labels.append("fails: " + ", ".join(names))
    else:
        handles, labels = ax.get_legend_handles_labels()
    ax.legend(
        handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False
    )
    pulled = "yes" if int(ds.attrs["slave_pulled"]) else "NO"
    free = "yes" if int(ds.attrs["can_drive_away"]) else "NO"
    t_mm = float(ds.attrs["thickness_m"]) * 1e3
    ax.set_xlabel(f"master ahead of the parked slave, s (mm); t_park = {t_mm:g} mm")
    ax.set_ylabel("force (N)")
    ax.set_title(
        ds.attrs["title"].replace(", model", "\nmodel")
        + f"; drives away: {free}; slave pulled before the bumper: {pulled}"
    )
    ax.grid(alpha=0.3)
    return ax
