"""Commands: figures. Every figure of the paper, from the model; no physics here."""

from __future__ import annotations

from pathlib import Path

import typer

from . import app
from .common import (
    UserError,
    check_magnet_model,
    console,
    magnet_model_name,
    output,
    robot_from,
    settings,
    shown,
)
from .options import DesignOption, ForceOption, MagnetModelOption, out_option

__all__ = ["figures", "check_figure_points"]

#: Grid points per axis that ``figures --points`` and ``run --points`` accept. The figures'
#: own defaults run from 61 (the response surfaces, a grid of points x points equilibria) to
#: 401 (the curves of Fig. 5 and 7); 401 per axis is a 160 000-point surface, far larger ones
#: run out of memory (--points 100000 asks for 75 GB).
FIGURE_POINTS_RANGE = (6, 401)

#: The ``--help`` text of both ``--points`` options.
POINTS_HELP = (
    f"grid points per axis, {FIGURE_POINTS_RANGE[0]}..{FIGURE_POINTS_RANGE[1]} "
    "(default: each figure's, 61 to 401; small = preview)"
)


def check_figure_points(points: int | None) -> int | None:
    """``--points`` of the figures, refused (exit 2) outside :data:`FIGURE_POINTS_RANGE`."""
    lo, hi = FIGURE_POINTS_RANGE
    if points is not None and not lo <= points <= hi:
        raise UserError(f"--points: must be at least {lo} and at most {hi} per axis, got {points}")
    return points


def _names(only: list[str] | None) -> list[str] | None:
    from ..figures import figure_names  # noqa: PLC0415 - keep ``--help`` fast

    if not only:
        return None
    names = [n.strip() for item in only for n in item.split(",") if n.strip()]
    valid = figure_names()
    if not names:
        raise UserError(f"--only: give at least one figure name; valid: {', '.join(valid)}")
    unknown = [n for n in names if n not in valid]
    if unknown:
        raise UserError(
            f"--only: unknown figure(s) {', '.join(unknown)}; valid: {', '.join(valid)}"
        )
    return names


@app.command()
def figures(
    ctx: typer.Context,
    out: Path = out_option(Path("upsidedown-figures"), "folder for the PNG, SVG and data files"),
    only: list[str] = typer.Option(
        None,
        "--only",
        help="figure name(s), repeat or comma-separate: fig3 fig5 fig7 fig9 fig11 fig12 fig13 "
        "fig14a fig14b fig16 fig17 heading (default: all)",
    ),
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    points: int = typer.Option(None, "--points", help=POINTS_HELP),
    force: bool = ForceOption,
) -> None:
    """Draw the paper's figures from the model: NAME.png, NAME.svg and data (NAME.nc, .csv)."""
    magnet_model_name(magnet_model)
    check_figure_points(points)
    names = _names(only)
    robot = robot_from(design)
    magnet_model = check_magnet_model(robot, magnet_model)
    from ..figures import make_figures  # noqa: PLC0415

    with output(out, "folder", force=force) as claim:  # refused here, before computing
        try:
            results = make_figures(
                robot,
                claim.temp,
                only=names,
                magnet_model=magnet_model,
                points=points,
                table_spec=settings(ctx).table_spec,
            )
        except ImportError as err:
            if isinstance(err, ModuleNotFoundError):  # the command line names the extra
                raise
            raise UserError(f"--magnet-model {magnet_model}: {err}") from None
    show = console()
    for r in results:
        files = ", ".join(p.name for p in r.files.values())
        show.print(f"[bold]{r.name}[/]: {shown(r.title)} -> {shown(files)}")
    show.print(f"{len(results)} figure(s) written to {shown(out)}/")
