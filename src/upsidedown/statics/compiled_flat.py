"""A whole flat solve with point dipoles, compiled: one loop from the inputs to the result.

:func:`~.solve.solve_flat` poses the slave (:func:`.tracks.flat_track`), finds its
equilibrium (:mod:`.roots`), the contact forces, the operating conditions and the clearances
(:mod:`.clearance`), each a pass of NumPy over the batch: on a small batch some thousand
small NumPy calls, most of its time, and on a big one a dozen temporary arrays per quantity.
:func:`solve_flat_compiled` does all of it in one compiled loop over the points. Each point
runs the same per-point functions as the other compiled loops (:func:`.compiled.search_point`,
:func:`.compiled_balance.balance_point`, :func:`.compiled_geometry.gap_point`), and the track,
the flags and the clearances term by term in the NumPy path's order; the sines and cosines
come from NumPy, so the results are the same to the last bit
(``tests/consistency/test_compiled_flat.py``; docs/model.md, "Numerical method").

What does not depend on the sheet or the gravity (the balance matrices' inverses, the magnet
bodies, the contacts) is computed once a design with NumPy, the same code as the NumPy path,
and kept for small designs (:func:`design_plan`). The loop reads every input through its own
strides over the batch, so no input is copied to the batch's size.
"""

from __future__ import annotations

import functools
import math
import weakref

import numpy as np

from . import compiled_lanes as lockstep
from . import compiled_points as points
from .balances import Balances
from .clearance import master_sheet_clearance
from .compiled import FLAT, compile_loop, frozen, point_function, use_compiled
from .compiled_balance import _MASTER_ENTRIES, _SLAVE_ENTRIES, _columns
from .compiled_lanes import ALIGNED, FALLBACK, INPUTS, LANES, SOURCE_ROWS
from .evaluators import design_blocks
from .params import Params
from .result import Equilibrium
from .tracks import flat_track

__all__ = [
    "solve_flat_compiled",
    "takes_compiled",
    "design_plan",
    "DesignPlan",
    "Tables",
    "layout",
    "gravity_rows",
]

_KERNEL = None

#: The design's numbers a point reads, in the order of :class:`DesignPlan`'s ``numbers``.
DESIGN_KEYS = ("master_height", "slave_height", "master_moment", "slave_moment",
               "slave_weight", "master_weight", "slave_com_x", "slave_com_y", "master_com_x",
               "master_com_y", "wheel_friction", "wheel_radius", "sheet_clearance",
               "slave_wheel_x", "slave_wheel_y", "slave_skid_x", "slave_skid_y",
               "master_wheel_x", "master_skid_x")  # fmt: skip
#: Where the blocks start in ``numbers``: the search's 9 slave entries, the contact forces'
#: 15 slave and 12 master entries, then the bodies (x, y, half width, half length of each
#: of the master's magnets, then of the slave's).
SEARCH_ROWS = len(DESIGN_KEYS)
SLAVE_ROWS = SEARCH_ROWS + 9
MASTER_ROWS = SLAVE_ROWS + 15
BODIES = MASTER_ROWS + 12


def track_point(sources, r0, r1, r2, r3, r4):
    """A point's rows ``r0``-``r4`` of the ``sources`` (:func:`_solve`) and the flat track
    there (Eq. 4-7; ``flat_track``, ``planar_slave_pose``): ``(dn, t, gx, gy, travel, group,
    x0, y0, aligned, half)``, SI."""
    dn = sources[0][r0]
    t = sources[1][r1, 0]
    gx, gy = sources[2][r2, 0], sources[2][r2, 1]
    travel = sources[3][r3, 0]
    g = sources[4][r4]
    cg, tg = g[1], g[3]
    hr, hs = dn[0], dn[1]
    gap = t + travel * tg
    distance = hr + gap + hs / cg
    x0 = -travel
    y0 = -(hr + t + hs / cg)
    aligned = travel / cg
    half = 1.5 * distance
    return dn, t, gx, gy, travel, g, x0, y0, aligned, half


def flat_inputs(sources, r0, r1, r2, r3, r4, r5):
    """A point's numbers: its rows ``r0``-``r5`` of the ``sources`` (:func:`_solve`), the
    flat track there (:func:`track_point`) and the virtual force's per-point terms
    (``DipoleKernel``): ``(dn, t, gx, gy, travel, group, ramp_length, x0, y0, aligned, half,
    p)``, SI, ``p`` the 12 numbers of :data:`.compiled.FLAT_KEYS`."""
    dn, t, gx, gy, travel, g, x0, y0, aligned, half = _TRACK(sources, r0, r1, r2, r3, r4)
    sg, sin_phi, cos_phi, cos_back, sin_back = g[2], g[5], g[6], g[7], g[8]
    ramp_length = sources[5][r5, 0]
    mr, mf, w_slave = dn[2], dn[3], dn[4]
    # the virtual force's per-point terms (DipoleKernel)
    c, sn = cos_back, sin_back
    wx = c * (w_slave * gx) - sn * (w_slave * gy)
    wy = sn * (w_slave * gx) + c * (w_slave * gy)
    torque_g = dn[6] * wy - dn[7] * wx
    p = (mr, x0, y0, g[1], sg, -mf * sin_phi, mf * cos_phi, c, sn, wx, wy, torque_g)
    return dn, t, gx, gy, travel, g, ramp_length, x0, y0, aligned, half, p


def flat_finish(
    i, q, found, done, steps, sources, r, x0, y0, aligned, slave_alts, masters, slaves, mu0,
    torque_limit, ramp, parallel, patterns, codes, out, flags, converged, iterations,
):  # fmt: skip
    """Point ``i``'s dipole interaction at its equilibrium ``q`` (m; Eq. 1-3, as
    :func:`.compiled_balance.balance_posed`), then :func:`finish_point`; its rows ``r`` of
    the ``sources`` and ``x0``, ``y0``, ``aligned`` of its track (:func:`flat_inputs`)."""
    dn = sources[0][r[0]]
    g = sources[4][r[4]]
    cg, sg, sin_phi, cos_phi = g[1], g[2], g[5], g[6]
    q_eval = q if np.isfinite(q) else aligned
    qx = x0 + q_eval * cg
    qy = y0 - q_eval * sg
    # the dipoles (planar_dipole_interaction): source (0, -mr), target the slave moment
    mf = dn[3]
    fx, fy, tau_f, tau_r = _TERMS(0.0, -dn[2], -mf * sin_phi, mf * cos_phi, qx, qy, mu0)
    _POINT_FINISH(i, q, found, done, steps, sources, r, x0, y0, aligned, slave_alts, masters,
                  slaves, torque_limit, ramp, parallel, patterns, codes, out, flags, converged,
                  iterations, fx, fy, tau_f, tau_r)  # fmt: skip


def finish_point(i, q, found, done, steps, sources, r, x0, y0, aligned, slave_alts, masters,
                 slaves, torque_limit, ramp, parallel, patterns, codes, out, flags, converged,
                 iterations, fx, fy, tau_f, tau_r):  # fmt: skip
    """Point ``i``'s contact forces (Eq. 4-13, 19) given the magnets' interaction at its
    equilibrium ``q`` (m; ``fx``, ``fy`` N, ``tau_f``, ``tau_r`` N·m, point dipoles or
    finite magnets), its flags (Eq. 20) and clearances, in the NumPy path's order
    (``solve.assemble``); its rows ``r`` of the ``sources`` and ``x0``, ``y0``, ``aligned`` of
    its track (:func:`flat_inputs`); writes its fields of the result."""
    dn = sources[0][r[0]]
    t = sources[1][r[1], 0]
    gx, gy = sources[2][r[2], 0], sources[2][r[2], 1]
    travel = sources[3][r[3], 0]
    g = sources[4][r[4]]
    ramp_length = sources[5][r[5], 0]
    cg, sg, tg, phi, sin_phi, cos_phi, cos_back, sin_back = (
        g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8])  # fmt: skip
    mr, mf, w_slave, w_master = dn[2], dn[3], dn[4], dn[5]
    q_eval = q if np.isfinite(q) else aligned
    qx = x0 + q_eval * cg
    qy = y0 - q_eval * sg
    p = (q_eval, x0, y0, cg, sg, sin_phi, cos_phi, cos_back, sin_back, mr, mf, w_slave,
         dn[6], dn[7], gx, gy, w_master, dn[8], dn[9], dn[10], dn[11], phi)  # fmt: skip
    n0, n1, fmu0, fmu1, f_eps, r0, r1, rmu1, rmu0, margin, torque = _CONTACTS(
        p, cos_back, sin_back, fx, fy, tau_f, tau_r, dn[SLAVE_ROWS:MASTER_ROWS],
        slave_alts, dn[MASTER_ROWS:BODIES], patterns,
    )  # fmt: skip
    flag = _FLAGS(found, done, n0, n1, r0, r1, margin, torque, torque_limit, codes)
    # the clearances (clearance.clearances) at the pose, over both carts' magnets
    gap_m = _GAPS(dn, BODIES, masters, slaves, qx, qy, cos_phi, sin_phi, parallel)
    sheet = dn[12] + 0.0
    thick = _RAMP(dn, BODIES, masters, slaves, qx, cos_phi, sin_phi, t, travel, tg,
                  ramp_length) if ramp else t + 0.0  # fmt: skip
    _STORE(out, flags, converged, iterations, i, q, (q - aligned) * 1.0, np.nan, qx, qy,
           found, done, steps, flag, gap_m, sheet, thick, (n0, n1, fmu0, fmu1, f_eps, -fx,
           -fy, tau_r, r0, r1, rmu1, rmu0, margin, torque), codes)  # fmt: skip


def _solve(
    sources, search_alts, slave_alts, strides, shape, masters, slaves, mu0, torque_limit,
    ramp, parallel, patterns, offsets, order, xtol_m, maxiter, codes, counter, at, values,
    have, lanes, state, lane_values, out, flags, converged, iterations,
):  # fmt: skip
    """Per point: the flat track (Eq. 4-7), the search, the contact forces (Eq. 4-13, 19),
    the flags (Eq. 20) and the clearances, in the NumPy path's order, the searches of
    :data:`.compiled_lanes.LANES` points at a time side by side. ``sources``: the design's
    numbers (``(designs, K)``), the thickness, gravity ``(-cos, sin)`` of theta, the travel,
    the ramp angle's group ``(gamma, cos, sin, tan, phi, sin phi, cos phi, cos -phi, sin
    -phi)`` and the ramp length, each read at the point through its row ``strides``
    (``(6, ndim)``, rows a batch step; 0 where it broadcasts) over the batch ``shape``;
    ``counter`` (ndim, at least 1), ``at`` (6), ``values`` and ``have`` (the grid) scratch,
    zeroed, and the lanes' (:func:`.compiled_lanes.search_lanes`)."""
    n = out.shape[1]
    k_force0 = 3 * mu0 / (4 * np.pi)
    k_field0 = mu0 / (4 * np.pi)
    for start in range(0, n, LANES):
        count = min(LANES, n - start)
        for l in range(count):  # the points' inputs into the lanes, their rows kept
            for k in range(6):
                state[SOURCE_ROWS + k * LANES + l] = at[k]
            point = _INPUTS(sources, at[0], at[1], at[2], at[3], at[4], at[5])
            _FILL(lanes, state, l, point[11], at[0], point[0][SEARCH_ROWS:SLAVE_ROWS],
                  search_alts[at[0]], point[9], point[10], 1.0)  # fmt: skip
            _ADVANCE(counter, at, strides, shape)
        _PAD(lanes, state, count)
        _LANES(FLAT, count, lanes, state, lane_values, have, patterns, offsets, order, xtol_m,
               maxiter, k_force0, k_field0, offsets, offsets)  # fmt: skip
        for l in range(count):
            row = SOURCE_ROWS + l
            r = (state[row], state[row + LANES], state[row + 2 * LANES], state[row + 3 * LANES],
                 state[row + 4 * LANES], state[row + 5 * LANES])  # fmt: skip
            if state[FALLBACK + l] == 0:
                q, found, done, steps = _RESULT(lanes, l)
            else:  # no bracket on the grid: the hump search, or no equilibrium
                point = _INPUTS(sources, r[0], r[1], r[2], r[3], r[4], r[5])
                q, found, done, steps = _SEARCH(
                    FLAT, point[11], point[0][SEARCH_ROWS:SLAVE_ROWS], search_alts[r[0]],
                    point[9], point[10], 1.0, k_force0, k_field0, patterns, offsets, order,
                    xtol_m, maxiter, values, have,
                )  # fmt: skip
            # the track's numbers as the lane holds them (flat_inputs)
            x0, y0 = lanes[INPUTS + LANES + l], lanes[INPUTS + 2 * LANES + l]
            _FINISH(start + l, q, found, done, steps, sources, r, x0, y0, lanes[ALIGNED + l],
                    slave_alts[r[0]], masters, slaves, mu0, torque_limit, ramp, parallel,
                    patterns, codes, out, flags, converged, iterations)  # fmt: skip


_SEARCH = _MIN = _MAX = _FLAGS = _GAPS = _STORE = _ADVANCE = _TERMS = _CONTACTS = None
_INPUTS = _FINISH = _POINT_FINISH = _FILL = _PAD = _LANES = _RESULT = _RAMP = _TRACK = None


def point_functions():
    """Compile (once a process) the per-point functions of the flat loop, and those they
    call; :func:`track_point` and :func:`finish_point` (``_TRACK``, ``_POINT_FINISH``) are the
    finite magnets' loop's too."""
    global _SEARCH, _MIN, _MAX, _FLAGS, _GAPS, _STORE, _ADVANCE, _TERMS, _CONTACTS
    global _INPUTS, _FINISH, _POINT_FINISH, _FILL, _PAD, _LANES, _RESULT, _RAMP, _TRACK
    if _FINISH is None:
        from . import compiled_balance  # noqa: PLC0415

        points.point_functions()  # the loop calls them: globals when it compiles
        _SEARCH, _MIN, _MAX = points._SEARCH, points._MIN, points._MAX
        _TERMS, _CONTACTS = compiled_balance._TERMS, compiled_balance._CONTACTS
        _FLAGS, _GAPS, _STORE = points._FLAGS, points._GAPS, points._STORE
        _ADVANCE, _RAMP = points._ADVANCE, points._RAMP
        _FILL, _PAD, _LANES = lockstep._FILL, lockstep._PAD, lockstep._LANES
        _RESULT = lockstep._RESULT
        _TRACK = point_function(track_point, inline=True)
        _INPUTS = point_function(flat_inputs, inline=True)
        _POINT_FINISH = point_function(finish_point, inline=True)
        _FINISH = point_function(flat_finish, inline=True)


def _kernel():
    global _KERNEL
    if _KERNEL is None:
        from numba import types  # noqa: PLC0415 - optional, and slow to import

        point_functions()
        f8, i8, b1 = types.float64, types.int64, types.boolean

        def ro(ndim, dtype=f8):
            return types.Array(dtype, ndim, "C", readonly=True)

        signature = types.void(
            types.UniTuple(ro(2), 6), ro(3), ro(3), ro(2, i8), ro(1, i8), i8, i8, f8, f8,
            b1, b1, ro(2), ro(1), ro(1, i8), f8, i8, ro(1, i8),
            *points.scratch_and_outputs(types),
        )  # fmt: skip
        _KERNEL = compile_loop(_solve, signature, "flat solve")
    return _KERNEL


class Tables:
    """A solve's per-design numbers as tables a loop reads by row: ``numbers`` ``(rows, K)``
    (the given numbers, then the search's 9 slave entries, the contact forces' 15 slave and 12
    master entries, then the magnet bodies: x, y, half width, half length of each master
    magnet, then of each slave magnet; SI), the sign patterns' slave blocks for the search
    ``(rows, 3, 9)`` and the contact forces ``(rows, 3, 15)``; the rows over ``shape``, the
    magnets' counts, the motor's torque limit (N·m, NaN: none) and ``mu0``."""

    def __init__(self, p: Params, solver: Balances, numbers: list):
        mb, sb = p.magnet_bodies.master, p.magnet_bodies.slave
        search_rows, search_alts = design_blocks(solver)
        blocks = [
            search_rows,
            _columns(solver.slave_inv, _SLAVE_ENTRIES),
            _columns(solver.master_inv, _MASTER_ENTRIES),
            mb.x, mb.y, mb.half_width, mb.half_length, sb.x, sb.y, sb.half_width,
            sb.half_length,
        ]  # fmt: skip
        slave_alts = np.stack([_columns(m, _SLAVE_ENTRIES) for m in solver.slave_sign_inverses], -2)
        arrays = [np.asarray(a, dtype=float) for a in numbers]
        self.shape = np.broadcast_shapes(
            *(a.shape for a in arrays), *(b.shape[:-1] for b in blocks),
            search_alts.shape[:-2], slave_alts.shape[:-2],
        )  # fmt: skip
        self.masters, self.slaves = mb.x.shape[-1], sb.x.shape[-1]
        columns = [np.broadcast_to(a, self.shape)[..., None] for a in arrays]
        columns += [np.broadcast_to(b, self.shape + b.shape[-1:]) for b in blocks]
        count = int(np.prod(self.shape))
        numbers = np.concatenate(columns, axis=-1)
        self.numbers = frozen(np.ascontiguousarray(numbers.reshape(count, numbers.shape[-1])))
        self.search_alts = frozen(
            np.ascontiguousarray(np.broadcast_to(search_alts, self.shape + (3, 9))).reshape(
                count, 3, 9))  # fmt: skip
        self.slave_alts = frozen(
            np.ascontiguousarray(np.broadcast_to(slave_alts, self.shape + (3, 15))).reshape(
                count, 3, 15))  # fmt: skip
        limit = p.motor_torque_limit
        self.torque_limit = math.nan if limit is None else float(limit)
        self.mu0 = float(solver.magnets.mu0)


class DesignPlan(Tables):
    """What a flat solve needs of a design and does not depend on the sheet or the gravity
    (:class:`Tables` over the designs, SI, the numbers of :data:`DESIGN_KEYS` first)."""

    def __init__(self, p: Params):
        track = flat_track(p, 1.0, 0.0, 0.0)  # the contacts of a flat sheet: any sheet
        solver = Balances(p, track, 0.0)
        magnets = solver.magnets
        sb = p.magnet_bodies.slave
        sc, mc = track.slave_contacts, track.master_contacts
        slave_surface = np.asarray(p.slave.height)[..., None] + sb.y - sb.half_length
        slave_surface = slave_surface[..., 0] if slave_surface.shape[-1] == 1 else (
            slave_surface.min(axis=-1))  # fmt: skip
        numbers = [p.master.height, p.slave.height, magnets.master_moment,
                   magnets.slave_moment, p.slave.mass * p.gravity, p.master.mass * p.gravity,
                   p.slave.com_x, p.slave.com_y, p.master.com_x, p.master.com_y,
                   p.master.wheel_friction, p.master.wheel_radius,
                   np.minimum(master_sheet_clearance(p), slave_surface),
                   *sc.wheel, *sc.skid, mc.wheel[0], mc.skid[0]]  # fmt: skip
        super().__init__(p, solver, numbers)


#: Designs of at most this many numbers per quantity keep their plan (by value) for the
#: next solve: the plan of a single design costs more than its solve.
PLANNED_MAX_SIZE = 16


def takes_compiled(p: Params, *shapes: tuple[int, ...]) -> bool:
    """Whether a solve of the design ``p`` over inputs of ``shapes`` takes a whole-solve loop
    (point dipoles, and :func:`.compiled.use_compiled`), decided before any work on the
    design: a batch the NumPy path solves pays nothing for a plan (no unit)."""
    if p.magnetic_model is not None:  # another model, or dipoles of other moments
        return False
    if use_compiled(0):  # loaded in this process, or asked for: every batch
        return True
    carts, bodies = (p.master, p.slave), (p.magnet_bodies.master, p.magnet_bodies.slave)
    designs = np.broadcast_shapes(
        np.shape(p.gravity),
        *(getattr(c, f).shape for c in carts for f in c.__dataclass_fields__),
        *(getattr(b, f).shape[:-1] for b in bodies for f in b.__dataclass_fields__),
    )
    return use_compiled(math.prod(np.broadcast_shapes(designs, *shapes)))


def _arrays(p: Params) -> list[np.ndarray]:
    """Every array of the design ``p``."""
    carts = (p.master, p.slave, p.magnet_bodies.master, p.magnet_bodies.slave)
    return [*(getattr(c, f) for c in carts for f in c.__dataclass_fields__), p.gravity]


def _key(arrays: list[np.ndarray], p: Params):
    """The design's value as a hashable key (None: too big to keep)."""
    if any(a.size > PLANNED_MAX_SIZE for a in arrays):
        return None
    return (p.mu0, p.motor_torque_limit, "".join(a.dtype.char for a in arrays),
            tuple(a.shape for a in arrays), b"".join(a.tobytes() for a in arrays))  # fmt: skip


_BY_VALUE: dict = {}  # small designs' plans, by value
_BY_OBJECT: dict = {}  # plans of designs whose arrays cannot change, by the object's id


def design_plan(p: Params) -> DesignPlan:
    """The :class:`DesignPlan` of ``p`` (the inverses of Eq. 11 and Eq. 16, the contacts and
    the magnet bodies, SI), kept while ``p`` lives where its arrays are read-only (as
    :meth:`.params.Params.from_robot` makes them), and by value for other small designs; a
    design whose arrays were changed in place is planned anew."""
    kept = _BY_OBJECT.get(id(p))
    if kept is not None and kept[0]() is p:
        return kept[1]
    arrays = _arrays(p)
    if not any(a.flags.writeable for a in arrays):
        plan = DesignPlan(p)
        number = id(p)
        _BY_OBJECT[number] = (weakref.ref(p, lambda _: _BY_OBJECT.pop(number, None)), plan)
        return plan
    key = _key(arrays, p)
    if key is None:
        return DesignPlan(p)
    plan = _BY_VALUE.get(key)
    if plan is None:
        if len(_BY_VALUE) >= 64:  # the oldest goes
            _BY_VALUE.pop(next(iter(_BY_VALUE)))
        plan = _BY_VALUE[key] = DesignPlan(p)
    return plan


def _rows_strides(lead: tuple[int, ...], shape: tuple[int, ...]) -> list[int]:
    """The row steps of an array of rows over axes ``lead`` (C order), which broadcast to
    ``shape``, per axis of ``shape``: 0 where it broadcasts."""
    strides = [0] * len(shape)
    step = 1
    for axis in range(len(lead) - 1, -1, -1):
        if lead[axis] != 1:
            strides[len(shape) - len(lead) + axis] = step
        step *= lead[axis]
    return strides


def _gamma_group(gamma: np.ndarray) -> tuple[np.ndarray, bool, bool]:
    """``(gamma, cos, sin, tan, phi, sin phi, cos phi, cos -phi, sin -phi)``, ``phi = pi -
    gamma``, one row per value of ``gamma`` (NumPy's functions, as the NumPy path's); whether
    any point is on a ramp, and whether every slave frame is turned by exactly ``pi`` (the
    clearances' aligned boxes, :func:`~upsidedown.geometry.rectangle_gap`)."""
    phi = np.pi - gamma
    columns = (gamma, np.cos(gamma), np.sin(gamma), np.tan(gamma), phi, np.sin(phi),
               np.cos(phi), np.cos(-phi), np.sin(-phi))  # fmt: skip
    group = frozen(np.stack(columns, axis=-1).reshape(-1, 9))
    return group, bool(gamma.any()), bool((phi == np.pi).all())


@functools.lru_cache(maxsize=16)
def _scalar_gamma_group(gamma: float) -> tuple[np.ndarray, bool, bool]:
    return _gamma_group(np.asarray(gamma, dtype=float))


def _gravity(theta: np.ndarray) -> np.ndarray:
    """``(-cos theta, sin theta)`` (:func:`~upsidedown.geometry.gravity_direction`), rows."""
    gravity = np.empty(theta.shape + (2,))
    gravity[..., 0] = -np.cos(theta)
    gravity[..., 1] = np.sin(theta)
    return frozen(gravity.reshape(-1, 2))


@functools.lru_cache(maxsize=256)
def _scalar_gravity(theta: float) -> np.ndarray:
    return _gravity(np.asarray(theta, dtype=float))


@functools.lru_cache(maxsize=256)
def layout(leading: tuple[tuple[int, ...], ...]):
    """The batch's shape for sources of ``leading`` shapes (rows over those axes), their row
    strides over it (``(sources, ndim)``, read-only; a count, no unit) and the shape as an
    array, for a loop that reads each source through its strides."""
    first = leading[0]
    shape = first if all(s == first for s in leading) else np.broadcast_shapes(*leading)
    strides = np.array([_rows_strides(lead, shape) for lead in leading], dtype=np.int64)
    strides = strides.reshape(len(leading), len(shape))
    return shape, frozen(strides), frozen(np.array(shape, dtype=np.int64))


def gravity_rows(theta: np.ndarray) -> np.ndarray:
    """Gravity's direction ``(-cos theta, sin theta)`` in the master frame (theta in rad;
    :func:`~upsidedown.geometry.gravity_direction`; docs/model.md, "Frames and signs"), one
    row per value, read-only."""
    return _scalar_gravity(float(theta)) if theta.ndim == 0 else _gravity(theta)


def _column(a: np.ndarray) -> np.ndarray:
    return frozen(np.ascontiguousarray(a).reshape(-1, 1))


def solve_flat_compiled(
    params: Params, thickness, theta, travel, ramp_angle, ramp_length
) -> Equilibrium | None:
    """:func:`~.solve.solve_flat` (Eq. 4-13, 19-20) in one compiled loop, the same numbers to
    the last bit (SI: thickness, travel and ramp length in m, angles in rad; the
    :class:`~.result.Equilibrium` in N, m, N·m); None where it does not apply (another
    magnetic model than point dipoles, or not :func:`.compiled.use_compiled`), and the NumPy
    path solves."""
    t, th, travel, gamma, length = (np.asarray(a, dtype=float) for a in (
        thickness, theta, travel, ramp_angle, ramp_length))  # fmt: skip
    if not takes_compiled(params, t.shape, th.shape, travel.shape, gamma.shape, length.shape):
        return None
    plan = design_plan(params)
    shape, strides, shape_array = layout(
        (plan.shape, t.shape, th.shape, travel.shape, gamma.shape, length.shape)
    )
    group, ramp, parallel = (
        _scalar_gamma_group(float(gamma)) if gamma.ndim == 0 else _gamma_group(gamma))  # fmt: skip
    sources = (plan.numbers, _column(t), gravity_rows(th), _column(travel), group, _column(length))
    arguments = (sources, plan.search_alts, plan.slave_alts, strides, shape_array, plan.masters,
                 plan.slaves, plan.mu0, plan.torque_limit, ramp, parallel)  # fmt: skip
    return points.run_loop(_kernel(), arguments, shape, len(sources))
