"""Commands: figures (issue 4). Every figure of the paper, from the model; no physics here."""

from __future__ import annotations

from pathlib import Path

import typer

from . import app
from .common import DesignOption, MagnetModelOption, UserError, console, robot_from


def _names(only: list[str] | None) -> list[str] | None:
    from ..figures import figure_names  # noqa: PLC0415 - keep ``--help`` fast

    if not only:
        return None
    names = [n.strip() for item in only for n in item.split(",") if n.strip()]
    valid = figure_names()
    unknown = [n for n in names if n not in valid]
    if unknown:
        raise UserError(
            f"--only: unknown figure(s) {', '.join(unknown)}; valid: {', '.join(valid)}"
        )
    return names


@app.command()
def figures(
    out: Path = typer.Option(
        Path("upsidedown-figures"), "--out", "-o", help="folder for the PNG, SVG and data files"
    ),
    only: list[str] = typer.Option(
        None,
        "--only",
        help="figure name(s), repeat or comma-separate: fig3 fig5 fig7 fig9 fig11 fig12 fig13 "
        "fig14a fig14b fig16 fig17 (default: all)",
    ),
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    points: int = typer.Option(
        None, "--points", help="grid points per axis (default: each figure's; small = preview)"
    ),
    progress: bool = typer.Option(False, "--progress", help="show sweep progress"),
) -> None:
    """Draw the paper's figures from the model: NAME.png, NAME.svg and data (NAME.nc, .csv)."""
    if magnet_model not in ("dipole", "finite"):
        raise UserError(f"--magnet-model: expected 'dipole' or 'finite', got {magnet_model!r}")
    if points is not None and points < 6:
        raise UserError(f"--points: must be at least 6, got {points}")
    names = _names(only)
    robot = robot_from(design)
    from ..figures import make_figures  # noqa: PLC0415

    if out.exists() and not out.is_dir():
        raise UserError(f"--out: {out} exists and is not a folder")
    try:
        results = make_figures(
            robot, out, only=names, magnet_model=magnet_model, progress=progress, points=points
        )
    except ImportError as err:
        raise UserError(f"--magnet-model {magnet_model}: {err}") from None
    except OSError as err:
        raise UserError(f"cannot write to {out}: {err.strerror or err}") from None
    show = console()
    for r in results:
        files = ", ".join(p.name for p in r.files.values())
        show.print(f"[bold]{r.name}[/]: {r.title} -> {files}")
    show.print(f"{len(results)} figure(s) written to {out}/")
