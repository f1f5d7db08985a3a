"""The finite magnets' interaction for a block of points in lockstep, compiled (Numba).

:func:`.compiled_table.unit_point` computes the interaction of one pose: a chain of a square
root, divisions, an arctangent, three more square roots, a logarithm and a cubic spline, each
waiting on the last, so a core computing one point at a time mostly waits (the finite search
ran at a quarter of the point dipoles' rate). :func:`unit_lanes` computes it for the
:data:`.compiled_lanes.LANES` points of a block at their positions ``q``, for the lanes'
search (:func:`.compiled_lanes.search_lanes` with the kind :data:`.compiled.FINITE`):

1. for every lane, without a branch, so that the loop vectorises: the dipole terms, the
   table's coordinates with the arctangent of :mod:`.compiled_math` (one division), and
   whether aligned boxes touch;
2. one lane at a time, for the lanes whose value is wanted, what is rare: the arctangent of a
   slave above the master (libm's) and the turned bodies that may touch;
3. for every lane, the logarithm of :mod:`.compiled_math` and the spline's cell and powers;
4. the spline's polynomials for the lanes whose value is wanted (:func:`polynomial_lanes`,
   compiled with its products and sums fused, as ``unit_point``'s polynomial is);
5. the interaction, NaN where the bodies touch.

Each lane's arithmetic is ``unit_point``'s, in its order, so the results are the same to the
last bit (``tests/consistency/test_compiled_finite.py``); the rows it reads and writes are
those of :mod:`.compiled_lanes` (docs/model.md, "Finite magnets"). The loops are bound by the
divider (a division or a square root takes it 2-3 cycles a lane): hence one division for the
arctangent, where the quotient ``rx / -ry`` and two more were.
"""

from __future__ import annotations

import numpy as np

from .compiled_lanes import INPUTS, LANES, PLANE, UNIT, UNIT_OK, WANTED, WORK, WORK_ROWS, Q

__all__ = ["unit_lanes", "polynomial_lanes", "PARALLEL", "point_functions"]

#: Where the lanes' table numbers (:data:`.compiled_table.CONSTANTS`) put whether the
#: bodies' outlines are aligned boxes (1.0) or turned (0.0).
PARALLEL = 17

# the scratch rows of unit_lanes, from WORK on
(_RX, _RY, _DIST, _FX, _FY, _TF, _K_FIELD, _K_FORCE, _PSI, _XI, _TOUCH, _CELL,
 _A0, _A1, _A2, _B0, _B1, _B2, _P0, _P1, _P2) = (
    WORK + r * LANES for r in range(WORK_ROWS))  # fmt: skip

# compiled, by point_functions
_DIRECTION = _LOGARITHM = _GAP = _APART = _POLYNOMIALS = _UNIT_LANES = None


def unit_lanes(lanes, planes, k):
    """The finite magnets' interaction of unit moments at each lane's ``q``
    (:func:`.compiled_table.unit_point`, term by term) into the rows :data:`UNIT` (force x,
    y and torque, N and N·m per unit moments) and :data:`UNIT_OK` (1.0 where the pose is in
    the table or the bodies touch): the lane's inputs ``(scale, x0, y0, dx, dy, tx, ty, ...)``
    (:data:`.compiled_finite.KEYS`' pose), its tilt's spline plane ``lanes[PLANE + l]`` of
    ``planes`` (flat: each cell's 48 coefficients in a row, the planes one after the other),
    ``k`` the table's numbers and :data:`PARALLEL` (Eq. 1-3 and the table's correction:
    docs/model.md, "Finite magnets")."""
    k0, k1, k2, k3, k4, k5, k6, k7 = k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7]
    k8, k9, k10, k11, k12 = k[8], k[9], k[10], k[11], k[12]
    k13, k14, k15, k16 = k[13], k[14], k[15], k[16]
    # 1. the dipoles of unit moments, the table's coordinates (no branch: it vectorises)
    for l in range(LANES):
        q = lanes[Q + l]
        rx = lanes[INPUTS + LANES + l] + q * lanes[INPUTS + 3 * LANES + l]
        ry = lanes[INPUTS + 2 * LANES + l] - q * lanes[INPUTS + 4 * LANES + l]
        tx, ty = lanes[INPUTS + 5 * LANES + l], lanes[INPUTS + 6 * LANES + l]
        r2 = rx * rx + ry * ry
        dist = np.sqrt(r2)
        per = 1.0 / dist
        ux = rx * per
        uy = ry * per
        s_u = -uy
        t_u = tx * ux + ty * uy
        radial = -ty - 5 * s_u * t_u
        k_field = k11 * (per * per * per)
        lanes[_K_FIELD + l] = k_field
        lanes[_K_FORCE + l] = 3 * k_field * per
        lanes[_FX + l] = s_u * tx + radial * ux
        lanes[_FY + l] = s_u * ty - t_u + radial * uy
        lanes[_TF + l] = tx * (3 * uy * s_u + 1) - ty * (3 * ux * s_u)
        lanes[_PSI + l] = _DIRECTION(rx, -ry)  # a slave above the master: step 2
        sx = rx * k7
        sy = ry * k8
        sx, sy = sx * sx, sy * sy
        sx, sy = sx * sx, sy * sy
        xi = 1.0 / np.sqrt(np.sqrt(np.sqrt(sx * sx + sy * sy))) if dist > 0 else np.inf
        lanes[_XI + l] = xi
        lanes[_RX + l], lanes[_RY + l], lanes[_DIST + l] = rx, ry, dist
        # aligned boxes touch where the larger of their gaps along the axes is not positive
        # (body_gap_point's sign, without its length)
        separation = _APART(k13, k14, k15, k16, rx, ry)[2]
        lanes[_TOUCH + l] = 1.0 if (dist < k12) & (separation <= 0) else 0.0
    # 2. what calls the C library or another function: one wanted lane at a time, rare
    parallel = k[PARALLEL] != 0.0
    for l in range(LANES):
        if lanes[WANTED + l] == 0.0:
            continue
        rx, ry = lanes[_RX + l], lanes[_RY + l]
        if not -ry > 0:  # a slave above the master (or beside it)
            lanes[_PSI + l] = np.arctan2(rx, -ry)
        if lanes[_DIST + l] < k12 and not parallel:  # turned rectangles that may touch
            tx, ty = lanes[INPUTS + 5 * LANES + l], lanes[INPUTS + 6 * LANES + l]
            gap = _GAP(k13, k14, k15, k16, rx, ry, ty, -tx, parallel)
            lanes[_TOUCH + l] = 1.0 if gap <= 0 else 0.0
    # 3. the spline's cell and its powers (UniformCubicSpline.__call__)
    cells = int(k5) - 1
    for l in range(LANES):
        psi = lanes[_PSI + l]
        # the radial coordinate (below LOG_MAX: compiled_table.constants)
        w = _LOGARITHM(1.0 + min(max(1.0 - lanes[_XI + l], 0.0), 1.0) * k9) * k10
        s0 = (psi - k0) * k1
        j0 = min(max(np.floor(s0), 0.0), k4 - 2.0)
        u0 = s0 - j0
        s1 = (w - k2) * k3
        j1 = min(max(np.floor(s1), 0.0), k5 - 2.0)
        u1 = s1 - j1
        # a lane whose value is not used (not wanted, or beyond the table) reads cell 0
        inside = (j0 >= 0.0) & (j0 <= k4 - 2.0) & (j1 >= 0.0) & (j1 <= k5 - 2.0)
        cell = int(j0) * cells + int(j1) if inside else 0
        lanes[_CELL + l] = int(lanes[PLANE + l]) * (int(k4) - 1) * cells + cell
        lanes[_A0 + l], lanes[_A1 + l], lanes[_A2 + l] = u0, u0 * u0, u0 * u0 * u0
        lanes[_B0 + l], lanes[_B1 + l], lanes[_B2 + l] = u1, u1 * u1, u1 * u1 * u1
    # 4. the polynomials, fused as unit_point's
    _POLYNOMIALS(lanes, planes)
    # 5. the interaction: NaN where the bodies touch, the dipoles' alone beyond the table
    for l in range(LANES):
        fx, fy, tf = lanes[_FX + l], lanes[_FY + l], lanes[_TF + l]
        psi, xi, dist = lanes[_PSI + l], lanes[_XI + l], lanes[_DIST + l]
        table = (abs(psi) <= k6) & (dist < np.inf) & (xi <= 1.0)
        k_force, k_field = lanes[_K_FORCE + l], lanes[_K_FIELD + l]
        fx_t = (fx + lanes[_P0 + l]) * k_force
        fy_t = (fy + lanes[_P1 + l]) * k_force
        tf_t = (tf + lanes[_P2 + l]) * k_field
        touch = lanes[_TOUCH + l] != 0.0
        lanes[UNIT + l] = np.nan if touch else (fx_t if table else fx)
        lanes[UNIT + LANES + l] = np.nan if touch else (fy_t if table else fy)
        lanes[UNIT + 2 * LANES + l] = np.nan if touch else (tf_t if table else tf)
        lanes[UNIT_OK + l] = 1.0 if touch | table else 0.0


def polynomial_lanes(lanes, planes):
    """Each wanted lane's three spline polynomials (:func:`.compiled_table.polynomial`, the
    same terms in the same tree) at its cell ``planes[lanes[_CELL + l]]`` (force x, y, torque:
    16 coefficients each, dimensionless) and powers, into the rows ``_P0``-``_P2``; compiled
    with its products and sums fused, as that function is (:func:`.compiled_table.contracted`;
    docs/model.md, "Finite magnets")."""
    for l in range(LANES):
        if lanes[WANTED + l] == 0.0:  # not vectorised anyway: only the values wanted
            continue
        # the cell's coefficients start here; unsigned, so that no index wraps around
        at = np.uint64(lanes[_CELL + l]) * np.uint64(48)
        a0, a1, a2 = lanes[_A0 + l], lanes[_A1 + l], lanes[_A2 + l]
        b0, b1, b2 = lanes[_B0 + l], lanes[_B1 + l], lanes[_B2 + l]
        for m in range(3):
            c = at + np.uint64(16 * m)
            g0 = (planes[c] + planes[c + np.uint64(1)] * b0) + (
                planes[c + np.uint64(2)] * b1 + planes[c + np.uint64(3)] * b2)  # fmt: skip
            g1 = (planes[c + np.uint64(4)] + planes[c + np.uint64(5)] * b0) + (
                planes[c + np.uint64(6)] * b1 + planes[c + np.uint64(7)] * b2)  # fmt: skip
            g2 = (planes[c + np.uint64(8)] + planes[c + np.uint64(9)] * b0) + (
                planes[c + np.uint64(10)] * b1 + planes[c + np.uint64(11)] * b2)  # fmt: skip
            g3 = (planes[c + np.uint64(12)] + planes[c + np.uint64(13)] * b0) + (
                planes[c + np.uint64(14)] * b1 + planes[c + np.uint64(15)] * b2)  # fmt: skip
            lanes[_P0 + m * LANES + l] = (g0 + g1 * a0) + (g2 * a1 + g3 * a2)


def point_functions():
    """Compile (once a process) :func:`unit_lanes` and what it calls, for the lanes' search
    (not cached on their own: :func:`.compiled.point_functions`); returns ``unit_lanes``."""
    global _DIRECTION, _LOGARITHM, _GAP, _APART, _POLYNOMIALS, _UNIT_LANES
    if _UNIT_LANES is None:
        from . import compiled_math, compiled_table  # noqa: PLC0415
        from .compiled import point_function  # noqa: PLC0415

        compiled_table.point_functions()
        _GAP, _APART = compiled_table._GAP, compiled_table._APART
        # inlined: the loops vectorise (the same functions as the one-point search's calls)
        _DIRECTION = point_function(compiled_math.direction, inline=True)
        _LOGARITHM = point_function(compiled_math.logarithm, inline=True)
        _POLYNOMIALS = compiled_table.contracted(polynomial_lanes)
        _UNIT_LANES = point_function(unit_lanes)
    return _UNIT_LANES
