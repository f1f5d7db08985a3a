"""Fit named parameters of the model to measurements: bounded nonlinear least squares.

The fit (``scipy.optimize.least_squares``, trust-region reflective, bounds from
:mod:`.parameters`) starts from the design's values and minimises ``sum r_i^2`` with

``r_i = (model_i - measured_i) / s_i``

* ``s_i`` the point's standard deviation when its file has a ``_sd`` column;
* otherwise ``s_i = sigma_f |measured_i|`` for forces and gaps (a relative residual) and
  ``s_i = sigma_f`` (in degrees) for angles, with ``sigma_f`` the scatter of file ``f`` about
  the model, estimated from the fit itself: ``sigma_f^2 = sum_f e^2 n / (n_f (n - p))`` with
  ``e`` the relative or degree errors of the file's points, iterated with the fit until it
  settles. Files in different units thus count by their own precision; with a single file
  this is plain least squares on relative (or degree) residuals, whatever ``sigma_f``.

The Jacobian is a central difference of the model, all ``2p`` parameter sets in one batched
evaluation, with steps ``1e-4 max(|x|, typical)`` (one-sided at a bound). The model's roots
are solved far tighter than that step moves them (break-free gaps to 1e-12 m, slip angles to
1e-10 rad; :mod:`.solvers`), so the difference sees the model, not solver noise.

At the optimum: the covariance ``s^2 (J^T J)^-1`` with the residual variance
``s^2 = sum r^2 / (n - p)``, standard errors, 95 % intervals (Student's t with ``n - p``
degrees of freedom), correlations, and warnings naming the parameters the data cannot tell
apart (a singular or near-singular Jacobian, a correlation above 0.95, a parameter the data
do not depend on, fewer points than parameters).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares
from scipy.stats import t as student_t

from ..analysis import MagnetModelName
from ..design import Robot
from ..progress import task
from .measurements import Measurements
from .parameters import bounds, check_names, design_value, typical
from .predict import PairForceBackend, Predictor, predictor
from .result import Calibration, ParameterEstimate
from .validate import dataset_errors

__all__ = [
    "Calibration",
    "ParameterEstimate",
    "calibrate",
    "model_jacobian",
    "RELATIVE_STEP",
    "CORRELATION_WARNING",
]

Array = NDArray[np.float64]

#: Relative finite-difference step of the Jacobian (times ``max(|x|, typical)``).
RELATIVE_STEP = 1e-4
#: Correlations above this (in absolute value) get a warning.
CORRELATION_WARNING = 0.95
#: Singular values of the column-scaled Jacobian below this fraction of the largest: the
#: parameters along that direction cannot be told apart.
SINGULAR_RCOND = 1e-6
#: Floors of a file's estimated scatter (relative; degrees): no file gets infinite weight.
_SCATTER_FLOOR = {"relative": 1e-4, "deg": 1e-3}
_REWEIGHT_ROUNDS = 8


class _Problem:
    """Residuals and their Jacobian over every file, with the files' weights."""

    def __init__(self, robot, datasets, names, magnet_model, backend, progress, table_spec):
        self.robot, self.datasets, self.names = robot, list(datasets), list(names)
        self.magnet_model = magnet_model
        self.predictors: list[Predictor] = [
            predictor(robot, d, magnet_model, tuple(names), backend, table_spec)
            for d in self.datasets
        ]
        self.progress = progress or (lambda evaluations: None)
        self.evaluations = 0
        self.scatter = [self.initial_scatter(d) for d in self.datasets]
        self._cache: tuple[bytes, list] | None = None

    @staticmethod
    def initial_scatter(data: Measurements) -> float | None:
        if data.sd is not None:
            return None
        return 0.05 if data.kind.error_unit == "relative" else 1.0

    def models(self, x: Array) -> list:
        """Predictions of every file at parameter sets ``x`` (K, p): one batched call each."""
        x = np.atleast_2d(x)
        values = {name: x[:, j] for j, name in enumerate(self.names)}
        out = [predict(values) for predict in self.predictors]
        self.evaluations += x.shape[0]
        self.progress(self.evaluations)
        return out

    def denominators(self) -> Array:
        """``s_i`` of every point (SI, the model's unit), in file order."""
        parts = []
        for data, scatter in zip(self.datasets, self.scatter, strict=True):
            if data.sd is not None:
                parts.append(data.sd)
            elif data.kind.error_unit == "relative":
                parts.append(scatter * np.abs(data.measured))
            else:
                parts.append(np.full(data.n, math.radians(scatter)))
        return np.concatenate(parts)

    def measured(self) -> Array:
        return np.concatenate([d.measured for d in self.datasets])

    def _stack(self, predictions) -> Array:
        return np.concatenate([p.value for p in predictions], axis=1)

    def residuals(self, x: Array) -> Array:
        key = np.asarray(x, dtype=float).tobytes()
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, self.models(np.asarray(x)[None, :]))
        model = self._stack(self._cache[1])[0]
        return (model - self.measured()) / self.denominators()

    def jacobian(self, x: Array, lower: Array, upper: Array, relative_step: float) -> Array:
        """Jacobian of the residuals (n, p)."""
        jac = model_jacobian(self.models, self.names, x, lower, upper, relative_step)
        return jac / self.denominators()[:, None]

    def update_scatter(self, x: Array) -> float:
        """Re-estimate each unweighted file's scatter at ``x``; the largest relative change."""
        predictions = self.models(np.asarray(x)[None, :])
        n = sum(d.n for d in self.datasets)
        p = len(self.names)
        change = 0.0
        for k, (data, pred) in enumerate(zip(self.datasets, predictions, strict=True)):
            if data.sd is not None:
                continue
            errors = dataset_errors(data, pred, self.magnet_model).error
            e = np.where(np.isfinite(errors), errors, 0.0)
            dof = max(n - p, 1)
            new = math.sqrt(float(np.sum(e * e)) * n / (data.n * dof))
            new = max(new, _SCATTER_FLOOR[data.kind.error_unit])
            change = max(change, abs(new / self.scatter[k] - 1.0))
            self.scatter[k] = new
        return change


def model_jacobian(
    models: Callable[[Array], list],
    names: Sequence[str],
    x: Array,
    lower: Array | None = None,
    upper: Array | None = None,
    relative_step: float = RELATIVE_STEP,
) -> Array:
    """Derivative of the model's values at every point with respect to the parameters.

    Central differences with steps ``relative_step * max(|x_j|, typical_j)`` (``typical``: a
    size of the parameter's unit, :func:`.parameters.typical`; one-sided where
    a step would leave the bounds), all ``2p`` parameter sets in one batched evaluation.

    Parameters
    ----------
    models : callable - ``models(sets)`` with ``sets`` of shape (K, p) returns one
        :class:`~.predict.Prediction` per file (values (K, n_f), SI).
    names : the p fittable names, in the order of ``x``.
    x : array (p,) - where, SI.
    lower, upper : arrays (p,), optional - bounds.
    relative_step : float.

    Returns
    -------
    array (n, p) - d model_i / d x_j, SI per SI, files in order.
    """
    x = np.asarray(x, dtype=float)
    p = x.size
    lower = np.full(p, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    upper = np.full(p, np.inf) if upper is None else np.asarray(upper, dtype=float)
    steps = np.array([typical(n) for n in names])
    h = relative_step * np.maximum(np.abs(x), steps)
    plus = np.where(x + h > upper, x, x + h)
    minus = np.where(x - h < lower, x, x - h)
    sets = np.concatenate([np.tile(x, (p, 1)), np.tile(x, (p, 1))])
    sets[np.arange(p), np.arange(p)] = plus
    sets[p + np.arange(p), np.arange(p)] = minus
    model = np.concatenate([pred.value for pred in models(sets)], axis=1)
    return ((model[:p] - model[p:]) / (plus - minus)[:, None]).T


def _diagnostics(names, jac, residuals, values):
    """Covariance, standard errors, correlations and warnings at the optimum.

    Parameters the data do not depend on, and combinations the data cannot separate (singular
    directions of the column-scaled Jacobian), get no standard error; the others' are
    computed with those held at their values (the warning says so).
    """
    n, p = jac.shape
    warnings: list[str] = []
    dof = n - p
    norms = np.linalg.norm(jac, axis=0)
    flat = norms <= 1e-12 * max(float(norms.max()), 1e-300)
    for j in np.flatnonzero(flat):
        warnings.append(
            f"the measurements do not depend on {names[j]}: it cannot be fitted from them"
        )
    if n < p:
        warnings.append(
            f"fewer points ({n}) than fitted parameters ({p}: {', '.join(names)}): "
            "the data cannot determine them all"
        )
    unknown = flat.copy()
    used = np.flatnonzero(~flat)
    if used.size:
        scaled = jac[:, used] / norms[used]
        _, s, vt = np.linalg.svd(scaled, full_matrices=True)
        s = np.concatenate([s, np.zeros(used.size - s.size)])  # n < p: zero singular values
        for k in np.flatnonzero(s < SINGULAR_RCOND * s[0]):
            involved = used[np.abs(vt[k]) > 0.2]
            unknown[involved] = True
            warnings.append(
                "the measurements cannot tell apart "
                + " and ".join(names[j] for j in involved)
                + " (a singular Jacobian: only a combination of them is determined)"
            )
    variance = float(residuals @ residuals / dof) if dof > 0 else None
    if dof == 0:
        warnings.append(
            f"as many points as parameters ({n}): no residual variance, no standard errors"
        )
    cov = np.full((p, p), np.nan)
    stderr: list[float | None] = [None] * p
    ci: list[tuple[float, float] | None] = [None] * p
    known = np.flatnonzero(~unknown)
    if variance is not None and known.size:
        if unknown.any():
            warnings.append(
                "the standard errors of "
                + ", ".join(names[j] for j in known)
                + " hold "
                + ", ".join(names[j] for j in np.flatnonzero(unknown))
                + " at the fitted value"
            )
        sub = jac[:, known]
        cov[np.ix_(known, known)] = variance * np.linalg.inv(sub.T @ sub)
        quantile = float(student_t.ppf(0.975, dof))
        for j in known:
            sd = float(math.sqrt(cov[j, j]))
            stderr[j] = sd
            ci[j] = (float(values[j] - quantile * sd), float(values[j] + quantile * sd))
    sd_all = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore"):
        corr = cov / np.outer(sd_all, sd_all)
    for i in range(p):
        for j in range(i + 1, p):
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > CORRELATION_WARNING:
                warnings.append(
                    f"{names[i]} and {names[j]} are correlated ({corr[i, j]:+.3f}): the "
                    "measurements hardly tell them apart; their intervals are wide together"
                )
    return cov, corr, stderr, ci, variance, max(dof, 0), warnings


def calibrate(
    robot: Robot,
    datasets: Sequence[Measurements],
    names: Sequence[str],
    magnet_model: MagnetModelName = "dipole",
    *,
    progress: Callable[[int], None] | None = None,
    pair_force_backend: PairForceBackend = "auto",
    max_evaluations: int | None = None,
    relative_step: float = RELATIVE_STEP,
    table_spec=None,
) -> Calibration:
    """Fit ``names`` (see :data:`.parameters.FITTABLE`) to ``datasets``, from the design's values.

    Parameters
    ----------
    robot : Robot - the design: starting values and everything not fitted.
    datasets : measurement files (:func:`.measurements.read_measurements`).
    names : fittable names.
    magnet_model : "dipole" or "finite".
    progress : callable, optional - called with the number of model evaluations so far (the
        evaluations are also reported to :func:`upsidedown.progress.task`).
    pair_force_backend : see :func:`.predict.predictor`.
    max_evaluations : int, optional - budget of least-squares iterations (default 50 per
        parameter).
    relative_step : float - finite-difference step of the Jacobian, relative.
    table_spec : TableSpec, optional - grid of the finite magnets' force table (default: the
        full grid).
    """
    with task(f"calibration of {', '.join(names)}: model evaluations") as advance:
        done = [0]

        def counted(evaluations: int) -> None:
            advance(evaluations - done[0])
            done[0] = evaluations
            if progress is not None:
                progress(evaluations)

        settings = (pair_force_backend, max_evaluations, relative_step, table_spec)
        return _fit(robot, datasets, names, magnet_model, counted, *settings)


def _fit(robot, datasets, names, magnet_model, progress, pair_force_backend, max_evaluations,
         relative_step, table_spec) -> Calibration:  # fmt: skip
    """:func:`calibrate` itself (the same arguments, all given)."""
    started = time.process_time()
    names = list(check_names(list(names)))
    if not names:
        raise ValueError("give at least one parameter to fit")
    if not datasets:
        raise ValueError("give at least one measurement file")
    x0 = np.array([design_value(robot, n) for n in names])
    lower, upper = (np.array(b) for b in zip(*(bounds(robot, n) for n in names), strict=True))
    if "gap_offset" in names:  # every gap stays positive
        gaps = [d.inputs[c] for d in datasets for c in ("face_gap_m", "t_m") if c in d.inputs] + [
            d.measured for d in datasets if d.kind.name == "break_free"
        ]
        j = names.index("gap_offset")
        lower[j] = max(lower[j], -0.9 * float(np.min(np.concatenate(gaps))))
    if np.any(x0 < lower) or np.any(x0 > upper):
        j = int(np.flatnonzero((x0 < lower) | (x0 > upper))[0])
        raise ValueError(
            f"the design's {names[j]} = {x0[j]:g} is outside the fit's bounds "
            f"[{lower[j]:g}, {upper[j]:g}]"
        )
    problem = _Problem(
        robot, datasets, names, magnet_model, pair_force_backend, progress, table_spec
    )
    before_predictions = problem.models(x0[None, :])
    before = [
        dataset_errors(d, p, magnet_model)
        for d, p in zip(problem.datasets, before_predictions, strict=True)
    ]
    budget = max_evaluations or 50 * len(names)
    x = x0.copy()
    for _round in range(_REWEIGHT_ROUNDS):
        result = least_squares(
            problem.residuals,
            x,
            jac=lambda v: problem.jacobian(v, lower, upper, relative_step),
            bounds=(lower, upper),
            method="trf",
            x_scale="jac",
            max_nfev=budget,
        )
        x = result.x
        converged = bool(result.success and result.status > 0)
        if not converged or all(d.sd is not None for d in problem.datasets):
            break
        if problem.update_scatter(x) < 1e-3:
            break
    jac = problem.jacobian(x, lower, upper, relative_step)
    residuals = problem.residuals(x)
    cov, corr, stderr, ci, variance, dof, warnings = _diagnostics(names, jac, residuals, x)
    after_predictions = problem.models(x[None, :])
    after = [
        dataset_errors(d, p, magnet_model)
        for d, p in zip(problem.datasets, after_predictions, strict=True)
    ]
    at_bound = np.asarray(result.active_mask) != 0
    for j in np.flatnonzero(at_bound):
        warnings.append(
            f"{names[j]} ended at its bound {x[j]:g}: the data pull it further; the interval "
            "assumes it is free"
        )
    for e in after:
        bad = int(np.count_nonzero(~e.valid))
        if bad:
            warnings.append(
                f"{e.data.file}: the model has no value at {bad} point(s) after the fit "
                "(see the notes); they enter the fit at the end of the range"
            )
    parameters = [
        ParameterEstimate(
            name,
            float(x0[j]),
            float(x[j]),
            stderr[j],
            ci[j],
            float(lower[j]),
            float(upper[j]),
            bool(at_bound[j]),
        )
        for j, name in enumerate(names)
    ]
    return Calibration(
        magnet_model=magnet_model,
        parameters=parameters,
        correlation=corr,
        covariance=cov,
        before=before,
        after=after,
        converged=converged,
        message=str(result.message),
        evaluations=problem.evaluations,
        residual_variance=variance,
        dof=dof,
        scatter=list(problem.scatter),
        warnings=warnings,
        seconds=time.process_time() - started,
    )
