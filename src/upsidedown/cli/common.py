"""Shared pieces of the command line: units, design loading, errors, output. No physics."""

from __future__ import annotations

import errno
import json
import math
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import typer

try:  # Typer >= 0.26 vendors its own copy of click; its exceptions are the ones it handles
    from typer._click.exceptions import ClickException
except ImportError:  # pragma: no cover - older Typer on the real click
    from click import ClickException

from ..design import Robot, design_warnings, prototype
from ..io import DesignError, load_design, to_jsonable
from ..quantities import PLAUSIBLE_MAX_M

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec
__all__ = [
    "Settings",
    "settings",
    "UserError",
    "parse_length",
    "parse_angle",
    "parse_degrees",
    "parse_number",
    "robot_from",
    "check_sheet",
    "refuse_impossible",
    "check_output_location",
    "output",
    "ENVIRONMENT_ERRNOS",
    "check_magnet_model",
    "check_seed",
    "magnet_model_name",
    "emit_json",
    "console",
    "shown",
    "new_table",
]


@dataclass(frozen=True)
class Settings:
    """What the command line hands the library beyond the options typed.

    Given by whoever runs the app: ``main(argv, settings=...)`` or Typer's
    ``CliRunner().invoke(app, args, obj=Settings(...))``; a user gets the defaults.

    Attributes
    ----------
    table_spec : TableSpec or None
        Grid and mesh of the finite magnets' force table (None: the full grid; tests use a
        coarse one that builds in a second).
    """

    table_spec: TableSpec | None = None


def settings(ctx: typer.Context) -> Settings:
    """The :class:`Settings` of this invocation (the defaults when none were given)."""
    obj = ctx.find_root().obj
    return obj if isinstance(obj, Settings) else Settings()


class UserError(ClickException):
    """A mistake in what the user typed or gave us: message to stderr, exit status 2.

    It derives from the click exception class that Typer itself catches (Typer vendors click),
    so it never reaches the user as a traceback, whether the app runs through
    :func:`upsidedown.cli.main` or Typer's own entry points and test runner.
    """

    exit_code = 2

    def show(self, file=None) -> None:  # no traceback, one clear line
        typer.echo(f"error: {self.format_message()}", err=True, file=file)


_LENGTH_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "in": 0.0254}
_ANGLE_UNITS = {"deg": 1.0, "°": 1.0, "rad": 180.0 / math.pi}
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def _comma_hint(text: str) -> str:
    """A hint for a decimal comma (``1,5mm``), or an empty string."""
    return (
        "; use a point as the decimal separator (1.5, not 1,5)"
        if re.search(r"\d,\d", str(text))
        else ""
    )


def parse_number(text: str, what: str) -> float:
    """A finite number from ``text`` (in the option's unit); anything else is exit 2 naming
    ``what``.
    """
    try:
        value = float(text)
    except ValueError:
        raise UserError(f"{what}: {text!r} is not a number{_comma_hint(text)}") from None
    if not math.isfinite(value):
        raise UserError(f"{what}: {text!r} is not a finite number")
    return value


def _split_unit(text: str, what: str, units: dict[str, float], default: str) -> float:
    match = re.fullmatch(rf"\s*({_NUMBER})\s*([^\d\s]*)\s*", str(text))
    if not match:
        raise UserError(
            f"{what}: {text!r} is not a number (with an optional unit){_comma_hint(text)}"
        )
    number, unit = match.groups()
    unit = unit or default
    if unit not in units:
        raise UserError(f"{what}: unknown unit {unit!r} in {text!r}; use one of {', '.join(units)}")
    return parse_number(number, what) * units[unit]


def _plausible_max(what: str) -> float | None:
    for token in re.findall(r"[A-Za-z_][\w-]*", what):
        name = token.strip("-").replace("-", "_")
        if name in PLAUSIBLE_MAX_M:
            return PLAUSIBLE_MAX_M[name]
    return None


def parse_length(
    text: str,
    what: str,
    positive: bool = True,
    allow_zero: bool = False,
    max_m: float | None = None,
) -> float:
    """Metres from ``"0.003"``, ``"3mm"``, ``"0.3 m"``, ``"30cm"``.

    A value above ``max_m`` (default: :data:`upsidedown.quantities.PLAUSIBLE_MAX_M` for the
    option, else 10 m) is
    refused with a hint when it reads as millimetres: ``--t 3`` -> "did you mean 3mm?".
    """
    value = _split_unit(text, what, _LENGTH_UNITS, "m")
    if positive and (value < 0 or (value == 0 and not allow_zero)):
        raise UserError(f"{what}: must be {'>= 0' if allow_zero else '> 0'}, got {text!r}")
    limit = max_m if max_m is not None else (_plausible_max(what) or 10.0)
    if abs(value) > limit:
        bare = re.fullmatch(rf"\s*{_NUMBER}\s*", str(text)) is not None
        hint = (
            f"; lengths are in metres unless a unit is given: did you mean {text.strip()}mm?"
            if bare and abs(value) / 1000 <= limit
            else ""
        )
        raise UserError(
            f"{what}: {text!r} is {value:g} m, more than the plausible {limit:g} m{hint}"
        )
    return value


def parse_angle(text: str, what: str, lo: float = -360.0, hi: float = 360.0) -> float:
    """Radians from degrees (``"90"``, ``"90deg"``) or radians (``"1.2rad"``); the range
    ``[lo, hi]`` is in degrees."""
    return math.radians(parse_degrees(text, what, lo, hi))


def parse_degrees(text: str, what: str, lo: float = -360.0, hi: float = 360.0) -> float:
    """Degrees from ``"90"``, ``"90deg"`` or ``"1.2rad"``, refused outside ``[lo, hi]``."""
    degrees = _split_unit(text, what, _ANGLE_UNITS, "deg")
    if not lo <= degrees <= hi:
        shown = (
            f"{text!r}"
            if re.fullmatch(rf"\s*{_NUMBER}\s*(deg|°)?\s*", str(text))
            else (f"{text!r} = {degrees:.4g} degrees")
        )
        raise UserError(f"{what}: {shown} is out of range [{lo:g}, {hi:g}] degrees")
    return degrees


def robot_from(design: Path | None) -> Robot:
    """The design in ``design`` (TOML), or the built-in prototype."""
    if design is None:
        return prototype()
    try:
        robot = load_design(design)
    except DesignError as err:
        raise UserError(str(err)) from None
    for path, message in design_warnings(robot):
        typer.echo(f"warning: {design}: {path}: {message}", err=True)
    return robot


def check_sheet(
    robot: Robot,
    thickness_m: float | None = None,
    bend_radius_m: float | None = None,
    face: str | None = None,
    options: str = "--t/--rho/--face",
) -> Robot:
    """The design with the sheet the options describe, validated like a design file.

    Catches what the physics would silently get wrong: carts that do not fit on the bend,
    a convex face thinner than the sheet. The parking gap is widened to ``thickness_m`` if
    needed (it is not what the options are about).
    """
    from pydantic import ValidationError

    from ..io import format_validation

    changes: dict[str, object] = {}
    if thickness_m is not None:
        changes["sheet.thickness_m"] = thickness_m
        changes["sheet.park_thickness_m"] = max(thickness_m, robot.sheet.park_thickness_m)
    if bend_radius_m is not None:
        changes["sheet.bend_radius_m"] = bend_radius_m
    if face is not None:
        changes["sheet.face"] = face
    try:
        return robot.replace(**changes)
    except ValidationError as err:
        problems = format_validation(err, options).splitlines()[1:]
        details = "; ".join(p.strip() for p in problems)
        raise UserError(f"{options} do not fit the design: {details}") from None


#: OSError numbers that say the machine refused (full disk, read-only, permissions, a file
#: size limit), not a bug: bad input (exit 2) naming the path.
ENVIRONMENT_ERRNOS = frozenset(
    getattr(errno, name)
    for name in ("ENOSPC", "EDQUOT", "EROFS", "EACCES", "EPERM", "EFBIG", "ENAMETOOLONG")
    if hasattr(errno, name)
)


def check_output_location(
    path: Path, option: str = "--out", kind: Literal["file", "folder"] = "file", force: bool = True
) -> None:
    """Refuse (exit 2) an output that cannot be written there, before any computing, without
    creating anything: :func:`upsidedown.io.check_output`. With the default ``force`` only
    the location is checked (the existing-output rule is :func:`output`'s)."""
    from ..io import OutputRefusedError, check_output

    try:
        check_output(path, kind, force=force, option=option)
    except OutputRefusedError as err:
        raise UserError(str(err)) from None


@contextmanager
def output(
    path: Path,
    kind: Literal["file", "folder"],
    *,
    force: bool = False,
    option: str | None = "--out",
) -> Iterator[Any]:
    """Claim a command's output: :func:`upsidedown.io.claim_output`, the rule every writer
    follows (see :mod:`upsidedown.io.atomic`), with its refusals and a write the machine
    refuses (a full disk, no permission, a file size limit) turned into exit status 2 naming
    the path. Yields the :class:`~upsidedown.io.Claim`: write into ``claim.temp``.
    """
    from ..io import OutputRefusedError, claim_output

    try:
        with claim_output(path, kind, force=force, option=option) as claim:
            yield claim
    except OutputRefusedError as err:
        raise UserError(str(err)) from None
    except OSError as err:
        if err.errno not in ENVIRONMENT_ERRNOS:
            raise
        raise UserError(f"cannot write to {path}: {err.strerror or err}") from None


def magnet_model_name(name: str) -> str:
    """``--magnet-model``: the name, refused (exit 2) unless it names a magnet model."""
    from ..analysis import check_magnet_model as library_check

    try:
        return library_check(name, "--magnet-model")
    except ValueError as err:
        raise UserError(str(err)) from None


def check_magnet_model(robot: Robot, name: str, what: str = "--magnet-model finite") -> str:
    """The magnet model name, refused (exit 2) when unknown or when the design cannot use it.

    The finite-magnet model needs each magnet's dimensions (a cylinder or a block); a bare
    point dipole has none; and one magnet a cart (magnet arrays use point dipoles).
    """
    name = magnet_model_name(name)
    if name == "finite":
        from ..magnetics.finite import robot_missing_dimensions
        from ..spatial.params import has_arrays

        if has_arrays(robot):
            raise UserError(
                f"{what}: the design's magnet arrays ([[cart.magnets]] or a magnet_row of more "
                "than one) use point dipoles; the finite-magnet model covers one magnet a cart"
            )

        missing = [field for fields in robot_missing_dimensions(robot).values() for field in fields]
        if missing:
            raise UserError(
                f"{what}: the magnets need dimensions; {', '.join(missing)} "
                f"{'is' if len(missing) == 1 else 'are'} not set (give diameter_m and length_m "
                "for a cylinder, or width_m, depth_m and length_m for a block)"
            )
    return name


def check_seed(seed: int) -> int:
    """``--seed``: refused (exit 2) unless a whole number >= 0
    (:func:`upsidedown.quantities.check_seed`)."""
    from ..quantities import check_seed as library_check

    try:
        library_check(seed, "--seed:")
    except ValueError as err:
        raise UserError(str(err)) from None
    return seed


def emit_json(data: Any) -> None:
    """Print ``data`` as JSON on stdout (SI values; NaN and infinities refused, never written)."""
    sys.stdout.write(json.dumps(to_jsonable(data), indent=2, allow_nan=False) + "\n")


def console():
    """The Rich console of command output (stdout).

    Lines are never wrapped (``soft_wrap``): a path or a value printed on one line stays one
    line whatever the terminal's width, so it can be copied or read by a script.
    """
    from rich.console import Console

    return Console(soft_wrap=True)


#: The option that sets each input of :class:`upsidedown.analysis.Configuration`, the unit
#: it is shown in and the factor from SI.
_OPTIONS = {
    "travel_m": ("--travel", "mm", 1e3),
    "ramp_angle_rad": ("--gamma", "deg", 180 / math.pi),
    "thickness_m": ("--t", "mm", 1e3),
    "bend_radius_m": ("--rho", "m", 1.0),
}


def _shown_limit(value: float, bound: str, unit: str, scale: float) -> str:
    """``value`` (SI) to 4 significant digits, rounded towards the possible side (down for the
    largest possible value, up for the smallest), in ``unit``."""
    shown_value = value * scale
    if shown_value == 0:
        return f"0 {unit}"
    factor = 10.0 ** (3 - math.floor(math.log10(abs(shown_value))))
    rounding = math.floor if bound == "largest" else math.ceil
    return f"{rounding(shown_value * factor) / factor:g} {unit}"


def refuse_impossible(limit) -> None:
    """Refuse (exit 2) a configuration that an option made impossible, naming the option and
    the nearest value that is possible (``limit``: an :class:`upsidedown.analysis.GeometryLimit`,
    or None: nothing to refuse)."""
    if limit is None:
        return
    why = "; ".join(limit.explanations)
    if limit.name == "face":
        raise UserError(
            f"--face {limit.value}: this configuration cannot exist: {why}; on the "
            f"{limit.limit} face it can"
        )
    if limit.name not in _OPTIONS:  # several inputs, only together impossible
        options = " and ".join(_OPTIONS[n][0] if n in _OPTIONS else "--face"
                               for n in limit.name.split(", "))  # fmt: skip
        raise UserError(f"{options} together describe a configuration that cannot exist: {why}")
    option, unit, scale = _OPTIONS[limit.name]
    raise UserError(
        f"{option} {limit.value * scale:.4g} {unit}: this configuration cannot exist: {why}; "
        f"the {limit.bound} possible {option} here is "
        f"{_shown_limit(limit.limit, limit.bound, unit, scale)}"
    )


def shown(value: object) -> str:
    """``value`` (a path, a name the user typed) as text for Rich markup: brackets escaped."""
    from rich.markup import escape

    return escape(str(value))


def new_table(title: str | None = None, **kwargs: Any):
    """A Rich table whose cells fold onto the next line instead of being cut with "…".

    ``add_column`` defaults to ``overflow="fold"``: a number in a narrow terminal keeps all its
    digits.
    """
    from rich.table import Table

    class FoldingTable(Table):
        def add_column(self, *args: Any, overflow: str = "fold", **options: Any) -> None:
            super().add_column(*args, overflow=overflow, **options)

    return FoldingTable(title=title, **kwargs)
