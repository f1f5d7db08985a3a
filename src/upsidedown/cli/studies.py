"""Commands: design, robust (studies of a design along a route). No physics here: parsing,
tables and files.

* ``upsidedown design [ROUTE] --vary NAME=LO:HI ... [--limit ...]`` searches the design that
  maximises the worst traction margin along the route (exit 1 when no design is feasible).
* ``upsidedown robust [ROUTE] --tol NAME=AMOUNT[%] ...`` Monte Carlo over tolerances.
"""

from __future__ import annotations

import math
import re
from contextlib import nullcontext
from pathlib import Path

import typer

from ..io import suggestion
from ..route import DESIGN_VARIABLES
from . import app
from .common import (
    UserError,
    check_seed,
    console,
    emit_json,
    new_table,
    output,
    parse_angle,
    parse_length,
    parse_number,
    settings,
    shown,
)
from .options import (
    DesignOption,
    ForceOption,
    JsonOption,
    MagnetModelOption,
    resolution_option,
    seed_option,
)
from .route import RouteArgument, route_inputs

__all__ = ["parse_count", "parse_vary", "parse_limit", "parse_tolerance"]

#: Accepted ranges of the search / Monte Carlo settings (larger ones run for hours or out of
#: memory: a generation is ``popsize`` x varied parameters route evaluations).
POPSIZE_RANGE = (4, 100)
MAXITER_RANGE = (1, 1000)
SAMPLES_RANGE = (1, 10_000_000)


def parse_count(text: str, option: str, lo: int, hi: int) -> int:
    """A whole number in ``lo..hi`` from ``"200"``, ``"1e4"`` or ``"10_000"``; else exit 2."""
    bounds = f"must be a whole number between {lo:,} and {hi:,}"
    try:
        value = float(str(text).strip().replace("_", ""))
    except ValueError:
        raise UserError(f"{option}: {bounds}, got {text!r}") from None
    if not math.isfinite(value) or value != int(value):
        raise UserError(f"{option}: {bounds}, got {text!r}")
    if not lo <= value <= hi:
        raise UserError(f"{option}: {bounds}, got {text}")
    return int(value)


def _variable(name: str, what: str, extra: tuple[str, ...] = ()):
    known = list(dict.fromkeys([*DESIGN_VARIABLES, *extra]))
    if name not in known:
        more = suggestion(name, known)
        raise UserError(f"{what}: unknown parameter {name!r}{more}; known: {', '.join(known)}")
    return DESIGN_VARIABLES.get(name)


def _value(name: str, text: str, what: str, kind: str | None) -> float:
    if kind == "length":  # the sign is the variable's check (a centre of mass may be < 0)
        return parse_length(text, what, positive=False)
    if kind == "angle":
        return parse_angle(text, what, -360, 360)
    return parse_number(text, what)


def parse_vary(text: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LO:HI`` -> (name, (lo, hi)) in SI (lengths with units, angles in degrees)."""
    what = f"--vary {text}"
    match = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*=\s*([^:]+):([^:]+)\s*", text)
    if not match:
        raise UserError(f"{what}: expected NAME=LOW:HIGH, e.g. t=1mm:6mm or ramp_angle=5:30")
    name, lo_text, hi_text = match.groups()
    var = _variable(name, what)
    lo, hi = (_value(name, x, what, var.kind) for x in (lo_text, hi_text))
    if not lo < hi:
        raise UserError(f"{what}: LOW must be less than HIGH, got {var.show(lo)} .. {var.show(hi)}")
    why = var.check(lo) or var.check(hi)
    if why:
        raise UserError(f"{what}: {why} (the values a design file accepts)")
    return name, (lo, hi)


def parse_limit(text: str):
    """``NAME<=V``, ``NAME>=V`` or ``NAME=V`` (``motor_torque=1.2`` N·m, ``total_mass<=0.3``)."""
    from ..studies.optimize import DERIVED_LIMITS, Limit

    what = f"--limit {text}"
    match = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*(<=|>=|=)\s*(.+?)\s*", text)
    if not match:
        raise UserError(f"{what}: expected NAME<=VALUE, NAME>=VALUE or motor_torque=VALUE")
    name, op, value_text = match.groups()
    var = _variable(name, what, tuple(DERIVED_LIMITS))
    value = _value(name, value_text, what, None if var is None else var.kind)
    if name == "motor_torque":
        if op != "=":
            raise UserError(f"{what}: set the motor's torque with '=' (N·m at the wheel)")
        if value <= 0:
            raise UserError(f"{what}: the motor torque must be > 0 N·m")
    elif name == "total_mass" and value <= 0:
        raise UserError(f"{what}: the total mass must be > 0 kg, got {value:g}")
    elif var is not None and (why := var.check(value)):
        raise UserError(f"{what}: {why}")
    return Limit(name, op, value)


def parse_tolerance(text: str):
    """``NAME=AMOUNT`` (SI or with a unit) or ``NAME=AMOUNT%`` (relative)."""
    from ..studies.robust import TOLERANCE_GROUPS, Tolerance

    what = f"--tol {text}"
    match = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*=\s*(.+?)\s*", text)
    if not match:
        raise UserError(f"{what}: expected NAME=AMOUNT or NAME=PERCENT%, e.g. t=0.2mm, mass=5%")
    name, amount_text = match.groups()
    var = _variable(name, what, tuple(TOLERANCE_GROUPS))
    if amount_text.endswith("%"):
        amount = parse_number(amount_text[:-1], what) / 100.0
        relative = True
    else:
        amount = _value(name, amount_text, what, None if var is None else var.kind)
        relative = False
    if amount < 0:
        raise UserError(f"{what}: a tolerance must be >= 0")
    if relative and amount >= 1:
        raise UserError(f"{what}: a relative tolerance must be below 100%")
    return Tolerance(name, amount, relative)


def _show(name: str, value: float) -> str:
    return DESIGN_VARIABLES[name].show(value)


@app.command("design")
def design_command(
    ctx: typer.Context,
    route_file: Path = RouteArgument,
    vary: list[str] = typer.Option(
        None, "--vary", help="NAME=LOW:HIGH to search, e.g. t=1mm:6mm, ramp_angle=5:30 (deg)"
    ),
    limit: list[str] = typer.Option(
        None, "--limit", help="motor_torque=1.2 (N·m), master_mass<=0.5, total_mass<=0.3, ..."
    ),
    design: Path = DesignOption,
    seed: int = seed_option("the search"),
    popsize: int = typer.Option(12, "--popsize", help="population per varied parameter (4..100)"),
    maxiter: int = typer.Option(60, "--maxiter", help="generations at most (1..1000)"),
    resolution: float = resolution_option(0.5, "route sampling during the search (1 = full)"),
    write: Path = typer.Option(
        None, "--write", help="write the optimal design as a TOML design file"
    ),
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
    force: bool = ForceOption,
) -> None:
    """Find the design maximising the worst traction margin along the route, subject to every
    operating condition and the limits; exit 1 when no design in the ranges is feasible.

    Parameters to vary: t, t_park, rho (lengths: 3mm), ramp_angle (deg), magnet_moment (both
    magnets), master_moment, slave_moment (A·m²), master_mass, slave_mass (kg), the friction
    coefficients (master_wheel_friction, ...), magnet heights and master_com_x/_y (m, may be
    negative); each range must lie within what a design file accepts for the field.
    """
    from ..studies.optimize import search_design

    if not vary:
        raise UserError("give at least one --vary NAME=LOW:HIGH (e.g. --vary t=1mm:6mm)")
    ranges: dict[str, tuple[float, float]] = {}
    for text in vary:
        name, bounds = parse_vary(text)
        if name in ranges:
            raise UserError(f"--vary: {name} is given twice; give one range for each parameter")
        ranges[name] = bounds
    limits = []
    given: dict[tuple[str, str], str] = {}
    for text in limit or []:
        lim = parse_limit(text)
        key = (lim.name, "=" if lim.name == "motor_torque" else lim.op)
        if key in given:
            raise UserError(
                f"--limit: {lim.name}{key[1]} is given twice ({given[key]} and {text.strip()}); "
                "keep one"
            )
        given[key] = text.strip()
        limits.append(lim)
    check_seed(seed)
    for option, value, (lo, hi) in (("--popsize", popsize, POPSIZE_RANGE),
                                    ("--maxiter", maxiter, MAXITER_RANGE)):  # fmt: skip
        if not lo <= value <= hi:
            raise UserError(f"{option}: must be between {lo} and {hi}, got {value}")
    route, robot, magnet_model = route_inputs(route_file, design, magnet_model, resolution, 4)
    claimed = output(write, "file", force=force, option="--write") if write else nullcontext()
    with claimed as claim:  # --write refused here, before searching
        try:
            result = search_design(
                route, robot, ranges, limits, seed=seed, popsize=popsize, maxiter=maxiter,
                resolution=resolution, magnet_model=magnet_model,
                table_spec=settings(ctx).table_spec,
            )  # fmt: skip
        except ValueError as err:  # RouteError included
            message = str(err)
            if any(message.startswith((f"{name} ", f"{name}:")) for name in ranges):
                message = f"--vary {message}"  # a range the design (or the search) cannot use
            raise UserError(message) from None
        if claim is not None and result.feasible and result.robot is not None:
            from ..io import write_design

            write_design(result.robot.model_copy(update={"name": "optimum"}), claim.temp)
        elif claim is not None:
            claim.discard()  # nothing feasible to write: the target stays as it was
    if json_out:
        emit_json(result.to_dict())
    else:
        _design_table(result)
    if not result.feasible:
        raise typer.Exit(1)


def _design_table(result) -> None:
    out = console()
    table = new_table(
        title="design search: " + ("optimum" if result.feasible else "closest design")
    )
    for col in ("parameter", "range", "value", "feasible window", "ends by"):
        table.add_column(col)
    windows = {w.name: w for w in result.windows}
    for name, value in result.values.items():
        lo, hi = result.ranges[name]
        w = windows.get(name)
        window = "-" if w is None else f"{_show(name, w.low)} .. {_show(name, w.high)}"
        ends = "-" if w is None else f"{', '.join(w.below)} / {', '.join(w.above)}"
        table.add_row(name, f"{_show(name, lo)} .. {_show(name, hi)}", _show(name, value),
                      window, ends)  # fmt: skip
    out.print(table)
    colour = "green" if result.feasible else "red"
    out.print(f"[bold {colour}]{result.message}[/]")
    for line in result.binding:
        out.print(f"  binds: {line}")
    proto = "undefined" if result.prototype_margin is None else f"{result.prototype_margin:.3f}"
    state = "works" if result.prototype_ok else "fails"
    out.print(
        f"the base design {state} on this route (worst margin {proto}); "
        f"{result.evaluations} route evaluations, {result.generations} generations"
    )


def _calibration_draws(path: Path | None, robot, samples: int, seed: int, magnet_model: str):
    """The design values of ``samples`` draws of a calibration's parameters (or none)."""
    if path is None:
        return None, ""
    import numpy as np

    from ..calibration.sampling import (
        CalibrationFileError,
        design_overrides,
        load_calibration,
        sample_parameters,
    )

    try:
        calibration = load_calibration(path)
        # a stream of its own: the tolerances draw the same numbers with or without it
        rng = np.random.default_rng([seed, 1])
        draws = sample_parameters(calibration, robot, samples, rng)
    except CalibrationFileError as err:
        raise UserError(f"--calibration: {err}") from None
    if calibration.magnet_model != magnet_model:
        typer.echo(
            f"warning: --calibration {shown(path)}: fitted with {calibration.magnet_model} "
            f"magnets, used with {magnet_model} magnets (--magnet-model)",
            err=True,
        )
    for name in calibration.fixed:
        typer.echo(
            f"warning: --calibration: {name} has no standard error; it stays at its fitted value",
            err=True,
        )
    drawn = ", ".join(calibration.uncertain) or "nothing"
    return design_overrides(robot, draws), f"{drawn} drawn from {Path(path).name}"


@app.command("robust")
def robust_command(
    ctx: typer.Context,
    route_file: Path = RouteArgument,
    tol: list[str] = typer.Option(
        None, "--tol", help="NAME=AMOUNT or NAME=PCT%: friction=10%, t=0.2mm, mass=5%, ..."
    ),
    samples: str = typer.Option(
        "10000", "--samples", "-n", help="Monte Carlo samples (1 .. 10000000; 1e4 is fine)"
    ),
    seed: int = seed_option("the draws"),
    distribution: str = typer.Option(
        "uniform", "--distribution", help="uniform (within +-tol) or normal (sigma = tol)"
    ),
    resolution: float = resolution_option(0.5, "route sampling (1 = every 2 deg on bends)"),
    design: Path = DesignOption,
    magnet_model: str = MagnetModelOption,
    calibration: Path = typer.Option(
        None,
        "--calibration",
        help="calib.json of 'upsidedown calibrate --out': draw the fitted parameters from "
        "their covariance too",
        dir_okay=False,
    ),
    json_out: bool = JsonOption,
) -> None:
    """Monte Carlo over manufacturing tolerances: the probability the route succeeds and
    which condition fails most often, and where.

    Tolerances: any parameter of ``design --vary``, plus the groups friction (all four
    coefficients), mass (both carts) and magnet_moment (each magnet drawn on its own);
    t and t_park apply to every sheet thickness / parking gap of the route. With
    --calibration the calibrated parameters are drawn from the fit's normal distribution
    (a gap offset adds to every sheet thickness), so the probability carries the
    calibration's uncertainty.
    """
    from ..studies.robust import check_tolerances, monte_carlo

    if not tol and calibration is None:
        raise UserError(
            "give at least one --tol NAME=AMOUNT (e.g. --tol friction=10%) or --calibration"
        )
    tolerances = [parse_tolerance(x) for x in tol or []]
    try:
        check_tolerances(tolerances)
    except ValueError as err:
        raise UserError(f"--tol: {err}") from None
    count = parse_count(samples, "--samples", *SAMPLES_RANGE)
    check_seed(seed)
    if distribution not in ("uniform", "normal"):
        raise UserError(f"--distribution: expected 'uniform' or 'normal', got {distribution!r}")
    route, robot, magnet_model = route_inputs(route_file, design, magnet_model, resolution, 4)
    sampled, sampled_from = _calibration_draws(calibration, robot, count, seed, magnet_model)
    try:
        result = monte_carlo(
            route, robot, tolerances, samples=count, seed=seed, distribution=distribution,
            resolution=resolution, magnet_model=magnet_model,
            table_spec=settings(ctx).table_spec, sampled=sampled, sampled_from=sampled_from,
        )  # fmt: skip
    except ValueError as err:  # RouteError included
        message = str(err)
        if message.startswith("the tolerance of"):  # too wide for the design or the route
            message = f"--tol: {message}"
        raise UserError(message) from None
    if json_out:
        emit_json(result.to_dict())
        return
    out = console()
    out.print(result.summary())
    table = new_table(title="first failure: segment and condition")
    table.add_column("where: condition")
    table.add_column("samples", justify="right")
    table.add_column("share", justify="right")
    for key, count in result.first_where.items():
        table.add_row(key, str(count), f"{count / result.samples:.2%}")
    if result.first_where:
        out.print(table)
    nominal = "works" if result.nominal.ok else "fails"
    out.print(f"nominal design {nominal}: {result.nominal.verdict()}")
