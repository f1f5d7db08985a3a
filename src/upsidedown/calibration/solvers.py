"""The model's side of Experiments 1 and 2, batched and solved tightly enough to differentiate.

A calibration differentiates the model's break-free gap and slip angle with respect to its
parameters by finite differences; a root found to a loose tolerance, or a minimum taken on a
grid, would put its noise into that derivative. Here:

* :func:`break_free_gaps` - Experiment 1 (Section 5.1): the thinnest parking gap at which the
  master breaks free of the parked slave, the root in ``t`` of the worst traction margin over
  the drive-away (Section 3.4, Eq. 19). The worst margin is taken on a grid of offsets and then
  refined on finer grids and a parabola (so it is a smooth function of ``t``, not a grid
  minimum that jumps as the grid slides), and the root is bracketed on a grid of gaps and
  refined with the vectorised Illinois iteration to ``xtol_m`` (default 1e-12 m).
* :func:`first_failure_angles` - Experiment 2 (Section 5.2) and its straight-sheet analogue:
  the first angle from the floor at which an operating condition fails (Eq. 20), bracketed on
  a grid of angles, bisected on the failure indicator and refined on the failing condition's
  own quantity to ``xtol_rad`` (default 1e-10 rad).

The experiments are those of docs/model.md, "Experiments (Eq. 21)"; the drive-away that of
docs/model.md, "Parking and engaging (Section 3.4)". Both work on every point of a batch at
once (points x parameter sets) and return a status per point: :data:`OK`, or why the model has
no value there (the value is then clamped to the end of the range, so that a fit still sees a
finite residual).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray

from ..analysis import MagnetModelName, make_params
from ..conditions import Failure
from ..design import Robot
from ..statics import illinois, solve_parked

__all__ = [
    "OK",
    "BELOW_RANGE",
    "ABOVE_RANGE",
    "FAILS_AT_START",
    "REACHES_TOP",
    "NO_VALUE",
    "STATUS_TEXT",
    "break_free_gaps",
    "worst_margins",
    "first_failure_angles",
    "BREAK_FREE_RANGE_M",
    "ANGLE_GRID_POINTS",
]

Array = NDArray[np.float64]

#: Status of a model value.
OK, BELOW_RANGE, ABOVE_RANGE, FAILS_AT_START, REACHES_TOP, NO_VALUE = 0, 1, 2, 3, 4, 5
STATUS_TEXT = {
    OK: "",
    BELOW_RANGE: "breaks free at every gap from {lo} m: clamped there",
    ABOVE_RANGE: "never breaks free up to {hi} m: clamped there",
    FAILS_AT_START: "fails already on the floor (-90 deg)",
    REACHES_TOP: "reaches the ceiling without failing: clamped at +90 deg",
    NO_VALUE: "no value (the magnets touch or overlap)",
}

#: Range of sheet thickness searched for the break-free gap, m.
BREAK_FREE_RANGE_M = (1e-4, 0.2)
#: Drive-away offsets: from 0 to this many magnet distances, on a grid of this many points.
_PARK_DISTANCES, _PARK_GRID = 12.0, 121
#: Gaps of the bracketing grid for the break-free root (geometric over the range).
_GAP_GRID = 16
#: Finer grids around the worst margin's grid minimum, and their points.
_REFINE_LEVELS, _REFINE_POINTS = 4, 21
#: Angles from floor to ceiling for the first-failure bracket (1 degree apart).
ANGLE_GRID_POINTS = 181


def _take(overrides: Mapping[str, Array], idx: NDArray[np.intp]) -> dict[str, Array]:
    """Overrides (flat arrays over the batch) at the points ``idx``, as columns (b, 1)."""
    return {k: v[idx][:, None] for k, v in overrides.items()}


def _margin_or_lifted(eq) -> Array:
    # a lifted wheel counts as -1 (it cannot drive away), as in the analysis of Experiment 1
    return np.where(np.isnan(eq.traction_margin), -1.0, eq.traction_margin)


def worst_margins(
    robot: Robot,
    magnet_model: MagnetModelName,
    overrides: Mapping[str, Array],
    thickness: Array,
    idx: NDArray[np.intp],
    theta: float,
    table_spec=None,
) -> Array:
    """Worst traction margin over the drive-away, refined, at gaps ``thickness`` (b,), m.

    ``overrides`` are flat arrays over a batch (statics overrides, e.g. ``master_mass``);
    ``idx`` (b,) picks the batch point of each gap; ``theta`` is the gravity angle (rad).

    The margin is taken on a grid of offsets from 0 to :data:`_PARK_DISTANCES` magnet
    distances; around the grid's minimum, :data:`_REFINE_LEVELS` finer grids of
    :data:`_REFINE_POINTS` offsets each narrow the bracket (by a factor of about 10 each), and
    the parabola through the finest grid's three lowest neighbours gives the minimum. The
    result is a smooth function of the gap (to ~1e-12 of the margin), which a grid minimum
    is not.
    """
    params = make_params(robot, magnet_model, table_spec, **_take(overrides, idx))
    t = thickness[:, None]
    h_r = np.broadcast_to(params.master.height, t.shape)[:, 0]
    h_f = np.broadcast_to(params.slave.height, t.shape)[:, 0]
    span = _PARK_DISTANCES * (h_r + thickness + h_f)
    offsets = np.linspace(0.0, 1.0, _PARK_GRID)[None, :] * span[:, None]
    rows = np.arange(thickness.size)
    for level in range(_REFINE_LEVELS + 1):
        margin = _margin_or_lifted(solve_parked(params, t, theta, offsets))
        k = np.clip(np.argmin(margin, axis=1), 1, offsets.shape[1] - 2)
        if level == _REFINE_LEVELS:
            break
        lo, hi = offsets[rows, k - 1], offsets[rows, k + 1]
        offsets = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, _REFINE_POINTS)
    f0, f1, f2 = (margin[rows, k + j] for j in (-1, 0, 1))
    curvature = f0 - 2.0 * f1 + f2
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = f1 - (f2 - f0) ** 2 / (8.0 * curvature)
    # a parabola only where the three points bracket a minimum (the margin may be flat, -1)
    usable = (curvature > 0) & (f1 <= f0) & (f1 <= f2)
    return np.where(usable, np.minimum(vertex, f1), np.min(margin, axis=1))


def break_free_gaps(
    robot: Robot,
    magnet_model: MagnetModelName,
    master_mass_kg: Array,
    overrides: Mapping[str, Array],
    gap_offset_m: Array,
    theta_rad: float = -math.pi / 2,
    t_range_m: tuple[float, float] = BREAK_FREE_RANGE_M,
    xtol_m: float = 1e-12,
    table_spec=None,
) -> tuple[Array, NDArray[np.int8]]:
    """Break-free sheet thickness (m) of every point of a batch (Experiment 1).

    Parameters
    ----------
    robot : Robot - the design (values not overridden).
    magnet_model : "dipole" or "finite".
    master_mass_kg : array (B), kg - master mass of each point.
    overrides : dict of arrays (B) - statics overrides (:data:`upsidedown.statics.OVERRIDES`).
    gap_offset_m : array (B), m - extra gap between the magnets: the magnets see ``t + offset``.
    theta_rad : float, rad - gravity orientation (-pi/2: on the floor, as in the paper).
    t_range_m : (float, float), m - sheet thicknesses searched (from where the magnets'
        gap ``t + offset`` is at least the lower end).
    xtol_m : float, m - tolerance of the root.
    table_spec : TableSpec, optional - grid of the finite magnets' force table.

    Returns
    -------
    t_min : array (B), m - the sheet thickness (without the offset) at which the refined worst
        margin crosses zero; clamped to the range's ends where it does not.
    status : int8 array (B) - :data:`OK`, :data:`BELOW_RANGE` (breaks free already at the
        thinnest sheet) or :data:`ABOVE_RANGE` (never within the range).
    """
    mass = np.asarray(master_mass_kg, dtype=float)
    shape = np.broadcast_shapes(
        mass.shape, np.shape(gap_offset_m), *(np.shape(v) for v in overrides.values())
    )
    flat = {k: np.broadcast_to(np.asarray(v, float), shape).ravel() for k, v in overrides.items()}
    flat["master_mass"] = np.broadcast_to(mass, shape).ravel()
    offset = np.broadcast_to(np.asarray(gap_offset_m, float), shape).ravel()
    n = offset.size
    # the magnets never come closer than the range's lower end, whatever the offset
    lo = np.maximum(t_range_m[0], t_range_m[0] - offset)
    hi = np.maximum(t_range_m[1], 2 * lo)
    grid = lo[:, None] * (hi / lo)[:, None] ** np.linspace(0.0, 1.0, _GAP_GRID)[None, :]
    # the worst margin on the grid of gaps, every point at once
    idx = np.repeat(np.arange(n), _GAP_GRID)
    t_grid = grid.ravel()
    margins = worst_margins(
        robot, magnet_model, flat, t_grid + offset[idx], idx, theta_rad, table_spec
    )
    margins = margins.reshape(n, _GAP_GRID)
    free = margins > 0
    status = np.full(n, OK, dtype=np.int8)
    status[free[:, 0]] = BELOW_RANGE
    status[~free.any(axis=1)] = ABOVE_RANGE
    t_min = np.where(status == BELOW_RANGE, lo, hi).astype(float)
    todo = np.flatnonzero(status == OK)
    if todo.size:
        j = np.argmax(free[todo], axis=1)  # first gap that breaks free (j >= 1)
        a, b = grid[todo, j - 1], grid[todo, j]
        fa, fb = margins[todo, j - 1], margins[todo, j]

        def residual(t: Array, sub: NDArray[np.intp]) -> Array:
            points = todo[sub]
            return worst_margins(
                robot, magnet_model, flat, t + offset[points], points, theta_rad, table_spec
            )

        root, _, _, _ = illinois(residual, a, b, fa, fb, xtol_m, maxiter=200, indexed=True)
        t_min[todo] = root
    return t_min.reshape(shape), status.reshape(shape)


#: Conditions with a continuous quantity that crosses zero where they start to fail (> 0
#: holds): on such a crossing the bracket is refined on the quantity, not on the indicator.
_CONTINUOUS = {
    int(Failure.WHEEL_SLIP): "traction_margin",
    int(Failure.MASTER_WHEEL_LIFTED): "master_wheel_normal_N",
    int(Failure.MASTER_SKID_LIFTED): "master_skid_normal_N",
    int(Failure.SLAVE_WHEEL_LIFTED): "slave_wheel_normal_N",
    int(Failure.SLAVE_SKID_LIFTED): "slave_skid_normal_N",
}
#: Bracket width (rad) at which the bisection hands a continuous crossing to Illinois.
_HANDOVER_RAD = 1e-3


def _quantity(eq, k: int, flags: NDArray[np.int64]) -> Array:
    """The continuous quantity of each point's failing condition (NaN if it has none), at
    position ``k`` of the equilibrium's last axis; the batch shape is ``flags``'s."""
    shape = np.shape(flags)
    out = np.full(shape, np.nan)
    for flag, key in _CONTINUOUS.items():
        sel = flags == flag
        if np.any(sel):
            value = np.asarray(getattr(eq, key))
            out[sel] = np.broadcast_to(value, shape + value.shape[-1:])[..., k][sel]
    return out


def first_failure_angles(
    solve: Callable[[Array], object],
    shape: tuple[int, ...],
    xtol_rad: float = 1e-10,
    points: int = ANGLE_GRID_POINTS,
) -> tuple[Array, NDArray[np.int64], NDArray[np.int8]]:
    """First angle from the floor at which an operating condition fails, for a batch.

    The first failing angle of a grid brackets the crossing; the bracket is bisected on the
    failure indicator (``failures != 0``: whichever condition fails) to 1e-3 rad, and then,
    where one condition with a continuous quantity fails (the traction margin, a normal
    force), refined with Illinois on that quantity (superlinear); other crossings are bisected
    on to ``xtol_rad``.

    Parameters
    ----------
    solve : callable
        ``solve(theta)`` with ``theta`` of shape ``shape + (k,)`` (rad; broadcasting against
        the batch along the leading axes) returns the
        :class:`~upsidedown.statics.Equilibrium` there, same shape.
    shape : tuple - the batch shape.
    xtol_rad : float, rad - width to which the bracket is narrowed.
    points : int - angles of the bracketing grid from -pi/2 (floor) to pi/2 (ceiling).

    Returns
    -------
    theta_slip : array (shape), rad - the crossing; -pi/2 where the robot fails on the floor
        already, +pi/2 where it reaches the ceiling.
    flags : int array (shape) - the flags at the failing end (0 where it reaches the top).
    status : int8 array (shape) - :data:`OK`, :data:`FAILS_AT_START` or :data:`REACHES_TOP`.
    """

    def failures(theta: Array) -> NDArray[np.int64]:
        return np.broadcast_to(solve(theta).failures, theta.shape)

    theta = np.linspace(-math.pi / 2, math.pi / 2, points)
    flags = failures(np.broadcast_to(theta, shape + (points,)))
    bad = flags != 0
    fails = bad.any(axis=-1)
    first = np.argmax(bad, axis=-1)
    at_start = fails & (first == 0)
    hi = theta[first]
    lo = theta[np.maximum(first - 1, 0)]
    flags_hi = np.take_along_axis(flags, first[..., None], axis=-1)[..., 0]
    active = fails & ~at_start

    def bisect(todo, width: float):
        nonlocal lo, hi, flags_hi
        while np.any(todo & (hi - lo > width)):
            now = todo & (hi - lo > width)
            mid = 0.5 * (lo + hi)
            f_mid = failures(mid[..., None])[..., 0]
            failing = f_mid != 0
            hi = np.where(now & failing, mid, hi)
            flags_hi = np.where(now & failing, f_mid, flags_hi)
            lo = np.where(now & ~failing, mid, lo)

    bisect(active, max(_HANDOVER_RAD, xtol_rad))
    # a single condition with a continuous quantity: Illinois on it
    smooth = active & np.isin(flags_hi, list(_CONTINUOUS))
    if np.any(smooth):
        ends = solve(np.stack([lo, hi], axis=-1))
        g_lo, g_hi = _quantity(ends, 0, flags_hi), _quantity(ends, 1, flags_hi)
        smooth &= (g_lo > 0) & (g_hi <= 0)

        def residual(x: Array) -> Array:
            return _quantity(solve(x[..., None]), 0, flags_hi)

        a = np.where(smooth, lo, hi)  # a zero-width bracket: nothing to do there
        root, _, done, _ = illinois(residual, a, hi, g_lo, g_hi, xtol_rad, maxiter=60)
        smooth &= done
        lo = np.where(smooth, root, lo)
        hi = np.where(smooth, root, hi)
    bisect(active & ~smooth, xtol_rad)
    status = np.full(shape, OK, dtype=np.int8)
    status[at_start] = FAILS_AT_START
    status[~fails] = REACHES_TOP
    out = np.where(active, 0.5 * (lo + hi), np.where(at_start, -math.pi / 2, math.pi / 2))
    return out, np.where(fails, flags_hi, 0).astype(np.int64), status
