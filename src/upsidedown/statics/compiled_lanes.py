"""The slave's equilibrium search over a block of points in lockstep, compiled (Numba).

:func:`.compiled.search_point` searches one point at a time: each evaluation of the virtual
force waits for a square root and four divisions in a row, so the processor mostly waits.
:func:`search_lanes` runs :data:`LANES` points side by side, one step of the search for all of
them at a time (the same grid position for every lane, then the Illinois steps together,
lanes that have converged idling), so that the processor's vector units evaluate the virtual
force of several points at once. Each lane's arithmetic is the point's own, in the same order
as :func:`.compiled.search_point`, so the results are the same to the last bit; a lane whose
grid holds no bracket (a hump of the virtual force, or no equilibrium: rare, and slow either
way) is left to :func:`.compiled.search_point` (docs/model.md, "Numerical method"). With
finite magnets (the kind :data:`.compiled.FINITE`) the lanes are those of
:func:`.compiled_finite.search_point`, the interaction computed by
:mod:`.compiled_finite_lanes`, with the same bits.

The lanes' numbers live in one flat array, a row of :data:`LANES` numbers per quantity, the
rows' starts constants (:data:`Q`, :data:`F`, ...): the compiler then knows that the rows a
loop writes are not those it reads, and vectorises the loops over the lanes, which it does
not for a 2-D array whose row length it learns only at run time.
"""

from __future__ import annotations

import numpy as np

from ..magnetics.dipole import normal_source_terms
from .compiled import CONCAVE, CONVEX, FINITE, FLAT, point_function
from .compiled_trig import REDUCED_MAX

__all__ = ["LANES", "LANE_SIZE", "STATE_SIZE", "search_lanes", "search_blocks", "virtual_lanes",
           "slave_load", "fill_lane", "pad_lanes", "lane_result", "lane_scratch",
           "point_functions"]  # fmt: skip

#: Points searched side by side (a multiple of the vector width: 4 doubles with AVX2).
LANES = 16
#: A block of at most this many points in use is searched one point at a time.
SOLO_MAX = 3
#: Lanes still without a bracket when the others all have one are searched one at a time.
STRAGGLERS = 2
#: The grid's intervals nearest the aligned pose visited by all lanes together; a lane whose
#: root is farther out (or that has none: a slave that falls off) is searched on its own.
TOGETHER = 4


def _rows(*names_counts):
    """Each row's start in the flat array (a multiple of LANES), and the array's size."""
    starts, at = [], 0
    for count in names_counts:
        starts.append(at * LANES)
        at += count
    return (*starts, at * LANES)


#: The scratch rows of the finite magnets' interaction (:mod:`.compiled_finite_lanes`).
WORK_ROWS = 21

# the lanes' float scratch: the 12 per-point inputs of :data:`.compiled.FLAT_KEYS`,
# :data:`.compiled.BENT_KEYS` or :data:`FINITE_KEYS`, the design's 9 search entries and 3 x 9
# alternatives, the search window (units of q) and metres per q, the finite magnets' spline
# plane (its number); the tolerance; the virtual force's position q, its value there, 1 where
# a contact of the slave pulls there, a bend's turn of the slave at q; the bracket (ends,
# values, last values of each end), Illinois' last side, its steps, 1 where a lane still
# iterates, 1 where it converged, 1 where the virtual force is wanted; for finite magnets the
# interaction of unit moments at q (force x, y, torque), 1 where it is in the table, 1 while
# every pose the lane's search visited was, the interaction at each end of the bracket, and
# the interaction's scratch
(INPUTS, ROWS, ALTERNATIVES, ALIGNED, HALF, LENGTH_PER_Q, PLANE, XTOL, Q, F, PULLS, COS_BETA,
 SIN_BETA, LOW, HIGH, F_LOW, F_HIGH, T_LOW, T_HIGH, SIDE, STEPS, ACTIVE, DONE, WANTED, UNIT,
 UNIT_OK, INSIDE, UNIT_LOW, UNIT_HIGH, WORK,
 LANE_SIZE) = _rows(12, 9, 27, *[1] * 21, 3, 1, 1, 3, 3, WORK_ROWS)  # fmt: skip
#: Rows up to here hold a point's inputs (copied into unused lanes).
INPUT_END = PLANE + LANES
#: A finite-magnet lane's 12 inputs (:data:`.compiled_finite.KEYS`' pose and load): the
#: product of the moments, the flat track, the slave's unit moment, the turn into its frame,
#: its weight in that frame and the weight's moment.
FINITE_KEYS = ("scale", "x0", "y0", "dx", "dy", "tx", "ty", "c", "sn", "wx", "wy", "torque_g")
# the lanes' integer scratch: the grid interval that brackets the root (-1: none yet), 1
# where the grid holds none, the design whose blocks the lane holds (-1: none yet), and the
# point's rows of a whole-solve loop's sources (up to 6)
BRACKET, FALLBACK, DESIGN, SOURCE_ROWS, STATE_SIZE = _rows(1, 1, 1, 6)


def slave_load(kind, lanes, l, k_force0, k_field0):
    """Lane ``l``'s load on the slave at its ``q``: the magnetic force and the weight in the
    master frame (N) and their torque (N·m), :func:`.compiled.search_point`'s ``virtual``
    term by term (Eq. 1-3)."""
    mr = lanes[INPUTS + l]
    q = lanes[Q + l]
    if kind == FINITE:  # the interaction of unit moments at q (unit_lanes), mr the moments'
        c, sn = lanes[INPUTS + 7 * LANES + l], lanes[INPUTS + 8 * LANES + l]
        wx, wy = lanes[INPUTS + 9 * LANES + l], lanes[INPUTS + 10 * LANES + l]
        tg = lanes[INPUTS + 11 * LANES + l]
        fx, fy = lanes[UNIT + l] * mr, lanes[UNIT + LANES + l] * mr
        tau = lanes[UNIT + 2 * LANES + l] * mr
        return _TURNED(c, sn, fx, fy, tau, wx, wy, tg)
    if kind == FLAT:
        rx = lanes[INPUTS + LANES + l] + q * lanes[INPUTS + 3 * LANES + l]
        ry = lanes[INPUTS + 2 * LANES + l] - q * lanes[INPUTS + 4 * LANES + l]
        tx, ty = lanes[INPUTS + 5 * LANES + l], lanes[INPUTS + 6 * LANES + l]
        c, sn = lanes[INPUTS + 7 * LANES + l], lanes[INPUTS + 8 * LANES + l]
        wx, wy = lanes[INPUTS + 9 * LANES + l], lanes[INPUTS + 10 * LANES + l]
        tg = lanes[INPUTS + 11 * LANES + l]
    else:
        cb, sb = lanes[COS_BETA + l], lanes[SIN_BETA + l]
        ox, oy = lanes[INPUTS + 3 * LANES + l], lanes[INPUTS + 4 * LANES + l]
        rx = lanes[INPUTS + LANES + l] + (cb * -ox - sb * -oy)
        ry = lanes[INPUTS + 2 * LANES + l] + (sb * -ox + cb * -oy)
        mf = lanes[INPUTS + 5 * LANES + l]
        tx, ty = -mf * sb, mf * cb
        c, sn = cb, -sb
        gx, gy = lanes[INPUTS + 6 * LANES + l], lanes[INPUTS + 7 * LANES + l]
        wx = c * gx - sn * gy
        wy = sn * gx + c * gy
        tg = lanes[INPUTS + 8 * LANES + l] * wy - lanes[INPUTS + 9 * LANES + l] * wx
    fx, fy, tau = _TERMS(mr, tx, ty, rx, ry, k_force0, k_field0)  # inlined: it vectorises
    return _TURNED(c, sn, fx, fy, tau, wx, wy, tg)


def turned_load(c, sn, fx, fy, tau, wx, wy, tg):
    """The magnetic force ``(fx, fy)`` (N) turned by the angle of cosine ``c`` and sine ``sn``
    and the weight ``(wx, wy)`` (N) added, and the torques ``tau + tg`` (N·m): the slave's
    load of :func:`slave_load`."""
    torque = tau + tg
    mfx = c * fx - sn * fy
    mfy = sn * fx + c * fy
    return mfx + wx, mfy + wy, torque


def same_sign(fc, fa):
    """``np.sign(fc) == np.sign(fa)``, NaN never equal, without a branch (Illinois' choice
    of the end to replace, :func:`search_lanes`)."""
    return ((fc > 0) & (fa > 0)) | ((fc < 0) & (fa < 0)) | ((fc == 0) & (fa == 0))


def _row_value(lanes, start, l, bx, by, torque):
    """``-(row . (bx, by, torque))`` for the 3 entries of a design block from ``start``."""
    return -(
        lanes[start + l] * bx + lanes[start + LANES + l] * by
        + lanes[start + 2 * LANES + l] * torque
    )  # fmt: skip


def turns_lanes(kind, lanes):
    """A bend's turn of the slave ``beta = pi +- q`` (rad) at each lane's :data:`Q`: its
    cosine and sine into the rows :data:`COS_BETA`, :data:`SIN_BETA`, vectorised
    (:mod:`.compiled_trig`), and by libm for a lane beyond its range (docs/model.md,
    "Numerical method")."""
    for l in range(LANES):
        lanes[COS_BETA + l], lanes[SIN_BETA + l] = _COS_SIN_REDUCED(_TURN(kind, lanes[Q + l]))
    for l in range(LANES):  # apart: a test in the loop above would keep it scalar
        beta = _TURN(kind, lanes[Q + l])
        if abs(beta) > REDUCED_MAX:
            lanes[COS_BETA + l], lanes[SIN_BETA + l] = _COS_SIN(beta)


def virtual_lanes(kind, lanes, patterns, k_force0, k_field0, planes, k):
    """The slave's virtual force F_eps_f (N) at each lane's ``q`` into its row :data:`F`
    (:func:`.compiled.search_point`'s ``virtual``; Eq. 1-3, 11-13; with finite magnets
    :func:`.compiled_finite.search_point`'s, ``planes`` and ``k`` those of
    :func:`.compiled_finite_lanes.unit_lanes`): every lane is computed, whether in use or
    not, so that the loop has no branch and vectorises; the lanes where a contact pulls then
    take the first sign pattern that holds."""
    if kind == FINITE:
        _UNIT_LANES(lanes, planes, k)
        for l in range(LANES):  # a pose beyond the table, where the value is wanted
            if lanes[WANTED + l] != 0.0 and lanes[UNIT_OK + l] == 0.0:
                lanes[INSIDE + l] = 0.0
    if kind in (CONCAVE, CONVEX):  # a bend: the slave's turn at every lane
        _TURNS(kind, lanes)
    for l in range(LANES):
        bx, by, torque = _LOAD(kind, lanes, l, k_force0, k_field0)
        lanes[F + l] = _ROW(lanes, ROWS + 6 * LANES, l, bx, by, torque)
        n0 = _ROW(lanes, ROWS, l, bx, by, torque)
        n1 = _ROW(lanes, ROWS + 3 * LANES, l, bx, by, torque)
        # two stores a lane, no count: a count would keep this loop from vectorising
        lanes[PULLS + l] = 1.0 if (n0 < 0) | (n1 < 0) else 0.0
    for l in range(LANES):
        if lanes[PULLS + l] == 0.0:
            continue
        # a contact pulls: the first sign pattern that holds, the load computed anew
        bx, by, torque = _LOAD(kind, lanes, l, k_force0, k_field0)
        for k in range(3):
            block = ALTERNATIVES + 9 * k * LANES
            m0 = _ROW(lanes, block, l, bx, by, torque)
            m1 = _ROW(lanes, block + 3 * LANES, l, bx, by, torque)
            if patterns[k, 0] * m0 >= 0 and patterns[k, 1] * m1 >= 0:
                lanes[F + l] = _ROW(lanes, block + 6 * LANES, l, bx, by, torque)
                break


def search_lanes(kind, count, lanes, state, values, have, patterns, offsets, order, xtol_m,
                 maxiter, k_force0, k_field0, planes, k):  # fmt: skip
    """:func:`.compiled.search_point` for the first ``count`` lanes of ``lanes`` (their
    inputs filled by :func:`fill_lane`, every lane holding numbers: the unused ones a copy,
    :func:`pad_lanes`); ``values`` (grid x :data:`LANES`) and ``have`` (grid) scratch.
    Writes per lane its position (units of q) in row :data:`LOW`, its steps and whether it
    converged (rows :data:`STEPS`, :data:`DONE`), and ``state[FALLBACK + l]`` 1 where the grid
    holds no bracket: that lane's result is the one-point search's to compute (docs/model.md,
    "Numerical method"). With finite magnets (``planes`` and ``k`` the force table's, as
    :func:`.compiled_finite_lanes.unit_lanes` takes them; any arrays of those types for point
    dipoles) also the interaction of unit moments at the position (rows :data:`UNIT_LOW`, NaN
    where no Illinois step evaluated it) and :data:`INSIDE` 0 where a pose the search visited
    is beyond the table. On a bend also the turn's cosine and sine at the root (rows
    :data:`COS_BETA`, :data:`SIN_BETA`, :func:`turns_lanes`), for the contact forces."""
    grid = offsets.shape[0]
    have[:] = False
    for l in range(LANES):
        state[BRACKET + l] = -1 if l < count else 0
        lanes[INSIDE + l] = 1.0
    if count <= SOLO_MAX:  # so few lanes in use: each point alone costs less
        for l in range(LANES):
            state[FALLBACK + l] = 1
        return
    # ---- the grid, visited outwards from the aligned pose, every lane at the same position
    for g in range(order.shape[0]):
        j = order[g]
        for jj in (j, j + 1):
            if not have[jj]:
                for l in range(LANES):
                    lanes[Q + l] = lanes[ALIGNED + l] + lanes[HALF + l] * offsets[jj]
                    lanes[WANTED + l] = 1.0 if state[BRACKET + l] < 0 else 0.0
                _VIRTUAL(kind, lanes, patterns, k_force0, k_field0, planes, k)
                for l in range(LANES):
                    values[jj * LANES + l] = lanes[F + l]
                have[jj] = True
        waiting = 0
        for l in range(count):
            if state[BRACKET + l] < 0:
                if values[j * LANES + l] > 0 and values[(j + 1) * LANES + l] <= 0:
                    state[BRACKET + l] = j
                else:
                    waiting += 1
        # the last few lanes still without a bracket (a far root, or none: a slave that
        # falls off) are left to the one-point search rather than keeping every lane on the
        # grid for them
        if waiting <= STRAGGLERS or g + 1 >= TOGETHER:
            break
    # ---- Illinois (roots.illinois), every lane a step at a time
    active = 0
    for l in range(LANES):
        bracketed = state[BRACKET + l] >= 0
        state[FALLBACK + l] = 0 if bracketed else 1
        kk = max(state[BRACKET + l], 0)
        a = lanes[ALIGNED + l] + lanes[HALF + l] * offsets[kk]
        b = lanes[ALIGNED + l] + lanes[HALF + l] * offsets[min(kk + 1, grid - 1)]
        fa, fb = values[kk * LANES + l], values[(kk + 1) * LANES + l]
        lanes[LOW + l], lanes[HIGH + l] = a, b
        lanes[F_LOW + l], lanes[F_HIGH + l] = fa, fb
        lanes[T_LOW + l], lanes[T_HIGH + l] = fa, fb
        xtol = xtol_m / lanes[LENGTH_PER_Q + l]
        lanes[XTOL + l] = xtol
        done = abs(b - a) <= xtol or fb == 0 or not np.isfinite(fa) or not np.isfinite(fb)
        busy = l < count and bracketed and not done
        lanes[SIDE + l], lanes[STEPS + l] = 0.0, 0.0
        lanes[DONE + l] = 1.0 if done else 0.0
        lanes[ACTIVE + l] = 1.0 if busy else 0.0
        active += 1 if busy else 0
        if kind == FINITE:  # the interaction at the ends, once an Illinois step puts one
            for m in range(3):
                lanes[UNIT_LOW + m * LANES + l] = np.nan
                lanes[UNIT_HIGH + m * LANES + l] = np.nan
    for _ in range(maxiter):
        if active == 0:
            break
        for l in range(LANES):
            a, b = lanes[LOW + l], lanes[HIGH + l]
            fa, fb = lanes[F_LOW + l], lanes[F_HIGH + l]
            cc = (a * fb - b * fa) / (fb - fa)
            # not finite, or not inside (min(a, b), max(a, b)): bisect
            outside = (not abs(cc) < np.inf) | ((cc <= a) & (cc <= b)) | ((cc >= a) & (cc >= b))
            lanes[Q + l] = 0.5 * (a + b) if outside else cc
            lanes[WANTED + l] = lanes[ACTIVE + l]
        _VIRTUAL(kind, lanes, patterns, k_force0, k_field0, planes, k)
        if kind == FINITE:  # the interaction moves with the end it replaces
            for l in range(LANES):  # selects, not branches: which end is a coin toss
                same = _SAME(lanes[F + l], lanes[F_LOW + l])
                to_low = (lanes[ACTIVE + l] != 0.0) & same
                to_high = (lanes[ACTIVE + l] != 0.0) & (not same)
                for m in range(3):
                    unit = lanes[UNIT + m * LANES + l]
                    low, high = UNIT_LOW + m * LANES + l, UNIT_HIGH + m * LANES + l
                    lanes[low] = unit if to_low else lanes[low]
                    lanes[high] = unit if to_high else lanes[high]
        # every lane a step, without a branch so that the loop vectorises: a lane that has
        # converged keeps its state
        for l in range(LANES):
            busy = lanes[ACTIVE + l] != 0.0
            cc, fc = lanes[Q + l], lanes[F + l]
            a, b = lanes[LOW + l], lanes[HIGH + l]
            fa, fb = lanes[F_LOW + l], lanes[F_HIGH + l]
            side = lanes[SIDE + l]
            same = _SAME(fc, fa)
            to_low = busy & same
            to_high = busy & (not same)
            lanes[F_LOW + l] = fc if to_low else (fa * 0.5 if to_high & (side == 1.0) else fa)
            lanes[F_HIGH + l] = fc if to_high else (fb * 0.5 if to_low & (side == -1.0) else fb)
            lanes[T_LOW + l] = fc if to_low else lanes[T_LOW + l]
            lanes[T_HIGH + l] = fc if to_high else lanes[T_HIGH + l]
            a = cc if to_low else a
            b = cc if to_high else b
            lanes[LOW + l], lanes[HIGH + l] = a, b
            lanes[SIDE + l] = -1.0 if to_low else (1.0 if to_high else side)
            lanes[STEPS + l] += 1.0 if busy else 0.0
            stop = busy & ((abs(b - a) <= lanes[XTOL + l]) | (fc == 0))
            lanes[DONE + l] = 1.0 if stop else lanes[DONE + l]
            lanes[ACTIVE + l] = 1.0 if busy & (not stop) else 0.0
        active = 0
        for l in range(LANES):
            active += 1 if lanes[ACTIVE + l] != 0.0 else 0
    for l in range(LANES):
        a, b = lanes[LOW + l], lanes[HIGH + l]
        take_low = abs(lanes[T_LOW + l]) < abs(lanes[T_HIGH + l])
        lanes[LOW + l] = a if take_low else b
        if kind == FINITE and not take_low:  # the root's interaction into UNIT_LOW
            for m in range(3):
                lanes[UNIT_LOW + m * LANES + l] = lanes[UNIT_HIGH + m * LANES + l]
    if kind in (CONCAVE, CONVEX):  # the turn at the root, for the contact forces
        for l in range(LANES):
            lanes[Q + l] = lanes[LOW + l]
        _TURNS(kind, lanes)


def fill_lane(lanes, state, l, p, design, rows, alts, aligned, half, length_per_q):
    """Lane ``l``'s inputs: ``p`` the 12 per-point inputs, ``rows`` (9) and ``alts`` (3, 9)
    the slave blocks of its design (number ``design``: copied only where the lane held
    another), its search window (units of q) and metres per unit of q (docs/model.md,
    "Numerical method")."""
    for k in range(12):
        lanes[INPUTS + k * LANES + l] = p[k]
    lanes[ALIGNED + l], lanes[HALF + l], lanes[LENGTH_PER_Q + l] = aligned, half, length_per_q
    if state[DESIGN + l] == design:
        return
    state[DESIGN + l] = design
    for k in range(9):
        lanes[ROWS + k * LANES + l] = rows[k]
    for k in range(3):
        for m in range(9):
            lanes[ALTERNATIVES + (9 * k + m) * LANES + l] = alts[k, m]


def pad_lanes(lanes, state, count):
    """The unused lanes from ``count`` on: copies of lane 0's inputs (numbers to compute)."""
    for l in range(count, LANES):
        state[DESIGN + l] = state[DESIGN]
        for row in range(0, INPUT_END, LANES):
            lanes[row + l] = lanes[row]


def search_blocks(
    kind, d, rows, alts, design, aligned, half, length_per_q,
    mu0, patterns, offsets, order, xtol_m, maxiter, values, have, lanes, state, lane_values,
    position, found, converged, iterations,
):  # fmt: skip
    """Per point ``i``: :func:`.compiled.search_point`'s result, the points searched
    :data:`LANES` at a time by :func:`search_lanes` (docs/model.md, "Numerical method"):
    the arrays broadcast to the batch, 1-D (``d`` the 12 per-point inputs of
    :data:`.compiled.FLAT_KEYS` or :data:`.compiled.BENT_KEYS`; ``rows`` ``(designs, 9)``
    and ``alts`` ``(designs, 3, 9)``, point ``i``'s design ``design[i]``); ``values`` and
    ``have`` scratch of the grid's length and the lanes' (:func:`lane_scratch`); writes the
    outputs (position in units of q)."""
    k_force0 = 3 * mu0 / (4 * np.pi)
    k_field0 = mu0 / (4 * np.pi)
    n = position.shape[0]
    for start in range(0, n, LANES):
        count = min(LANES, n - start)
        for l in range(count):
            i = start + l
            p = (d[0][i], d[1][i], d[2][i], d[3][i], d[4][i], d[5][i],
                 d[6][i], d[7][i], d[8][i], d[9][i], d[10][i], d[11][i])  # fmt: skip
            r = design[i]
            _FILL(lanes, state, l, p, r, rows[r], alts[r], aligned[i], half[i],
                  length_per_q[i])  # fmt: skip
        _PAD(lanes, state, count)
        _LANES(kind, count, lanes, state, lane_values, have, patterns, offsets, order,
               xtol_m, maxiter, k_force0, k_field0, offsets, offsets)  # fmt: skip
        for l in range(count):
            i = start + l
            if state[FALLBACK + l] == 0:
                position[i], found[i], converged[i], iterations[i] = _RESULT(lanes, l)
                continue
            p = (d[0][i], d[1][i], d[2][i], d[3][i], d[4][i], d[5][i],
                 d[6][i], d[7][i], d[8][i], d[9][i], d[10][i], d[11][i])  # fmt: skip
            r = design[i]
            position[i], found[i], converged[i], iterations[i] = _POINT(
                kind, p, rows[r], alts[r], aligned[i], half[i], length_per_q[i], k_force0,
                k_field0, patterns, offsets, order, xtol_m, maxiter, values, have,
            )  # fmt: skip


_POINT = _FILL = _PAD = _LANES = _VIRTUAL = _ROW = _LOAD = _TERMS = _RESULT = None
_UNIT_LANES = _TURNED = _SAME = _COS_SIN_REDUCED = _COS_SIN = _TURNS = _TURN = None


def lane_result(lanes, l):
    """Lane ``l``'s search result (:func:`search_lanes`, a lane with a bracket): its position
    (units of q), found, whether it converged and its Illinois steps (docs/model.md,
    "Numerical method")."""
    return lanes[LOW + l], True, lanes[DONE + l] != 0.0, int(lanes[STEPS + l])


def lane_scratch(grid_points: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lanes' scratch for a search on a grid of ``grid_points``: the float and the
    integer rows (no lane holding a design yet) and the grid's values (no unit)."""
    state = np.zeros(STATE_SIZE, dtype=np.int64)
    state[DESIGN : DESIGN + LANES] = -1
    return np.zeros(LANE_SIZE), state, np.zeros(grid_points * LANES)


def point_functions():
    """Compile (once a process) this module's functions for the loops that call them, and
    :func:`.compiled.search_point`, which they fall back on."""
    global _POINT, _FILL, _PAD, _LANES, _VIRTUAL, _ROW, _LOAD, _TERMS, _RESULT, _UNIT_LANES
    global _TURNED, _SAME, _COS_SIN_REDUCED, _COS_SIN, _TURNS, _TURN
    if _LANES is None:
        from . import compiled, compiled_finite_lanes, compiled_trig  # noqa: PLC0415

        _COS_SIN_REDUCED, _COS_SIN = compiled_trig.point_functions()
        _TURN = compiled_trig._TURN
        _TURNS = point_function(turns_lanes)  # a call: inlined, the first compile took longer

        _UNIT_LANES = compiled_finite_lanes.point_functions()

        compiled.point_functions()
        _POINT = compiled._POINT
        # inlined where called: a call keeps a loop from vectorising
        _ROW = point_function(_row_value, inline=True)
        _TURNED = point_function(turned_load, inline=True)
        _SAME = point_function(same_sign, inline=True)
        _LOAD = point_function(slave_load, inline=True)
        _TERMS = point_function(normal_source_terms, inline=True)
        _RESULT = point_function(lane_result, inline=True)
        _VIRTUAL = point_function(virtual_lanes)
        _FILL = point_function(fill_lane, inline=True)
        _PAD = point_function(pad_lanes, inline=True)
        _LANES = point_function(search_lanes)
