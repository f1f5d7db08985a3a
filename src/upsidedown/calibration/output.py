"""The output folder of a calibration: ``calib.json``, ``points.csv`` and one figure per file.

``calib.json`` is :meth:`Calibration.to_dict` plus the files and the design it started from:
what ``robust --calibration`` reads to sample the fitted parameters from their covariance.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from ..design import Robot
from ..io import atomic_write, write_json
from .result import Calibration

__all__ = ["write_calibration_folder", "CALIBRATION_JSON"]

#: Name of the calibration's JSON in the output folder.
CALIBRATION_JSON = "calib.json"


def _figure_base(folder: Path, file: str, taken: set[str]) -> Path:
    stem = Path(file).stem or "measurements"
    name, k = stem, 2
    while name in taken:
        name, k = f"{stem}-{k}", k + 1
    taken.add(name)
    return folder / f"{name}-measured"


def write_calibration_folder(
    folder: Path, robot: Robot, calibration: Calibration, result: dict, files: Sequence[str]
) -> list[Path]:
    """Write the calibration's files into ``folder`` (which exists); returns their paths."""
    from ..figures.measured import save_measurement_figure  # noqa: PLC0415 - Matplotlib

    folder = Path(folder)
    written = []
    path = folder / CALIBRATION_JSON
    write_json({**result, "files": list(files), "design": robot}, path)
    written.append(path)
    path = folder / "points.csv"
    with atomic_write(path) as fh:
        writer = csv.writer(fh)
        writer.writerow(
            ["file", "line", "measured", "model_before", "model_after", "error_after", "note"]
        )
        for p in result["points"]:
            writer.writerow(
                [
                    p["file"],
                    p["line"],
                    p["measured"],
                    "" if p["model_before"] is None else p["model_before"],
                    "" if p["model_after"] is None else p["model_after"],
                    "" if p["error_after"] is None else p["error_after"],
                    p["note_after"],
                ]
            )
    written.append(path)
    taken: set[str] = set()
    for before, after in zip(calibration.before, calibration.after, strict=True):
        base = _figure_base(folder, before.data.file, taken)
        written.extend(save_measurement_figure(base, before, after).values())
    return written
