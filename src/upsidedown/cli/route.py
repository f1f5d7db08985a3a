"""Command: route. No physics here: parsing, tables and files.

* ``upsidedown route [ROUTE]`` evaluates a design along a route (default: the paper's Figure 2
  track) and writes the margin plot, the profile CSV and a JSON summary to ``--out``.

The studies along a route, ``design`` and ``robust``, are in :mod:`upsidedown.cli.studies`.
"""

from __future__ import annotations

from pathlib import Path

import typer

from ..route import (
    RouteError,
    RouteResult,
    builtin_route,
    evaluate_route,
    load_route,
    plot_route,
    route_report_section,
    write_profile_csv,
)
from . import app
from .common import (
    UserError,
    check_magnet_model,
    console,
    emit_json,
    new_table,
    output,
    robot_from,
    settings,
    shown,
)
from .options import (
    DesignOption,
    ForceOption,
    JsonOption,
    MagnetModelOption,
    out_option,
    resolution_option,
)

__all__ = [
    "load_route_arg",
    "route_inputs",
    "parse_vary",
    "parse_limit",
    "parse_tolerance",
    "write_route_outputs",
    "route_for_run",
]

#: Names that select a built-in route instead of a file ("builtin": the Figure 2 track).
BUILTIN_NAMES = ("figure2", "builtin", "window", "headings")

RouteArgument = typer.Argument(
    None,
    help="TOML route file (default, or 'figure2': the built-in Figure 2 track; 'window': an "
    "S-path on a vertical pane at headings 0, 90, 180 and 90 degrees; 'headings': every "
    "heading on a wall)",
)

ROUTE_FILES = {"plot": "route.png", "profile": "route_profile.csv", "summary": "route.json"}


def load_route_arg(path: Path | None):
    """The route in ``path`` or the built-in one; RouteError -> UserError (exit 2)."""
    builtin = path is None or (str(path) in BUILTIN_NAMES and not Path(path).exists())
    name = str(path) if str(path) in ("window", "headings") else "figure2"
    try:
        return builtin_route(name) if builtin else load_route(path)
    except RouteError as err:
        raise UserError(str(err)) from None


def route_inputs(
    route_file: Path | None, design: Path | None, magnet_model: str, resolution: float,
    finest: float,
):  # fmt: skip
    """The route, the design and the magnet model of a command; bad input is exit 2."""
    if not 0.05 <= resolution <= finest:
        raise UserError(f"--resolution must lie between 0.05 and {finest:g}, got {resolution:g}")
    route = load_route_arg(route_file)
    robot = robot_from(design)
    model = check_magnet_model(robot, magnet_model)
    check_route_model(route, model)
    return route, robot, model


def check_route_model(route, model: str) -> None:
    """Refuse a route with a heading under the finite-magnet model (exit 2, before computing):
    the three-dimensional model uses point dipoles."""
    headings = [
        i for i, seg in enumerate(route.segment) if getattr(seg, "headings_deg", None) is not None
    ]
    if model != "dipole" and headings:
        raise UserError(
            f"--magnet-model {model}: segment[{headings[0]}] has a heading; the "
            "three-dimensional model uses point dipoles (--magnet-model dipole)"
        )


def _evaluate(route, robot, **kwargs) -> RouteResult:
    try:
        return evaluate_route(route, robot, **kwargs)
    except RouteError as err:
        raise UserError(str(err)) from None


def write_route_outputs(result: RouteResult, out: Path) -> dict[str, Path]:
    """The plot, the profile CSV and the JSON summary of a route, in the folder ``out``."""
    from ..io import write_json

    paths = {k: out / v for k, v in ROUTE_FILES.items()}
    plot_route(result, paths["plot"])
    write_profile_csv(result, paths["profile"])
    write_json(result.to_dict(), paths["summary"])
    return paths


def route_for_run(robot, route, out: Path, magnet_model: str = "dipole", table_spec=None) -> dict:
    """For ``upsidedown run --route``: evaluate ``route`` (a :class:`~upsidedown.route.Route`,
    from :func:`load_route_arg`) and write the files into ``out``.

    Returns the JSON-ready ``summary``, the ``result``, the ``files`` and the report's route
    ``section`` (a builder reading ``ctx.extras["route"]``, for
    :func:`upsidedown.report.with_section`).
    """
    result = _evaluate(route, robot, magnet_model=magnet_model, table_spec=table_spec)
    paths = write_route_outputs(result, out)

    def section(ctx) -> str:
        res = ctx.extras.get("route")
        if res is None:
            return ""
        for label, key in (("route profile (CSV)", "profile"), ("route summary (JSON)", "summary")):
            ctx.add_data_file(ctx.out_dir / ROUTE_FILES[key], label)
        return route_report_section(res, ROUTE_FILES["plot"])

    return {"summary": result.to_dict(), "result": result, "files": paths, "section": section}


def _route_table(result: RouteResult) -> None:
    magnets = "" if result.magnet_model == "dipole" else f" ({result.magnet_model} magnets)"
    table = new_table(title=f"route {result.route.name}: {result.robot.name}{magnets}")
    for col, justify in (("#", "right"), ("segment", "left"), ("kind", "left"),
                         ("s (m)", "right"), ("verdict", "left"), ("worst T_mu", "right"),
                         ("weakest / first failure", "left")):  # fmt: skip
        table.add_column(col, justify=justify)
    for seg in result.segments:
        verdict = "[green]works[/]" if seg.works else "[red]FAILS[/]"
        margin = "undefined" if seg.worst_margin is None else f"{seg.worst_margin:.3f}"
        what = (
            f"{seg.first_failure.position}: {', '.join(seg.first_failure.failures)}"
            if seg.first_failure
            else seg.weakest
        )
        table.add_row(
            str(seg.index), seg.name, seg.kind, f"{seg.start_m:.3f}-{seg.end_m:.3f}", verdict,
            margin, what,
        )  # fmt: skip
    out = console()
    out.print(table)
    colour = "green" if result.ok else "red"
    out.print(f"[bold {colour}]{'works' if result.ok else 'fails'}[/]: {result.verdict()}")
    if result.first_failure is not None:
        for text in result.first_failure.explanations:
            out.print(f"    {text}")


@app.command("route")
def route_command(
    ctx: typer.Context,
    route_file: Path = RouteArgument,
    design: Path = DesignOption,
    out: Path = out_option(Path("upsidedown-route"), "folder for route.png, CSV and JSON"),
    resolution: float = resolution_option(
        1.0, "samples per segment, relative to the default (2 deg on bends)"
    ),
    magnet_model: str = MagnetModelOption,
    json_out: bool = JsonOption,
    force: bool = ForceOption,
) -> None:
    """Evaluate the design along a whole route: margin and forces along the path, the first
    failure (where, which condition) and the weakest point of every segment.

    A route file lists [[segment]] tables in driving order, kind = floor (mode coupled or
    alone), straight (theta_deg), bend (theta_from_deg, theta_to_deg, radius_m, face), ramp
    (angle_deg, end_thickness_m, direction up or down) or park (action park or engage); each
    may set thickness_m (default: the design's). Example: upsidedown/data/figure2_route.toml.
    """
    route, robot, magnet_model = route_inputs(route_file, design, magnet_model, resolution, 20)
    with output(out, "folder", force=force) as claim:  # refused here, before computing
        result = _evaluate(
            route,
            robot,
            resolution=resolution,
            magnet_model=magnet_model,
            table_spec=settings(ctx).table_spec,
        )
        written = write_route_outputs(result, claim.temp)
    paths = {key: out / path.name for key, path in written.items()}
    if json_out:
        emit_json({**result.to_dict(), "files": {k: str(v) for k, v in paths.items()}})
        return
    _route_table(result)
    console().print(f"plot, profile and summary written to {shown(out)}/")


# ``design`` and ``robust`` (``studies.py``) register after ``route``, in the order ``--help``
# lists them, and their parsers stay importable from here.
from .studies import parse_limit, parse_tolerance, parse_vary  # noqa: E402
