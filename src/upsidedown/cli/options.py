"""The options the commands share, defined once, and their parsers.

Each shared option (``--design``, ``--json``, ``--magnet-model``, ``--force``, ``--out``,
``--t``, ``--theta``, ``--gamma``, ``--travel``, ``--park-offset``, ``--surface``, ``--rho``,
``--face``, ``--seed``, ``--resolution``) has one definition here, and an operating quantity
typed on the command line is parsed by :func:`parse_input` with the accepted range of the
registry (:data:`upsidedown.quantities.INPUTS`: ``--theta`` in [-180, 180] degrees, ``--gamma``
in [-89, 89]), not with numbers typed in each command. A new command takes its options from
here.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import typer

from ..design import Robot
from ..quantities import INPUTS
from .common import (
    UserError,
    check_sheet,
    parse_degrees,
    parse_length,
    parse_number,
)

__all__ = [
    "DesignOption",
    "JsonOption",
    "MagnetModelOption",
    "ForceOption",
    "out_option",
    "seed_option",
    "resolution_option",
    "POINT_HELP",
    "ThicknessOption",
    "ThetaOption",
    "GammaOption",
    "TravelOption",
    "ParkOffsetOption",
    "HeadingOption",
    "SurfaceOption",
    "FaceOption",
    "rho_option",
    "registry_range",
    "parse_input",
    "parse_surface",
    "parse_face",
    "check_surface_options",
    "point_options",
]

DesignOption = typer.Option(
    None,
    "--design",
    "-d",
    help="TOML design file (default: the built-in prototype)",
    dir_okay=False,
)
JsonOption = typer.Option(False, "--json", help="print JSON for machines instead of a table")
MagnetModelOption = typer.Option(
    "dipole", "--magnet-model", help="dipole (the paper's point dipoles) or finite (Magpylib)"
)
ForceOption = typer.Option(
    False,
    "--force",
    help="replace an existing output (a regular file, or a folder upsidedown wrote)",
)


def out_option(default: Path | None, what: str) -> Any:
    """``--out``/``-o``: where a command writes (``what``: "folder for the PNG and data")."""
    return typer.Option(default, "--out", "-o", help=what)


def seed_option(what: str) -> Any:
    """``--seed``: a whole number >= 0 (checked by :func:`upsidedown.cli.common.check_seed`)."""
    return typer.Option(0, "--seed", help=f"seed of {what} (reproducible)")


def resolution_option(default: float, what: str) -> Any:
    """``--resolution``: route sampling relative to the default (checked by the command)."""
    return typer.Option(default, "--resolution", help=what)


def registry_range(name: str) -> str:
    """The accepted range of the input ``name`` as the command line types it: ``[-180, 180]``
    (degrees for an angle), from :data:`upsidedown.quantities.INPUTS`."""
    q = INPUTS[name]
    return q.range_text(180.0 / math.pi if q.kind == "angle" else 1.0)


#: Help of the options of ``upsidedown point`` (the explorer's controls say the same).
POINT_HELP = {
    "t": "sheet thickness (m, or with unit: 3mm)",
    "theta": f"gravity angle in degrees: -90 floor, 0 wall, 90 ceiling, {registry_range('theta')}",
    "surface": "flat or cylinder",
    "rho": "bend radius of the master face (cylinder), m",
    "face": "concave (default) or convex (cylinder)",
    "gamma": f"ramp angle, degrees (flat), {registry_range('gamma')}",
    "travel": "travel L along the ramp, m (flat)",
    "park_offset": "park: master this far ahead of the parked slave, m",
    "heading": "heading in degrees on a flat sheet (three-dimensional model): 0 up, 90 across "
    f"(the master's +z side uphill), 180 down, {registry_range('heading')}",
}

ThicknessOption = typer.Option(None, "--t", help=POINT_HELP["t"])
ThetaOption = typer.Option("-90", "--theta", help=POINT_HELP["theta"])
GammaOption = typer.Option("0", "--gamma", help=POINT_HELP["gamma"])
TravelOption = typer.Option("0", "--travel", help=POINT_HELP["travel"])
ParkOffsetOption = typer.Option(None, "--park-offset", help=POINT_HELP["park_offset"])
HeadingOption = typer.Option(None, "--heading", help=POINT_HELP["heading"])
SurfaceOption = typer.Option("flat", "--surface", help=POINT_HELP["surface"])
FaceOption = typer.Option(None, "--face", help=POINT_HELP["face"])


def rho_option(default: str | None = None, what: str = POINT_HELP["rho"]) -> Any:
    """``--rho``: the bend radius of the master's face (m, or with a unit: 30cm)."""
    return typer.Option(default, "--rho", help=what)


def parse_input(name: str, text: str, option: str) -> float:
    """The operating input ``name`` of the registry typed as ``text`` for ``option``: SI
    (metres; an angle typed in degrees, returned in radians), refused (exit 2) outside the
    registry's range (:data:`upsidedown.quantities.INPUTS`)."""
    q = INPUTS[name]
    if q.kind == "angle":
        degrees = parse_degrees(text, option, math.degrees(q.low), math.degrees(q.high))
        return math.radians(degrees)
    if q.kind == "length":
        value = parse_length(text, option, allow_zero=not q.low_open)
    else:
        value = parse_number(text, option)
    why = q.check(value)
    if why:
        raise UserError(f"{option}: {why}")
    return value


def parse_surface(text: str) -> str:
    """``--surface``: ``flat`` or ``cylinder``."""
    if text not in ("flat", "cylinder"):
        raise UserError(f"--surface: expected 'flat' or 'cylinder', got {text!r}")
    return text


def parse_face(text: str | None) -> str | None:
    """``--face``: ``concave``, ``convex`` or not given (the design's)."""
    if text is not None and text not in ("concave", "convex"):
        raise UserError(f"--face: expected 'concave' or 'convex', got {text!r}")
    return text


def check_surface_options(surface: str, rho: str | None, face: str | None) -> None:
    """``--rho`` and ``--face`` only with ``--surface cylinder``."""
    if surface == "flat" and (rho is not None or face is not None):
        raise UserError("--rho and --face apply to --surface cylinder only")


def point_options(
    robot: Robot,
    t: str | None = None,
    theta: str = "-90",
    surface: str = "flat",
    rho: str | None = None,
    face: str | None = None,
    gamma: str = "0",
    travel: str = "0",
    park_offset: str | None = None,
    heading: str | None = None,
) -> dict[str, Any]:
    """The options of ``upsidedown point`` as typed (text: ``"3mm"``, ``"-30"``), checked and
    converted to the keyword arguments of :func:`upsidedown.analysis.operating_point` (SI,
    radians). A bad value or combination raises :class:`UserError` naming the option. With a
    ``heading`` the dict also holds ``heading_rad`` (the three-dimensional model,
    :func:`upsidedown.spatial.heading_point`, flat sheets only).
    """
    thickness = None if t is None else parse_input("t", t, "--t")
    theta_rad = parse_input("theta", theta, "--theta")
    surface = parse_surface(surface)
    face = parse_face(face)
    gamma_rad = parse_input("gamma", gamma, "--gamma")
    travel_m = parse_input("travel", travel, "--travel")
    offset = (
        None if park_offset is None else parse_input("park_offset", park_offset, "--park-offset")
    )
    if surface == "cylinder" and (offset is not None or gamma_rad != 0 or travel_m != 0):
        raise UserError("--park-offset, --gamma and --travel apply to flat sheets only")
    check_surface_options(surface, rho, face)
    if offset is not None and (gamma_rad != 0 or travel_m != 0):
        raise UserError("--park-offset (parking) cannot be combined with --gamma/--travel")
    rho_m = None if rho is None else parse_input("rho", rho, "--rho")
    if surface == "cylinder":
        check_sheet(robot, thickness, rho_m, face)
    extra: dict[str, Any] = {}
    if heading is not None:
        extra["heading_rad"] = parse_input("heading", heading, "--heading")
        if surface != "flat" or offset is not None or gamma_rad != 0 or travel_m != 0:
            raise UserError(
                "--heading: the three-dimensional model covers flat sheets only; drop "
                "--surface cylinder, --park-offset, --gamma and --travel"
            )
    return {
        **extra,
        "theta_rad": theta_rad,
        "thickness_m": thickness,
        "surface": surface,
        "bend_radius_m": rho_m,
        "face": face,
        "ramp_angle_rad": gamma_rad,
        "travel_m": travel_m,
        "park_offset_m": offset,
    }
