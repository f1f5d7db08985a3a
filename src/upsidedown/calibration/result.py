"""The outcome of a calibration: the fitted parameters with their uncertainty, the errors of
every file before and after, and the JSON of ``calibrate --json`` (SI).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .parameters import FITTABLE
from .validate import DatasetErrors

__all__ = ["Calibration", "ParameterEstimate"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ParameterEstimate:
    """One fitted parameter (SI). ``stderr``/``ci95`` are None where they cannot be had."""

    name: str
    initial: float
    value: float
    stderr: float | None
    ci95: tuple[float, float] | None
    lower: float
    upper: float
    at_bound: bool

    def to_dict(self) -> dict:
        """The JSON of one parameter in ``calibrate --json`` (SI, with its unit)."""
        entry = FITTABLE[self.name]
        return {
            "initial": self.initial,
            "value": self.value,
            "stderr": self.stderr,
            "ci95": None if self.ci95 is None else list(self.ci95),
            "unit": entry.unit,
            "symbol": entry.symbol,
            "bounds": [self.lower, self.upper],
            "at_bound": self.at_bound,
        }


@dataclass(frozen=True)
class Calibration:
    """The outcome of :func:`~upsidedown.calibration.fit.calibrate` (SI)."""

    magnet_model: str
    parameters: list[ParameterEstimate]
    correlation: Array | None
    covariance: Array | None
    before: list[DatasetErrors]
    after: list[DatasetErrors]
    converged: bool
    message: str
    evaluations: int
    residual_variance: float | None
    dof: int
    scatter: list[float | None]
    warnings: list[str] = field(default_factory=list)
    seconds: float = 0.0  # CPU time of the fit (process time), s

    @property
    def names(self) -> list[str]:
        """The fitted parameters' names, in order."""
        return [p.name for p in self.parameters]

    @property
    def values(self) -> dict[str, float]:
        """The fitted values by name (SI)."""
        return {p.name: p.value for p in self.parameters}

    def to_dict(self) -> dict:
        """The JSON of ``calibrate --json`` (and of ``calib.json``)."""
        datasets = []
        for k, (b, a) in enumerate(zip(self.before, self.after, strict=True)):
            datasets.append(
                {
                    "file": b.data.file,
                    "kind": b.data.kind.name,
                    "n": b.data.n,
                    "error_unit": b.data.kind.error_unit,
                    "rms_error_before": b.rms_error,
                    "rms_error_after": a.rms_error,
                    "mean_abs_error_before": b.mean_abs_error,
                    "mean_abs_error_after": a.mean_abs_error,
                    "max_abs_error_after": a.max_abs_error,
                    "paper_mean_abs_error_after": a.paper_mean_abs_error,
                    "weighting": "sd column" if b.data.sd is not None else "scatter of the file",
                    "scatter": self.scatter[k],
                }
            )
        points = []
        for b, a in zip(self.before, self.after, strict=True):
            for pb, pa in zip(b.points(), a.points(), strict=True):
                points.append(
                    {
                        "file": pb["file"],
                        "line": pb["line"],
                        "measured": pb["measured"],
                        "model_before": pb["model"],
                        "model_after": pa["model"],
                        "error_before": pb["error"],
                        "error_after": pa["error"],
                        "note_after": pa["note"],
                    }
                )
        matrix = lambda m: None if m is None else m.tolist()  # noqa: E731
        return {
            "converged": self.converged,
            "message": self.message,
            "magnet_model": self.magnet_model,
            "parameters": {p.name: p.to_dict() for p in self.parameters},
            "correlation": matrix(self.correlation),
            "covariance": matrix(self.covariance),
            "residual_variance": self.residual_variance,
            "dof": self.dof,
            "evaluations": self.evaluations,
            "cpu_seconds": self.seconds,
            "warnings": list(self.warnings),
            "datasets": datasets,
            "points": points,
        }
