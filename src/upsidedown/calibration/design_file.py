"""A calibrated design file: the design with the fitted values, each line saying where it
came from ("calibrated from FILES: value ± standard error"), and a header that names every
fitted parameter with its interval (read back by :func:`read_fitted`, for the report)."""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from pathlib import Path

from ..design import Robot
from ..io import atomic_write, design_to_toml
from .parameters import FITTABLE, apply, changed_paths
from .result import Calibration

__all__ = [
    "calibrated_design",
    "calibrated_toml",
    "write_calibrated_design",
    "read_fitted",
    "FITTED_PREFIX",
]

#: Header lines of a calibrated design file that name a fitted parameter start with this.
FITTED_PREFIX = "fitted:"
_FITTED = re.compile(
    r"#\s*fitted:\s*(?P<name>\w+)\s*=\s*(?P<value>\S+)\s*±\s*(?P<stderr>\S+)\s*(?P<unit>[^(]*?)\s*"
    r"\(95 % interval (?P<lo>\S+) to (?P<hi>\S+)\)"
)


def _unit(unit: str) -> str:
    return f" {unit}" if unit and unit != "1" else ""


def _estimate(value: float, stderr: float | None, unit: str) -> str:
    if stderr is None:
        return f"{value:.6g}{_unit(unit)} (no standard error: see the calibration's warnings)"
    return f"{value:.6g} ± {stderr:.2g}{_unit(unit)}"


def calibrated_design(robot: Robot, calibration: Calibration) -> Robot:
    """The design with the calibration's fitted values written into its fields."""
    return apply(robot, calibration.values).model_copy(
        update={"name": f"{robot.name} (calibrated)"}
    )


def _notes(robot: Robot, calibration: Calibration, files: Sequence[str]) -> dict[str, str]:
    """Comment for each design field the calibration set (dotted path -> text)."""
    source = "calibrated from " + ", ".join(os.fspath(f) for f in files)
    notes: dict[str, str] = {}
    for p in calibration.parameters:
        estimate = _estimate(p.value, p.stderr, FITTABLE[p.name].unit)
        for path in changed_paths(p.name):
            if path.endswith("moment_Am2") and "polarization" in p.name:
                # the moment follows from the polarisation: m = J V / mu0
                magnet = getattr(robot, path.split(".")[0]).magnet
                ratio = magnet.moment_Am2 / magnet.polarization
                se = None if p.stderr is None else p.stderr * ratio
                notes[path] = (
                    f"{source}: {_estimate(p.value * ratio, se, 'A·m²')} "
                    f"(from {p.name} = {estimate})"
                )
            else:
                notes[path] = f"{source}: {estimate}"
    return notes


def _header(calibration: Calibration, files: Sequence[str]) -> list[str]:
    lines = [
        f"Calibrated with upsidedown calibrate ({calibration.magnet_model} magnets) from "
        + ", ".join(os.fspath(f) for f in files)
        + "."
    ]
    for p in calibration.parameters:
        unit = FITTABLE[p.name].unit
        if p.stderr is None or p.ci95 is None:
            lines.append(f"{FITTED_PREFIX} {p.name} = {p.value:.6g}{_unit(unit)} (no interval)")
        else:
            lo, hi = p.ci95
            lines.append(
                f"{FITTED_PREFIX} {p.name} = {p.value:.6g} ± {p.stderr:.2g}{_unit(unit)} "
                f"(95 % interval {lo:.6g} to {hi:.6g})"
            )
    if any(p.name == "gap_offset" for p in calibration.parameters):
        lines += [
            "gap_offset is an extra gap between the magnets that a design file has no field",
            "for: add it to your sheet thicknesses (or to a magnet height) when you use the",
            "design; robust --calibration adds it to every sheet thickness and parking gap.",
        ]
    if not calibration.converged:
        lines.append("WARNING: the fit did not converge; these values are its last iterate.")
    return lines


def calibrated_toml(robot: Robot, calibration: Calibration, files: Sequence[str]) -> str:
    """The calibrated design as commented TOML (see :func:`calibrated_design`)."""
    return design_to_toml(
        calibrated_design(robot, calibration),
        notes=_notes(robot, calibration, files),
        header=_header(calibration, files),
    )


def write_calibrated_design(
    path: str | os.PathLike, robot: Robot, calibration: Calibration, files: Sequence[str]
) -> None:
    """Write :func:`calibrated_toml` to ``path`` atomically."""
    text = calibrated_toml(robot, calibration, files)
    with atomic_write(path) as fh:
        fh.write(text)


def read_fitted(path: str | os.PathLike) -> list[dict]:
    """The fitted parameters a calibrated design file names in its header: ``name``,
    ``value``, ``stderr``, ``unit``, ``ci95`` (SI), in order; empty for any other design."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return []
    out = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        match = _FITTED.match(line)
        if match and match["name"] in FITTABLE:
            out.append(
                {
                    "name": match["name"],
                    "value": float(match["value"]),
                    "stderr": float(match["stderr"]),
                    "unit": match["unit"].strip(),
                    "ci95": [float(match["lo"]), float(match["hi"])],
                }
            )
    return out
