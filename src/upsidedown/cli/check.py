"""Command: check (issue 6). Does the design work in every phase, and with what margin?

Exit status: 0 when every operating condition holds with at least ``--min-margin`` of
traction margin, 1 when any condition fails (listed in words), 2 on invalid input.
No physics here: the phases come from :func:`upsidedown.analysis.flat_phases` and
:func:`upsidedown.climb.bend_phases`, the condition margins from the batched core.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import typer

from .. import analysis
from ..conditions import EXPLANATIONS, Failure
from ..design import Robot, magnet_clearance_m
from ..io import DesignError
from ..statics import solve_flat
from . import app
from .common import (
    JsonOption,
    MagnetModelOption,
    UserError,
    check_magnet_model,
    console,
    emit_json,
    new_table,
    robot_from,
    settings,
)

__all__ = ["check", "evaluate"]

#: Default smallest traction margin accepted as "works with a margin".
DEFAULT_MIN_MARGIN = 0.05


def _finite(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _phases(robot: Robot, magnet_model: str, table_spec=None) -> list[dict]:
    from ..climb import bend_phases

    verdicts = list(analysis.flat_phases(robot, magnet_model, table_spec))
    verdicts.extend(bend_phases(robot, magnet_model, table_spec))
    return [v.to_dict() for v in verdicts]


def _conditions(robot: Robot, magnet_model: str, min_margin: float, table_spec=None) -> list[dict]:
    """Operating conditions (Eq. 19-20) on a straight sheet at every inclination, with margins.

    Margins are in the condition's own unit: the traction margin T_mu (dimensionless, must
    reach ``min_margin``), contact forces in N (must stay > 0), the motor's spare torque as a
    fraction of its limit, and the free gap between the magnets in m.
    """
    t = robot.sheet.thickness_m
    theta = np.radians(np.linspace(-90.0, 90.0, 181))
    eq = solve_flat(analysis.make_params(robot, magnet_model, table_spec), t, theta)
    flags = int(np.bitwise_or.reduce(np.asarray(eq.failures).ravel()))
    found = ~(np.asarray(eq.failures) & int(Failure.NO_SLAVE_EQUILIBRIUM)).astype(bool)

    def worst(values) -> float | None:
        values = np.asarray(values, dtype=float)
        if not np.all(found) or np.any(np.isnan(values)):
            return None
        return _finite(np.min(values))

    rows = []

    def row(name: str, text: str, margin: float | None, unit: str, holds: bool) -> None:
        rows.append(
            {"condition": name, "meaning": text, "holds": bool(holds), "margin": margin,
             "unit": unit}
        )  # fmt: skip

    row(
        "slave_follows",
        "the slave finds a stable position under the master",
        None,
        "",
        not flags & int(Failure.NO_SLAVE_EQUILIBRIUM | Failure.NOT_CONVERGED),
    )
    slave_min = worst(np.minimum(eq.slave_wheel_normal_N, eq.slave_skid_normal_N))
    row("slave_pressed", "slave wheel and skid pressed on their surface (smallest normal force)",
        slave_min, "N", slave_min is not None and slave_min > 0)  # fmt: skip
    wheel_min = worst(eq.master_wheel_normal_N)
    row("master_wheel_pressed", "master's driven wheel pressed on its surface (R_perp0r > 0)",
        wheel_min, "N", wheel_min is not None and wheel_min > 0)  # fmt: skip
    skid_min = worst(eq.master_skid_normal_N)
    row("master_skid_pressed", "master's skid pressed on its surface (R_perp1r > 0)",
        skid_min, "N", skid_min is not None and skid_min > 0)  # fmt: skip
    traction = worst(eq.traction_margin)
    row("traction", f"traction margin T_mu at least {min_margin:g} (the wheel does not slip)",
        traction, "", traction is not None and traction >= min_margin)  # fmt: skip
    limit = robot.motor_torque_limit_Nm
    if limit is not None:
        torque = worst(-np.asarray(eq.wheel_torque_Nm))
        spare = None if torque is None else 1.0 + torque / limit
        row("motor_torque", f"wheel torque within the motor's {limit:g} N·m (spare fraction)",
            spare, "", spare is not None and spare >= 0)  # fmt: skip
    clearance = magnet_clearance_m(robot, t)
    row("magnets_clear", "the magnets stay clear of each other (free gap between them)",
        clearance, "m", clearance > 0)  # fmt: skip
    return rows


def evaluate(
    robot: Robot, magnet_model: str = "dipole", min_margin: float = 0.05, table_spec=None
) -> dict:
    """Everything ``upsidedown check`` reports, as plain data (NaN already None)."""
    phases = _phases(robot, magnet_model, table_spec)
    conditions = _conditions(robot, magnet_model, min_margin, table_spec)
    problems: list[str] = []
    for p in phases:
        if not p["works"]:
            words = "; ".join(p["explanations"]) or "fails"
            problems.append(f"{p['phase']} ({p['where']}): {words}")
        elif p["worst_margin"] is not None and p["worst_margin"] < min_margin:
            problems.append(
                f"{p['phase']}: works, but its worst traction margin {p['worst_margin']:.3f} "
                f"({p['where']}) is below the required {min_margin:g}"
            )
    for c in conditions:
        if not c["holds"]:
            if c["condition"] == "magnets_clear":
                problems.append(f"on a straight sheet: {EXPLANATIONS[Failure.MAGNETS_TOUCH]}")
            else:
                problems.append(f"on a straight sheet: {c['meaning']} does not hold")
    return {
        "design": robot.name,
        "magnet_model": magnet_model,
        "min_margin": min_margin,
        "ok": not problems,
        "phases": phases,
        "conditions": conditions,
        "problems": problems,
    }


def _fmt_margin(c: dict) -> str:
    value = c["margin"]
    if value is None:
        return "undefined" if c["condition"] != "slave_follows" else "-"
    if c["unit"] == "m":
        return f"{value * 1e3:.2f} mm"
    return f"{value:.3g} {c['unit']}".strip()


def _print(result: dict) -> None:
    out = console()
    table = new_table(
        title=f"{result['design']}: phases (min traction margin {result['min_margin']:g}, "
        f"{result['magnet_model']} model)"
    )
    for col in ("phase", "verdict", "worst T_mu", "where / what"):
        table.add_column(col, justify="right" if col == "worst T_mu" else "left")
    for p in result["phases"]:
        margin = p["worst_margin"]
        low = margin is not None and margin < result["min_margin"]
        verdict = "[red]FAILS[/]" if not p["works"] else ("[yellow]low margin[/]" if low else
                                                          "[green]works[/]")  # fmt: skip
        what = p["where"] + ("" if p["works"] else ": " + ", ".join(p["failures"]))
        table.add_row(p["phase"], verdict, "undefined" if margin is None else f"{margin:.3f}", what)
    out.print(table)
    table = new_table(title="operating conditions on a straight sheet, floor to ceiling")
    for col in ("condition", "holds", "worst margin", "meaning"):
        table.add_column(col, justify="right" if col == "worst margin" else "left")
    for c in result["conditions"]:
        holds = "[green]yes[/]" if c["holds"] else "[red]NO[/]"
        table.add_row(c["condition"], holds, _fmt_margin(c), c["meaning"])
    out.print(table)
    if result["ok"]:
        out.print("[bold green]works[/]: every operating condition holds with a margin")
    else:
        out.print("[bold red]fails[/]:")
        for text in result["problems"]:
            out.print(f"  - {text}", highlight=False)


@app.command()
def check(
    ctx: typer.Context,
    design: Path = typer.Argument(
        None, help="TOML design file (default: the built-in prototype)", dir_okay=False
    ),
    min_margin: float = typer.Option(
        DEFAULT_MIN_MARGIN,
        "--min-margin",
        help="smallest traction margin T_mu accepted, 0 to 1 (default 0.05)",
    ),
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
    design_option: Path = typer.Option(
        None, "--design", "-d", help="the design file, as for the other commands", dir_okay=False
    ),
) -> None:
    """Check the design over every phase: exit 0 if it works with a margin, 1 if not."""
    if design is not None and design_option is not None and design != design_option:
        raise UserError(f"two design files given ({design} and --design {design_option}); give one")
    design = design if design is not None else design_option
    if not math.isfinite(min_margin) or not 0 <= min_margin < 1:
        raise UserError(
            f"--min-margin: expected a traction margin from 0 to below 1, got {min_margin:g}"
        )
    robot = robot_from(design)
    magnet_model = check_magnet_model(robot, magnet_model)
    try:
        result = evaluate(robot, magnet_model, min_margin, settings(ctx).table_spec)
    except (ValueError, DesignError) as err:
        raise UserError(str(err)) from None
    if json_out:
        emit_json(result)
    else:
        _print(result)
    if not result["ok"]:
        raise typer.Exit(1)
