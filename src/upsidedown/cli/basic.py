"""Commands: init, point, experiment park, run."""

from __future__ import annotations

from pathlib import Path

import typer

from .. import analysis
from ..io import DesignError, write_design, write_json
from ..quantities import OUTPUTS, POINT_KEYS
from . import app, experiment_app
from .common import (
    UserError,
    check_magnet_model,
    console,
    emit_json,
    magnet_model_name,
    new_table,
    output,
    refuse_impossible,
    robot_from,
    settings,
    shown,
)
from .figures import POINTS_HELP, check_figure_points
from .options import (
    DesignOption,
    FaceOption,
    ForceOption,
    GammaOption,
    HeadingOption,
    JsonOption,
    MagnetModelOption,
    ParkOffsetOption,
    SurfaceOption,
    ThetaOption,
    ThicknessOption,
    TravelOption,
    out_option,
    point_options,
    rho_option,
)

__all__ = ["init", "point", "experiment_park", "run", "run_analyses"]


@app.command()
def init(
    file: Path = typer.Argument(..., help="where to write the design (TOML)"),
    force: bool = ForceOption,
) -> None:
    """Write the built-in prototype design as a commented TOML file to edit."""
    from ..design import prototype

    with output(file, "file", force=force, option=None) as claim:
        write_design(prototype(), claim.temp)
    typer.echo(f"wrote the prototype design to {file}")


def print_point(result: dict, title: str) -> None:
    """A readable table of one operating point."""
    table = new_table(title=title, show_header=True)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key in POINT_KEYS:
        quantity = OUTPUTS[key]
        if not quantity.label:  # not one of the table's rows
            continue
        value = result.get(key)
        if value is None and key == "slave_angle_rad":
            continue
        shown = "undefined" if value is None else f"{value * quantity.display_scale:.4g}"
        if key in result.get("pressed_by_the_slot", ()):
            shown += " (slot)"
        table.add_row(quantity.label, shown, quantity.shown_unit)
    out = console()
    out.print(table)
    for note in result.get("notes", ()):
        out.print(f"(slot): {note}")
    if result["ok"]:
        out.print("[bold green]works[/]: every operating condition holds")
    else:
        out.print("[bold red]fails[/]:")
        for name, text in zip(result["failures"], result["explanations"], strict=True):
            out.print(f"  - {name}: {text}")


@app.command()
def point(
    ctx: typer.Context,
    t: str = ThicknessOption,
    theta: str = ThetaOption,
    surface: str = SurfaceOption,
    rho: str = rho_option(),
    face: str = FaceOption,
    gamma: str = GammaOption,
    travel: str = TravelOption,
    park_offset: str = ParkOffsetOption,
    heading: str = HeadingOption,
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
) -> None:
    """Solve one operating point: slave equilibrium, master contact forces, conditions."""
    robot = robot_from(design)
    options = point_options(
        robot, t, theta, surface, rho, face, gamma, travel, park_offset, heading
    )
    if "heading_rad" in options:
        _heading_point(robot, options, magnet_model_name(magnet_model), json_out)
        return
    models = dict(magnet_model=magnet_model_name(magnet_model), table_spec=settings(ctx).table_spec)
    try:
        config = analysis.configuration(robot, **options)
        refuse_impossible(analysis.geometry_limit(robot, config, **models))
        result = analysis.operating_point(robot, **options, **models).to_dict()
    except (ValueError, DesignError) as err:
        raise UserError(str(err)) from None
    if json_out:
        emit_json(result)
    else:
        inputs = result["inputs"]
        title = ", ".join(
            f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in inputs.items()
        )
        print_point(result, title)


def _heading_point(robot, options: dict, magnet_model: str, json_out: bool) -> None:
    """``point --heading``: the three-dimensional model's point, printed or as JSON."""
    from ..quantities import HEADING_POINT_KEYS  # noqa: PLC0415
    from ..spatial import heading_point  # noqa: PLC0415

    if magnet_model != "dipole":
        raise UserError(
            "--heading: the three-dimensional model uses point dipoles (--magnet-model dipole)"
        )
    try:
        result = heading_point(
            robot, options["theta_rad"], options["heading_rad"], options["thickness_m"]
        )
    except (ValueError, DesignError) as err:
        raise UserError(str(err)) from None
    if json_out:
        emit_json(result)
        return
    inputs = result["inputs"]
    title = ", ".join(
        f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in inputs.items()
    )
    table = new_table(title="across the track (three-dimensional model)", show_header=True)
    for column, justify in (("quantity", "left"), ("value", "right"), ("unit", "left")):
        table.add_column(column, justify=justify)
    for key in HEADING_POINT_KEYS:
        quantity, value = OUTPUTS[key], result["lateral"].get(key)
        shown_value = "undefined" if value is None else f"{value * quantity.display_scale:.4g}"
        table.add_row(quantity.label or quantity.long_name, shown_value, quantity.shown_unit)
    console().print(table)
    models = result["models"]
    console().print(f"traction margin: {models['side_split']}; {models['slave']}")
    print_point(result, title)


@experiment_app.command("park", context_settings={"allow_extra_args": True})
def experiment_park(
    ctx: typer.Context,
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
    measurements: list[Path] = typer.Option(
        None,
        "--measurements",
        help="break_free measurement files (CSV): measured, model and error side by side",
        dir_okay=False,
    ),
) -> None:
    """Experiment 1: minimum parking gap at which the master breaks free of the slave."""
    from .calibrate import experiment_with_measurements

    robot = robot_from(design)
    if experiment_with_measurements(ctx, robot, measurements, "park", magnet_model, json_out):
        return
    result = analysis.experiment_park(
        robot,
        magnet_model=check_magnet_model(robot, magnet_model),
        table_spec=settings(ctx).table_spec,
    )
    if json_out:
        emit_json(result.to_dict())
        return
    table = new_table(title="Experiment 1 (model): break-free sheet thickness in parking")
    for col in ("master mass (kg)", "t_min (mm)", "index t/mu_0r (mm)"):
        table.add_column(col, justify="right")
    for p in result.points():
        t_min = "never" if p["t_min_m"] is None else f"{p['t_min_m'] * 1e3:.3f}"
        index = "-" if p["index"] is None else f"{p['index'] * 1e3:.3f}"
        table.add_row(f"{p['master_mass_kg']:g}", t_min, index)
    console().print(table)


def _phase_table(verdicts, title: str) -> None:
    table = new_table(title=title)
    table.add_column("phase")
    table.add_column("verdict")
    table.add_column("worst T_mu", justify="right")
    table.add_column("where / what")
    for v in verdicts:
        verdict = "[green]works[/]" if v.works else "[red]FAILS[/]"
        margin = "undefined" if v.worst_margin is None else f"{v.worst_margin:.3f}"
        what = v.where + ("" if v.works else ": " + ", ".join(v.failures))
        table.add_row(v.phase, verdict, margin, what)
    console().print(table)


def run_analyses(robot, magnet_model: str, table_spec=None) -> dict:
    """Everything ``upsidedown run`` computes, as plain data (see ``report.compute_analyses``)."""
    from ..report import compute_analyses

    return compute_analyses(robot, magnet_model, table_spec)


@app.command(context_settings={"allow_extra_args": True})
def run(
    ctx: typer.Context,
    design: Path = DesignOption,
    out: Path = out_option(Path("upsidedown-report"), "output folder"),
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
    force: bool = ForceOption,
    points: int = typer.Option(None, "--points", help=f"{POINTS_HELP}, for the report's figures"),
    route: Path = typer.Option(
        None, "--route", help="also evaluate this route file (TOML) and report it", dir_okay=False
    ),
    measurements: list[Path] = typer.Option(
        None,
        "--measurements",
        help="measurement files (CSV; --measurements a.csv b.csv): a Validation section with "
        "the model against them",
        dir_okay=False,
    ),
    svg: bool = typer.Option(
        False, "--svg", help="also write every figure as SVG (for editing) beside its PNG"
    ),
) -> None:
    """The main job: analyse the design over every phase and write the report
    (index.html with the design, verdicts, every figure of the paper and the data files;
    with --measurements, the model against them).

    The report is built in a temporary folder and moved into place when complete, so an
    interrupted run leaves nothing half-written.
    """
    from .calibrate import measurement_files, read_files, validation_line

    robot = robot_from(design)
    magnet_model = check_magnet_model(robot, magnet_model)
    table_spec = settings(ctx).table_spec
    check_figure_points(points)  # before the analyses: --points 100000 needs 75 GB
    datasets = read_files(measurement_files(ctx, measurements, "--measurements"), robot)
    if route is not None:
        from .route import check_route_model, load_route_arg, route_for_run

        route = load_route_arg(route)  # a bad route file is refused before the analyses
        check_route_model(route, magnet_model)
    with (
        output(out, "folder", force=force) as claim,  # refused here, before computing
        _report_started(robot, claim.temp, magnet_model, points, table_spec, svg) as finish,
    ):  # the figures are made in worker processes while this one computes the analyses
        tmp = claim.temp
        from ..report import DEFAULT_SECTIONS, with_section

        data = run_analyses(robot, magnet_model, table_spec)
        extras = {}
        sections = DEFAULT_SECTIONS
        if route is not None:  # the route's plot, CSV, JSON and report section
            routed = route_for_run(robot, route, tmp, magnet_model, table_spec)
            data["route"], extras["route"] = routed["summary"], routed["result"]
            sections = with_section(sections, "route", routed["section"], after="experiments")
        if datasets:  # the model against the user's measurements
            from ..report.validation import validation_for_run

            checked = validation_for_run(
                robot, datasets, tmp, magnet_model, table_spec, design_path=design, svg=svg
            )
            data["validation"] = checked["summary"]
            sections = with_section(sections, "validation", checked["section"], after="experiments")
        write_json({"design": robot, **data}, tmp / "summary.json")
        _write_phase_csv(data["phases"], tmp / "phases.csv")
        finish(data, extras=extras, sections=sections)
    if json_out:
        emit_json(data)
        return
    verdicts = [analysis.PhaseVerdict(**v) for v in data["phases"]]
    _phase_table(verdicts, f"{robot.name}: operating conditions by phase")
    failing = [v for v in verdicts if not v.works]
    out_console = console()
    for v in failing:
        out_console.print(f"[red]{v.phase}[/]: {v.description}; {v.where}.")
        for text in v.explanations:
            out_console.print(f"    {text}")
    if "route" in data:
        out_console.print(f"route {data['route']['route']}: {data['route']['verdict']}")
    for d in data.get("validation", {}).get("datasets", []):
        if d["magnet_model"] == magnet_model:
            out_console.print(validation_line(d))
    out_console.print(f"report written to {shown(out / 'index.html')} (data and figures beside it)")


def _report_started(robot, folder: Path, magnet_model: str, points, table_spec, svg: bool):
    from ..report import report_started

    return report_started(
        robot, folder, magnet_model, points=points, table_spec=table_spec, svg=svg
    )


def _write_phase_csv(phases: list[dict], path: Path) -> None:
    import csv

    from ..io import atomic_write

    with atomic_write(path) as fh:
        writer = csv.writer(fh)
        writer.writerow(["phase", "works", "worst_traction_margin", "where", "failures"])
        for v in phases:
            margin = "" if v["worst_margin"] is None else f"{v['worst_margin']:.6g}"
            writer.writerow([v["phase"], v["works"], margin, v["where"], ";".join(v["failures"])])
