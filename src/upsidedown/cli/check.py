"""Command: check. Does the design work in every phase, and with what margin?

Exit status: 0 when every operating condition holds with at least ``--min-margin`` of
traction margin, 1 when any condition fails (listed in words), 2 on invalid input.
No physics here: the verdicts and margins come from :func:`upsidedown.analysis.check_design`.
"""

from __future__ import annotations

import math
from pathlib import Path

import typer

from ..analysis import DEFAULT_MIN_MARGIN, check_design
from ..io import DesignError
from . import app
from .common import (
    UserError,
    check_magnet_model,
    console,
    emit_json,
    new_table,
    robot_from,
    settings,
)
from .options import JsonOption, MagnetModelOption

__all__ = ["check"]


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
        result = check_design(robot, magnet_model, min_margin, settings(ctx).table_spec)
    except (ValueError, DesignError) as err:
        raise UserError(str(err)) from None
    if json_out:
        emit_json(result)
    else:
        _print(result)
    if not result["ok"]:
        raise typer.Exit(1)
