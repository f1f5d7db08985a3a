"""Commands: dipole-error, finite-table (finite magnets). No physics here."""

from __future__ import annotations

import math
from pathlib import Path

import typer

from . import app
from .common import (
    UserError,
    check_magnet_model,
    check_seed,
    console,
    emit_json,
    output,
    robot_from,
    settings,
    shown,
)
from .options import DesignOption, ForceOption, JsonOption, out_option, seed_option

__all__ = ["dipole_error", "finite_table"]

#: Most random poses ``finite-table`` checks (a minute of direct Magpylib calls).
MAX_SAMPLES = 10_000
#: Most grid points per axis of ``dipole-error`` (the map is direct Magpylib calls over a
#: square grid: 101 takes some 15 s, 201 about a minute).
MAX_POINTS = 201


@app.command("dipole-error")
def dipole_error(
    ctx: typer.Context,
    out: Path = out_option(Path("upsidedown-dipole-error"), "folder for the PNG, SVG and data"),
    design: Path = DesignOption,
    points: int = typer.Option(51, "--points", help="grid points per axis (>= 5)"),
    json_out: bool = JsonOption,
    force: bool = ForceOption,
) -> None:
    """Map the point-dipole model's error against finite magnets (Magpylib).

    Writes dipole_error.png/.svg and the data: dipole_error.nc/.csv (forces and ratios dipole /
    finite over the gap between the magnet faces and the lateral offset) and
    dipole_error_margin.nc/.csv (traction margins with the slave held at an offset, over the
    sheet thickness and the offset).
    """
    if points < 5:
        raise UserError(f"--points: must be at least 5, got {points}")
    if points > MAX_POINTS:
        raise UserError(
            f"--points: must be at most {MAX_POINTS} per axis (the map takes about a minute "
            f"at {MAX_POINTS}), got {points:,}"
        )
    robot = robot_from(design)
    check_magnet_model(robot, "finite", "dipole-error")  # names e.g. master.magnet.length_m
    from ..figures.dipole_error import (  # noqa: PLC0415
        dipole_error_map,
        plot_dipole_error_map,
        ratio_at_design_gap,
        split_tables,
    )
    from ..figures.style import save_data, save_figure  # noqa: PLC0415

    with output(out, "folder", force=force) as claim:  # refused before the Magpylib calls
        try:
            ds = dipole_error_map(robot, points=points, table_spec=settings(ctx).table_spec)
        except ValueError as err:
            raise UserError(str(err)) from None
        axes = plot_dipole_error_map(ds)
        written = save_figure(axes[0].figure, claim.temp / "dipole_error")
        forces, margins = split_tables(ds)
        written.update(save_data(forces, claim.temp / "dipole_error"))
        margin_files = save_data(margins, claim.temp / "dipole_error_margin")
        written.update({f"margin_{k}": v for k, v in margin_files.items()})
    files = {key: out / path.name for key, path in written.items()}
    design_gap = ds.attrs["design_gap_m"]
    at_design = ratio_at_design_gap(ds)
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
    text.print(f"written: {shown(', '.join(str(p) for p in files.values()))}")


@app.command("finite-table")
def finite_table(
    ctx: typer.Context,
    design: Path = DesignOption,
    samples: int = typer.Option(40, "--samples", help="random poses checked against Magpylib"),
    seed: int = seed_option("the checked poses"),
    json_out: bool = JsonOption,
) -> None:
    """Build (or load) the design's finite-magnet force table and check it against Magpylib.

    Reports the cache file, the table's interpolation error against direct Magpylib calls at
    random poses the statics visit (sheets from 0.1 mm to 25 mm, offsets up to 0.1 m, tilts up
    to 0.2 rad), and the force's convergence with the Magpylib mesh at the design's gap.
    """
    from ..magnetics.finite import table_accuracy

    if not 1 <= samples <= MAX_SAMPLES:
        raise UserError(
            f"--samples: must be between 1 and {MAX_SAMPLES:,} (each pose is a direct Magpylib "
            f"call, about 6 ms), got {samples:,}"
        )
    check_seed(seed)
    robot = robot_from(design)
    try:
        summary = table_accuracy(robot, samples, seed, spec=settings(ctx).table_spec)
    except ValueError as err:
        raise UserError(str(err)) from None
    seconds, levels, pulls = (
        summary["seconds"],
        summary["mesh_levels"],
        summary["pull_at_design_gap_N"],
    )
    if json_out:
        emit_json(summary)
        return
    out = console()
    out.print(f"force table: {shown(summary['cache_file'])} (ready in {seconds:.1f} s)")
    out.print(
        f"table vs direct Magpylib at {samples} poses: force error max "
        f"{summary['force_error_max']:.2e}, median {summary['force_error_median']:.2e} "
        "(relative to the force)"
    )
    text = ", ".join(f"level {lvl}: {p:.4f} N" for lvl, p in zip(levels, pulls, strict=True))
    out.print(f"pull at the design's gap vs Magpylib mesh: {text}")
