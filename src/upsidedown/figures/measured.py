"""Measured points beside the model: one figure per measurement file.

Each figure has two panels: the measurement in its own axes (force against face gap for a
pull measurement, break-free gap against master mass for Experiment 1, slip angle against
sheet thickness for Experiment 2 and the straight sheet) with the model's values at the
measured points, and measured against model with the line of equality. With a calibration
the model is drawn before (dashed) and after (solid) the fit.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .style import FIGURE_FORMATS, model_label, new_figure, save_figure, styled

__all__ = ["plot_measurements", "plot_parity", "save_measurement_figure"]

#: (x input, x label, x scale, y label, y scale) per kind.
_AXES = {
    "pair_force": ("face_gap_m", "face gap (mm)", 1e3, "force (N)", 1.0),
    "break_free": ("master_mass_kg", "master mass (kg)", 1.0, "break-free gap t_min (mm)", 1e3),
    "slip_bend": ("t_m", "sheet thickness t (mm)", 1e3, "slip angle θ_slip (°)", 180 / np.pi),
    "slip_flat": ("t_m", "sheet thickness t (mm)", 1e3, "slip angle θ_slip (°)", 180 / np.pi),
}


def _log_axis(axis, values) -> None:
    """A log axis with plain tick labels at 1, 2, 5 x 10^k within the data's range."""
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator  # noqa: PLC0415

    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values) & (values > 0)]
    lo, hi = float(values.min()), float(values.max())
    ticks = [
        m * 10.0**k
        for k in range(int(np.floor(np.log10(lo))) - 1, int(np.ceil(np.log10(hi))) + 1)
        for m in (1, 2, 5)
        if lo / 1.5 <= m * 10.0**k <= hi * 1.5
    ]
    axis.set_major_locator(FixedLocator(ticks))
    axis.set_major_formatter(lambda v, _pos: f"{v:g}")
    axis.set_minor_locator(NullLocator())
    axis.set_minor_formatter(NullFormatter())


def _groups(errors) -> list[tuple[str, np.ndarray]]:
    """Points drawn as one line: per master mass on Experiment 2, else all together."""
    data = errors.data
    mass = data.inputs.get("master_mass_kg")
    if data.kind.name in ("slip_bend", "slip_flat") and mass is not None:
        return [(f"{m:g} kg", np.flatnonzero(mass == m)) for m in np.unique(mass)]
    return [("", np.arange(data.n))]


def plot_measurements(before, after=None, ax=None, labels=None):
    """The file's points (markers) and the model (lines) in the measurement's own axes.

    Parameters
    ----------
    before : DatasetErrors - the model at the design's values (or the only model shown).
    after : DatasetErrors, optional - the model after a calibration (or another magnet
        model).
    ax : Matplotlib axes, optional.
    labels : the two lines' names (default "before fit", "after fit").
    """
    if ax is None:
        _, ax = new_figure()
    data = before.data
    key, xlabel, xs, ylabel, ys = _AXES[data.kind.name]
    x_all = data.inputs[key] * xs
    from matplotlib.lines import Line2D  # noqa: PLC0415

    groups = _groups(before)
    first, second = labels or ("before fit", "after fit")
    shown = [(before, "--", first), (after, "-", second)]
    if after is None:
        shown = [(before, "-", model_label(before.magnet_model))]
    for k, (label, idx) in enumerate(groups):
        color = f"C{k % 10}"
        order = idx[np.argsort(x_all[idx])]
        ax.plot(x_all[order], data.measured[order] * ys, "o", color=color, label=label or None)
        for errors, style, _ in shown:
            ax.plot(x_all[order], errors.model[order] * ys, style, color=color)
    handles, _ = ax.get_legend_handles_labels()
    handles = [h for h in handles if h.get_label() and not h.get_label().startswith("_")]
    handles.append(Line2D([], [], color="k", marker="o", ls="none", label="measured"))
    for _, style, what in shown:
        handles.append(Line2D([], [], color="k", ls=style, label=what))
    ax.legend(handles=handles, fontsize=8)
    if data.kind.name == "pair_force":
        ax.set_xscale("log")
        ax.set_yscale("log")
        _log_axis(ax.xaxis, x_all)
        _log_axis(ax.yaxis, data.measured)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{Path(data.file).name}: {data.kind.description}")
    ax.grid(True, alpha=0.3)
    return ax


def plot_parity(series: Sequence, ax=None, labels: Sequence[str] | None = None):
    """Measured against model, with the line of equality (one marker series per entry)."""
    if ax is None:
        _, ax = new_figure()
    data = series[0].data
    _, _, _, ylabel, ys = _AXES[data.kind.name]
    values = [data.measured * ys]
    for k, errors in enumerate(series):
        label = labels[k] if labels else model_label(errors.magnet_model)
        marker = "o" if k == len(series) - 1 else "x"
        ax.plot(data.measured * ys, errors.model * ys, marker, label=label)
        values.append(errors.model * ys)
    finite = np.concatenate(values)
    finite = finite[np.isfinite(finite)]
    lo, hi = float(finite.min()), float(finite.max())
    if data.kind.name == "pair_force":
        ax.set_xscale("log")
        ax.set_yscale("log")
        _log_axis(ax.xaxis, finite)
        _log_axis(ax.yaxis, finite)
    ax.plot([lo, hi], [lo, hi], "k-", lw=0.8, label="model = measured")
    ax.set_xlabel(f"measured {ylabel}")
    ax.set_ylabel(f"model {ylabel}")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    return ax


@styled
def save_measurement_figure(
    base: Path, before, after=None, labels=None, formats=FIGURE_FORMATS
) -> dict[str, Path]:
    """Both panels for one file, saved as ``base.png`` and ``base.svg`` (the ``formats``).

    ``labels`` name ``before`` and ``after`` (default "before fit", "after fit"; two magnet
    models: their names)."""
    fig, (left, right) = new_figure(ncols=2, width=11.0, height=4.5)
    plot_measurements(before, after, ax=left, labels=labels)
    if after is None:
        plot_parity([before], ax=right)
    else:
        plot_parity([before, after], ax=right, labels=list(labels or ("before fit", "after fit")))
    return save_figure(fig, base, formats)
