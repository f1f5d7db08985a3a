"""The per-point steps both whole-solve loops share (:mod:`.compiled_flat`,
:mod:`.compiled_bent`), compiled by Numba for them: the operating conditions' flags, the gap
between the carts' magnet bodies, the result's fields, the step to the next point.

Each does what its NumPy counterpart does for one point, in the same order
(``solve.assemble``, ``balances.master_flags``, ``clearance.clearances``); docs/model.md,
"Numerical method".
"""

from __future__ import annotations

import math

import numpy as np

from ..conditions import Failure
from .balances import SIGN_PATTERNS
from .compiled import _grid as grid
from .compiled import frozen, point_function
from .compiled import point_functions as search_functions
from .compiled_balance import point_functions as balance_functions
from .compiled_geometry import point_functions as gap_functions
from .compiled_lanes import lane_scratch
from .compiled_lanes import point_functions as lane_functions
from .result import FLOAT_FIELDS, Equilibrium

__all__ = ["CODES", "FAILURE_CODES", "PATTERNS", "operating_flags", "body_gaps", "store",
           "advance", "ramp_thickness", "point_functions", "scratch_and_outputs",
           "run_loop"]  # fmt: skip

#: The search's grid and tolerance, as :func:`.roots.find_equilibrium`'s defaults.
GRID_POINTS, XTOL_M, MAXITER = 25, 1e-12, 100

#: The failure flags the loop sets, in the order of its ``codes`` argument.
CODES = (Failure.NO_SLAVE_EQUILIBRIUM, Failure.NOT_CONVERGED, Failure.SLAVE_WHEEL_LIFTED,
         Failure.SLAVE_SKID_LIFTED, Failure.MASTER_WHEEL_LIFTED, Failure.MASTER_SKID_LIFTED,
         Failure.WHEEL_SLIP, Failure.MOTOR_TORQUE, Failure.MAGNETS_TOUCH,
         Failure.MAGNET_IN_SHEET, Failure.SHEETS_MEET)  # fmt: skip
#: The values of :data:`CODES`, as the loops take them (int64, read-only).
FAILURE_CODES = frozen(np.array([int(c) for c in CODES], dtype=np.int64))
#: :data:`~.balances.SIGN_PATTERNS` as the loops take them (float64, read-only).
PATTERNS = frozen(np.array(SIGN_PATTERNS, dtype=np.float64))

_SEARCH = _BALANCE = _GAP = None
_MIN = _MAX = _FLAGS = _GAPS = _STORE = _ADVANCE = _RAMP = None


def _nan_min(a, b):  # np.minimum: NaN wins
    if a != a or b != b:
        return a + b
    return a if a <= b else b


def _nan_max(a, b):  # np.maximum: NaN wins
    if a != a or b != b:
        return a + b
    return a if a >= b else b


def operating_flags(found, done, n0, n1, r0, r1, margin, torque, torque_limit, codes):
    """One point's failure flags of the search and the operating conditions (Eq. 20;
    ``solve.assemble``, ``balances.master_flags``), forces in N, torques in N·m (the limit NaN:
    none), the flags' values ``codes`` in the order of :data:`CODES`."""
    flag = 0
    if not found:
        return flag | codes[0]
    if not done:
        flag |= codes[1]
    if n0 <= 0:
        flag |= codes[2]
    if n1 <= 0:
        flag |= codes[3]
    if r0 <= 0:
        flag |= codes[4]
    if r1 <= 0:
        flag |= codes[5]
    if r0 > 0 and not margin > 0:
        flag |= codes[6]
    if torque > torque_limit:  # NaN: no limit
        flag |= codes[7]
    return flag


def body_gaps(dn, start, masters, slaves, qx, qy, c, s, parallel):
    """The smallest gap (m) between the master's and the slave's magnet bodies
    (``clearance.clearances``; docs/model.md, "Impossible geometry"): the bodies in ``dn``
    from ``start`` (x, y, half width, half length of each master magnet, then of each slave
    magnet), the slave's reference point at ``(qx, qy)`` (m) and its frame turned by the
    angle of cosine ``c`` and sine ``s``; ``parallel``: turned by exactly pi (the aligned
    boxes of :func:`~upsidedown.geometry.rectangle_gap`)."""
    gap = 0.0
    base = start + 4 * masters
    for a in range(masters):
        mx, my = dn[start + a], dn[start + masters + a]
        mw, ml = dn[start + 2 * masters + a], dn[start + 3 * masters + a]
        row = 0.0
        for b in range(slaves):
            fxb, fyb = dn[base + b], dn[base + slaves + b]
            fw, fl = dn[base + 2 * slaves + b], dn[base + 3 * slaves + b]
            rx = qx + (c * fxb - s * fyb) - mx
            ry = qy + (s * fxb + c * fyb) - my
            if parallel:
                out_x = abs(rx) - (mw + fw)
                out_y = abs(ry) - (ml + fl)
                apart = math.hypot(_MAX(out_x, 0.0), _MAX(out_y, 0.0))
                separation = _MAX(out_x, out_y)
                one = apart if separation > 0 else separation
            else:
                one = _GAP(mw, ml, fw, fl, rx, ry, c, s)
            row = one if b == 0 else _MIN(row, one)
        gap = row if a == 0 else _MIN(gap, row)
    return gap


def ramp_thickness(dn, start, masters, slaves, qx, c, s, t, travel, tan_gamma, ramp_length):
    """The sheet's thickness (m) under the robot on a ramp (``clearance.clearances``): under
    its hindmost or its foremost point, whichever is thinner, the sheet ``t`` thick before the
    ramp, which rises at ``tan_gamma`` over ``ramp_length`` (m) from ``travel`` (m) behind the
    master's origin; ``dn`` the design's numbers (the contacts from index 13, the magnet bodies
    from ``start``, as :func:`body_gaps`), the slave's reference point at ``qx`` (m) and its
    frame turned by the angle of cosine ``c`` and sine ``s`` (docs/model.md, "Impossible
    geometry")."""
    low = high = dn[17]
    low, high = _MIN(low, dn[18]), _MAX(high, dn[18])
    for a in range(masters):
        mx, mw = dn[start + a], dn[start + 2 * masters + a]
        for x in (mx - mw, mx + mw):
            low, high = _MIN(low, x), _MAX(high, x)
    base = start + 4 * masters
    for b in range(slaves):
        fxb, fyb = dn[base + b], dn[base + slaves + b]
        fw, fl = dn[base + 2 * slaves + b], dn[base + 3 * slaves + b]
        for cx, cy in ((fxb + -1.0 * fw, fyb + -1.0 * fl), (fxb + fw, fyb + -1.0 * fl),
                       (fxb + fw, fyb + fl), (fxb + -1.0 * fw, fyb + fl)):  # fmt: skip
            x = qx + c * cx - s * cy
            low, high = _MIN(low, x), _MAX(high, x)
    for wx, wy in ((dn[13], dn[14]), (dn[15], dn[16])):
        x = qx + c * wx - s * wy
        low, high = _MIN(low, x), _MAX(high, x)
    return (
        _MIN(
            t + _MIN(_MAX(low + travel, 0.0), ramp_length) * tan_gamma,
            t + _MIN(_MAX(high + travel, 0.0), ramp_length) * tan_gamma,
        )
        + 0.0
    )


def store(out, flags, converged, iterations, i, q, offset, angle, qx, qy, found, done, steps,
          flag, gap, sheet, thickness, forces, codes):  # fmt: skip
    """Point ``i``'s fields of :class:`~.result.Equilibrium` (``solve.assemble``; SI): a
    configuration that cannot exist (a clearance, m, ``<= 0``) carries only those flags, and
    its forces (``forces``: the 14 force fields of :data:`~.result.FLOAT_FIELDS` from
    ``slave_wheel_normal_N``, N and N·m) are NaN, as where no equilibrium was found
    (docs/model.md, "Impossible geometry")."""
    impossible = 0
    if gap <= 0:
        impossible |= codes[8]
    if sheet <= 0:
        impossible |= codes[9]
    if thickness <= 0:
        impossible |= codes[10]
    defined = found and impossible == 0
    nan = np.nan
    out[0, i], out[1, i], out[2, i] = q, offset, angle
    out[3, i] = qx if found else nan
    out[4, i] = qy if found else nan
    for k in range(14):
        out[5 + k, i] = forces[k] if defined else nan
    out[19, i], out[20, i], out[21, i] = gap, sheet, thickness
    flags[i] = impossible if impossible != 0 else flag
    converged[i] = done
    iterations[i] = steps


def scratch_and_outputs(types) -> list:
    """The Numba types of the whole-solve loops' last arguments: the scratch (``counter``,
    ``at``, ``values``, ``have``, and the lanes' :func:`.compiled_lanes.lane_scratch`) and the
    outputs (the float fields ``(fields, n)``, the flags, ``converged``, ``iterations``); a
    list of types, no unit."""
    f8, i8, b1 = types.float64, types.int64, types.boolean
    kinds = ((i8, 1), (i8, 1), (f8, 1), (b1, 1), (f8, 1), (i8, 1), (f8, 1), (f8, 2), (i8, 1),
             (b1, 1), (i8, 1))  # fmt: skip
    return [types.Array(dtype, ndim, "C") for dtype, ndim in kinds]


def advance(counter, at, strides, shape):
    """The next point in C order: ``counter`` its index over ``shape``, ``at`` the row each
    source reads (``strides`` ``(sources, ndim)``, rows a step; a count, no unit)."""
    d = shape.shape[0] - 1
    while d >= 0:
        counter[d] += 1
        for k in range(at.shape[0]):
            at[k] += strides[k, d]
        if counter[d] < shape[d]:
            return
        for k in range(at.shape[0]):
            at[k] -= strides[k, d] * shape[d]
        counter[d] = 0
        d -= 1


def point_functions():
    """Compile (once a process) the per-point functions of the whole-solve loops, and those
    they call (:func:`.compiled.point_functions`)."""
    global _SEARCH, _BALANCE, _GAP, _MIN, _MAX, _FLAGS, _GAPS, _STORE, _ADVANCE, _RAMP
    if _ADVANCE is None:
        from . import compiled, compiled_balance, compiled_geometry  # noqa: PLC0415

        search_functions()
        lane_functions()
        balance_functions()
        gap_functions()
        _SEARCH, _BALANCE, _GAP = compiled._POINT, compiled_balance._POINT, compiled_geometry._POINT
        _MIN, _MAX = point_function(_nan_min), point_function(_nan_max)
        # inlined where called (point_function): each is called once a point
        _FLAGS = point_function(operating_flags, inline=True)
        _GAPS = point_function(body_gaps, inline=True)
        _STORE = point_function(store, inline=True)
        _ADVANCE = point_function(advance, inline=True)
        _RAMP = point_function(ramp_thickness, inline=True)


def run_loop(kernel, arguments: tuple, shape: tuple[int, ...], sources: int) -> Equilibrium:
    """Call a whole-solve loop ``kernel`` on its leading ``arguments`` (the ``sources`` tables
    and what the loop's kind needs), then the search's constants, its scratch and its
    outputs over the batch ``shape``; the :class:`~.result.Equilibrium` it wrote (SI;
    docs/model.md, "Numerical method")."""
    n = math.prod(shape)
    out = np.empty((len(FLOAT_FIELDS),) + shape)
    flags = np.empty(shape, dtype=np.int64)
    converged = np.empty(shape, dtype=bool)
    iterations = np.empty(shape, dtype=np.int64)
    offsets, order = grid(GRID_POINTS)
    kernel(
        *arguments, PATTERNS, offsets, order, XTOL_M, MAXITER, FAILURE_CODES,
        np.zeros(max(len(shape), 1), dtype=np.int64), np.zeros(sources, dtype=np.int64),
        np.empty(len(offsets)), np.zeros(len(offsets), dtype=bool), *lane_scratch(len(offsets)),
        out.reshape(len(FLOAT_FIELDS), n), flags.reshape(n), converged.reshape(n),
        iterations.reshape(n),
    )  # fmt: skip
    return Equilibrium(*out, failures=flags, converged=converged, iterations=iterations)
