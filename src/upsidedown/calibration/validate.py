"""Model against measurement, point by point and per file, as the paper states its errors.

The error of a point is

* relative for forces and gaps: ``(model - measured) / measured`` (``error_unit =
  "relative"``); for a break-free gap this is the paper's own metric for Experiment 1;
* absolute for angles, in degrees: ``model - measured`` (``error_unit = "deg"``); the paper's
  metric for Experiment 2 is Eq. 21's normalised error ``(theta_num - theta_exp) / (pi/2)``,
  given beside it (``paper_error``; docs/model.md, "Experiments (Eq. 21)": the mean of it and
  of its absolute value are both reported).

Per file: the mean, largest and root-mean-square absolute error (and the mean signed error, a
bias) over the points where the model has a value; points where it has none (a robot that
reaches the ceiling, a master that never breaks free in the searched range) are counted and
named, never averaged in.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..analysis import MagnetModelName
from ..design import Robot
from .measurements import Measurements
from .predict import Prediction, predictor
from .solvers import BREAK_FREE_RANGE_M, OK, STATUS_TEXT

__all__ = [
    "DatasetErrors",
    "Validation",
    "dataset_errors",
    "validate",
    "display_scale",
    "PAPER_METRIC",
]

Array = NDArray[np.float64]

#: The paper's own error metric for each kind of measurement.
PAPER_METRIC = {
    "pair_force": "relative error of the force",
    "break_free": "relative error of the break-free thickness (Experiment 1)",
    "slip_bend": "Eq. 21: (theta_num - theta_exp) / (pi/2) (Experiment 2)",
    "slip_flat": "Eq. 21: (theta_num - theta_exp) / (pi/2)",
}


def display_scale(data: Measurements) -> float:
    """Factor from SI to the unit of the file's measured column (N, m; rad -> deg)."""
    return 180.0 / math.pi if data.kind.error_unit == "deg" else 1.0


def _errors(data: Measurements, model: Array) -> Array:
    """Error of each point in the kind's error unit (relative, or degrees)."""
    if data.kind.error_unit == "deg":
        return np.degrees(model - data.measured)
    return (model - data.measured) / np.abs(data.measured)


def _note(status: int) -> str:
    lo, hi = BREAK_FREE_RANGE_M
    return STATUS_TEXT[int(status)].format(lo=f"{lo:g}", hi=f"{hi:g}")


@dataclass(frozen=True)
class DatasetErrors:
    """One file against the model.

    Attributes
    ----------
    data : Measurements
    magnet_model : str
    model : array (n,) - the model's value, SI (NaN where it has none).
    error : array (n,) - error in ``error_unit`` (NaN where the model has no value).
    status : int8 array (n,) - why the model has no value (0: it has one).
    """

    data: Measurements
    magnet_model: str
    model: Array
    error: Array
    status: NDArray[np.int8]

    @property
    def valid(self) -> NDArray[np.bool_]:
        return self.status == OK

    def _stat(self, fn) -> float | None:
        e = self.error[self.valid]
        return float(fn(e)) if e.size else None

    @property
    def mean_abs_error(self) -> float | None:
        return self._stat(lambda e: np.mean(np.abs(e)))

    @property
    def max_abs_error(self) -> float | None:
        return self._stat(lambda e: np.max(np.abs(e)))

    @property
    def rms_error(self) -> float | None:
        return self._stat(lambda e: np.sqrt(np.mean(e * e)))

    @property
    def mean_error(self) -> float | None:
        return self._stat(np.mean)

    @property
    def paper_errors(self) -> Array:
        """The paper's metric per point: Eq. 21 for angles, the relative error otherwise."""
        if self.data.kind.error_unit == "deg":
            return self.error / 90.0
        return self.error

    @property
    def paper_mean_error(self) -> float | None:
        """Mean of the paper's metric (signed: > 0 when the model slips later)."""
        e = self.paper_errors[self.valid]
        return float(np.mean(e)) if e.size else None

    @property
    def paper_mean_abs_error(self) -> float | None:
        e = self.paper_errors[self.valid]
        return float(np.mean(np.abs(e))) if e.size else None

    def summary(self) -> dict:
        """The file's line of the JSON: the keys of ``validate --json``, and more."""
        d = self.data
        return {
            "file": d.file,
            "kind": d.kind.name,
            "magnet_model": self.magnet_model,
            "n": d.n,
            "error_unit": d.kind.error_unit,
            "mean_abs_error": self.mean_abs_error,
            "max_abs_error": self.max_abs_error,
            "rms_error": self.rms_error,
            "mean_error": self.mean_error,
            "n_without_model": int(np.count_nonzero(~self.valid)),
            "paper_metric": PAPER_METRIC[d.kind.name],
            "paper_mean_abs_error": self.paper_mean_abs_error,
            "paper_mean_error": self.paper_mean_error,
        }

    def points(self) -> list[dict]:
        """One dict per point, in the file's units (N, m, deg)."""
        d, scale = self.data, display_scale(self.data)
        out = []
        for i in range(d.n):
            ok = bool(self.valid[i])
            out.append(
                {
                    "file": d.file,
                    "line": int(d.lines[i]),
                    "magnet_model": self.magnet_model,
                    "measured": float(d.measured[i] * scale),
                    "model": float(self.model[i] * scale) if ok else None,
                    "error": float(self.error[i]) if ok else None,
                    "paper_error": float(self.paper_errors[i]) if ok else None,
                    "note": _note(self.status[i]),
                    **{k: float(v[i]) for k, v in d.inputs.items() if v.dtype.kind == "f"},
                }
            )
        return out


def dataset_errors(data: Measurements, prediction: Prediction, magnet_model: str) -> DatasetErrors:
    """Errors of one file from the model's prediction for one parameter set (K = 1)."""
    value = np.asarray(prediction.value, dtype=float).reshape(-1)
    status = np.asarray(prediction.status).reshape(-1).astype(np.int8)
    model = np.where(status == OK, value, np.nan)
    return DatasetErrors(data, magnet_model, model, _errors(data, model), status)


@dataclass(frozen=True)
class Validation:
    """Every file against the model, for one or more magnet models."""

    datasets: list[DatasetErrors]

    def to_dict(self) -> dict:
        """``{"datasets": [...], "points": [...]}`` (the keys of ``validate --json``)."""
        return {
            "datasets": [e.summary() for e in self.datasets],
            "points": [p for e in self.datasets for p in e.points()],
        }


def validate(
    robot: Robot,
    datasets: Sequence[Measurements],
    magnet_models: Sequence[MagnetModelName] = ("dipole",),
    values: Mapping[str, float] | None = None,
    table_spec=None,
) -> Validation:
    """The model (at the design's values, or with ``values`` of fittable names) against
    every file, for each magnet model (finite magnets on the force table's grid
    ``table_spec``, default the full grid)."""
    out = []
    for magnet_model in magnet_models:
        for data in datasets:
            predict = predictor(robot, data, magnet_model, table_spec=table_spec)
            out.append(dataset_errors(data, predict(dict(values or {})), magnet_model))
    return Validation(out)
