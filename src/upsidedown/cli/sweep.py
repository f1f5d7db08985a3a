"""Commands: sweep (issues 4, 5). No physics here: see :mod:`upsidedown.sweep`."""

from __future__ import annotations

import difflib
import math
import os
import tempfile
from pathlib import Path

import numpy as np
import typer

from . import app
from .common import (
    DesignOption,
    MagnetModelOption,
    UserError,
    console,
    parse_angle,
    parse_length,
    parse_number,
    robot_from,
)

# parameters typed as lengths (unit suffixes allowed) and which may be zero
_LENGTHS = {"t": False, "rho": False, "park_offset": True, "travel": True}
_ANGLES = ("theta", "gamma")


def _known_names() -> list[str]:
    from ..sweep import PARAMETERS

    return list(PARAMETERS)


def _check_name(name: str, option: str) -> str:
    from ..sweep import _suggest

    known = _known_names()
    if name not in known:
        hint = _suggest(name, known)
        raise UserError(f"{option}: unknown parameter {name!r}{hint}; known: {', '.join(known)}")
    return name


def _value(name: str, text: str, option: str) -> float:
    """One value of ``name`` in the sweep's units (m, deg, kg, A·m², 1)."""
    what = f"{option} {name}"
    if name in _LENGTHS:
        return parse_length(text, what, allow_zero=_LENGTHS[name])
    if name in _ANGLES:
        return math.degrees(parse_angle(text, what, -180.0, 180.0))
    return parse_number(text.strip(), what)


def parse_over(text: str) -> tuple[str, np.ndarray]:
    """``NAME=START:STOP:COUNT`` -> (name, evenly spaced values, START and STOP included)."""
    name, sep, rng = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise UserError(f"--over: expected NAME=START:STOP:COUNT, got {text!r}")
    _check_name(name, "--over")
    parts = rng.split(":")
    if len(parts) != 3:
        raise UserError(f"--over {name}: expected START:STOP:COUNT, got {rng!r}")
    start, stop = (_value(name, p, "--over") for p in parts[:2])
    try:
        count = int(parts[2])
    except ValueError:
        raise UserError(f"--over {name}: COUNT {parts[2]!r} is not a whole number") from None
    if count < 1:
        raise UserError(f"--over {name}: COUNT must be at least 1, got {count}")
    if count == 1 and start != stop:
        raise UserError(f"--over {name}: COUNT 1 needs START == STOP (or use --fixed {name}=VALUE)")
    if count > 1 and not stop > start:
        raise UserError(f"--over {name}: STOP must be greater than START, got {rng!r}")
    return name, np.linspace(start, stop, count)


def parse_fixed(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` -> (name, value in the sweep's units)."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise UserError(f"--fixed: expected NAME=VALUE, got {text!r}")
    _check_name(name, "--fixed")
    return name, _value(name, value, "--fixed")


def _check_writable(out: Path) -> None:
    """Fail before a long sweep rather than after it."""
    if out.is_dir():
        raise UserError(f"--out {out}: is a folder; give a file name ending in .nc or .csv")
    if out.suffix.lower() not in (".nc", ".csv"):
        raise UserError(f"--out {out}: unknown output type {out.suffix!r}; use .nc or .csv")
    parent = out.parent if str(out.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=parent, prefix=".upsidedown-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise UserError(f"--out {out}: cannot write there ({err.strerror})") from None


def _summary(ds, out: Path, elapsed: float) -> None:
    size = int(ds["ok"].size)
    ok = float(ds["ok"].mean()) if size else 0.0
    dims = " x ".join(f"{d} {ds.sizes[d]}" for d in ds["ok"].dims)
    text = console()
    text.print(f"swept {size} points ({dims}) on a {ds.attrs['surface']} sheet in {elapsed:.2f} s")
    text.print(f"operating conditions hold at {ok:.1%} of the points")
    if "traction_margin" in ds:
        margin = ds["traction_margin"].values
        finite = margin[np.isfinite(margin)]
        if finite.size:
            text.print(f"traction margin: min {finite.min():.4g}, max {finite.max():.4g}")
        else:
            text.print("traction margin: undefined everywhere (see failures)")
    failed = int(np.bitwise_or.reduce(ds["failures"].values.ravel())) if size else 0
    if failed:
        from ..conditions import failure_names

        text.print("failures seen: " + ", ".join(failure_names(failed)))
    text.print(f"written to {out}")


@app.command("sweep")
def sweep_command(
    over: list[str] = typer.Option(
        ...,
        "--over",
        help="swept parameter NAME=START:STOP:COUNT (repeatable), e.g. t=1mm:6mm:51",
    ),
    out: Path = typer.Option(..., "--out", "-o", help="output file: .nc (NetCDF) or .csv"),
    surface: str = typer.Option("flat", "--surface", help="flat or cylinder"),
    rho: str = typer.Option(None, "--rho", help="bend radius of the master face (cylinder), m"),
    face: str = typer.Option(None, "--face", help="concave (default) or convex (cylinder)"),
    fixed: list[str] = typer.Option(
        None, "--fixed", help="a parameter not swept, NAME=VALUE (repeatable)"
    ),
    quantity: list[str] = typer.Option(
        None, "--quantity", "-q", help="quantity to record (repeatable; default: all)"
    ),
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    dask: str = typer.Option(
        None, "--dask", help="run the chunks on Dask: 'local' or a scheduler tcp://host:8786"
    ),
    chunk_size: int = typer.Option(200_000, "--chunk-size", help="points solved at once"),
) -> None:
    """Sweep parameters over a grid and write the results (NetCDF or CSV).

    Names: t, rho, travel, park_offset (m; unit suffixes like 3mm allowed), theta, gamma
    (degrees), master_mass, slave_mass (kg), magnet_moment (A·m², both magnets) and the
    friction coefficients. park_offset selects parking (slave held by the bumper).
    """
    import time

    from ..sweep import QUANTITIES, save, sweep

    if surface not in ("flat", "cylinder"):
        raise UserError(f"--surface: expected 'flat' or 'cylinder', got {surface!r}")
    if face is not None and face not in ("concave", "convex"):
        raise UserError(f"--face: expected 'concave' or 'convex', got {face!r}")
    if surface == "flat" and (rho is not None or face is not None):
        raise UserError("--rho and --face apply to --surface cylinder only")
    if magnet_model not in ("dipole", "finite"):
        raise UserError(f"--magnet-model: expected 'dipole' or 'finite', got {magnet_model!r}")
    if chunk_size < 1:
        raise UserError(f"--chunk-size: must be at least 1, got {chunk_size}")
    if dask is not None and dask != "local" and "://" not in dask:
        raise UserError(
            f"--dask: expected 'local' or an address like tcp://host:8786, got {dask!r}"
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
        values["rho"] = parse_length(rho, "--rho")
    if face is not None:
        values["face"] = face
    for q in quantity or []:
        if q not in QUANTITIES:
            match = difflib.get_close_matches(q, list(QUANTITIES), n=1, cutoff=0.5)
            hint = f" (did you mean {match[0]!r}?)" if match else ""
            raise UserError(f"--quantity: unknown quantity {q!r}{hint}")
    _check_writable(out)
    robot = robot_from(design)
    total = int(np.prod([len(v) for v in grid.values()]))
    import xarray  # noqa: F401  (imported before the clock starts: the summary times the solve)

    started = time.perf_counter()
    try:
        ds = sweep(
            robot,
            grid,
            surface=surface,
            quantities=list(quantity) if quantity else None,
            fixed=values,
            magnet_model=magnet_model,
            chunk_size=chunk_size,
            progress=total > chunk_size,
            dask=dask,
        )
    except ValueError as err:  # SweepError, or a design the magnet model cannot use
        raise UserError(str(err)) from None
    elapsed = time.perf_counter() - started
    try:
        save(ds, out)
    except OSError as err:
        raise UserError(f"--out {out}: cannot write ({err.strerror or err})") from None
    _summary(ds, out, elapsed)
