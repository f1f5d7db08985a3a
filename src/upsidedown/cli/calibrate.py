"""Commands: validate, calibrate. No physics here: see :mod:`upsidedown.calibration`."""

from __future__ import annotations

import contextlib
from pathlib import Path

import typer

from ..design import Robot
from ..quantities import FIT_PARAMETERS
from . import app
from .common import (
    UserError,
    check_magnet_model,
    console,
    emit_json,
    new_table,
    output,
    robot_from,
    settings,
    shown,
)
from .exits import ExitCode
from .options import DesignOption, ForceOption, JsonOption, MagnetModelOption, out_option

__all__ = ["validate", "calibrate", "example_data", "experiment_with_measurements"]

FilesArgument = typer.Argument(
    ..., help="measurement files (CSV, SI units; the kind is told by the columns)"
)


def measurement_files(ctx: typer.Context, given: list[Path] | None, option: str) -> list[Path]:
    """The files of ``--measurements A B C`` (also repeated: ``--measurements A
    --measurements B``): the option takes the first, the command's extra arguments the rest.
    Extra arguments without the option are refused, as any unexpected argument."""
    extra = [Path(a) for a in ctx.args]
    if extra and not given:
        raise UserError(f"unexpected argument(s): {' '.join(ctx.args)}")
    return [*(given or []), *extra]


def read_files(files: list[Path], robot: Robot):
    """The measurement files read and checked, also against ``robot`` (a bend it does not
    fit); bad input is a :class:`UserError` (exit 2)."""
    if not files:  # SciPy's statistics (the calibration package) only when there are some
        return []
    from ..calibration import MeasurementError, check_fits_design, read_measurements

    try:
        datasets = [read_measurements(f) for f in files]
        for data in datasets:
            check_fits_design(robot, data)
    except MeasurementError as err:
        raise UserError(str(err)) from None
    return datasets


def _magnet_models(robot, name: str, allow_both: bool) -> tuple[str, ...]:
    if allow_both and name == "both":
        return (check_magnet_model(robot, "dipole"), check_magnet_model(robot, "finite"))
    if name == "both":
        raise UserError("--magnet-model: 'both' is for validate; calibrate fits one model")
    return (check_magnet_model(robot, name),)


def _fmt(value: float | None, digits: str = ".3g") -> str:
    return "-" if value is None else format(value, digits)


def _error_text(value: float | None, unit: str) -> str:
    if value is None:
        return "-"
    return f"{value * 100:+.1f} %" if unit == "relative" else f"{value:+.2f}°"


def _abs_error_text(value: float | None, unit: str) -> str:
    if value is None:
        return "-"
    return f"{value * 100:.1f} %" if unit == "relative" else f"{value:.2f}°"


def validation_line(d: dict) -> str:
    """One line of a file's errors (a validation's dataset summary), for the terminal."""
    unit = d["error_unit"]
    mean, largest = (_abs_error_text(d[k], unit) for k in ("mean_abs_error", "max_abs_error"))
    text = (
        f"{shown(d['file'])} ({d['kind']}, {d['magnet_model']} magnets): mean |error| {mean}, "
        f"max {largest}"
    )
    if unit == "deg" and d["paper_mean_abs_error"] is not None:
        text += f", Eq. 21 mean |error| {d['paper_mean_abs_error'] * 100:.1f} %"
    return text


#: What ``experiment park|slip --measurements`` compares: the kind and its columns.
_EXPERIMENT_KINDS = {"park": "break_free", "slip": "slip_bend"}


def experiment_with_measurements(
    ctx: typer.Context, robot, given: list[Path] | None, experiment: str, magnet_model: str,
    json_out: bool,
) -> bool:  # fmt: skip
    """``experiment park|slip --measurements``: compare and return True, or False without
    measurement files (the command then shows the model alone)."""
    files = measurement_files(ctx, given, "--measurements")
    if not files:
        return False
    model = check_magnet_model(robot, magnet_model)
    experiment_comparison(robot, files, experiment, model, settings(ctx).table_spec, json_out)
    return True


def experiment_comparison(
    robot, files: list[Path], experiment: str, magnet_model: str, table_spec, json_out: bool
) -> None:
    """``experiment park|slip --measurements``: measured, model and error side by side, with
    the paper's metric (the relative error of t_min; Eq. 21 for slip angles)."""
    from ..calibration import KINDS
    from ..calibration import validate as run_validate

    kind = _EXPERIMENT_KINDS[experiment]
    datasets = read_files(files, robot)
    for data in datasets:
        if data.kind.name != kind:
            raise UserError(
                f"{data.file}: a {data.kind.name} file; experiment {experiment} compares "
                f"{kind} measurements (columns {', '.join(KINDS[kind].required)})"
            )
    result = run_validate(robot, datasets, [magnet_model], table_spec=table_spec).to_dict()
    if json_out:
        emit_json({"master_wheel_friction": robot.master.wheel_friction, **result})
        return
    mu = robot.master.wheel_friction
    out = console()
    for summary in result["datasets"]:
        points = [p for p in result["points"] if p["file"] == summary["file"]]
        if experiment == "park":
            title = f"Experiment 1: break-free thickness, measured ({summary['file']}) and model"
            cols = ("master mass (kg)", "measured t_min (mm)", "model t_min (mm)", "error",
                    "measured t/mu_0r (mm)", "model t/mu_0r (mm)")  # fmt: skip
        else:
            title = f"Experiment 2: slip angle on the bend, measured ({summary['file']}) and model"
            cols = ("master mass (kg)", "t (mm)", "rho (m)", "measured theta (deg)",
                    "model theta (deg)", "error", "Eq. 21")  # fmt: skip
        table = new_table(title=f"{title}, {magnet_model} magnets")
        for col in cols:
            table.add_column(col, justify="right")
        for p in points:
            model = p["model"]
            if experiment == "park":
                table.add_row(
                    f"{p['master_mass_kg']:g}", f"{p['measured'] * 1e3:.3f}",
                    "-" if model is None else f"{model * 1e3:.3f}",
                    _error_text(p["error"], "relative"), f"{p['measured'] / mu * 1e3:.3f}",
                    "-" if model is None else f"{model / mu * 1e3:.3f}",
                )  # fmt: skip
            else:
                table.add_row(
                    f"{p['master_mass_kg']:g}", f"{p['t_m'] * 1e3:g}", f"{p['rho_m']:g}",
                    f"{p['measured']:+.2f}", "-" if model is None else f"{model:+.2f}",
                    _error_text(p["error"], "deg"),
                    "-" if p["paper_error"] is None else f"{p['paper_error'] * 100:+.1f} %",
                )  # fmt: skip
        out.print(table)
        for p in points:
            if p["note"]:
                out.print(f"  note: line {p['line']}: {p['note']}")
        paper, signed = summary["paper_mean_abs_error"], summary["paper_mean_error"]
        what = "relative error of t_min" if experiment == "park" else "Eq. 21 error"
        out.print(
            f"paper's metric ({what}): mean |error| "
            + ("-" if paper is None else f"{paper * 100:.1f} %")
            + ("" if signed is None else f", mean {signed * 100:+.1f} %")
            + ("; the paper reports 0.5-14 %" if experiment == "park" else "; the paper: 5 %")
        )


def _summary_table(rows: list[dict], title: str):
    table = new_table(title=title)
    for col in ("file", "kind", "magnet model", "n", "mean |error|", "max |error|", "rms error"):
        table.add_column(col, justify="left" if col in ("file", "kind") else "right")
    angles = any(r["error_unit"] == "deg" for r in rows)
    if angles:  # for forces and gaps the paper's metric is the relative error itself
        table.add_column("Eq. 21, mean |error|", justify="right")
    for r in rows:
        unit = r["error_unit"]
        paper = r["paper_mean_abs_error"]
        cells = [
            r["file"],
            r["kind"],
            r["magnet_model"],
            str(r["n"])
            + (f" ({r['n_without_model']} without model)" if r["n_without_model"] else ""),
            _abs_error_text(r["mean_abs_error"], unit),
            _abs_error_text(r["max_abs_error"], unit),
            _abs_error_text(r["rms_error"], unit),
        ]
        if angles:
            cells.append("-" if paper is None or unit != "deg" else f"{paper * 100:.1f} %")
        table.add_row(*cells)
    return table


_UNITS = {"pair_force": "N", "break_free": "mm", "slip_bend": "°", "slip_flat": "°"}
_SCALE = {"pair_force": 1.0, "break_free": 1e3, "slip_bend": 1.0, "slip_flat": 1.0}
_INPUTS = {
    "pair_force": (("face_gap_m", "gap (mm)", 1e3), ("lateral_offset_m", "offset (mm)", 1e3)),
    "break_free": (("master_mass_kg", "master (kg)", 1.0),),
    "slip_bend": (
        ("master_mass_kg", "master (kg)", 1.0),
        ("t_m", "t (mm)", 1e3),
        ("rho_m", "rho (m)", 1.0),
    ),
    "slip_flat": (("master_mass_kg", "master (kg)", 1.0), ("t_m", "t (mm)", 1e3)),
}


def _points_table(file: str, kind: str, unit: str, columns: dict[str, list[dict]]):
    """Measured and model side by side, one column pair per model (or before/after)."""
    table = new_table(title=f"{file} ({kind})")
    table.add_column("line", justify="right")
    first = next(iter(columns.values()))
    inputs = [
        (k, label, s)
        for k, label, s in _INPUTS[kind]
        if k in first[0] and (k != "lateral_offset_m" or any(p[k] != 0 for p in first))
    ]
    for _, label, _ in inputs:
        table.add_column(label, justify="right")
    q, scale = _UNITS[kind], _SCALE[kind]
    table.add_column(f"measured ({q})", justify="right")
    for name in columns:
        table.add_column(f"{name} ({q})", justify="right")
        table.add_column("error", justify="right")
    notes = []
    for i, p in enumerate(first):
        cells = [str(p["line"])] + [f"{p[k] * s:g}" for k, _, s in inputs]
        cells.append(f"{p['measured'] * scale:.4g}")
        for name, points in columns.items():
            point = points[i]
            cells.append("-" if point["model"] is None else f"{point['model'] * scale:.4g}")
            cells.append(_error_text(point["error"], unit))
            if point.get("note"):
                notes.append(f"line {p['line']} ({name}): {point['note']}")
        table.add_row(*cells)
    return table, notes


def _print_validation(result: dict, models: tuple[str, ...]) -> None:
    out = console()
    for summary in result["datasets"]:
        if summary["magnet_model"] != models[0]:
            continue
        file = summary["file"]
        columns = {
            f"model, {m}": [
                p for p in result["points"] if p["file"] == file and p["magnet_model"] == m
            ]
            for m in models
        }
        table, notes = _points_table(file, summary["kind"], summary["error_unit"], columns)
        out.print(table)
        for note in notes:
            out.print(f"  note: {note}")
    out.print(_summary_table(result["datasets"], "model against measurement"))
    out.print(
        "errors: relative for forces and gaps, degrees for angles; the paper's metric is the "
        "relative error of the break-free gap (Experiment 1) and Eq. 21, "
        "(theta_model - theta_measured)/(pi/2), for slip angles (Experiment 2)"
    )


@app.command()
def validate(
    ctx: typer.Context,
    files: list[Path] = FilesArgument,
    design: Path = DesignOption,
    magnet_model: str = typer.Option(
        "dipole", "--magnet-model", help="dipole, finite (Magpylib) or both side by side"
    ),
    json_out: bool = JsonOption,
) -> None:
    """The model against measurements: point by point and per file (mean and max error)."""
    from ..calibration import validate as run_validate

    robot = robot_from(design)
    models = _magnet_models(robot, magnet_model, allow_both=True)
    datasets = read_files(files, robot)
    try:
        result = run_validate(
            robot, datasets, models, table_spec=settings(ctx).table_spec
        ).to_dict()
    except ValueError as err:
        raise UserError(str(err)) from None
    if json_out:
        emit_json(result)
    else:
        _print_validation(result, models)


def _print_calibration(result: dict, files: list[str]) -> None:
    out = console()
    table = new_table(
        title=f"calibrated from {', '.join(files)} ({result['magnet_model']} magnets)"
    )
    for col in ("parameter", "symbol", "initial", "fitted", "std. error", "95 % interval", "unit"):
        table.add_column(col, justify="left" if col in ("parameter", "symbol") else "right")
    for name, p in result["parameters"].items():
        ci = p["ci95"]
        table.add_row(
            name,
            p["symbol"],
            f"{p['initial']:.5g}",
            f"{p['value']:.5g}",
            _fmt(p["stderr"], ".2g"),
            "-" if ci is None else f"[{ci[0]:.5g}, {ci[1]:.5g}]",
            "" if p["unit"] == "1" else p["unit"],
        )
    out.print(table)
    names = list(result["parameters"])
    corr = result["correlation"]
    if len(names) > 1 and corr is not None:
        out.print(
            "correlations: "
            + "; ".join(
                f"{names[i]} / {names[j]}: {_fmt(corr[i][j], '+.3f')}"
                for i in range(len(names))
                for j in range(i + 1, len(names))
            )
        )
    errors = new_table(title="error before and after the fit")
    for col in ("file", "kind", "n", "rms before", "rms after", "max after"):
        errors.add_column(col, justify="left" if col in ("file", "kind") else "right")
    for d in result["datasets"]:
        unit = d["error_unit"]
        errors.add_row(
            d["file"],
            d["kind"],
            str(d["n"]),
            _abs_error_text(d["rms_error_before"], unit),
            _abs_error_text(d["rms_error_after"], unit),
            _abs_error_text(d["max_abs_error_after"], unit),
        )
    out.print(errors)
    if result["converged"]:
        out.print(f"[green]converged[/] after {result['evaluations']} model evaluations")
    else:
        out.print(f"[red]did not converge[/]: {result['message']}")


@app.command()
def calibrate(
    ctx: typer.Context,
    files: list[Path] = FilesArgument,
    fit: list[str] = typer.Option(
        ...,
        "--fit",
        help="a parameter to fit (repeat for more): " + ", ".join(FIT_PARAMETERS),
    ),
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    write: Path = typer.Option(None, "--write", help="write the calibrated design here (TOML)"),
    out: Path = out_option(None, "folder for calib.json, points.csv and the figures"),
    force: bool = ForceOption,
    max_evaluations: int = typer.Option(
        None,
        "--max-evaluations",
        help="budget of least-squares iterations (default 50 per parameter)",
    ),
    json_out: bool = JsonOption,
) -> None:
    """Fit named parameters to measurements (bounded least squares): values, standard
    errors, 95 % intervals, correlations, and the error before and after.

    Exit 0 when the fit converges, 3 when it does not (its results are written all the same),
    2 on bad input."""
    from ..calibration import UnknownParameterError
    from ..calibration import calibrate as run_calibrate
    from ..calibration.design_file import write_calibrated_design
    from ..calibration.output import write_calibration_folder

    robot = robot_from(design)
    (model,) = _magnet_models(robot, magnet_model, allow_both=False)
    if max_evaluations is not None and not 1 <= max_evaluations <= 100_000:
        raise UserError(f"--max-evaluations: must be between 1 and 100000, got {max_evaluations}")
    datasets = read_files(files, robot)
    names = [n.strip() for item in fit for n in item.split(",") if n.strip()]
    shown = [str(f) for f in files]
    with contextlib.ExitStack() as claims:  # both outputs refused here, before the fit
        design_file = write and claims.enter_context(
            output(write, "file", force=force, option="--write")
        )
        folder = out and claims.enter_context(output(out, "folder", force=force))
        try:
            calibration = run_calibrate(
                robot,
                datasets,
                names,
                model,
                max_evaluations=max_evaluations,
                table_spec=settings(ctx).table_spec,
            )
        except UnknownParameterError as err:
            raise UserError(f"--fit: {err}") from None
        except ValueError as err:
            raise UserError(str(err)) from None
        result = calibration.to_dict()
        if folder:
            write_calibration_folder(folder.temp, robot, calibration, result, shown)
        if design_file:
            write_calibrated_design(design_file.temp, robot, calibration, shown)
    if json_out:
        emit_json(result)
    else:
        _print_calibration(result, shown)
        for text in result["warnings"]:
            typer.echo(f"warning: {text}", err=True)
        if write is not None:
            console().print(f"calibrated design written to {write}")
        if out is not None:
            console().print(f"calibration written to {out} (calib.json, points.csv, figures)")
    if not calibration.converged:
        raise typer.Exit(ExitCode.FAILS)


#: The files ``example-data`` writes (shipped in ``upsidedown/data``).
EXAMPLE_DATA = (
    "warmt_pull.csv",
    "warmt_magnets.toml",
    "example_pull.csv",
    "example_exp1.csv",
    "example_exp2.csv",
)


@app.command("example-data")
def example_data(
    folder: Path = typer.Argument(
        Path("."), help="folder to write the files into", file_okay=False
    ),
    force: bool = ForceOption,
) -> None:
    """Write the shipped measurement files to a folder: real pull measurements of two NdFeB
    magnets (WarmT, with their design) and SYNTHETIC measurements of the prototype.

    The folder may hold other files: each of the five is its own output (refused if it
    exists, unless --force), all claimed before any is written and moved into place together.
    """
    from ..calibration.examples import data_path

    with contextlib.ExitStack() as claims:
        written = [
            (name, claims.enter_context(output(folder / name, "file", force=force, option=None)))
            for name in EXAMPLE_DATA
        ]
        for name, claim in written:
            claim.temp.write_text(data_path(name).read_text(encoding="utf-8"), encoding="utf-8")
    typer.echo(
        f"wrote {', '.join(EXAMPLE_DATA)} to {folder} (warmt_*: real measurements; "
        "example_*: synthetic, generated by the model)"
    )
