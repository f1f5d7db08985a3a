"""Measurement files: CSV in SI units, one kind of measurement per file, told by its columns.

=============  ==========================================================  ========================
kind           required columns                                            optional columns
=============  ==========================================================  ========================
pair_force     ``face_gap_m``, ``force_N``                                 ``lateral_offset_m`` (0),
                                                                           ``interaction``
                                                                           (``attract``/``repel``),
                                                                           ``force_sd_N``
break_free     ``master_mass_kg``, ``t_min_m``                             ``t_min_sd_m``
slip_bend      ``master_mass_kg``, ``t_m``, ``rho_m``, ``theta_slip_deg``  ``theta_sd_deg``
slip_flat      ``t_m``, ``theta_slip_deg``                                 ``master_mass_kg``,
                                                                           ``theta_sd_deg``
=============  ==========================================================  ========================

* ``pair_force``: the axial force between the design's two magnets, coaxial (or offset
  sideways by ``lateral_offset_m``) at a gap ``face_gap_m`` between their faces, positive in the
  sense of the interaction (a pull for ``attract``, a push for ``repel``).
* ``break_free``: Experiment 1 (paper Section 5.1): the thinnest parking gap at which the
  master drives away from the parked slave, on the floor.
* ``slip_bend``: Experiment 2 (Section 5.2): the angle ``theta`` (-90 floor, 0 wall, +90
  ceiling) at which the robot first fails climbing a bend of radius ``rho_m`` from the floor.
* ``slip_flat``: the same on a straight sheet tilted to ``theta`` (the inclination at which it
  first fails, climbing from the floor); the master mass defaults to the design's.

Lines starting with ``#`` are comments (a file's header may state its source); blank lines
are skipped. Values are plain numbers in the unit the column name states (``t_m`` in metres,
``theta_slip_deg`` in degrees): a unit in a value, a missing value, a negative gap, columns
that fit no kind are :class:`MeasurementError` naming the file, line and column.

A :class:`Measurements` holds SI arrays (angles in radians) and the line of each point.
"""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..design import Cart, Robot, Sheet
from ..io.inputs import read_text_file

__all__ = [
    "Kind",
    "KINDS",
    "Measurements",
    "MeasurementError",
    "read_measurements",
    "kind_of_columns",
    "check_fits_design",
]

Array = NDArray[np.float64]


class MeasurementError(ValueError):
    """A measurement file that cannot be used: the message names file, line and column."""

    def __init__(self, message: str, file: str = "", line: int | None = None, column: str = ""):
        super().__init__(message)
        self.file, self.line, self.column = file, line, column


@dataclass(frozen=True)
class Kind:
    """A kind of measurement: its columns and how its error is stated.

    ``measured`` is the measured column, ``sd`` its standard-deviation column; ``error_unit``
    is ``relative`` (forces, gaps: ``(model - measured) / measured``) or ``deg`` (angles:
    ``model - measured`` in degrees).
    """

    name: str
    required: tuple[str, ...]
    optional: dict[str, object]
    measured: str
    sd: str
    error_unit: str
    description: str

    @property
    def columns(self) -> tuple[str, ...]:
        return self.required + tuple(self.optional)


KINDS: dict[str, Kind] = {
    k.name: k
    for k in (
        Kind(
            "pair_force",
            ("face_gap_m", "force_N"),
            {"lateral_offset_m": 0.0, "interaction": "attract", "force_sd_N": None},
            "force_N",
            "force_sd_N",
            "relative",
            "force between the two magnets at a face gap",
        ),
        Kind(
            "break_free",
            ("master_mass_kg", "t_min_m"),
            {"t_min_sd_m": None},
            "t_min_m",
            "t_min_sd_m",
            "relative",
            "break-free parking gap (Experiment 1)",
        ),
        Kind(
            "slip_bend",
            ("master_mass_kg", "t_m", "rho_m", "theta_slip_deg"),
            {"theta_sd_deg": None},
            "theta_slip_deg",
            "theta_sd_deg",
            "deg",
            "slip angle climbing a bend (Experiment 2)",
        ),
        Kind(
            "slip_flat",
            ("t_m", "theta_slip_deg"),
            {"master_mass_kg": None, "theta_sd_deg": None},
            "theta_slip_deg",
            "theta_sd_deg",
            "deg",
            "slip angle on a straight sheet",
        ),
    )
}

#: Columns that must be > 0 (gaps, masses, radii, standard deviations).
_POSITIVE = {
    "face_gap_m",
    "master_mass_kg",
    "t_min_m",
    "t_m",
    "rho_m",
    "force_sd_N",
    "t_min_sd_m",
    "theta_sd_deg",
}
_TEXT = {"interaction": ("attract", "repel")}


def _largest(model: type, name: str) -> float:
    """The largest value a design file accepts for ``model``'s field ``name``."""
    return next(m.le for m in model.model_fields[name].metadata if hasattr(m, "le"))


#: Columns with an upper end: the design file's field for the same quantity (a sheet of
#: 0.5 m or a 10^9 kg master is a slip of the unit, not a measurement), by column.
_LARGEST = {
    "t_m": ("sheet.thickness_m", _largest(Sheet, "thickness_m")),
    "t_min_m": ("sheet.park_thickness_m", _largest(Sheet, "park_thickness_m")),
    "rho_m": ("sheet.bend_radius_m", _largest(Sheet, "bend_radius_m")),
    "master_mass_kg": ("master.mass_kg", _largest(Cart, "mass_kg")),
    "face_gap_m": ("a magnet's height_m", 1.0),  # two magnets' faces, at most 1 m apart
    "lateral_offset_m": ("a cart's x, wheel_x_m", _largest(Cart, "wheel_x_m")),
}
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


@dataclass(frozen=True)
class Measurements:
    """The points of one measurement file, SI (angles in radians).

    Attributes
    ----------
    file : str - the file's name as given (for messages and reports).
    kind : Kind
    lines : int array (n,) - the line of each point in the file (1 = first line).
    measured : array (n,) - the measured quantity, SI (N, m, rad).
    sd : array (n,) or None - its standard deviation, SI, when the file gives one.
    inputs : dict of str to array (n,) - the other columns, SI, by column name with angles in
        radians under ``*_rad``; optional columns take their default (``master_mass_kg`` of a
        ``slip_flat`` file missing it is absent: the design's mass applies); ``interaction``
        becomes the bool array ``attract``.
    header : list of str - the comment lines of the file, without ``#``.
    """

    file: str
    kind: Kind
    lines: NDArray[np.int64]
    measured: Array
    sd: Array | None
    inputs: dict[str, Array]
    header: list[str] = field(default_factory=list)

    @property
    def n(self) -> int:
        return int(self.lines.size)


def kind_of_columns(columns: list[str]) -> Kind | None:
    """The kind whose required columns are all present and which knows every column."""
    have = set(columns)
    for kind in KINDS.values():
        if set(kind.required) <= have <= set(kind.columns):
            return kind
    return None


def _describe_kinds() -> str:
    return "; ".join(
        f"{k.name}: {', '.join(k.required)}"
        + (f" [optional {', '.join(k.optional)}]" if k.optional else "")
        for k in KINDS.values()
    )


def _columns_error(name: str, line: int, columns: list[str]) -> MeasurementError:
    known = {c for k in KINDS.values() for c in k.columns}
    unknown = [c for c in columns if c not in known]
    have = set(columns)
    # the kind that needs the fewest missing columns, for a hint
    best = min(KINDS.values(), key=lambda k: len(set(k.required) - have))
    missing = [c for c in best.required if c not in have]
    details = []
    if unknown:
        details.append(f"unknown column(s) {', '.join(unknown)}")
    if missing:
        details.append(f"a {best.name} file would need {', '.join(missing)}")
    extra = [c for c in columns if c in known and c not in best.columns]
    if not unknown and not missing and extra:
        details.append(f"{', '.join(extra)} do(es) not belong in a {best.name} file")
    return MeasurementError(
        f"{name}:{line}: the columns {', '.join(columns)} fit no kind of measurement "
        f"({'; '.join(details)}). Kinds: {_describe_kinds()}",
        name,
        line,
    )


#: Units a value might carry by mistake, per column unit: factor to the column's unit.
_UNIT_SLIPS = {
    "m": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6, "in": 0.0254},
    "kg": {"kg": 1.0, "g": 1e-3},
    "N": {"N": 1.0, "mN": 1e-3, "kN": 1e3, "gf": 9.80665e-3},
    "deg": {"deg": 1.0, "°": 1.0, "rad": 180.0 / math.pi},
}
_WHAT = {"_sd_": "a standard deviation", "mass": "a mass", "rho": "a radius"}


def _unit_hint(text: str, column: str) -> str:
    """A hint for a value typed with a unit (``3mm`` in ``t_m``), or an empty string."""
    match = re.fullmatch(rf"\s*({_NUMBER.pattern})\s*([^\d\s]+)\s*", text)
    if not match:
        return ""
    unit = column.rsplit("_", 1)[-1]
    factor = _UNIT_SLIPS.get(unit, {}).get(match.group(2))
    plain = f"values are plain numbers in the column's unit ({unit}), without a unit"
    if factor is None:
        return f"; {plain}"
    return f"; {plain}: write {float(match.group(1)) * factor:.6g} for {text.strip()}"


def _number(text: str, name: str, line: int, column: str) -> float:
    where = f"{name}:{line}: column {column}"
    if text == "":
        raise MeasurementError(f"{where}: missing value", name, line, column)
    try:
        value = float(text)
    except ValueError:
        hint = _unit_hint(text, column)
        if not hint and re.search(r"\d,\d", text):
            hint = "; use a point as the decimal separator"
        raise MeasurementError(
            f"{where}: {text!r} is not a number{hint}", name, line, column
        ) from None
    if not math.isfinite(value):
        raise MeasurementError(f"{where}: {text!r} is not a finite number", name, line, column)
    if column in _POSITIVE and value <= 0:
        what = next((w for key, w in _WHAT.items() if key in f"_{column}"), "a gap")
        raise MeasurementError(f"{where}: {text!r}: {what} must be > 0", name, line, column)
    if column in _LARGEST and abs(value) > _LARGEST[column][1]:
        field_name, largest = _LARGEST[column]
        unit = column.rsplit("_", 1)[-1]
        raise MeasurementError(
            f"{where}: {text!r} is more than {largest:g} {unit}, the most a design file "
            f"accepts for {field_name}; is the unit right?",
            name,
            line,
            column,
        )
    if column.startswith("theta_slip") and not -90.0 <= value <= 90.0:
        raise MeasurementError(
            f"{where}: {text!r} is outside [-90, 90] degrees (-90 floor, 0 wall, 90 ceiling)",
            name,
            line,
            column,
        )
    return value


def read_measurements(path: str | os.PathLike, name: str | None = None) -> Measurements:
    """Read and check one measurement file (see the module notes).

    Parameters
    ----------
    path : path of the CSV file.
    name : how the file is named in messages (default: ``path`` as given).

    Raises
    ------
    MeasurementError
        A file that cannot be read, columns that fit no kind, a bad value (naming file, line
        and column).
    """
    name = os.fspath(path) if name is None else name
    text = read_text_file(
        path,
        "measurement file",
        lambda message: MeasurementError(message, name),
        text_format="CSV",
        name=name,
    )
    header_comments: list[str] = []
    rows: list[tuple[int, list[str]]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            if not rows:
                header_comments.append(stripped[1:].strip())
            continue
        cells = next(csv.reader([raw]))
        rows.append((number, [c.strip() for c in cells]))
    if not rows:
        raise MeasurementError(f"{name}: no header line and no data (only comments?)", name)
    header_line, columns = rows[0]
    if any(c == "" for c in columns):
        raise MeasurementError(f"{name}:{header_line}: an empty column name", name, header_line)
    duplicates = sorted({c for c in columns if columns.count(c) > 1})
    if duplicates:
        raise MeasurementError(
            f"{name}:{header_line}: column {duplicates[0]} appears twice", name, header_line
        )
    kind = kind_of_columns(columns)
    if kind is None:
        raise _columns_error(name, header_line, columns)
    data = rows[1:]
    if not data:
        raise MeasurementError(f"{name}: a header but no data lines", name, header_line)
    values: dict[str, list] = {c: [] for c in columns}
    lines = []
    for number, cells in data:
        if len(cells) != len(columns):
            raise MeasurementError(
                f"{name}:{number}: {len(cells)} values for {len(columns)} columns "
                f"({', '.join(columns)})",
                name,
                number,
            )
        for column, cell in zip(columns, cells, strict=True):
            if column in _TEXT:
                allowed = _TEXT[column]
                if cell not in allowed:
                    raise MeasurementError(
                        f"{name}:{number}: column {column}: {cell!r}; expected "
                        + " or ".join(allowed),
                        name,
                        number,
                        column,
                    )
                values[column].append(cell)
            else:
                values[column].append(_number(cell, name, number, column))
        lines.append(number)
    return _assemble(name, kind, columns, values, lines, header_comments)


def _assemble(name, kind: Kind, columns, values, lines, header) -> Measurements:
    n = len(lines)
    measured = np.asarray(values[kind.measured], dtype=float)
    sd = np.asarray(values[kind.sd], dtype=float) if kind.sd in values else None
    if kind.error_unit == "deg":
        measured = np.radians(measured)
        sd = None if sd is None else np.radians(sd)
    if kind.name == "pair_force" and sd is None and np.any(measured == 0):
        k = int(np.flatnonzero(measured == 0)[0])
        raise MeasurementError(
            f"{name}:{lines[k]}: column force_N: 0: a relative error needs a non-zero force "
            "(give force_sd_N to weight by absolute error instead)",
            name,
            lines[k],
            "force_N",
        )
    inputs: dict[str, Array] = {}
    for column in kind.columns:
        if column in (kind.measured, kind.sd):
            continue
        if column == "interaction":
            cells = values.get(column) or [kind.optional[column]] * n
            inputs["attract"] = np.array([c == "attract" for c in cells])
            continue
        if column in values:
            inputs[column] = np.asarray(values[column], dtype=float)
        elif kind.optional.get(column) is not None:
            inputs[column] = np.full(n, float(kind.optional[column]))
    return Measurements(
        file=name,
        kind=kind,
        lines=np.asarray(lines, dtype=np.int64),
        measured=measured,
        sd=sd,
        inputs=inputs,
        header=list(header),
    )


def check_fits_design(robot: Robot, data: Measurements) -> None:
    """Refuse the rows of a slip file whose sheet the design cannot drive on: a bend
    (``rho_m``, with its ``t_m``, on the design's face) its carts or magnets do not fit, a sheet
    a convex face cannot take; raises :class:`MeasurementError` naming the line (the design's
    own checks, :class:`upsidedown.design.Robot`)."""
    from pydantic import ValidationError

    from ..io import format_validation

    if "t_m" not in data.inputs:
        return
    rho = data.inputs.get("rho_m")
    seen: set[tuple[float, float | None]] = set()
    for k, t in enumerate(data.inputs["t_m"]):
        sheet = (float(t), None if rho is None else float(rho[k]))
        if sheet in seen:
            continue
        seen.add(sheet)
        changes: dict[str, object] = {
            "sheet.thickness_m": sheet[0],
            "sheet.park_thickness_m": max(sheet[0], robot.sheet.park_thickness_m),
        }
        if sheet[1] is not None:
            changes["sheet.bend_radius_m"] = sheet[1]
        try:
            robot.replace(**changes)
        except ValidationError as err:
            problems = format_validation(err, data.file).splitlines()[1:]
            line = int(data.lines[k])
            columns = "t_m" if sheet[1] is None else "t_m, rho_m"
            raise MeasurementError(
                f"{data.file}:{line}: columns {columns}: the design cannot drive this sheet: "
                + "; ".join(p.strip() for p in problems),
                data.file,
                line,
                "rho_m" if sheet[1] is not None else "t_m",
            ) from None
