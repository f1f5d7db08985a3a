"""The contact forces at the equilibrium found, with point dipoles, compiled.

After the search (:mod:`.compiled`), a solve computes, at every point's slave position, the
slave's pose, the dipole interaction (Eq. 1-3), the slave's unknowns under Coulomb friction
(Eq. 4-10, 15-18 with ``mu |N|``), the master's (Eq. 11-13), the traction margin (Eq. 19) and
the wheel torque: in NumPy, a dozen temporary arrays per quantity, most of a big batch's time.
:func:`contact_forces` does the same arithmetic as one loop over the points, term by term in
the NumPy path's order (:meth:`.balances.Balances.slave_unknowns`,
:func:`~upsidedown.magnetics.planar_dipole_interaction`,
:meth:`.balances.Balances.master_unknowns`, :func:`~upsidedown.conditions.traction_margin`).
On a flat sheet that needs only ``+ - * /``, ``sqrt`` and ``abs`` (the frame's sine and
cosine come from NumPy), so the results are the same to the last bit; on a bent sheet the
pose's sine and cosine are computed per point in the loop, and the results agree with NumPy's
to 1e-12 (``tests/consistency/test_compiled_kernel.py``). It runs where the compiled search
does (:func:`.compiled.use_compiled`; docs/model.md, "Numerical method").
"""

from __future__ import annotations

import numpy as np

from ..magnetics import DipoleModel
from ..magnetics.dipole import planar_dipole_terms
from .balances import SIGN_PATTERNS, Balances
from .compiled import (
    CONCAVE,
    CONVEX,
    FLAT,
    by_design,
    compile_loop,
    frozen,
    point_function,
    point_lines,
    use_compiled,
)

__all__ = ["contact_forces", "OUTPUTS", "INPUTS", "balance_point", "balance_turned",
           "balance_posed", "contacts_point"]  # fmt: skip

#: The rows of the loop's output, in order.
OUTPUTS = ("n0", "n1", "fmu0", "fmu1", "f_eps", "qx", "qy", "fx", "fy", "tau_r",
           "r0", "r1", "rmu1", "rmu0", "margin", "torque", "phi")  # fmt: skip

#: The per-point inputs, in the order the loop reads them.
INPUTS = ("q", "x0", "y0", "dx", "dy", "sin_phi", "cos_phi", "cos_back", "sin_back", "mr", "mf",
          "slave_weight", "slave_com_x", "slave_com_y", "gx", "gy", "master_weight",
          "master_com_x", "master_com_y", "wheel_friction", "wheel_radius", "phi")  # fmt: skip

#: A bent sheet's inputs in the places of the flat sheet's pose (the axes in both frames,
#: :func:`~upsidedown.geometry.cylinder_slave_pose`); its angles are computed per point.
BENT_POSE = {"x0": "mx", "y0": "my", "dx": "fx", "dy": "fy"}

_KERNEL = None
_TERMS = None  # planar_dipole_terms, compiled: the loop calls it (set before compiling)
_POINT = None  # balance_point, compiled (set before compiling the loops that call it)
_CONTACTS = None  # contacts_point, compiled: balance_point calls it
_POSED = _TURNED = None  # balance_posed and balance_turned, compiled: balance_point calls them
_TURN = _TURN_COS_SIN = None  # compiled_trig.turn and turn_cos_sin, compiled: called here


def balance_point(kind, p, slave, alts, master, patterns, mu0):
    """One point's contact forces: ``p`` the inputs of :data:`INPUTS` (a tuple of numbers),
    ``slave`` (15), ``alts`` (3, 15) and ``master`` (12) its design's blocks (the slave's
    inverse rows N0, N1, Fmu0, Fmu1, F_eps by the load columns force x', force y', moment, per
    sign pattern; the master's rows N0, N1, Fmu1, R_mu0 by columns x, y, moment). Returns the
    17 numbers of :data:`OUTPUTS` (Eq. 1-3, 4-13 and 19; SI); every loop that needs the
    contact forces calls it (:func:`_balances`, and :mod:`.compiled_flat`)."""
    q = p[0]
    if kind == FLAT:  # the pose (planar_slave_pose)
        qx = p[1] + q * p[3]
        qy = p[2] - q * p[4]
        return _POSED(p, qx, qy, p[5], p[6], p[7], p[8], p[21], slave, alts, master, patterns,
                      mu0)  # fmt: skip
    cos_phi, sin_phi = _TURN_COS_SIN(kind, q)  # as the search's (compiled_trig)
    return _TURNED(kind, p, cos_phi, sin_phi, slave, alts, master, patterns, mu0)


def balance_turned(kind, p, cos_phi, sin_phi, slave, alts, master, patterns, mu0):
    """:func:`balance_point` on a bend (``kind`` concave or convex) whose pose's cosine and
    sine (of its turn ``phi = pi +- q``, rad) the caller has computed: the 17 numbers of
    :data:`OUTPUTS` (Eq. 1-3, 4-13, 14-19; SI)."""
    phi = _TURN(kind, p[0])
    ox, oy = p[3], p[4]  # cylinder_slave_pose: turned by beta about the axes
    qx = p[1] + (cos_phi * -ox - sin_phi * -oy)
    qy = p[2] + (sin_phi * -ox + cos_phi * -oy)
    # cos(-beta), sin(-beta)
    return _POSED(p, qx, qy, sin_phi, cos_phi, cos_phi, -sin_phi, phi, slave, alts, master,
                  patterns, mu0)  # fmt: skip


def balance_posed(p, qx, qy, sin_phi, cos_phi, c, s, phi, slave, alts, master, patterns, mu0):
    """:func:`balance_point` once the slave is posed: its reference point ``(qx, qy)`` (m),
    the sine and cosine of its frame's turn ``phi`` (rad) and ``(c, s)`` those of the master
    frame's turn seen from it; the 17 numbers of :data:`OUTPUTS` (Eq. 1-3, 4-13, 19; SI)."""
    # the dipoles (planar_dipole_interaction): source (0, -mr), target the slave moment
    sx, sy = 0.0, -p[9]
    tx, ty = -p[10] * sin_phi, p[10] * cos_phi
    fx, fy, tau_f, tau_r = _TERMS(sx, sy, tx, ty, qx, qy, mu0)
    x0, x1, x2, x3, x4, r0, r1, rmu1, rmu0, margin, torque = _CONTACTS(
        p, c, s, fx, fy, tau_f, tau_r, slave, alts, master, patterns
    )
    return (x0, x1, x2, x3, x4, qx, qy, fx, fy, tau_r,
            r0, r1, rmu1, rmu0, margin, torque, phi)  # fmt: skip


def contacts_point(p, c, s, fx, fy, tau_f, tau_r, slave, alts, master, patterns):
    """The contact forces of one point given the magnets' interaction at its pose: ``fx``,
    ``fy`` (N), ``tau_f``, ``tau_r`` (N·m) in the master frame (Eq. 1-3 for point dipoles,
    or a finite-magnet model's), the slave frame turned by the angle of cosine ``c`` and
    sine ``s`` (of ``-phi``); ``p`` and the design's blocks as :func:`balance_point`'s.
    Returns the slave's ``(N0, N1, F_mu0, F_mu1, F_eps)`` (Eq. 4-10 with ``mu |N|``), the
    master's ``(N0, N1, F_mu1, R_mu0)`` (Eq. 11-13), the traction margin (Eq. 19) and the
    wheel torque (N·m)."""
    # the slave's loads in its own frame (Balances.slave_loads)
    gx, gy = p[14], p[15]
    wsx, wsy = p[11] * gx, p[11] * gy
    wx, wy = c * wsx - s * wsy, s * wsx + c * wsy
    mfx, mfy = c * fx - s * fy, s * fx + c * fy
    torque = tau_f + (p[12] * wy - p[13] * wx)
    bx, by = mfx + wx, mfy + wy
    # the slave's unknowns, pressed, then the first consistent sign pattern (coulomb); as
    # numbers, not a scratch array, which the compiler could not keep in registers
    x0 = -(slave[0] * bx + slave[1] * by + slave[2] * torque)
    x1 = -(slave[3] * bx + slave[4] * by + slave[5] * torque)
    x2 = -(slave[6] * bx + slave[7] * by + slave[8] * torque)
    x3 = -(slave[9] * bx + slave[10] * by + slave[11] * torque)
    x4 = -(slave[12] * bx + slave[13] * by + slave[14] * torque)
    if x0 < 0 or x1 < 0:
        for k in range(patterns.shape[0]):
            a = alts[k]
            y0 = -(a[0] * bx + a[1] * by + a[2] * torque)
            y1 = -(a[3] * bx + a[4] * by + a[5] * torque)
            if patterns[k, 0] * y0 >= 0 and patterns[k, 1] * y1 >= 0:
                x0, x1 = y0, y1
                x2 = -(a[6] * bx + a[7] * by + a[8] * torque)
                x3 = -(a[9] * bx + a[10] * by + a[11] * torque)
                x4 = -(a[12] * bx + a[13] * by + a[14] * torque)
                break
    # the master (Balances.master_unknowns)
    wmx, wmy = p[16] * gx, p[16] * gy
    b0 = -(wmx - fx)
    b1 = -(wmy - fy)
    b3 = -(p[17] * wmy - p[18] * wmx) - tau_r
    r0 = master[0] * b0 + master[1] * b1 + master[2] * b3
    r1 = master[3] * b0 + master[4] * b1 + master[5] * b3
    rmu1 = master[6] * b0 + master[7] * b1 + master[8] * b3
    rmu0 = master[9] * b0 + master[10] * b1 + master[11] * b3
    # the traction margin (traction_margin) and the wheel torque
    traction = abs(rmu0)
    capacity = p[19] * r0
    if capacity > 0:
        margin = 1.0 - traction / capacity
    elif traction == 0:
        margin = 1.0
    else:
        margin = np.nan
    if not r0 > 0:
        margin = np.nan
    return (x0, x1, x2, x3, x4, r0, r1, rmu1, rmu0, margin, traction * p[20])


def _balances(kind, d, slave, alts, master, design, patterns, mu0, out):
    """Per point ``i``: :func:`balance_point` on the inputs ``d`` (:data:`INPUTS`, 1-D lines
    over the batch) and point ``i``'s design's blocks ``slave[design[i]]`` (``(designs, 15)``),
    ``alts`` (``(designs, 3, 15)``), ``master`` (``(designs, 12)``); writes ``out``
    ``(17, n)``."""
    for i in range(out.shape[1]):
        p = (d[0][i], d[1][i], d[2][i], d[3][i], d[4][i], d[5][i], d[6][i], d[7][i],
             d[8][i], d[9][i], d[10][i], d[11][i], d[12][i], d[13][i], d[14][i], d[15][i],
             d[16][i], d[17][i], d[18][i], d[19][i], d[20][i], d[21][i])  # fmt: skip
        g = design[i]
        (
            out[0, i],
            out[1, i],
            out[2, i],
            out[3, i],
            out[4, i],
            out[5, i],
            out[6, i],
            out[7, i],
            out[8, i],
            out[9, i],
            out[10, i],
            out[11, i],
            out[12, i],
            out[13, i],
            out[14, i],
            out[15, i],
            out[16, i],
        ) = _POINT(
            kind, p, slave[g], alts[g], master[g], patterns, mu0
        )  # fmt: skip (a tuple indexed by a variable costs more than the arithmetic)


def point_functions():
    """Compile (once a process) the per-point functions the loops call (not cached on their
    own: :func:`.compiled.point_functions`)."""
    global _TERMS, _CONTACTS, _POINT, _POSED, _TURNED, _TURN, _TURN_COS_SIN
    if _POINT is None:
        from . import compiled_trig  # noqa: PLC0415

        compiled_trig.point_functions()
        _TURN, _TURN_COS_SIN = compiled_trig._TURN, compiled_trig._TURN_COS_SIN
        _TERMS = point_function(planar_dipole_terms, inline=True)
        _CONTACTS = point_function(contacts_point, inline=True)
        _POSED = point_function(balance_posed, inline=True)
        _TURNED = point_function(balance_turned, inline=True)
        _POINT = point_function(balance_point, inline=True)


def _kernel():
    global _KERNEL
    if _KERNEL is None:
        from numba import types  # noqa: PLC0415 - optional, and slow to import

        point_functions()

        def ro(ndim):
            return types.Array(types.float64, ndim, "A", readonly=True)

        signature = types.void(
            types.int64, types.UniTuple(ro(1), len(INPUTS)), ro(2), ro(3), ro(2),
            types.Array(types.int64, 1, "A", readonly=True), ro(2), types.float64,
            types.Array(types.float64, 2, "C"),
        )  # fmt: skip
        _KERNEL = compile_loop(_balances, signature, "contact forces")
    return _KERNEL


#: Index arrays of the inverse matrices' entries the loop reads (made once: fancy indexing
#: with fresh index arrays costs more than a small batch's arithmetic).
_SLAVE_ENTRIES = (np.arange(5)[:, None], np.array([0, 1, 4])[None, :])
_MASTER_ENTRIES = (np.arange(4)[:, None], np.array([0, 1, 3])[None, :])


def _columns(inverse, entries) -> np.ndarray:
    """``inverse[..., rows, columns]`` flattened row by row: ``(..., len(rows) * len(columns))``."""
    picked = inverse[..., entries[0], entries[1]]
    return picked.reshape(picked.shape[:-2] + (picked.shape[-2] * picked.shape[-1],))


def contact_forces(solver: Balances, q) -> dict[str, np.ndarray] | None:
    """The quantities of :data:`OUTPUTS` (SI: N, m, N·m, rad; arrays of ``q``'s shape) at
    slave positions ``q`` (finite; m on a flat sheet, rad on a bent one) with point dipoles
    (Eq. 1-3, 4-19), compiled; None where the compiled loop does not apply (another magnetic
    model, or not :func:`.compiled.use_compiled`), and the NumPy path computes them."""
    track, p = solver.track, solver.p
    q = np.asarray(q, dtype=float)
    if type(solver.magnets) is not DipoleModel or not use_compiled(q.size):
        return None
    shape, n = q.shape, q.size
    d = track.pose_data
    if track.is_angle:
        kind = CONCAVE if d["sign"] else CONVEX
        pose = {key: d[name] for key, name in BENT_POSE.items()}
        phi = np.zeros(())  # per point, in the loop
    else:
        kind, pose = FLAT, {key: d[key] for key in BENT_POSE}
        phi = np.asarray(d["phi"], dtype=float)
    weight_s, weight_m = p.slave.mass * p.gravity, p.master.mass * p.gravity
    values = {
        "q": q, **pose, "phi": phi,
        "sin_phi": np.sin(phi), "cos_phi": np.cos(phi), "cos_back": np.cos(-phi),
        "sin_back": np.sin(-phi), "mr": solver.magnets.master_moment,
        "mf": solver.magnets.slave_moment, "slave_weight": weight_s,
        "slave_com_x": p.slave.com_x, "slave_com_y": p.slave.com_y,
        "gx": solver.gx, "gy": solver.gy, "master_weight": weight_m,
        "master_com_x": p.master.com_x, "master_com_y": p.master.com_y,
        "wheel_friction": p.master.wheel_friction, "wheel_radius": p.master.wheel_radius,
    }  # fmt: skip
    values = {k: np.asarray(v, dtype=float) for k, v in values.items()}
    if np.broadcast_shapes(shape, *(v.shape for v in values.values())) != shape:
        return None  # the designs span more than the batch: leave it to NumPy
    data = point_lines(values, INPUTS, shape)

    sign_blocks = np.stack([_columns(m, _SLAVE_ENTRIES) for m in solver.slave_sign_inverses], -2)
    try:  # one table row a design: the loop reads its point's design
        design, (slave, alts, master) = by_design(
            shape, (_columns(solver.slave_inv, _SLAVE_ENTRIES), 1), (sign_blocks, 2),
            (_columns(solver.master_inv, _MASTER_ENTRIES), 1),
        )  # fmt: skip
    except ValueError:  # the designs span more than the batch: leave it to NumPy
        return None
    out = np.empty((len(OUTPUTS), n))
    patterns = frozen(np.array(SIGN_PATTERNS, dtype=np.float64))
    mu0 = float(solver.magnets.mu0)
    _kernel()(kind, data, slave, alts, master, design, patterns, mu0, out)
    return {name: out[row].reshape(shape) for row, name in enumerate(OUTPUTS)}
