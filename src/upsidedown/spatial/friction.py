"""Friction cones of the wheels (docs/model.md, "Heading and the lateral direction
(three-dimensional model)").

A driven wheel transmits a traction ``T`` along its rolling direction and a side force ``L``
across it inside the elliptic cone ``sqrt((T/mu)^2 + (L/mu_side)^2) <= N`` (``mu`` its
traction coefficient, ``mu_side`` its side grip; equal for an isotropic Coulomb cone). Its
cone usage is ``u = sqrt((T/mu)^2 + (L/mu_side)^2) / N``.

The two wheels of an axle share one summed side force ``L = L0 + L1`` (statics fixes only the
sum: both wheels act at the same ``x`` and height). :func:`most_favourable_split` chooses the
split that makes the worst wheel's usage smallest: with the normal forces fixed, the wheels
hold (no wheel slides) exactly when such a split exists (the lower-bound theorem of limit
analysis, each wheel's cone a fixed convex set). The traction margin of the master is
``1 - u*`` of that split.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["SplitResult", "cone_usage", "most_favourable_split"]

Array = NDArray[np.float64]


def cone_usage(traction: ArrayLike, side: ArrayLike, normal: ArrayLike, mu, mu_side) -> Array:
    """``sqrt((T/mu)^2 + (L/mu_side)^2) / N`` (NaN where ``N <= 0``)."""
    demand = np.hypot(np.asarray(traction) / mu, np.asarray(side) / mu_side)
    normal = np.asarray(normal, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(normal > 0, demand / normal, np.nan)


class SplitResult(NamedTuple):
    """The most favourable split of an axle's side force (arrays of the batch shape)."""

    usage: Array  # u*: the worst wheel's cone usage at the best split (NaN: a wheel unloaded)
    traction_usage: Array  # max_i |T_i| / (mu N_i): the usage with no side force at all
    side0: Array  # side force on wheel 0 (N) at the split
    side1: Array  # side force on wheel 1 (N)


def most_favourable_split(
    traction0, traction1, normal0, normal1, side_total, mu, mu_side, iterations: int = 200
) -> SplitResult:
    """Split ``side_total`` between two wheels to minimise the larger cone usage.

    At usage ``u`` wheel ``i`` can take a side force up to
    ``c_i(u) = mu_side sqrt((u N_i)^2 - (T_i/mu)^2)`` (``u N_i >= |T_i|/mu``); ``c_0 + c_1``
    grows with ``u``, and ``u*`` is the smallest ``u >= max_i |T_i|/(mu N_i)`` with
    ``c_0(u) + c_1(u) >= |L|``, found by bisection to round-off. The side forces are shared in
    proportion to ``c_i(u*)``. Where a wheel carries no load (``N_i <= 0``) the usage is NaN.
    All arguments broadcast; forces in N.
    """
    t0, t1, n0, n1, side, mu, mu_side = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (traction0, traction1, normal0, normal1,
                                                side_total, mu, mu_side))
    )  # fmt: skip
    loaded = (n0 > 0) & (n1 > 0)
    n0s, n1s = np.where(loaded, n0, 1.0), np.where(loaded, n1, 1.0)
    d0, d1 = np.abs(t0) / mu, np.abs(t1) / mu  # traction demand in units of N
    need = np.abs(side) / mu_side
    u_low = np.maximum(d0 / n0s, d1 / n1s)

    def capacity(u):
        c0 = np.sqrt(np.maximum((u * n0s) ** 2 - d0 * d0, 0.0))
        c1 = np.sqrt(np.maximum((u * n1s) ** 2 - d1 * d1, 0.0))
        return c0, c1

    # sqrt(a^2 - b^2) >= a - b: at u_high the capacities certainly suffice
    u_high = np.maximum(u_low, (need + d0 + d1) / (n0s + n1s))
    c0, c1 = capacity(u_low)
    done = c0 + c1 >= need
    lo, hi = u_low.copy(), u_high.copy()
    active = ~done
    for _ in range(iterations):
        if not active.any():
            break
        mid = 0.5 * (lo + hi)
        m0, m1 = capacity(mid)
        enough = m0 + m1 >= need
        hi = np.where(active & enough, mid, hi)
        lo = np.where(active & ~enough, mid, lo)
        active &= (hi - lo) > 4 * np.finfo(float).eps * hi
    usage = np.where(done, u_low, hi)
    c0, c1 = capacity(usage)
    # at u* = u_low the wheel whose traction sets it has no side capacity left: exactly zero,
    # not the square root of a round-off
    first_sets_it = d0 / n0s >= d1 / n1s
    c0 = np.where(done & first_sets_it, 0.0, c0)
    c1 = np.where(done & ~first_sets_it, 0.0, c1)
    total = c0 + c1
    with np.errstate(divide="ignore", invalid="ignore"):
        share0 = np.where(total > 0, c0 / total, 0.5)
    side0 = side * share0
    side1 = side - side0
    nan = ~loaded
    return SplitResult(
        np.where(nan, np.nan, usage),
        np.where(nan, np.nan, u_low),
        side0,
        side1,
    )
