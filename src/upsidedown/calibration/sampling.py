"""A calibration's uncertainty as samples: the fitted parameters drawn from their covariance.

``calib.json`` (written by ``upsidedown calibrate --out``) holds each fitted parameter's value
and the covariance of the estimates. :func:`load_calibration` reads and checks it;
:func:`sample_parameters` draws the parameters from the multivariate normal distribution the
fit estimated (those without a standard error stay at their fitted value, and are named);
:func:`design_overrides` turns the draws into the statics' and the route's per-sample design
values (moments from polarisations; a gap offset becomes an extra sheet thickness).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..design import Robot
from ..io.inputs import read_text_file
from .parameters import FITTABLE, UnknownParameterError, bounds, check_names, resolve

__all__ = [
    "CalibrationFile",
    "CalibrationFileError",
    "load_calibration",
    "sample_parameters",
    "design_overrides",
]

Array = NDArray[np.float64]


class CalibrationFileError(ValueError):
    """A calibration JSON that cannot be used: the message names the file and the key."""


@dataclass(frozen=True)
class CalibrationFile:
    """What a calibration JSON says: fitted values and their covariance (SI)."""

    path: str
    names: tuple[str, ...]
    values: Array
    covariance: Array  # NaN rows/columns for parameters without a standard error
    magnet_model: str
    converged: bool

    @property
    def uncertain(self) -> tuple[str, ...]:
        """Names with a standard error (the ones that are sampled)."""
        diag = np.diag(self.covariance)
        return tuple(n for n, v in zip(self.names, diag, strict=True) if np.isfinite(v) and v > 0)

    @property
    def fixed(self) -> tuple[str, ...]:
        return tuple(n for n in self.names if n not in self.uncertain)


def load_calibration(path: str | os.PathLike) -> CalibrationFile:
    """Read and check a calibration JSON (``calib.json`` of ``upsidedown calibrate --out``)."""
    name = os.fspath(path)
    text = read_text_file(path, "calibration file", CalibrationFileError, text_format="JSON")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise CalibrationFileError(f"{name}: not JSON ({err.msg}, line {err.lineno})") from None
    except RecursionError:  # "[[[[..." within the size cap: deeper than Python parses
        raise CalibrationFileError(
            f"{name}: not a calibration file: its lists or tables are nested too deeply"
        ) from None
    if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
        raise CalibrationFileError(
            f"{name}: no 'parameters' table; expected the calib.json written by "
            "'upsidedown calibrate --out'"
        )
    names = tuple(data["parameters"])
    if not names:
        raise CalibrationFileError(f"{name}: 'parameters' is empty")
    try:
        check_names(list(names))
    except UnknownParameterError as err:
        raise CalibrationFileError(f"{name}: parameters: {err}") from None
    values = []
    for key in names:
        value = (
            data["parameters"][key].get("value")
            if isinstance(data["parameters"][key], dict)
            else None
        )
        if (
            not isinstance(value, (int, float))
            or isinstance(value, bool)
            or not math.isfinite(value)
        ):
            raise CalibrationFileError(f"{name}: parameters.{key}.value: expected a number")
        values.append(float(value))
    cov = data.get("covariance")
    p = len(names)
    try:
        matrix = np.array(
            [[math.nan if c is None else float(c) for c in row] for row in cov], dtype=float
        )
    except (TypeError, ValueError):
        raise CalibrationFileError(
            f"{name}: covariance: expected a {p} x {p} matrix of numbers"
        ) from None
    if matrix.shape != (p, p):
        raise CalibrationFileError(
            f"{name}: covariance: expected a {p} x {p} matrix, got shape {matrix.shape}"
        )
    known = np.isfinite(np.diag(matrix))
    sub = matrix[np.ix_(known, known)]
    if not np.all(np.isfinite(sub)) or not np.allclose(sub, sub.T, rtol=1e-9, atol=0):
        raise CalibrationFileError(f"{name}: covariance: not a symmetric matrix")
    if sub.size and np.min(np.linalg.eigvalsh(sub)) < -1e-12 * np.max(np.abs(sub)):
        raise CalibrationFileError(f"{name}: covariance: not positive semi-definite")
    return CalibrationFile(
        path=name,
        names=names,
        values=np.array(values),
        covariance=matrix,
        magnet_model=str(data.get("magnet_model", "dipole")),
        converged=bool(data.get("converged", False)),
    )


def sample_parameters(
    calibration: CalibrationFile, robot: Robot, samples: int, rng: np.random.Generator
) -> dict[str, Array]:
    """``samples`` draws of every parameter (name -> array), from the fit's normal law.

    Parameters without a standard error keep their fitted value. A draw outside a
    parameter's bounds (a friction below 0, a polarisation above 2 T) is an error naming it,
    never clipped in silence: the calibration is then too uncertain to sample.
    """
    names = list(calibration.names)
    out = {n: np.full(samples, v) for n, v in zip(names, calibration.values, strict=True)}
    uncertain = [names.index(n) for n in calibration.uncertain]
    if uncertain:
        mean = calibration.values[uncertain]
        cov = calibration.covariance[np.ix_(uncertain, uncertain)]
        draws = rng.multivariate_normal(mean, cov, size=samples, method="eigh")
        for k, j in enumerate(uncertain):
            out[names[j]] = draws[:, k]
    for name, value in out.items():
        lower, upper = bounds(robot, name)
        if name == "gap_offset":
            lower = -math.inf
        bad = (value < lower) | (value > upper)
        if np.any(bad):
            raise CalibrationFileError(
                f"{calibration.path}: {name}: {int(np.count_nonzero(bad))} of {samples} draws "
                f"fall outside [{lower:g}, {upper:g}] {FITTABLE[name].unit}: the calibration is "
                "too uncertain to sample (measure more)"
            )
    return out


def design_overrides(robot: Robot, sampled: dict[str, Array]) -> dict[str, Array]:
    """Per-sample design values for the batched core and the route evaluation.

    Friction coefficients, moments (a polarisation becomes the moments ``J V / mu0``) and
    magnet heights by their override names; a gap offset becomes ``t_delta`` and
    ``t_park_delta``, added to every sheet thickness and parking gap.
    """
    res = resolve(robot, sampled)
    out = {k: np.asarray(v, dtype=float) for k, v in res.overrides.items()}
    if "gap_offset" in sampled:
        out["t_delta"] = np.asarray(res.gap_offset, dtype=float)
        out["t_park_delta"] = np.asarray(res.gap_offset, dtype=float)
    return out
