"""Command: sweep. No physics here: see :mod:`upsidedown.studies.sweep`."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import typer

from ..io import suggestion
from . import app
from .common import (
    UserError,
    check_output_location,
    check_sheet,
    console,
    magnet_model_name,
    output,
    parse_degrees,
    parse_length,
    parse_number,
    robot_from,
    settings,
    shown,
)
from .options import (
    DesignOption,
    FaceOption,
    ForceOption,
    MagnetModelOption,
    SurfaceOption,
    check_surface_options,
    out_option,
    parse_face,
    parse_input,
    parse_surface,
    rho_option,
)

__all__ = ["sweep_command", "parse_over", "parse_fixed"]


def _known_names() -> list[str]:
    from ..studies.sweep import PARAMETERS

    return list(PARAMETERS)


def _check_name(name: str, option: str) -> str:
    from ..studies.sweep import ALIASES

    known = _known_names()
    if name in ("face", "surface"):
        raise UserError(
            f"{option}: {name!r} is not a numeric parameter; choose it with --{name} "
            f"({'concave or convex' if name == 'face' else 'flat or cylinder'})"
        )
    if name not in known:
        hint = suggestion(name, known, ALIASES, cutoff=0.5)
        raise UserError(f"{option}: unknown parameter {name!r}{hint}; known: {', '.join(known)}")
    return name


def _typed(name: str, text: str, option: str) -> float:
    """One value of ``name`` as typed: metres for lengths (``3mm`` -> 0.003), degrees for
    angles, the SI unit for the rest; range checked against the registry (exit 2)."""
    from ..studies.sweep import PARAMETERS

    q = PARAMETERS[name]
    what = f"{option} {name}"
    if q.kind == "length":
        value = parse_length(text, what, allow_zero=not q.low_open)
    elif q.kind == "angle":
        value = parse_degrees(text, what)  # the range is the registry's, checked below
    else:
        value = parse_number(text.strip(), what)
    if not q.accepts(_si(name, value)):
        angle = q.kind == "angle"
        units = " degrees" if angle else ("" if q.unit == "1" else f" {q.unit}")
        bare = re.fullmatch(r"[-+]?[\d.]+(?:[eE][-+]?\d+)?", text.strip()) is not None
        shown = f"{text.strip()}{units}" if bare else f"{text.strip()} ({value:g}{units})"
        scale = 180.0 / math.pi if angle else 1.0
        raise UserError(f"{what}: {shown} is out of range {q.range_text(scale)}")
    return value


def _si(name: str, typed):
    """A typed value (or array) of ``name`` in SI units: degrees become radians."""
    from ..studies.sweep import PARAMETERS

    return np.radians(typed) if PARAMETERS[name].kind == "angle" else typed


def parse_over(text: str) -> tuple[str, np.ndarray]:
    """``NAME=START:STOP:COUNT`` -> (name, evenly spaced values, START and STOP included).

    The values are SI (angles typed in degrees are spaced in degrees, then turned into
    radians)."""
    name, sep, rng = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise UserError(f"--over: expected NAME=START:STOP:COUNT, got {text!r}")
    _check_name(name, "--over")
    parts = rng.split(":")
    if len(parts) != 3:
        raise UserError(f"--over {name}: expected START:STOP:COUNT, got {rng!r}")
    start, stop = (_typed(name, p, "--over") for p in parts[:2])
    from ..studies import sweep as sweep_mod

    try:
        count = int(parts[2])
    except ValueError:
        raise UserError(f"--over {name}: COUNT {parts[2]!r} is not a whole number") from None
    if count < 1:
        raise UserError(f"--over {name}: COUNT must be at least 1, got {count}")
    if count > sweep_mod.MAX_POINTS:  # the coordinates are held in memory
        raise UserError(
            f"--over {name}: COUNT {count:,} is more than an axis's limit of "
            f"{sweep_mod.MAX_POINTS:,} values; use fewer, or split the range into several sweeps"
        )
    if count == 1 and start != stop:
        raise UserError(f"--over {name}: COUNT 1 needs START == STOP (or use --fixed {name}=VALUE)")
    if count > 1 and not stop > start:
        raise UserError(f"--over {name}: STOP must be greater than START, got {rng!r}")
    return name, _si(name, np.linspace(start, stop, count))


def parse_fixed(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` -> (name, value in SI units; angles typed in degrees, in radians)."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise UserError(f"--fixed: expected NAME=VALUE, got {text!r}")
    _check_name(name, "--fixed")
    return name, float(_si(name, _typed(name, value, "--fixed")))


def _check_writable(out: Path, force: bool) -> None:
    """Fail before a long sweep rather than after it (the claim comes after the design checks)."""
    check_output_location(out, force=force)
    if out.suffix.lower() not in (".nc", ".csv"):
        raise UserError(f"--out {out}: unknown output type {out.suffix!r}; use .nc or .csv")


def _summary(summary, out: Path, elapsed: float) -> None:
    dims = " x ".join(f"{d} {n}" for d, n in summary.dims.items())
    text = console()
    text.print(
        f"swept {summary.points} points ({dims}) on a {summary.surface} sheet in {elapsed:.2f} s"
    )
    text.print(f"operating conditions hold at {summary.ok_fraction:.1%} of the points")
    if "traction_margin" in summary.quantities:
        if summary.traction_margin_range is not None:
            low, high = summary.traction_margin_range
            text.print(f"traction margin: min {low:.4g}, max {high:.4g}")
        else:
            text.print("traction margin: undefined everywhere (see failures)")
    failed = summary.failures
    if failed:
        from ..conditions import failure_names

        text.print("failures seen: " + ", ".join(failure_names(failed)))
    text.print(f"written to {shown(out)}")


@app.command("sweep")
def sweep_command(
    ctx: typer.Context,
    over: list[str] = typer.Option(
        ...,
        "--over",
        help="swept parameter NAME=START:STOP:COUNT (repeatable), e.g. t=1mm:6mm:51",
    ),
    out: Path = out_option(..., "output file: .nc (NetCDF) or .csv"),
    surface: str = SurfaceOption,
    rho: str = rho_option(),
    face: str = FaceOption,
    fixed: list[str] = typer.Option(
        None, "--fixed", help="a parameter not swept, NAME=VALUE (repeatable)"
    ),
    quantity: list[str] = typer.Option(
        None, "--quantity", "-q", help="quantity to record (repeatable; default: all)"
    ),
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    dask: str = typer.Option(
        None,
        "--dask",
        help="run the chunks on Dask: 'local' (threads), 'local:N' (N worker processes) "
        "or a scheduler tcp://host:8786",
    ),
    chunk_size: int = typer.Option(
        200_000, "--chunk-size", help="points solved and written at once"
    ),
    force: bool = ForceOption,
) -> None:
    """Sweep parameters over a grid and write the results (NetCDF or CSV).

    Names: t, rho, travel, park_offset (m; unit suffixes like 3mm allowed), theta, gamma
    (degrees), master_mass, slave_mass (kg), magnet_moment (A·m², both magnets) and the
    friction coefficients. park_offset selects parking (slave held by the bumper).

    The file is SI: its theta and gamma coordinates are in radians (typed in degrees here).

    The results go to the file chunk by chunk as they are solved (with --dask too), so
    memory holds a few chunks whatever the grid; a sweep has at most 2,000,000,000 points.
    """
    import time

    from ..studies.sweep import QUANTITIES, stream_sweep

    parse_surface(surface)
    parse_face(face)
    check_surface_options(surface, rho, face)
    magnet_model_name(magnet_model)
    if chunk_size < 1:
        raise UserError(f"--chunk-size: must be at least 1, got {chunk_size}")
    if dask is not None and dask != "local" and "://" not in dask:
        count = dask.removeprefix("local:")
        if not (dask.startswith("local:") and count.isdigit() and int(count) >= 1):
            raise UserError(
                "--dask: expected 'local', 'local:N' (N >= 1 worker processes) or an address "
                f"like tcp://host:8786, got {dask!r}"
            )
    grid: dict[str, np.ndarray] = {}
    for text in over:
        name, values = parse_over(text)
        if name in grid:
            raise UserError(f"--over {name}: given twice")
        grid[name] = values
    values: dict[str, object] = {}
    for text in fixed or []:
        name, value = parse_fixed(text)
        if name in values or name in grid:
            raise UserError(f"--fixed {name}: already given")
        values[name] = value
    if rho is not None:
        if "rho" in values or "rho" in grid:
            raise UserError("--rho: rho is already given")
        values["rho"] = parse_input("rho", rho, "--rho")
    if face is not None:
        values["face"] = face
    for q in quantity or []:
        if q not in QUANTITIES:
            hint = suggestion(q, QUANTITIES, cutoff=0.5)
            raise UserError(f"--quantity: unknown quantity {q!r}{hint}")
    from ..studies import sweep as sweep_mod

    too_many = sweep_mod.too_many_points(
        {name: len(v) for name, v in grid.items()}, sweep_mod.MAX_STREAMED_POINTS, streamed=True
    )
    if too_many:
        raise UserError(f"--over: {too_many}")
    _check_writable(out, force)
    robot = robot_from(design)
    if surface == "cylinder":  # the carts must fit the tightest bend, like 'point' checks
        t_max = float(np.max(grid["t"])) if "t" in grid else values.get("t")
        rho_min = float(np.min(grid["rho"])) if "rho" in grid else values.get("rho")
        given = [
            f"--over {n}" if n in grid else ("--rho" if n == "rho" and rho else f"--fixed {n}")
            for n in ("t", "rho")
            if n in grid or n in values
        ]
        check_sheet(robot, t_max, rho_min, face, options=", ".join([*given, "--face"]))
    import xarray  # noqa: F401  (imported before the clock starts: the summary times the solve)

    with output(out, "file", force=force) as claim:  # refused here, before computing
        started = time.perf_counter()
        try:
            summary = stream_sweep(
                robot,
                grid,
                claim.temp,
                surface=surface,
                quantities=list(quantity) if quantity else None,
                fixed=values,
                magnet_model=magnet_model,
                table_spec=settings(ctx).table_spec,
                chunk_size=chunk_size,
                dask=dask,
                atomic=False,  # claim.temp is the temporary, moved into place at the end
            )
        except ValueError as err:  # SweepError, or a design the magnet model cannot use
            raise UserError(str(err)) from None
        elapsed = time.perf_counter() - started
    _summary(summary, out, elapsed)
