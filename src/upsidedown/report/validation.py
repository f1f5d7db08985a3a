"""The report's Validation section: the model against the user's measurements.

:func:`validation_for_run` (for ``upsidedown run --measurements``) reads the measurement files,
compares the model with them (:func:`upsidedown.calibration.validate`; both magnet models when
the report compares them), writes the figures and data files, and returns the section's
builder. The section shows:

* the fitted values with their 95 % intervals when the design came from ``calibrate``
  (its header names them, :func:`upsidedown.calibration.design_file.read_fitted`);
* the error table: per file and magnet model the mean, largest and rms error, and the paper's
  own metrics (the relative error of the break-free thickness, Eq. 21 for slip angles);
* the measured points on Fig. 16 (Experiment 1) and Fig. 17 (Experiment 2) beside the model,
  and measured against model for every file.
"""

from __future__ import annotations

import csv
import os
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..design import Robot
from ..io import atomic_write, write_json
from .analyses import compares_magnet_models
from .context import FIGURES_DIR, ReportContext, e, fmt_value, html_table

__all__ = ["validation_for_run", "validation_section", "VALIDATION_FILES"]

#: The data files the section writes (under the report folder).
VALIDATION_FILES = {"summary": "validation.json", "points": "validation_points.csv"}

_PAPER_MASSES_KG = (0.2, 0.4, 0.6, 1.2)


def _fig16(robot, errors, magnet_model, table_spec, folder: Path, formats) -> Path | None:
    from ..figures.experiments import experiment1, plot_experiment1  # noqa: PLC0415
    from ..figures.style import new_figure, save_figure  # noqa: PLC0415

    files = [x for x in errors if x.data.kind.name == "break_free"]
    if not files:
        return None
    masses = sorted({*_PAPER_MASSES_KG, *(float(m) for x in files for m in _mass(x))})
    ds = experiment1(robot, masses_kg=masses, magnet_model=magnet_model, table_spec=table_spec)
    measured = [
        {"label": Path(x.data.file).name, "master_mass_kg": _mass(x), "t_min_m": x.data.measured}
        for x in files
    ]
    fig, ax = new_figure(width=7.0, height=5.0)
    plot_experiment1(ds, ax=ax, measured=measured)
    return save_figure(fig, folder / "fig16-measured", formats)["png"]


def _fig17(robot, errors, magnet_model, table_spec, folder: Path, formats) -> Path | None:
    from ..figures.experiments import experiment2, plot_experiment2  # noqa: PLC0415
    from ..figures.style import new_figure, save_figure  # noqa: PLC0415

    files = [x for x in errors if x.data.kind.name == "slip_bend"]
    if not files:
        return None
    rhos = Counter(float(r) for x in files for r in x.data.inputs["rho_m"])
    rho = rhos.most_common(1)[0][0]  # the model's bend: the one most points were taken on
    masses = sorted({float(m) for x in files for m in x.data.inputs["master_mass_kg"]})
    ts = sorted({float(t) for x in files for t in x.data.inputs["t_m"]})
    ds = experiment2(
        robot, masses_kg=masses, thicknesses_m=ts, radius_m=rho, magnet_model=magnet_model,
        table_spec=table_spec,
    )  # fmt: skip
    measured = []
    for x in files:
        on = x.data.inputs["rho_m"] == rho
        measured.append(
            {
                "label": Path(x.data.file).name + ("" if on.all() else f" (ρ = {rho:g} m only)"),
                "master_mass_kg": x.data.inputs["master_mass_kg"][on],
                "t_m": x.data.inputs["t_m"][on],
                "theta_slip_deg": np.degrees(x.data.measured[on]),
            }
        )
    fig, ax = new_figure(width=7.0, height=5.2)
    plot_experiment2(ds, ax=ax, measured=measured)
    return save_figure(fig, folder / "fig17-measured", formats)["png"]


def _mass(errors) -> np.ndarray:
    mass = errors.data.inputs.get("master_mass_kg")
    return np.asarray(mass if mass is not None else [], dtype=float)


def _write_points(validation, path: Path) -> None:
    with atomic_write(path) as fh:
        writer = csv.writer(fh)
        writer.writerow(["file", "line", "magnet_model", "measured", "model", "error", "note"])
        for p in validation.to_dict()["points"]:
            writer.writerow(
                [
                    p["file"],
                    p["line"],
                    p["magnet_model"],
                    p["measured"],
                    "" if p["model"] is None else p["model"],
                    "" if p["error"] is None else p["error"],
                    p["note"],
                ]
            )


def validation_for_run(
    robot: Robot,
    datasets: Sequence,
    out_dir: str | os.PathLike,
    magnet_model: str = "dipole",
    table_spec=None,
    design_path: str | os.PathLike | None = None,
    svg: bool = False,
) -> dict:
    """For ``upsidedown run --measurements``: validate the measurement files ``datasets``
    (:func:`upsidedown.calibration.read_measurements`), write the figures (PNG; with ``svg``,
    SVG too) and data files into ``out_dir``, and return the JSON-ready ``summary`` and the
    report's ``section`` builder (for :func:`upsidedown.report.with_section`).
    """
    formats = ("png", "svg") if svg else ("png",)
    from ..calibration import validate  # noqa: PLC0415
    from ..calibration.design_file import read_fitted  # noqa: PLC0415
    from ..figures.measured import save_measurement_figure  # noqa: PLC0415
    from ..figures.style import model_label  # noqa: PLC0415

    models = ["dipole", "finite"] if compares_magnet_models(robot, magnet_model) else []
    models = list(dict.fromkeys([magnet_model, *models]))
    result = validate(robot, datasets, models, table_spec=table_spec)
    out = Path(out_dir)
    folder = out / FIGURES_DIR
    folder.mkdir(parents=True, exist_ok=True)
    main = [x for x in result.datasets if x.magnet_model == magnet_model]
    figures: list[tuple[Path, str]] = []
    for make, caption in (
        (_fig16, "Fig. 16 (Experiment 1) with the measured break-free gaps"),
        (_fig17, "Fig. 17 (Experiment 2) with the measured slip angles"),
    ):
        path = make(robot, main, magnet_model, table_spec, folder, formats)
        if path is not None:
            figures.append((path, caption))
    taken: set[str] = set()
    for k, errors in enumerate(main):
        stem = Path(errors.data.file).stem or f"measurements-{k}"
        name = stem if stem not in taken else f"{stem}-{k}"
        taken.add(name)
        compared = [x for x in result.datasets if x.data is errors.data][:2]
        labels = [model_label(x.magnet_model) for x in compared] if len(compared) == 2 else None
        path = save_measurement_figure(
            folder / f"{name}-measured", *compared, labels=labels, formats=formats
        )
        path = path["png"]
        figures.append((path, f"{errors.data.file}: measured against the model"))
    fitted = read_fitted(design_path) if design_path is not None else []
    summary = {**result.to_dict(), "fitted": fitted, "magnet_models": models}
    write_json(summary, out / VALIDATION_FILES["summary"])
    _write_points(result, out / VALIDATION_FILES["points"])

    def section(ctx: ReportContext) -> str:
        for label, key in (("validation (JSON)", "summary"), ("measured points (CSV)", "points")):
            ctx.add_data_file(ctx.out_dir / VALIDATION_FILES[key], label)
        return validation_section(ctx, summary, figures)

    return {"summary": summary, "section": section, "validation": result}


def _error(value, unit: str) -> str:
    if value is None:
        return "—"
    return f"{value * 100:.1f} %" if unit == "relative" else f"{value:.2f}°"


def validation_section(ctx: ReportContext, summary: dict, figures) -> str:
    """The section's HTML: fitted values, the error table and the figures."""
    parts = ["<h2>Validation: the model against measurements</h2>"]
    files = sorted({d["file"] for d in summary["datasets"]})
    parts.append(
        "<p>Measurement files: "
        + ", ".join(f"<code>{e(f)}</code>" for f in files)
        + ". Errors are relative for forces and gaps, (model − measured)/measured, and in "
        "degrees for angles; the paper's own metrics are the relative error of the "
        "break-free thickness (Experiment 1) and Eq. 21, (ϑ<sub>num</sub> − "
        "ϑ<sub>exp</sub>)/(π/2), for slip angles (Experiment 2).</p>"
    )
    if summary["fitted"]:
        rows = [
            [
                e(f["name"]),
                f"{f['value']:.6g}",
                f"{f['stderr']:.2g}",
                f"{f['ci95'][0]:.6g} to {f['ci95'][1]:.6g}",
                e(f["unit"]),
            ]
            for f in summary["fitted"]
        ]
        parts.append(
            "<h3>Calibrated values of this design</h3>"
            + html_table(["parameter", "value", "std. error", "95 % interval", "unit"], rows)
        )
    rows = []
    for d in summary["datasets"]:
        unit = d["error_unit"]
        paper = d["paper_mean_abs_error"]
        rows.append(
            [
                e(d["file"]),
                e(d["kind"]),
                e(d["magnet_model"]),
                str(d["n"]),
                _error(d["mean_abs_error"], unit),
                _error(d["max_abs_error"], unit),
                _error(d["rms_error"], unit),
                _error(d["mean_error"], unit),
                "—" if paper is None else f"{paper * 100:.1f} %",
                fmt_value(d["n_without_model"]),
            ]
        )
    parts.append(
        "<h3>Errors per file</h3>"
        + html_table(
            [
                "file",
                "kind",
                "magnets",
                "n",
                "mean |error|",
                "max |error|",
                "rms",
                "mean (bias)",
                "paper's metric, mean |error|",
                "points without a model value",
            ],
            rows,
            "numbers",
        )  # fmt: skip
    )
    for path, caption in figures:
        rel = Path(os.path.relpath(path, ctx.out_dir)).as_posix()
        parts.append(
            f'<figure><a href="{e(rel)}"><img src="{e(rel)}" alt="{e(caption)}" '
            f'loading="eager"></a><figcaption>{e(caption)}.</figcaption></figure>'
        )
    return "\n".join(parts)
