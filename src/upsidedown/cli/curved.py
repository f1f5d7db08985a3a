"""Commands: climb, experiment slip. No physics here: see :mod:`upsidedown.analysis.climb`."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import typer

from .. import analysis
from ..io import DesignError
from . import app, experiment_app
from .common import (
    UserError,
    check_sheet,
    console,
    emit_json,
    magnet_model_name,
    new_table,
    parse_number,
    refuse_impossible,
    robot_from,
    settings,
)
from .options import (
    DesignOption,
    FaceOption,
    JsonOption,
    MagnetModelOption,
    ThicknessOption,
    parse_face,
    parse_input,
    rho_option,
)

__all__ = ["climb", "experiment_slip"]


def _fmt(value: float | None, scale: float = 1.0, digits: str = ".3f") -> str:
    return "undefined" if value is None else format(value * scale, digits)


def _print_climb(result: dict, step_deg: float) -> None:
    title = (
        f"climbing a bend: rho = {result['rho_m'] * 1e3:g} mm, t = {result['t_m'] * 1e3:g} mm, "
        f"master on the {result['face']} face"
    )
    table = new_table(title=title, caption="forces in N; status details below the table")
    for col in ("θ (°)", "T_mu", "R⊥0r", "R⊥1r", "Rμ0r", "F⊥0f", "F⊥1f", "α (°)", "status"):
        table.add_column(col, justify="left" if col == "status" else "right")
    slip = result["theta_slip_deg"]
    last_shown = -math.inf
    profile = result["profile"]
    rows = []
    for k, row in enumerate(profile):
        theta = row["theta_deg"]
        is_edge = k in (0, len(profile) - 1)
        if not is_edge and theta < last_shown + step_deg - 1e-9:
            continue
        last_shown = theta
        rows.append((theta, 1, row))
    if result["at_slip"] is not None:
        rows.append((slip, 0, result["at_slip"]))  # before a grid row at the same angle
    for theta, order, row in sorted(rows, key=lambda r: r[:2]):
        if order == 0:
            status = "[bold red]slips here[/]"
        else:
            status = "[green]ok[/]" if not row["failures"] else "[red]FAIL[/]"
        table.add_row(
            f"{theta:+.2f}" if order == 0 else f"{theta:+.1f}",
            _fmt(row["traction_margin"]),
            *(
                _fmt(row[key], digits=".2f")
                for key in (
                    "master_wheel_normal_N",
                    "master_skid_normal_N",
                    "wheel_traction_N",
                    "slave_wheel_normal_N",
                    "slave_skid_normal_N",
                )
            ),
            _fmt(row["slave_angle_rad"], 180 / math.pi, "+.3f"),
            status,
        )
    out = console()
    out.print(table)
    if result["reaches_top"]:
        worst = _fmt(result["worst_margin"])
        out.print(f"[bold green]reaches the ceiling[/]: every condition holds (worst T_mu {worst})")
    else:
        out.print(
            f"[bold red]fails at theta = {slip:+.2f} deg[/] on the way up: "
            + ", ".join(result["failures"])
        )
        for name, text in zip(result["failures"], result["explanations"], strict=True):
            out.print(f"  - {name}: {text}")


@app.command()
def climb(
    ctx: typer.Context,
    rho: str = rho_option(None, "bend radius of the master's face (m, or 30cm)"),
    t: str = ThicknessOption,
    face: str = FaceOption,
    points: int = typer.Option(181, "--points", help="path angles from floor to ceiling (>= 2)"),
    step: str = typer.Option("10", "--step", help="table row spacing, degrees (table only)"),
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
) -> None:
    """Climb a bend from floor to ceiling: margin and contact forces, and where it fails."""

    robot = robot_from(design)
    rho_m = None if rho is None else parse_input("rho", rho, "--rho")
    t_m = None if t is None else parse_input("t", t, "--t")
    face = parse_face(face)
    step_deg = parse_number(step, "--step")
    if step_deg <= 0:
        raise UserError(f"--step: must be > 0 degrees, got {step!r}")
    if not 2 <= points <= 100_000:
        raise UserError(f"--points: must be between 2 and 100000, got {points}")
    check_sheet(robot, t_m, rho_m, face)
    theta = [(-0.5 + k / (points - 1)) * math.pi for k in range(points)]
    models = dict(magnet_model=magnet_model_name(magnet_model), table_spec=settings(ctx).table_spec)
    try:
        whole_bend = analysis.configuration(robot, np.array(theta), t_m, "cylinder", rho_m,
                                            face)  # fmt: skip
        refuse_impossible(analysis.geometry_limit(robot, whole_bend, **models))
        result = analysis.climb_profile(
            robot,
            rho=rho_m,
            t=t_m,
            theta_rad_array=theta,
            face=face,
            **models,
        ).to_dict()
    except (ValueError, DesignError) as err:
        raise UserError(str(err)) from None
    result = {"magnet_model": magnet_model, **result}
    if json_out:
        emit_json(result)
    else:
        _print_climb(result, step_deg)


@experiment_app.command("slip", context_settings={"allow_extra_args": True})
def experiment_slip(
    ctx: typer.Context,
    rho: str = rho_option("0.3", "bend radius (m); the paper used 0.3 m"),
    face: str = FaceOption,
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
    measurements: list[Path] = typer.Option(
        None,
        "--measurements",
        help="slip_bend measurement files (CSV; their rho_m, not --rho): measured, model and "
        "error side by side",
        dir_okay=False,
    ),
) -> None:
    """Experiment 2: slip angle climbing a bend, 4 master masses x 4 sheet thicknesses."""
    from .calibrate import experiment_with_measurements

    robot = robot_from(design)
    if experiment_with_measurements(ctx, robot, measurements, "slip", magnet_model, json_out):
        return
    rho_m = parse_input("rho", rho, "--rho")
    face = parse_face(face)
    check_sheet(robot, None, rho_m, face, options="--rho/--face")
    try:
        result = analysis.experiment_slip(
            robot,
            rho=rho_m,
            face=face,
            magnet_model=magnet_model_name(magnet_model),
            table_spec=settings(ctx).table_spec,
        )
    except (ValueError, DesignError) as err:
        raise UserError(str(err)) from None
    if json_out:
        emit_json(result.to_dict())
        return
    table = new_table(
        title=f"Experiment 2 (model): slip angle climbing a bend of rho = {rho_m:g} m"
    )
    for col in ("master mass (kg)", "t (mm)", "theta_slip (deg)", "failing condition"):
        table.add_column(col, justify="right")
    for p in result.points():
        slip = "reaches the top" if p["theta_slip_deg"] is None else f"{p['theta_slip_deg']:+.2f}"
        table.add_row(
            f"{p['master_mass_kg']:g}", f"{p['t_m'] * 1e3:g}", slip, ", ".join(p["failures"]) or "-"
        )
    console().print(table)
