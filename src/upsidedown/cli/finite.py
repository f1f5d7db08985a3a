"""Commands: finite-magnet commands (issue 7). No physics here."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from . import app
from .common import DesignOption, JsonOption, UserError, console, emit_json, robot_from


@app.command("dipole-error")
def dipole_error(
    out: Path = typer.Option(
        Path("upsidedown-dipole-error"), "--out", "-o", help="folder for the PNG, SVG and data"
    ),
    design: Path = DesignOption,
    points: int = typer.Option(51, "--points", help="grid points per axis (>= 5)"),
    json_out: bool = JsonOption,
) -> None:
    """Map the point-dipole model's error against finite magnets (Magpylib).

    Writes dipole_error.png/.svg and the data (dipole_error.nc, .csv): force ratios dipole /
    finite over the gap between the magnet faces and the lateral offset, and the traction
    margin error with the slave held at an offset.
    """
    if points < 5:
        raise UserError(f"--points: must be at least 5, got {points}")
    robot = robot_from(design)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out: {out} exists and is not a folder")
    from ..figures._style import save_data, save_figure  # noqa: PLC0415
    from ..figures.dipole_error import dipole_error_map, plot_dipole_error_map  # noqa: PLC0415

    try:
        ds = dipole_error_map(robot, points=points)
    except ValueError as err:
        raise UserError(str(err)) from None
    try:
        out.mkdir(parents=True, exist_ok=True)
        axes = plot_dipole_error_map(ds)
        files = save_figure(axes[0].figure, out / "dipole_error")
        files.update(save_data(ds, out / "dipole_error"))
    except OSError as err:
        raise UserError(f"cannot write to {out}: {err.strerror}") from None
    on_axis = ds["normal_ratio"].sel(offset=0.0, method="nearest")
    design_gap = ds.attrs["design_gap_m"]
    at_design = float(on_axis.sel(gap=design_gap, method="nearest"))
    trusted = ds.attrs["trusted_gap_on_axis_m"]
    summary = {
        "files": {k: str(v) for k, v in files.items()},
        "master_magnet": ds.attrs["master_magnet"],
        "slave_magnet": ds.attrs["slave_magnet"],
        "design_gap_m": design_gap,
        "normal_ratio_on_axis_at_design_gap": at_design,
        "trusted_gap_on_axis_m": trusted if math.isfinite(trusted) else None,
        "band": ds.attrs["band"],
    }
    if json_out:
        emit_json(summary)
        return
    text = console()
    text.print(f"magnets: master {summary['master_magnet']}, slave {summary['slave_magnet']}")
    text.print(
        f"at the design's face gap ({design_gap * 1e3:.1f} mm) the point dipoles pull "
        f"{at_design:.2f}x as hard as the finite magnets"
    )
    if summary["trusted_gap_on_axis_m"] is None:
        text.print("on the axis the dipole pull is never within ±10 % in the mapped gaps")
    else:
        text.print(
            f"on the axis the dipole pull is within ±10 % beyond a {trusted * 1e3:.0f} mm gap"
        )
    text.print(f"written: {', '.join(str(p) for p in files.values())}")
