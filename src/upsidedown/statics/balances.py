"""The slave's and the master's balances as linear maps (paper Eq. 11-13 and 15-18).

The contact geometry of each cart does not move with the slave, so the slave's 5x5 matrix
``A_f`` (Eq. 16) and the master's 4x4 matrix ``A_r`` (Eq. 11) are built and inverted once per
design; :class:`Balances` then maps the magnetic force, torque and gravity at a pose to the
contact forces, the slave's virtual force ``F_eps_f`` and the master's unknowns.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..conditions import Failure
from ..geometry import CartContacts, gravity_direction, rotate
from .params import Params
from .tracks import Track

__all__ = [
    "cross",
    "stack_matrix",
    "slave_matrix",
    "master_matrix",
    "inverse",
    "Balances",
    "master_flags",
    "SIGN_PATTERNS",
    "coulomb",
]

Array = NDArray[np.float64]


def cross(ax, ay, bx, by):
    """The z component of the cross product ``a x b`` of planar vectors (elementwise; in the product
    of their units, e.g. m·N = N·m): the moments of the balances, Eq. 4-18.
    """
    return ax * by - ay * bx


def stack_matrix(rows: list[list[Array]]) -> Array:
    """Stack matrix entries (arrays of any broadcastable shapes) into ``(..., n, m)``: the
    balance matrices of Eq. 11 and Eq. 16 (docs/model.md, "Numerical method")."""
    entries = [[np.asarray(e, dtype=float) for e in row] for row in rows]
    shape = np.broadcast_shapes(*(e.shape for row in entries for e in row))
    out = np.empty(shape + (len(rows), len(rows[0])))
    for i, row in enumerate(entries):
        for j, entry in enumerate(row):
            out[..., i, j] = entry  # broadcast by assignment: one array, no stacked copies
    return out


def slave_matrix(c: CartContacts, mu_wheel, mu_skid, virtual: tuple[Array, Array]) -> Array:
    """``A_f`` of Eq. 16 in the slave frame; unknowns (N0, N1, Fmu0, Fmu1, F_eps).

    Friction acts along the cart's own +x' tangent: the slave is dragged along -x'.
    """
    (p0x, p0y), (p1x, p1y) = c.wheel, c.skid
    (n0x, n0y), (n1x, n1y) = c.wheel_normal, c.skid_normal
    (t0x, t0y), (t1x, t1y) = c.wheel_tangent, c.skid_tangent
    ex, ey = virtual
    zero = np.zeros_like(p0x + ex)
    one = np.ones_like(zero)
    mu_wheel = mu_wheel + zero
    mu_skid = mu_skid + zero
    rows = [
        [n0x, n1x, t0x, t1x, ex],
        [n0y, n1y, t0y, t1y, ey],
        [mu_wheel, zero, -one, zero, zero],
        [zero, mu_skid, zero, -one, zero],
        [
            cross(p0x, p0y, n0x, n0y),
            cross(p1x, p1y, n1x, n1y),
            cross(p0x, p0y, t0x, t0y),
            cross(p1x, p1y, t1x, t1y),
            zero,
        ],
    ]
    return stack_matrix(rows)


def master_matrix(c: CartContacts, mu_skid) -> Array:
    """``A_r`` of Eq. 11; unknowns (N0, N1, Fmu1, R_mu0), N. Skid friction along -t, traction +t."""
    (p0x, p0y), (p1x, p1y) = c.wheel, c.skid
    (n0x, n0y), (n1x, n1y) = c.wheel_normal, c.skid_normal
    (t0x, t0y), (t1x, t1y) = c.wheel_tangent, c.skid_tangent
    zero = np.zeros_like(p0x)
    one = np.ones_like(zero)
    mu_skid = mu_skid + zero
    rows = [
        [n0x, n1x, -t1x, t0x],
        [n0y, n1y, -t1y, t0y],
        [zero, mu_skid, -one, zero],
        [
            cross(p0x, p0y, n0x, n0y),
            cross(p1x, p1y, n1x, n1y),
            cross(p1x, p1y, -t1x, -t1y),
            cross(p0x, p0y, t0x, t0y),
        ],
    ]
    return stack_matrix(rows)


#: Signs of the slave's (wheel, skid) normal forces other than the pressed ``(+, +)``, in the
#: order they are tried: Coulomb friction ``mu |N|`` (Eq. 9) is linear on each, and the
#: slave's balance with it is ``A_f(signs) X = B`` with the friction rows ``mu s N - F_mu``.
SIGN_PATTERNS = ((-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0))


def _rows(inverse_matrix: Array, rows, fx, fy, tau) -> list[Array]:
    """Rows ``rows`` of ``X = A^-1 B`` for the loads ``B = -(fx, fy, 0, 0, tau)``."""
    inv = inverse_matrix
    return [-(inv[..., i, 0] * fx + inv[..., i, 1] * fy + inv[..., i, 4] * tau) for i in rows]


def coulomb(x: list[Array], rows, fx, fy, tau, sign_inverses) -> list[Array]:
    """The slave's unknowns ``x`` (rows ``rows`` of ``X``, which include the normal forces 0
    and 1, solved with the pressed law ``F_mu = mu N``) under Coulomb friction ``mu |N|``
    (Eq. 9): where a normal force is negative, the rows of the first sign pattern of
    :data:`SIGN_PATTERNS` whose solution has those signs (``sign_inverses``: its inverse
    matrices, in that order). Where no pattern is consistent (friction too large for the
    geometry) the pressed law's solution stays. Points with both normal forces >= 0 are
    returned unchanged, bit for bit."""
    n0, n1 = x[rows.index(0)], x[rows.index(1)]
    todo = (np.asarray(n0) < 0) | (np.asarray(n1) < 0)
    if not np.any(todo):
        return x
    shape = np.broadcast_shapes(*(np.shape(v) for v in x))
    x = [np.array(np.broadcast_to(v, shape), dtype=float) for v in x]
    todo = np.array(np.broadcast_to(todo, shape))
    for (s0, s1), inv in zip(SIGN_PATTERNS, sign_inverses, strict=True):
        y = [np.broadcast_to(v, shape) for v in _rows(inv, rows, fx, fy, tau)]
        consistent = todo & (s0 * y[rows.index(0)] >= 0) & (s1 * y[rows.index(1)] >= 0)
        for k in range(len(x)):
            x[k] = np.where(consistent, y[k], x[k])
        todo &= ~consistent
        if not todo.any():
            break
    return x


def inverse(matrix: Array, what: str) -> Array:
    """The inverse of a (batched) balance ``matrix``: the slave's (Eq. 4-10) or the master's
    (Eq. 11-13) force and moment balance; a singular one is a ValueError naming ``what``."""
    try:
        return np.linalg.inv(matrix)
    except np.linalg.LinAlgError as err:  # pragma: no cover - guarded by design validation
        raise ValueError(f"the {what} balance is singular for this geometry") from err


class Balances:
    """Precomputed linear maps for one batch; evaluates slave and master balances (SI: N, N·m)."""

    def __init__(self, p: Params, track: Track, theta):
        self.p = p
        self.track = track
        self.magnets = p.magnets()
        gx, gy = gravity_direction(theta)
        self.gx, self.gy = gx, gy
        mu0, mu1 = p.slave.wheel_friction, p.slave.skid_friction
        pressed = slave_matrix(track.slave_contacts, mu0, mu1, track.virtual)
        # the sign patterns change only the friction rows' mu entries: one stack, one inverse
        stack = np.empty((1 + len(SIGN_PATTERNS),) + pressed.shape)
        stack[:] = pressed
        for k, (s0, s1) in enumerate(SIGN_PATTERNS, start=1):
            stack[k, ..., 2, 0] = s0 * mu0 + 0.0  # + 0.0: as slave_matrix adds its zeros
            stack[k, ..., 3, 1] = s1 * mu1 + 0.0
        inverses = inverse(stack, "slave")
        self.slave_inv = inverses[0]
        #: the slave's inverse matrices for the other signs of its normal forces (Eq. 9 with
        #: ``mu |N|``), in the order of :data:`SIGN_PATTERNS`
        self.slave_sign_inverses = tuple(inverses[1:])
        self.master_inv = inverse(
            master_matrix(track.master_contacts, p.master.skid_friction), "master"
        )

    def slave_loads(self, q, interaction=None):
        """External loads on the slave in its own frame: (Fx', Fy', tau), plus the pose;
        ``interaction``: the magnets' ``(Fx, Fy, tau_f, tau_r)`` at the poses of ``q`` (N,
        N·m), if known already (else the magnetic model is asked)."""
        p, s = self.p, self.p.slave
        qx, qy, phi = self.track.pose(q)
        if interaction is None:
            interaction = self.magnets.interaction(qx, qy, phi)
        fx, fy, tau_f, tau_r = interaction
        weight = s.mass * p.gravity
        wx, wy = rotate(weight * self.gx, weight * self.gy, -phi)
        mfx, mfy = rotate(fx, fy, -phi)
        torque = tau_f + cross(s.com_x, s.com_y, wx, wy)
        return (mfx + wx, mfy + wy, torque), (qx, qy, phi, fx, fy, tau_r)

    def virtual_force(self, q):
        """``F_eps_f(q)``, N: net force on the slave along its track (forward positive), with
        Coulomb friction ``mu |N|`` (Eq. 9)."""
        (fx, fy, tau), _ = self.slave_loads(q)
        rows = (0, 1, 4)
        x = coulomb(_rows(self.slave_inv, rows, fx, fy, tau), rows, fx, fy, tau,
                    self.slave_sign_inverses)  # fmt: skip
        return x[2]

    def slave_unknowns(self, q, interaction=None):
        """The slave's ``(N0, N1, F_mu0, F_mu1, F_eps)`` (Eq. 15-18 with Coulomb friction
        ``mu |N|``, Eq. 9) at positions ``q``, and ``(qx, qy, phi, fx, fy, tau_r)``
        (``interaction``: as :meth:`slave_loads`')."""
        (fx, fy, tau), extra = self.slave_loads(q, interaction)
        rows = (0, 1, 2, 3, 4)
        x = coulomb(_rows(self.slave_inv, rows, fx, fy, tau), rows, fx, fy, tau,
                    self.slave_sign_inverses)  # fmt: skip
        return x, extra

    def master_unknowns(self, fx_slave, fy_slave, tau_master):
        """Master contact forces (N0, N1, Fmu1, R_mu0), Eq. 11-13; F_mr = -F_mf."""
        p, m = self.p, self.p.master
        weight = m.mass * p.gravity
        wx, wy = weight * self.gx, weight * self.gy
        b0 = -(wx - fx_slave)
        b1 = -(wy - fy_slave)
        b3 = -cross(m.com_x, m.com_y, wx, wy) - tau_master
        inv = self.master_inv
        return [inv[..., i, 0] * b0 + inv[..., i, 1] * b1 + inv[..., i, 3] * b3 for i in range(4)]


def master_flags(r0, r1, margin, torque, torque_limit) -> NDArray[np.int64]:
    """The master's operating conditions (Eq. 20) as failure flags.

    ``r0``, ``r1``: wheel and skid normal forces (N) that must be positive; ``margin``: the
    traction margin (checked where the wheel is loaded; NaN there, a wheel without friction,
    slips); ``torque`` (N·m) against the motor's
    ``torque_limit`` (None: no limit). Arrays of one shape or broadcastable.
    """
    r0, r1 = np.asarray(r0), np.asarray(r1)
    flags = np.where(r0 <= 0, int(Failure.MASTER_WHEEL_LIFTED), 0)
    flags = flags | np.where(r1 <= 0, int(Failure.MASTER_SKID_LIFTED), 0)
    # a loaded wheel slips where its margin is <= 0, or undefined (no friction: NaN)
    slips = (r0 > 0) & ~(np.asarray(margin) > 0)
    flags = flags | np.where(slips, int(Failure.WHEEL_SLIP), 0)
    if torque_limit is not None:
        flags = flags | np.where(np.asarray(torque) > torque_limit, int(Failure.MOTOR_TORQUE), 0)
    return flags
