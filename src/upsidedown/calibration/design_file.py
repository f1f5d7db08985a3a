"""A calibrated design file: the design with the fitted values, each line saying where it
came from ("calibrated from FILES: value ± standard error")."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence

from ..design import Robot
from ..io import atomic_write, design_to_toml
from .fit import Calibration
from .parameters import FITTABLE, apply, changed_paths

__all__ = ["calibrated_design", "calibrated_toml", "write_calibrated_design", "annotate_toml"]


def _number(value: float) -> str:
    return f"{value:.6g}"


def _estimate(value: float, stderr: float | None, unit: str) -> str:
    unit = f" {unit}" if unit and unit != "1" else ""
    if stderr is None:
        return f"{_number(value)}{unit} (no standard error: see the calibration's warnings)"
    return f"{_number(value)} ± {stderr:.2g}{unit}"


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
        entry = FITTABLE[p.name]
        estimate = _estimate(p.value, p.stderr, entry.unit)
        for path in changed_paths(p.name):
            if path.endswith("moment_Am2") and "polarization" in p.name:
                # the moment follows from the polarisation: m = J V / mu0
                cart = path.split(".")[0]
                magnet = getattr(robot, cart).magnet
                ratio = magnet.moment_Am2 / magnet.polarization
                se = None if p.stderr is None else p.stderr * ratio
                notes[path] = (
                    f"{source}: {_estimate(p.value * ratio, se, 'A·m²')} "
                    f"(from {p.name} = {estimate})"
                )
            else:
                notes[path] = f"{source}: {estimate}"
    return notes


def annotate_toml(text: str, notes: Mapping[str, str]) -> str:
    """Append ``[note]`` to the comment of each ``key = value`` line named by a dotted path
    in ``notes`` (the TOML written by :func:`upsidedown.io.design_to_toml`)."""
    out, table = [], ""
    for line in text.splitlines():
        header = re.fullmatch(r"\[([^\]]+)\]", line.strip())
        if header:
            table = header.group(1)
        key = re.match(r"([A-Za-z0-9_]+)\s*=", line)
        if key and not header:
            path = f"{table}.{key.group(1)}" if table else key.group(1)
            if path in notes:
                note = " ".join(notes[path].split())  # one line
                line = re.sub(r"\s*\[ASSUMED: [^\]]*\]", "", line)  # measured now
                line = line + (f"  [{note}]" if "#" in line else f"   # [{note}]")
        out.append(line)
    return "\n".join(out) + "\n"


def calibrated_toml(robot: Robot, calibration: Calibration, files: Sequence[str]) -> str:
    """The calibrated design as commented TOML (see :func:`calibrated_design`).

    A fitted ``gap_offset`` has no design field: it is stated in the header.
    """
    calibrated = calibrated_design(robot, calibration)
    text = annotate_toml(design_to_toml(calibrated), _notes(robot, calibration, files))
    header = [
        f"# Calibrated with upsidedown calibrate ({calibration.magnet_model} magnets) from "
        + ", ".join(os.fspath(f) for f in files)
        + ".",
    ]
    for p in calibration.parameters:
        if p.name == "gap_offset":
            header.append(
                "# gap_offset = "
                + _estimate(p.value, p.stderr, "m")
                + ": an extra gap between the magnets that this file has no field for; add"
            )
            header.append(
                "# it to your sheet thicknesses (or to a magnet height) when you use the design."
            )
    if not calibration.converged:
        header.append("# WARNING: the fit did not converge; these values are its last iterate.")
    return "\n".join(header) + "\n" + text


def write_calibrated_design(
    path: str | os.PathLike, robot: Robot, calibration: Calibration, files: Sequence[str]
) -> None:
    """Write :func:`calibrated_toml` to ``path`` atomically."""
    text = calibrated_toml(robot, calibration, files)
    with atomic_write(path) as fh:
        fh.write(text)
