"""The finite-magnet model's interaction at one pose, compiled (Numba), for the loops of
:mod:`.compiled_finite` and :mod:`.compiled_finite_flat`.

:func:`unit_point` is ``_unit_interaction`` of
:class:`~upsidedown.magnetics.finite.FiniteMagnetModel` for one pose, term by term: the point
dipoles of unit moments (Eq. 1-3), the table's coordinates, the cubic spline's correction at
the slave's tilt (docs/model.md, "Finite magnets"), NaN where the bodies touch. Its
arctangent and logarithm are not NumPy's (:mod:`.compiled_math`, within one unit in the last
place), and its products and sums are fused, so it agrees with the NumPy model to rounding
(``tests/consistency/test_compiled_finite.py``).
"""

from __future__ import annotations

import math

import numpy as np

from .compiled import _OPTIONS, frozen, point_function
from .compiled_math import LOG_MAX

__all__ = ["CONSTANTS", "constants", "unit_point", "point_functions"]

# compiled, by point_functions
_UNIT = _GAP = _polynomial = _DIRECTION = _LOGARITHM = _TURNED = _APART = None

#: The table's numbers the loop reads (``constants``), in this order.
CONSTANTS = ("psi_start", "per_psi_step", "w_start", "per_w_step", "psi_nodes", "w_nodes",
             "psi_max", "per_semi_a", "per_semi_b", "stretch_expm1", "per_stretch", "k_field",
             "touch_radius", "master_half_width", "master_half_length",
             "slave_half_width", "slave_half_length")  # fmt: skip


def unit_point(rx, ry, tx, ty, plane, k, parallel):
    """The finite magnets' interaction of unit moments at one pose (``_unit_interaction`` of
    :class:`~upsidedown.magnetics.finite.FiniteMagnetModel`, term by term: the dipoles of
    Eq. 1-3 and the table's correction, docs/model.md, "Finite magnets"): the slave magnet's
    centre ``(rx, ry)`` (m), its unit moment ``(tx, ty) = (-sin phi, cos phi)``, ``plane``
    the spline's coefficients at its tilt (:meth:`.UniformCubicSpline.plane`), ``k`` the
    numbers of :data:`CONSTANTS`; ``parallel``: the bodies' outlines are aligned boxes.
    Returns ``(fx, fy, tau_f, inside)``: force (N) and torque (N·m) on the slave per unit
    moments, NaN where the bodies touch; ``inside`` false where the pose is not in the table
    (the NumPy path then asks Magpylib or the point dipoles: the values are not used)."""
    r2 = rx * rx + ry * ry
    dist = np.sqrt(r2)
    per = 1.0 / dist  # one division for the NumPy path's four (the same to rounding)
    ux = rx * per
    uy = ry * per
    s_u = -uy
    t_u = tx * ux + ty * uy
    radial = -ty - 5 * s_u * t_u
    k_field = k[11] * (per * per * per)
    k_force = 3 * k_field * per
    fx = s_u * tx + radial * ux
    fy = s_u * ty - t_u + radial * uy
    tf = tx * (3 * uy * s_u + 1) - ty * (3 * ux * s_u)
    if dist < k[12]:  # within the circumscribed circles: the bodies may touch
        gap = _GAP(k[13], k[14], k[15], k[16], rx, ry, ty, -tx, parallel)
        if gap <= 0:
            return np.nan, np.nan, np.nan, True
    # the table's coordinates (ForceTable.coordinates_at)
    psi = _DIRECTION(rx, -ry) if -ry > 0 else np.arctan2(rx, -ry)  # the slave below, or not
    # xi = r_in(psi) / r = ((rx / a)^8 + (ry / b)^8)^(-1/8): from the pose, not its direction
    # (the same number to rounding, off the chain through the distance)
    sx = rx * k[7]
    sy = ry * k[8]
    sx, sy = sx * sx, sy * sy
    sx, sy = sx * sx, sy * sy
    xi = 1.0 / np.sqrt(np.sqrt(np.sqrt(sx * sx + sy * sy))) if dist > 0 else np.inf
    if not (abs(psi) <= k[6] and dist < np.inf and xi <= 1.0):
        return fx, fy, tf, False
    w = _LOGARITHM(1.0 + min(max(1.0 - xi, 0.0), 1.0) * k[9]) * k[10]  # below LOG_MAX
    # the spline (UniformCubicSpline.__call__): the cell, then its polynomial in (u0, u1)
    s0 = (psi - k[0]) * k[1]
    j0 = min(max(np.floor(s0), 0.0), k[4] - 2.0)
    u0 = s0 - j0
    s1 = (w - k[2]) * k[3]
    j1 = min(max(np.floor(s1), 0.0), k[5] - 2.0)
    u1 = s1 - j1
    row = plane[int(j0) * (int(k[5]) - 1) + int(j1)]
    a0, a1, a2 = u0, u0 * u0, u0 * u0 * u0
    b0, b1, b2 = u1, u1 * u1, u1 * u1 * u1
    fx = (fx + _polynomial(row[0], a0, a1, a2, b0, b1, b2)) * k_force
    fy = (fy + _polynomial(row[1], a0, a1, a2, b0, b1, b2)) * k_force
    tf = (tf + _polynomial(row[2], a0, a1, a2, b0, b1, b2)) * k_field
    return fx, fy, tf, True


def polynomial(c, a0, a1, a2, b0, b1, b2):
    """A spline cell's polynomial: the coefficients ``c`` (16) of ``u0^a u1^b`` at ``4 a +
    b``, with ``a0, a1, a2 = u0, u0^2, u0^3`` and ``b0, b1, b2`` the powers of ``u1``; summed
    as a tree (a short chain of dependent additions; the NumPy path's ``einsum`` sums the
    same sixteen terms in its own order)."""
    g0 = (c[0] + c[1] * b0) + (c[2] * b1 + c[3] * b2)
    g1 = (c[4] + c[5] * b0) + (c[6] * b1 + c[7] * b2)
    g2 = (c[8] + c[9] * b0) + (c[10] * b1 + c[11] * b2)
    g3 = (c[12] + c[13] * b0) + (c[14] * b1 + c[15] * b2)
    return (g0 + g1 * a0) + (g2 * a1 + g3 * a2)


def body_gap_point(mw, ml, fw, fl, rx, ry, c, s, parallel):
    """The gap between the magnets' outlines (m; :func:`upsidedown.geometry.rectangle_gap`):
    aligned boxes when ``parallel``, else the turned rectangles of
    :func:`.compiled_geometry.gap_point` (the turn's cosine ``c`` and sine ``s``)."""
    if parallel:
        out_x, out_y, separation = _APART(mw, ml, fw, fl, rx, ry)
        if separation > 0:
            return math.hypot(out_x if out_x > 0 else 0.0, out_y if out_y > 0 else 0.0)
        return separation
    return _TURNED(mw, ml, fw, fl, rx, ry, c, s)


def aligned_apart(mw, ml, fw, fl, rx, ry):
    """How far apart aligned boxes of half widths ``mw``, ``fw`` and half lengths ``ml``,
    ``fl`` (m) are along each axis, their centres ``(rx, ry)`` (m) apart, and the larger of
    the two: ``(out_x, out_y, separation)``, m; they touch where ``separation <= 0``
    (:func:`body_gap_point`; docs/model.md, "Impossible geometry")."""
    out_x = abs(rx) - (mw + fw)
    out_y = abs(ry) - (ml + fl)
    return out_x, out_y, out_x if out_x >= out_y else out_y


def contracted(function):
    """``function`` compiled as :func:`.compiled.point_function` does, its products and sums
    fused (``a * b + c`` rounded once: the processor's FMA; a difference in the last bit).
    Only for a function that calls no other: a function it calls was seen compiled with the
    same flags, and the point dipoles' loops, which share the gap between the magnets'
    bodies, then lost their bits (``tests/consistency/test_compiled_flat.py``)."""
    import numba  # noqa: PLC0415 - optional, and slow to import

    return numba.njit(fastmath={"contract"}, **_OPTIONS)(function)


def constants(model) -> np.ndarray:
    """The numbers of :data:`CONSTANTS` of a finite-magnet ``model`` (SI; the table's grid and
    inner boundary, docs/model.md, "Finite magnets")."""
    table, spline = model.table, model.table.spline
    master, slave = table.master, table.slave
    a, b = table.inner_semi_axes
    values = {
        "psi_start": spline.starts[0], "per_psi_step": 1.0 / spline.steps[0],
        "w_start": spline.starts[1], "per_w_step": 1.0 / spline.steps[1],
        "psi_nodes": spline.nodes[0], "w_nodes": spline.nodes[1],
        "psi_max": table.spec.psi_max_rad, "per_semi_a": 1.0 / a, "per_semi_b": 1.0 / b,
        "stretch_expm1": math.expm1(table.w_stretch), "per_stretch": 1.0 / table.w_stretch,
        "k_field": model.mu0 / (4 * np.pi), "touch_radius": model.touch_radius_m,
        "master_half_width": master.width_m / 2, "master_half_length": master.length_m / 2,
        "slave_half_width": slave.width_m / 2, "slave_half_length": slave.length_m / 2,
    }  # fmt: skip
    # the logarithm's argument 1 + (1 - xi) expm1(k) stays below e^k (compiled_math.logarithm)
    if not 1.0 + values["stretch_expm1"] < LOG_MAX:
        raise ValueError(f"the table's stretch {table.w_stretch} is beyond the compiled log's")
    return frozen(np.array([float(values[key]) for key in CONSTANTS]))


def point_functions():
    """Compile (once a process) the per-point functions the loops call (not cached on their
    own: :func:`.compiled.point_functions`); :func:`unit_point` is ``_UNIT``."""
    global _UNIT, _GAP, _TURNED, _polynomial, _DIRECTION, _LOGARITHM, _APART
    if _UNIT is None:
        from . import compiled_geometry, compiled_math  # noqa: PLC0415

        compiled_geometry.point_functions()
        _TURNED = compiled_geometry._POINT
        _APART = point_function(aligned_apart, inline=True)
        _GAP = point_function(body_gap_point, inline=True)
        _polynomial = contracted(polynomial)
        # calls, not inlined: the one-point search evaluates in many places, and inlined
        # there they made its first compile twice as long
        _DIRECTION = point_function(compiled_math.direction)
        _LOGARITHM = point_function(compiled_math.logarithm)
        _UNIT = point_function(unit_point, inline=True)
