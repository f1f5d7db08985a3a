"""Quasistatic balances of slave and master, batched (paper Eq. 8-18).

The pure, vectorised core of the project. Every function takes NumPy arrays that broadcast
against each other (a batch of designs and operating points) and returns arrays.

How a configuration is solved:

1. Contact geometry of each cart in its own frame (:mod:`upsidedown.geometry`). It does not
   move with the slave, so the slave's 5x5 balance matrix ``A_f`` (Eq. 16) and the master's
   4x4 matrix ``A_r`` (Eq. 11) are built and inverted once per design.
2. The slave's virtual force ``F_eps_f(q)`` (Eq. 10 / Eq. 15-18) along its track, as a function
   of its position ``q`` (``s`` in metres on flat sheets, ``alpha`` in radians on a cylinder),
   is then a linear map of the magnetic force, torque and gravity at that pose.
3. The stable equilibrium ``q_eq`` (``F_eps_f = 0`` with ``dF_eps_f/dq < 0``, the root nearest
   the aligned pose) is bracketed on a grid and refined with a vectorised Illinois
   (regula falsi) iteration, every point to the same tolerance.
4. The master's contact forces follow from ``A_r X_r = B_r`` (Eq. 11-13), and the traction
   margin and operating conditions from Eq. 19-20.

Departures from the paper's printed text (see MODEL.md): the flat slave balance uses the full
5x5 system of Eq. 15-18 (the 2x2 system of Eq. 8 leaves out the moment of the friction forces
about ``Q_f``); signs and frames are those of MODEL.md.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from operator import attrgetter

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .conditions import Failure, traction_margin
from .design import Robot
from .geometry import (
    CartContacts,
    aligned_slave_angle,
    cart_contacts,
    cylinder_slave_pose,
    gravity_direction,
    planar_slave_pose,
    rotate,
)
from .magnetics import DipoleModel, MagneticModel

__all__ = [
    "Params",
    "Equilibrium",
    "solve_flat",
    "solve_cylinder",
    "solve_parked",
    "solve_master_alone",
    "illinois",
    "OVERRIDES",
    "CART_FIELDS",
]

Array = NDArray[np.float64]

#: Names accepted by :meth:`Params.from_robot` as array overrides, with the design field(s).
OVERRIDES: dict[str, tuple[str, ...]] = {
    "master_mass": ("master.mass_kg",),
    "slave_mass": ("slave.mass_kg",),
    "magnet_moment": ("master.magnet.moment_Am2", "slave.magnet.moment_Am2"),
    "master_moment": ("master.magnet.moment_Am2",),
    "slave_moment": ("slave.magnet.moment_Am2",),
    "master_wheel_friction": ("master.wheel_friction",),
    "master_skid_friction": ("master.skid_friction",),
    "slave_wheel_friction": ("slave.wheel_friction",),
    "slave_skid_friction": ("slave.skid_friction",),
    "master_magnet_height": ("master.magnet.height_m",),
    "slave_magnet_height": ("slave.magnet.height_m",),
    "master_com_x": ("master.com_x_m",),
    "master_com_y": ("master.com_y_m",),
    "gravity": ("gravity_m_s2",),
}

#: Each cart parameter of the solvers and the design field it comes from (path in a Cart).
CART_FIELDS: dict[str, str] = {
    "mass": "mass_kg",
    "height": "magnet.height_m",
    "wheel_x": "wheel_x_m",
    "skid_x": "skid_x_m",
    "wheel_radius": "wheel_radius_m",
    "com_x": "com_x_m",
    "com_y": "com_y_m",
    "wheel_friction": "wheel_friction",
    "skid_friction": "skid_friction",
    "moment": "magnet.moment_Am2",
}


@dataclass(frozen=True)
class CartParams:
    """One cart's parameters as arrays (SI)."""

    mass: Array
    height: Array
    wheel_x: Array
    skid_x: Array
    wheel_radius: Array
    com_x: Array
    com_y: Array
    wheel_friction: Array
    skid_friction: Array
    moment: Array


@dataclass(frozen=True)
class Params:
    """Design parameters as broadcastable arrays; what the batched core consumes.

    Build it with :meth:`from_robot`, overriding any of :data:`OVERRIDES` with arrays.
    """

    master: CartParams
    slave: CartParams
    gravity: Array
    mu0: float
    motor_torque_limit: float | None
    magnetic_model: MagneticModel | None = field(default=None, compare=False)

    @classmethod
    def from_robot(cls, robot: Robot, **overrides: ArrayLike) -> Params:
        unknown = set(overrides) - set(OVERRIDES)
        if unknown:
            raise KeyError(
                f"unknown parameter override(s) {sorted(unknown)}; known: {sorted(OVERRIDES)}"
            )

        key_of = {path: key for key, path in CART_FIELDS.items()}

        def cart(c, prefix: str) -> CartParams:
            values = {key: attrgetter(path)(c) for key, path in CART_FIELDS.items()}
            for name, paths in OVERRIDES.items():
                if name not in overrides:
                    continue
                for path in paths:
                    if path.startswith(prefix + "."):
                        values[key_of[path.removeprefix(prefix + ".")]] = overrides[name]
            return CartParams(**{k: np.asarray(v, dtype=float) for k, v in values.items()})

        return cls(
            master=cart(robot.master, "master"),
            slave=cart(robot.slave, "slave"),
            gravity=np.asarray(overrides.get("gravity", robot.gravity_m_s2), dtype=float),
            mu0=robot.mu0,
            motor_torque_limit=robot.motor_torque_limit_Nm,
        )

    def magnets(self) -> MagneticModel:
        """The magnetic model in use (point dipoles unless another was attached)."""
        if self.magnetic_model is not None:
            return self.magnetic_model
        return DipoleModel(self.master.moment, self.slave.moment, self.mu0)

    def with_magnetic_model(self, model: MagneticModel) -> Params:
        return dataclasses.replace(self, magnetic_model=model)


@dataclass(frozen=True)
class Equilibrium:
    """Solved configurations: every field an array over the batch shape (SI units).

    ``failures`` holds :class:`~upsidedown.conditions.Failure` bit flags; a quantity that is
    undefined at a point (no slave equilibrium, a lifted wheel) is NaN there and the point's
    flags say why.
    """

    slave_position: Array  # s (m) on a flat sheet, alpha (rad) on a cylinder
    slave_offset_m: Array  # along the slave's track from the aligned pose; < 0 lags behind
    slave_angle_rad: Array  # alpha on a cylinder; NaN on a flat sheet
    slave_x_m: Array
    slave_y_m: Array
    slave_wheel_normal_N: Array
    slave_skid_normal_N: Array
    slave_wheel_friction_N: Array
    slave_skid_friction_N: Array
    slave_virtual_force_N: Array  # residual at equilibrium; the bumper force when parked
    magnetic_force_x_N: Array  # on the master, master frame
    magnetic_force_y_N: Array
    magnetic_torque_master_Nm: Array
    master_wheel_normal_N: Array
    master_skid_normal_N: Array
    master_skid_friction_N: Array
    wheel_traction_N: Array
    traction_margin: Array
    wheel_torque_Nm: Array
    failures: NDArray[np.int64]
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int64]

    @property
    def ok(self) -> NDArray[np.bool_]:
        return self.failures == 0

    @property
    def shape(self) -> tuple[int, ...]:
        return self.traction_margin.shape

    def as_dict(self) -> dict[str, Array]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


# --------------------------------------------------------------------------- linear systems


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def _stack_matrix(rows: list[list[Array]]) -> Array:
    """Stack matrix entries (arrays of any broadcastable shapes) into ``(..., n, m)``."""
    flat = np.broadcast_arrays(*(np.asarray(e, dtype=float) for row in rows for e in row))
    width = len(rows[0])
    return np.stack(
        [np.stack(flat[i * width : (i + 1) * width], axis=-1) for i in range(len(rows))], axis=-2
    )


def _slave_matrix(c: CartContacts, mu_wheel, mu_skid, virtual: tuple[Array, Array]) -> Array:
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
            _cross(p0x, p0y, n0x, n0y),
            _cross(p1x, p1y, n1x, n1y),
            _cross(p0x, p0y, t0x, t0y),
            _cross(p1x, p1y, t1x, t1y),
            zero,
        ],
    ]
    return _stack_matrix(rows)


def _master_matrix(c: CartContacts, mu_skid) -> Array:
    """``A_r`` of Eq. 11; unknowns (N0, N1, Fmu1, R_mu0). Skid friction along -t, traction +t."""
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
            _cross(p0x, p0y, n0x, n0y),
            _cross(p1x, p1y, n1x, n1y),
            _cross(p1x, p1y, -t1x, -t1y),
            _cross(p0x, p0y, t0x, t0y),
        ],
    ]
    return _stack_matrix(rows)


def _inverse(matrix: Array, what: str) -> Array:
    try:
        return np.linalg.inv(matrix)
    except np.linalg.LinAlgError as err:  # pragma: no cover - guarded by design validation
        raise ValueError(f"the {what} balance is singular for this geometry") from err


# --------------------------------------------------------------------------- root finder


def illinois(
    fun,
    lo: Array,
    hi: Array,
    f_lo: Array,
    f_hi: Array,
    xtol: Array,
    maxiter=100,
    *,
    indexed: bool = False,
):
    """Vectorised Illinois (modified regula falsi) on brackets ``[lo, hi]``.

    ``f_lo`` and ``f_hi`` must have opposite signs (or be zero) where ``valid``; every point
    iterates until its bracket is narrower than its ``xtol`` or the residual is exactly zero.
    Only the points still iterating are updated (and, with ``indexed``, evaluated), so the
    cost follows the mean number of iterations, not the worst point's.

    Parameters
    ----------
    fun : callable
        ``fun(x)`` with ``x`` of the batch shape, returning the residual at every point; with
        ``indexed=True`` instead ``fun(x, index)``, ``x`` the 1-D positions of the points
        still iterating and ``index`` their flat (C-order) indices into the batch.
    lo, hi, f_lo, f_hi, xtol : arrays broadcasting to the batch shape
        Bracket ends, residuals there, and the bracket width at which a point is done (units
        of ``x``).
    maxiter : int

    Returns ``(root, f_root, converged, iterations)``, arrays of the batch shape: ``root`` is
    the end of the final bracket with the smaller residual ``f_root``.
    """
    shape = np.broadcast_shapes(*(np.shape(v) for v in (lo, hi, f_lo, f_hi, xtol)))
    a, b, fa, fb, tol = (
        np.array(np.broadcast_to(np.asarray(v, dtype=float), shape)).ravel()
        for v in (lo, hi, f_lo, f_hi, xtol)
    )
    ta, tb = fa.copy(), fb.copy()  # true residuals at the ends (fa, fb get halved)
    iterations = np.zeros(a.shape, dtype=np.int64)
    done = (np.abs(b - a) <= tol) | (fb == 0) | ~np.isfinite(fa) | ~np.isfinite(fb)
    act = np.flatnonzero(~done)
    A, B, FA, FB, TA, TB, TOL = (v[act] for v in (a, b, fa, fb, ta, tb, tol))
    side = np.zeros(act.shape, dtype=np.int8)  # which end was kept last time (Illinois rule)

    def store(sel):
        k = act[sel]
        a[k], b[k], ta[k], tb[k] = A[sel], B[sel], TA[sel], TB[sel]
        return k

    for _ in range(maxiter):
        if act.size == 0:
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            c = (A * FB - B * FA) / (FB - FA)
        bad = ~np.isfinite(c) | (c <= np.minimum(A, B)) | (c >= np.maximum(A, B))
        c = np.where(bad, 0.5 * (A + B), c)
        if indexed:
            fc = np.asarray(fun(c, act), dtype=float)
        else:
            full = b.copy()
            full[act] = c
            fc = np.broadcast_to(np.asarray(fun(full.reshape(shape)), dtype=float), shape)
            fc = fc.ravel()[act]
        iterations[act] += 1
        same_as_a = np.sign(fc) == np.sign(FA)
        # replace the end whose sign fc shares; halve the other end's value if it was kept twice
        FA, FB = (
            np.where(same_as_a, fc, np.where(side == 1, FA * 0.5, FA)),
            np.where(same_as_a, np.where(side == -1, FB * 0.5, FB), fc),
        )
        TA = np.where(same_as_a, fc, TA)
        TB = np.where(same_as_a, TB, fc)
        A = np.where(same_as_a, c, A)
        B = np.where(same_as_a, B, c)
        side = np.where(same_as_a, -1, 1).astype(np.int8)
        finished = (np.abs(B - A) <= TOL) | (fc == 0)
        if finished.any():
            done[store(finished)] = True
            keep = ~finished
            act, A, B, FA, FB, TA, TB, TOL, side = (
                v[keep] for v in (act, A, B, FA, FB, TA, TB, TOL, side)
            )
    store(np.ones(act.shape, dtype=bool))  # points out of iterations: their last bracket
    take_a = np.abs(ta) < np.abs(tb)
    root = np.where(take_a, a, b).reshape(shape)
    f_root = np.where(take_a, ta, tb).reshape(shape)
    return root, f_root, done.reshape(shape), iterations.reshape(shape)


# --------------------------------------------------------------------------- tracks


@dataclass
class _Track:
    """How the slave's position ``q`` maps to its pose, for one kind of sheet."""

    #: ``pose_fn(q, *pose_args) -> (qx, qy, phi)``; the arguments are arrays (or scalars) that
    #: broadcast with the batch, so that a subset of its points can be posed on its own
    pose_fn: object
    pose_args: tuple
    aligned: Array  # q at the aligned pose
    half_window: Array  # search window half-width around ``aligned`` (units of q)
    length_per_q: Array  # metres of slave-magnet travel per unit of q
    virtual: tuple[Array, Array]  # direction of F_eps in the slave frame
    slave_contacts: CartContacts
    master_contacts: CartContacts
    is_angle: bool
    #: what ``pose`` computes, as arrays, for the fast evaluator (:class:`_Kernel`):
    #: flat: ``{"x0", "y0", "dx", "dy", "phi"}`` with ``Q_f = (x0 + q dx, y0 - q dy)``;
    #: cylinder: ``{"mx", "my", "fx", "fy", "sign"}`` (axes in both frames, beta = pi + sign q)
    pose_data: dict = field(default_factory=dict)

    def pose(self, q):
        """``(qx, qy, phi)``: the slave magnet centre in the master frame (m) and the slave
        frame's rotation (rad) at positions ``q`` (broadcasting with the batch)."""
        return self.pose_fn(q, *self.pose_args)


def _flat_track(p: Params, thickness, travel, ramp_angle) -> _Track:
    thickness = np.asarray(thickness, dtype=float)
    travel = np.asarray(travel, dtype=float)
    gamma = np.asarray(ramp_angle, dtype=float)
    m, s = p.master, p.slave
    gap = thickness + travel * np.tan(gamma)
    distance = m.height + gap + s.height / np.cos(gamma)

    # 0-d, not batch-shaped: the slave matrix (and its inverse) then stays one per design
    one = np.ones(())
    cg, sg = np.cos(gamma), np.sin(gamma)
    pose_data = {  # planar_slave_pose, term by term
        "x0": -travel,
        "y0": -(np.asarray(m.height) + thickness + np.asarray(s.height) / cg),
        "dx": cg,
        "dy": sg,
        "phi": np.pi - gamma,
    }
    return _Track(
        pose_fn=planar_slave_pose,
        pose_args=(thickness, m.height, s.height, travel, gamma),
        aligned=travel / np.cos(gamma),
        half_window=1.5 * distance,
        length_per_q=one,
        virtual=(one, 0 * one),
        slave_contacts=cart_contacts(s.wheel_x, s.skid_x, s.height, s.wheel_radius),
        master_contacts=cart_contacts(m.wheel_x, m.skid_x, m.height, m.wheel_radius),
        is_angle=False,
        pose_data=pose_data,
    )


def _cylinder_track(p: Params, thickness, radius, concave: bool) -> _Track:
    thickness = np.asarray(thickness, dtype=float)
    radius = np.asarray(radius, dtype=float)
    m, s = p.master, p.slave
    slave_radius = radius + thickness if concave else radius - thickness
    mc = cart_contacts(m.wheel_x, m.skid_x, m.height, m.wheel_radius, radius, concave=concave)
    sc = cart_contacts(
        s.wheel_x, s.skid_x, s.height, s.wheel_radius, slave_radius, concave=not concave
    )
    ox, oy = sc.axis
    arm = np.hypot(ox, oy)  # slave magnet distance from the axis
    # F_eps acts at Q_f along the tangent of its circle about the axis, pointing along +x'
    ex, ey = -oy / arm, ox / arm
    flip = np.where(ex < 0, -1.0, 1.0)
    aligned = aligned_slave_angle(mc.axis, sc.axis, concave)
    distance = m.height + thickness + s.height

    def pose(q, mx, my, fx, fy):
        return cylinder_slave_pose(q, (mx, my), (fx, fy), concave)

    return _Track(
        pose_fn=pose,
        pose_args=(*mc.axis, *sc.axis),
        aligned=aligned,
        half_window=1.5 * distance / arm,
        length_per_q=arm,
        virtual=(ex * flip, ey * flip),
        slave_contacts=sc,
        master_contacts=mc,
        is_angle=True,
        pose_data={"mx": mc.axis[0], "my": mc.axis[1], "fx": ox, "fy": oy, "sign": concave},
    )


# --------------------------------------------------------------------------- the solve


class _Solver:
    """Precomputed linear maps for one batch; evaluates slave and master balances."""

    def __init__(self, p: Params, track: _Track, theta):
        self.p = p
        self.track = track
        self.magnets = p.magnets()
        gx, gy = gravity_direction(theta)
        self.gx, self.gy = gx, gy
        self.slave_inv = _inverse(
            _slave_matrix(
                track.slave_contacts, p.slave.wheel_friction, p.slave.skid_friction, track.virtual
            ),
            "slave",
        )
        self.master_inv = _inverse(
            _master_matrix(track.master_contacts, p.master.skid_friction), "master"
        )

    def slave_loads(self, q):
        """External loads on the slave in its own frame: (Fx', Fy', tau), plus the pose."""
        p, s = self.p, self.p.slave
        qx, qy, phi = self.track.pose(q)
        fx, fy, tau_f, tau_r = self.magnets.interaction(qx, qy, phi)
        weight = s.mass * p.gravity
        wx, wy = rotate(weight * self.gx, weight * self.gy, -phi)
        mfx, mfy = rotate(fx, fy, -phi)
        torque = tau_f + _cross(s.com_x, s.com_y, wx, wy)
        return (mfx + wx, mfy + wy, torque), (qx, qy, phi, fx, fy, tau_r)

    def virtual_force(self, q):
        """``F_eps_f(q)``, N: net force on the slave along its track (forward positive)."""
        (fx, fy, tau), _ = self.slave_loads(q)
        inv = self.slave_inv
        return -(inv[..., 4, 0] * fx + inv[..., 4, 1] * fy + inv[..., 4, 4] * tau)

    def slave_unknowns(self, q):
        (fx, fy, tau), extra = self.slave_loads(q)
        inv = self.slave_inv
        x = [-(inv[..., i, 0] * fx + inv[..., i, 1] * fy + inv[..., i, 4] * tau) for i in range(5)]
        return x, extra

    def master_unknowns(self, fx_slave, fy_slave, tau_master):
        """Master contact forces (N0, N1, Fmu1, R_mu0), Eq. 11-13; F_mr = -F_mf."""
        p, m = self.p, self.p.master
        weight = m.mass * p.gravity
        wx, wy = weight * self.gx, weight * self.gy
        b0 = -(wx - fx_slave)
        b1 = -(wy - fy_slave)
        b3 = -_cross(m.com_x, m.com_y, wx, wy) - tau_master
        inv = self.master_inv
        return [inv[..., i, 0] * b0 + inv[..., i, 1] * b1 + inv[..., i, 3] * b3 for i in range(4)]


class _Kernel:
    """``F_eps_f(q)`` of a whole batch, flattened to 1-D, on any subset of its points.

    The same arithmetic as :meth:`_Solver.virtual_force` for point dipoles, but every
    per-point array is broadcast and flattened once, the pose terms that do not depend on
    ``q`` (all of them on a flat sheet: the slave frame does not turn) are computed once, and
    a call evaluates only the points it is given. Arrays that are the same for every point
    stay scalars.
    """

    def __init__(self, solver: _Solver):
        p, tr, s = solver.p, solver.track, solver.p.slave
        inv = solver.slave_inv
        mags = solver.magnets
        weight = s.mass * p.gravity
        self.mu0 = mags.mu0
        self.flat = not tr.is_angle
        pieces = {
            "i40": inv[..., 4, 0],
            "i41": inv[..., 4, 1],
            "i44": inv[..., 4, 4],
            "mr": mags.master_moment,
            "aligned": tr.aligned,
            "half": tr.half_window,
            "length_per_q": tr.length_per_q,
        }
        d = tr.pose_data
        if self.flat:
            phi = d["phi"]
            c, sn = np.cos(-phi), np.sin(-phi)
            wx = c * (weight * solver.gx) - sn * (weight * solver.gy)
            wy = sn * (weight * solver.gx) + c * (weight * solver.gy)
            pieces.update(
                x0=d["x0"],
                y0=d["y0"],
                dx=d["dx"],
                dy=d["dy"],
                tx=-mags.slave_moment * np.sin(phi),
                ty=mags.slave_moment * np.cos(phi),
                c=c,
                sn=sn,
                wx=wx,
                wy=wy,
                torque_g=_cross(s.com_x, s.com_y, wx, wy),
            )
        else:
            self.concave = bool(d["sign"])
            pieces.update(
                mx=d["mx"],
                my=d["my"],
                fx=d["fx"],
                fy=d["fy"],
                mf=mags.slave_moment,
                gx=weight * solver.gx,
                gy=weight * solver.gy,
                com_x=s.com_x,
                com_y=s.com_y,
            )
        self.shape = np.broadcast_shapes(*(np.shape(v) for v in pieces.values()))
        self.size = int(np.prod(self.shape))
        self.v = {}
        for key, value in pieces.items():
            value = np.asarray(value, dtype=float)
            if value.size == 1:
                self.v[key] = float(value.reshape(()))
            else:
                self.v[key] = np.broadcast_to(value, self.shape).ravel()

    def full(self, key: str) -> Array:
        """A per-point array (or scalar) expanded to all points, 1-D."""
        return np.broadcast_to(self.v[key], (self.size,))

    def _at(self, idx, *keys):
        out = []
        for key in keys:
            value = self.v[key]
            out.append(value if isinstance(value, float) or idx is None else value[idx])
        return out

    def _dipole(self, mr, tx, ty, rx, ry):
        """:func:`~upsidedown.magnetics.planar_dipole_interaction` for the master moment
        ``(0, -mr)`` (its zero x-component dropped) and without the master's torque:
        force ``(fx, fy)`` on the slave moment ``(tx, ty)`` at ``(rx, ry)``, torque on it."""
        r2 = rx * rx + ry * ry
        dist = np.sqrt(r2)
        ux, uy = rx / dist, ry / dist
        s_u = -mr * uy
        t_u = tx * ux + ty * uy
        k_force = 3 * self.mu0 / (4 * np.pi) / (r2 * r2)
        radial = -mr * ty - 5 * s_u * t_u
        fx = k_force * (s_u * tx + radial * ux)
        fy = k_force * (s_u * ty - t_u * mr + radial * uy)
        k_field = self.mu0 / (4 * np.pi) / (r2 * dist)
        tau = k_field * (tx * (3 * uy * s_u + mr) - ty * (3 * ux * s_u))
        return fx, fy, tau

    def __call__(self, q: Array, idx: NDArray[np.intp] | None = None) -> Array:
        """``F_eps_f`` (N) at positions ``q`` (1-D) of the points ``idx`` (all if None)."""
        i40, i41, i44, mr = self._at(idx, "i40", "i41", "i44", "mr")
        if self.flat:
            x0, y0, dx, dy, tx, ty, c, sn, wx, wy, tg = self._at(
                idx, "x0", "y0", "dx", "dy", "tx", "ty", "c", "sn", "wx", "wy", "torque_g"
            )
            fx, fy, tau_f = self._dipole(mr, tx, ty, x0 + q * dx, y0 - q * dy)
            torque = tau_f + tg
        else:
            mx, my, ox, oy, mf, gx, gy, cx, cy = self._at(
                idx, "mx", "my", "fx", "fy", "mf", "gx", "gy", "com_x", "com_y"
            )
            beta = np.pi + (q if self.concave else -q)
            cb, sb = np.cos(beta), np.sin(beta)
            qx = mx + (cb * -ox - sb * -oy)
            qy = my + (sb * -ox + cb * -oy)
            fx, fy, tau_f = self._dipole(mr, -mf * sb, mf * cb, qx, qy)
            c, sn = cb, -sb  # rotation by -beta into the slave frame
            wx, wy = c * gx - sn * gy, sn * gx + c * gy
            torque = tau_f + _cross(cx, cy, wx, wy)
        mfx, mfy = c * fx - sn * fy, sn * fx + c * fy
        return -(i40 * (mfx + wx) + i41 * (mfy + wy) + i44 * torque)


def _flatten(value, shape: tuple[int, ...]):
    """A per-point array broadcast to ``shape`` and flattened (C order); one value: a float."""
    value = np.asarray(value, dtype=float)
    if value.size == 1:
        return float(value.reshape(()))
    return np.broadcast_to(value, shape).ravel()


class _PointEvaluator:
    """``F_eps_f(q)`` of a whole batch, flattened to 1-D, on any subset of its points, for
    magnetic models other than point dipoles that can be restricted to a subset of the batch:
    ``model.take(index, shape)``, the model of the points ``index`` (flat C-order indices) of a
    batch of ``shape`` (:meth:`upsidedown.magnetics.finite.FiniteMagnetModel.take`).

    The arithmetic of :meth:`_Solver.virtual_force`, term by term, on the points asked for:
    every per-point array of the solver and the track is broadcast and flattened once (one
    value stays a scalar), and a call poses, and asks the model about, only its own points.
    ``aligned_values`` holds ``F_eps_f`` at every point's aligned pose (computed to find the
    batch's shape, reused by the grid search).
    """

    def __init__(self, solver: _Solver):
        p, tr, s = solver.p, solver.track, solver.p.slave
        inv = solver.slave_inv
        weight = s.mass * p.gravity
        self.pose_fn = tr.pose_fn
        self.aligned_values = np.asarray(
            solver.virtual_force(np.asarray(tr.aligned, dtype=float)), dtype=float
        )
        self.shape = self.aligned_values.shape
        self.size = int(np.prod(self.shape))
        self.aligned_values = self.aligned_values.ravel()
        pieces = {
            "i40": inv[..., 4, 0],
            "i41": inv[..., 4, 1],
            "i44": inv[..., 4, 4],
            "gx": weight * solver.gx,
            "gy": weight * solver.gy,
            "com_x": s.com_x,
            "com_y": s.com_y,
            "aligned": tr.aligned,
            "half": tr.half_window,
            "length_per_q": tr.length_per_q,
        }
        self.v = {key: _flatten(value, self.shape) for key, value in pieces.items()}
        self.pose_args = [_flatten(value, self.shape) for value in tr.pose_args]
        # the model's per-point parameters flattened once; a call then only indexes them
        self.model = solver.magnets.take(np.arange(self.size), self.shape)

    def full(self, key: str) -> Array:
        """A per-point array (or scalar) expanded to all points, 1-D."""
        return np.broadcast_to(self.v[key], (self.size,))

    def __call__(self, q: Array, idx: NDArray[np.intp] | None = None) -> Array:
        """``F_eps_f`` (N) at positions ``q`` (1-D) of the points ``idx`` (all if None)."""
        if idx is None:
            idx = np.arange(self.size)
        pick = lambda v: v if isinstance(v, float) else v[idx]  # noqa: E731
        i40, i41, i44, gx, gy, cx, cy = (
            pick(self.v[k]) for k in ("i40", "i41", "i44", "gx", "gy", "com_x", "com_y")
        )
        qx, qy, phi = self.pose_fn(q, *(pick(a) for a in self.pose_args))
        fx, fy, tau_f, _ = self.model.take(idx, (self.size,)).interaction(qx, qy, phi)
        # _Solver.slave_loads and virtual_force (geometry.rotate by -phi, its cos and sin once)
        c, sn = np.cos(-phi), np.sin(-phi)
        wx, wy = c * gx - sn * gy, sn * gx + c * gy
        mfx, mfy = c * fx - sn * fy, sn * fx + c * fy
        torque = tau_f + _cross(cx, cy, wx, wy)
        return -(i40 * (mfx + wx) + i41 * (mfy + wy) + i44 * torque)


class _FullEvaluator:
    """Fallback for magnetic models that cannot be restricted to a subset of the batch (no
    ``take``, see :class:`_PointEvaluator`): evaluates the whole batch through
    :meth:`_Solver.virtual_force` and picks the points asked for."""

    def __init__(self, solver: _Solver):
        tr = solver.track
        self.solver = solver
        self.shape = np.shape(solver.virtual_force(np.asarray(tr.aligned, dtype=float)))
        self.size = int(np.prod(self.shape))
        self.v = {
            key: np.broadcast_to(np.asarray(val, dtype=float), self.shape).ravel()
            for key, val in (
                ("aligned", tr.aligned),
                ("half", tr.half_window),
                ("length_per_q", tr.length_per_q),
            )
        }

    def full(self, key: str) -> Array:
        return self.v[key]

    def __call__(self, q: Array, idx: NDArray[np.intp] | None = None) -> Array:
        x = self.v["aligned"].copy()
        x[slice(None) if idx is None else idx] = q
        f = self.solver.virtual_force(x.reshape(self.shape))
        f = np.broadcast_to(f, self.shape).ravel()
        return f if idx is None else f[idx]


def _hump_brackets(ev, todo, values, aligned, half, offsets, length_per_q, lo, hi, f_lo, f_hi):
    """Stable roots the grid cannot see: a hump of ``F_eps_f`` that rises above zero between
    two grid positions (the edge of the slave being left behind, where the stable and the
    unstable root are closer than the grid spacing).

    For the points ``todo`` without a grid bracket whose largest grid value is an interior
    local maximum at or below zero, maximise ``F_eps_f`` between its neighbours by golden
    section (to 1 nm); where the maximum ``q*`` is positive, ``[q*, next grid position]`` is a
    stable bracket. Writes ``lo, hi, f_lo, f_hi`` in place (flat arrays).
    """
    grid = np.stack([values[j][todo] for j in range(len(offsets))])  # (G, m)
    k = np.argmax(grid[1:-1], axis=0) + 1
    col = np.arange(todo.size)
    top, left, right = grid[k, col], grid[k - 1, col], grid[k + 1, col]
    hump = (top <= 0) & (top >= left) & (top >= right)
    pts, k = todo[hump], k[hump]
    if pts.size == 0:
        return
    a = aligned[pts] + half[pts] * offsets[k - 1]
    b = aligned[pts] + half[pts] * offsets[k + 1]
    f_right = _values_at(values, k + 1, pts)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = b - ratio * (b - a), a + ratio * (b - a)
    f1, f2 = ev(x1, pts), ev(x2, pts)
    best_x, best_f = np.where(f1 > f2, x1, x2), np.maximum(f1, f2)
    tol = 1e-9 / length_per_q[pts]
    active = (best_f <= 0) & (b - a > tol)
    for _ in range(60):
        if not active.any():
            break
        idx = np.flatnonzero(active)
        left_wins = f1[idx] > f2[idx]
        # keep the better inner point; the new one mirrors it in the shrunken interval
        na = np.where(left_wins, a[idx], x1[idx])
        nb = np.where(left_wins, x2[idx], b[idx])
        keep_x = np.where(left_wins, x1[idx], x2[idx])
        keep_f = np.where(left_wins, f1[idx], f2[idx])
        new_x = np.where(left_wins, nb - ratio * (nb - na), na + ratio * (nb - na))
        new_f = ev(new_x, pts[idx])
        a[idx], b[idx] = na, nb
        x1[idx] = np.where(left_wins, new_x, keep_x)
        f1[idx] = np.where(left_wins, new_f, keep_f)
        x2[idx] = np.where(left_wins, keep_x, new_x)
        f2[idx] = np.where(left_wins, keep_f, new_f)
        better = new_f > best_f[idx]
        best_x[idx] = np.where(better, new_x, best_x[idx])
        best_f[idx] = np.where(better, new_f, best_f[idx])
        active[idx] = (best_f[idx] <= 0) & (nb - na > tol[idx])
    up = best_f > 0
    sel = pts[up]
    lo[sel], f_lo[sel] = best_x[up], best_f[up]
    hi[sel], f_hi[sel] = aligned[sel] + half[sel] * offsets[k[up] + 1], f_right[up]


def _values_at(values: dict, j: NDArray[np.intp], pts: NDArray[np.intp]) -> Array:
    """``values[j[i]][pts[i]]`` for every i: grid values at per-point grid positions."""
    out = np.empty(pts.size)
    for jj in np.unique(j):
        sel = j == jj
        out[sel] = values[int(jj)][pts[sel]]
    return out


def _find_equilibrium(solver: _Solver, grid_points: int = 25, xtol_m: float = 1e-12):
    """Stable root of ``F_eps_f`` nearest the aligned pose, every point of the batch at once.

    The search window (``aligned +- half_window``) is cut into ``grid_points - 1`` intervals;
    a point's bracket is the interval with ``F_eps_f`` going from > 0 to <= 0 whose centre is
    nearest the aligned pose (the lower one of two equally near). The intervals are visited
    outwards from the centre and each point stops at its first bracket, so a point evaluates
    ``F_eps_f`` at 3 grid positions when its root is near the aligned pose, and at all of them
    only when it has none; those points are then searched for a narrow hump above zero between
    grid positions (:func:`_hump_brackets`). The bracket is refined with :func:`illinois`,
    evaluating only the points still iterating.
    """
    magnets = solver.magnets
    if type(magnets) is DipoleModel:
        ev = _Kernel(solver)
    elif callable(getattr(magnets, "take", None)):
        ev = _PointEvaluator(solver)
    else:
        ev = _FullEvaluator(solver)
    shape, n = ev.shape, ev.size
    aligned, half = ev.full("aligned"), ev.full("half")
    offsets = np.linspace(-1.0, 1.0, grid_points)
    centre = grid_points // 2
    distance = np.abs(np.arange(grid_points - 1) + 0.5 - centre)
    bracket = np.full(n, -1, dtype=np.intp)  # chosen interval per point, -1: none yet
    todo = np.arange(n)
    values: dict[int, Array] = {}  # F_eps_f at grid point j (valid where it was evaluated)
    for d in np.unique(distance):
        if todo.size == 0:
            break
        group = np.flatnonzero(distance == d)  # ascending: the lower interval wins a tie
        for j in sorted({int(i) for i in group} | {int(i) + 1 for i in group}):
            if j in values:
                continue
            values[j] = np.empty(n)
            at_aligned = getattr(ev, "aligned_values", None)
            if at_aligned is not None and offsets[j] == 0.0:  # the centre: known already
                values[j][todo] = at_aligned[todo]
            else:
                values[j][todo] = ev(aligned[todo] + half[todo] * offsets[j], todo)
        for i in group:
            stable = (values[i][todo] > 0) & (values[i + 1][todo] <= 0)
            stable &= bracket[todo] < 0
            bracket[todo[stable]] = i
        todo = todo[bracket[todo] < 0]
    found = bracket >= 0
    k = np.where(found, bracket, 0)
    lo = aligned + half * offsets[k]
    hi = np.where(found, aligned + half * offsets[np.minimum(k + 1, grid_points - 1)], lo)
    f_lo = np.zeros(n)
    f_hi = np.zeros(n)
    for i in np.unique(bracket[found]):
        sel = bracket == i
        f_lo[sel] = values[i][sel]
        f_hi[sel] = values[i + 1][sel]
    length_per_q = np.broadcast_to(ev.full("length_per_q"), (n,))
    if todo.size:
        _hump_brackets(ev, todo, values, aligned, half, offsets, length_per_q, lo, hi, f_lo, f_hi)
        found |= f_lo > 0  # brackets found on a hump (f_lo stays 0 where there is none)
    xtol = xtol_m / length_per_q
    root, _, converged, iterations = illinois(ev, lo, hi, f_lo, f_hi, xtol, indexed=True)
    found = found.reshape(shape)
    return (
        np.where(found, root.reshape(shape), np.nan),
        found,
        converged.reshape(shape) & found,
        iterations.reshape(shape),
    )


def _master_flags(r0, r1, margin, torque, torque_limit) -> NDArray[np.int64]:
    """The master's operating conditions (Eq. 20) as failure flags.

    ``r0``, ``r1``: wheel and skid normal forces (N) that must be positive; ``margin``: the
    traction margin (checked where the wheel is loaded); ``torque`` (N·m) against the motor's
    ``torque_limit`` (None: no limit). Arrays of one shape or broadcastable.
    """
    r0, r1 = np.asarray(r0), np.asarray(r1)
    flags = np.where(r0 <= 0, int(Failure.MASTER_WHEEL_LIFTED), 0)
    flags = flags | np.where(r1 <= 0, int(Failure.MASTER_SKID_LIFTED), 0)
    flags = flags | np.where((r0 > 0) & (np.asarray(margin) <= 0), int(Failure.WHEEL_SLIP), 0)
    if torque_limit is not None:
        flags = flags | np.where(np.asarray(torque) > torque_limit, int(Failure.MOTOR_TORQUE), 0)
    return flags


def _assemble(solver: _Solver, q, found, converged, iterations, parked: bool) -> Equilibrium:
    p, tr = solver.p, solver.track
    q_eval = np.where(np.isfinite(q), q, tr.aligned)
    (n0, n1, fmu0, fmu1, f_eps), (qx, qy, phi, fx, fy, tau_r) = solver.slave_unknowns(q_eval)
    r0, r1, rmu1, rmu0 = solver.master_unknowns(fx, fy, tau_r)
    margin = traction_margin(rmu0, r0, p.master.wheel_friction)
    torque = np.abs(rmu0) * p.master.wheel_radius
    arrays = np.broadcast_arrays(
        q, n0, n1, fmu0, fmu1, f_eps, fx, fy, tau_r, r0, r1, rmu1, rmu0, margin, torque, qx, qy
    )
    shape = arrays[0].shape
    bc = lambda a: np.broadcast_to(np.asarray(a), shape)  # noqa: E731
    found, converged, iterations = bc(found), bc(converged), bc(iterations)
    flags = np.zeros(shape, dtype=np.int64)

    def flag(mask, what):
        nonlocal flags
        flags = flags | np.where(mask, int(what), 0)

    flag(~found, Failure.NO_SLAVE_EQUILIBRIUM)
    flag(found & ~converged, Failure.NOT_CONVERGED)
    if not parked:
        flag(found & (bc(n0) <= 0), Failure.SLAVE_WHEEL_LIFTED)
        flag(found & (bc(n1) <= 0), Failure.SLAVE_SKID_LIFTED)
    master = _master_flags(bc(r0), bc(r1), bc(margin), bc(torque), p.motor_torque_limit)
    flags = flags | np.where(found, master, 0)
    touching = getattr(solver.magnets, "touching", None)  # finite magnets have it

    if touching is not None:
        flag(bc(touching(qx, qy, phi)), Failure.MAGNETS_TOUCH)

    nan_if_lost = lambda a: np.where(found, bc(a), np.nan)  # noqa: E731
    aligned = bc(tr.aligned)
    offset = (bc(q) - aligned) * bc(tr.length_per_q)
    return Equilibrium(
        slave_position=bc(q).astype(float),
        slave_offset_m=offset,
        slave_angle_rad=bc(q).astype(float) if tr.is_angle else np.full(shape, np.nan),
        slave_x_m=nan_if_lost(qx),
        slave_y_m=nan_if_lost(qy),
        slave_wheel_normal_N=nan_if_lost(n0),
        slave_skid_normal_N=nan_if_lost(n1),
        slave_wheel_friction_N=nan_if_lost(fmu0),
        slave_skid_friction_N=nan_if_lost(fmu1),
        slave_virtual_force_N=nan_if_lost(f_eps),
        magnetic_force_x_N=nan_if_lost(-bc(fx)),
        magnetic_force_y_N=nan_if_lost(-bc(fy)),
        magnetic_torque_master_Nm=nan_if_lost(tau_r),
        master_wheel_normal_N=nan_if_lost(r0),
        master_skid_normal_N=nan_if_lost(r1),
        master_skid_friction_N=nan_if_lost(rmu1),
        wheel_traction_N=nan_if_lost(rmu0),
        traction_margin=nan_if_lost(margin),
        wheel_torque_Nm=nan_if_lost(torque),
        failures=flags,
        converged=np.array(converged),
        iterations=np.array(iterations, dtype=np.int64),
    )


def _ride(params: Params, track: _Track, theta) -> Equilibrium:
    """The slave dragged along ``track``: its stable equilibrium, then the master and conditions."""
    solver = _Solver(params, track, theta)
    q, found, converged, iterations = _find_equilibrium(solver)
    return _assemble(solver, q, found, converged, iterations, parked=False)


def solve_flat(
    params: Params,
    thickness: ArrayLike,
    theta: ArrayLike,
    travel: ArrayLike = 0.0,
    ramp_angle: ArrayLike = 0.0,
) -> Equilibrium:
    """Driving on flat sheets (Phases A, C, D): slave equilibrium, master balance, conditions.

    Parameters
    ----------
    params : Params
    thickness : array, m — sheet thickness ``t`` at the ramp's start.
    theta : array, rad — gravity orientation ``theta`` (-pi/2 floor, 0 wall, pi/2 ceiling).
    travel : array, m — ramp travel ``L`` (0 off the ramp).
    ramp_angle : array, rad — ramp angle ``gamma`` (> 0: the sheets diverge forward).
    """
    return _ride(params, _flat_track(params, thickness, travel, ramp_angle), theta)


def solve_cylinder(
    params: Params,
    thickness: ArrayLike,
    theta: ArrayLike,
    radius: ArrayLike,
    concave: bool = True,
) -> Equilibrium:
    """Driving on a sheet bent with radius ``rho`` (Phase B, Eq. 14-18).

    ``radius`` is the radius of the master's face (m); the slave rides on the other face at
    ``rho + t`` (master on the concave face) or ``rho - t`` (convex).
    """
    return _ride(params, _cylinder_track(params, thickness, radius, concave), theta)


def solve_parked(
    params: Params, thickness: ArrayLike, theta: ArrayLike, park_offset: ArrayLike
) -> Equilibrium:
    """Parking (Phase E, Section 3.4): slave held by the bumper, master ``park_offset`` ahead.

    ``L = 0``, ``gamma = 0``, ``t = t_park``; the slave sits at ``s = -park_offset`` and the
    bumper takes ``F_eps_f`` (reported as ``slave_virtual_force_N``).
    """
    track = _flat_track(params, thickness, 0.0, 0.0)
    solver = _Solver(params, track, theta)
    q = -np.asarray(park_offset, dtype=float)
    shape = np.broadcast_shapes(q.shape, np.shape(thickness), np.shape(theta))
    true = np.ones(shape, dtype=bool)
    return _assemble(solver, q + np.zeros(shape), true, true, np.zeros(shape, int), True)


def solve_master_alone(params: Params, theta: ArrayLike) -> Equilibrium:
    """The master on its own (Phase F, free floor driving): no slave, no magnetic force."""
    track = _flat_track(params, params.master.height * 0 + 1.0, 0.0, 0.0)
    solver = _Solver(params, track, theta)
    m = params.master
    zero = np.zeros(np.broadcast_shapes(np.shape(theta), m.mass.shape))
    r0, r1, rmu1, rmu0 = solver.master_unknowns(zero, zero, zero)
    margin = traction_margin(rmu0, r0, m.wheel_friction)
    torque = np.abs(rmu0) * m.wheel_radius
    shape = np.broadcast_shapes(np.shape(r0), np.shape(margin))
    nan = np.full(shape, np.nan)
    flags = np.zeros(shape, dtype=np.int64) | _master_flags(
        r0, r1, margin, torque, params.motor_torque_limit
    )
    bc = lambda a: np.broadcast_to(np.asarray(a, dtype=float), shape)  # noqa: E731
    return Equilibrium(
        slave_position=nan,
        slave_offset_m=nan,
        slave_angle_rad=nan,
        slave_x_m=nan,
        slave_y_m=nan,
        slave_wheel_normal_N=nan,
        slave_skid_normal_N=nan,
        slave_wheel_friction_N=nan,
        slave_skid_friction_N=nan,
        slave_virtual_force_N=nan,
        magnetic_force_x_N=bc(0.0),
        magnetic_force_y_N=bc(0.0),
        magnetic_torque_master_Nm=bc(0.0),
        master_wheel_normal_N=bc(r0),
        master_skid_normal_N=bc(r1),
        master_skid_friction_N=bc(rmu1),
        wheel_traction_N=bc(rmu0),
        traction_margin=bc(margin),
        wheel_torque_Nm=bc(torque),
        failures=flags,
        converged=np.ones(shape, bool),
        iterations=np.zeros(shape, np.int64),
    )
