"""Scalar reference solver: one configuration at a time, written for clarity (Eq. 4-20).

This is the slow, obvious implementation the batched core (:mod:`upsidedown.statics`) is
tested against. It shares only the design objects and the 3-D point-dipole functions
(:func:`~upsidedown.magnetics.dipole_force`, :func:`~upsidedown.magnetics.dipole_torque`) with
the core; contact geometry, poses, the two linear systems and the root search are written
again from the model notes (docs/model.md, "Slave on a flat or ramped sheet (Eq. 4–10)",
"Master balance (Eq. 11–13)", "Cylindrical sheet (Eq. 14–18)"):

* contact geometry of each cart in its own frame: flat sheet, or a cylinder of radius ``rho``
  on which the point-like skid lies and the wheel is tangent (found here with ``brentq`` on
  the direction of the axis, not with the core's circle-intersection formula);
* the slave's 5x5 system ``A_f X_f = B_f`` (Eq. 15-17; the full system also on flat sheets,
  so that the moments of the friction forces about ``Q_f`` are kept), solved with
  :func:`numpy.linalg.solve` at every trial position, with Coulomb friction ``mu |N|``
  (Eq. 9) by fixed-point iteration where a normal force is negative (not the core's choice
  among sign patterns);
* the stable equilibrium ``F_eps_f(q) = 0`` with ``dF_eps_f/dq < 0`` nearest the aligned pose,
  found by scanning a fine grid and refining every sign change with
  :func:`scipy.optimize.brentq`; without a sign change, the highest interior hump of the scan
  is maximised (:func:`scipy.optimize.minimize_scalar`) in case it rises above zero between
  two scan points;
* the master's 4x4 system ``A_r X_r = B_r`` (Eq. 11-13) and the traction margin (Eq. 19);
* whether the configuration can exist, from sampled outlines and numerical minimisation
  (:mod:`upsidedown.reference_geometry`), not the core's closed forms.

Units are SI; angles in radians. Nothing is vectorised: every call solves one point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from operator import attrgetter

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from . import reference_geometry as geo
from .conditions import Failure
from .design import Robot, magnet_half_size_m
from .magnetics import dipole_force, dipole_torque
from .statics import CART_FIELDS, OVERRIDES

__all__ = ["Contacts", "ReferencePoint", "contacts", "reference_point", "SCAN_POINTS"]

#: Grid points of the scan for sign changes of ``F_eps_f`` over the search window.
SCAN_POINTS = 801
#: The search window: this many magnet-to-magnet distances either side of the aligned pose.
WINDOW_DISTANCES = 1.5
#: Steps of the fixed-point iteration for Coulomb friction mu |N| (it contracts by about
#: mu h / wheelbase a step).
COULOMB_ITERATIONS = 200


@dataclass(frozen=True)
class Contacts:
    """One cart's contact geometry in its own frame (m; unit vectors).

    ``axis`` is the cylinder axis projection ``Omega`` (None on a flat sheet); normals point
    from the sheet into the cart, tangents along the cart's own +x.
    """

    wheel: np.ndarray  # (2,)
    skid: np.ndarray  # (2,)
    wheel_normal: np.ndarray  # (2,)
    skid_normal: np.ndarray  # (2,)
    axis: np.ndarray | None  # (2,) or None

    @property
    def wheel_tangent(self) -> np.ndarray:
        return np.array([self.wheel_normal[1], -self.wheel_normal[0]])

    @property
    def skid_tangent(self) -> np.ndarray:
        return np.array([self.skid_normal[1], -self.skid_normal[0]])


@dataclass(frozen=True)
class ReferencePoint:
    """The solved configuration, scalars in SI units (NaN where undefined; see ``failures``).

    Field names match :class:`upsidedown.statics.Equilibrium`.
    """

    slave_position: float
    slave_offset_m: float
    slave_wheel_normal_N: float
    slave_skid_normal_N: float
    slave_wheel_friction_N: float
    slave_skid_friction_N: float
    slave_virtual_force_N: float
    magnetic_force_x_N: float
    magnetic_force_y_N: float
    magnetic_torque_master_Nm: float
    master_wheel_normal_N: float
    master_skid_normal_N: float
    master_skid_friction_N: float
    wheel_traction_N: float
    traction_margin: float
    wheel_torque_Nm: float
    magnet_clearance_m: float
    sheet_clearance_m: float
    sheet_min_thickness_m: float
    failures: int


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _rot(v, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def contacts(
    wheel_x: float,
    skid_x: float,
    height: float,
    wheel_radius: float,
    surface_radius: float = math.inf,
    concave: bool = True,
) -> Contacts:
    """Contact points of a cart on a flat (``surface_radius = inf``) or circular surface.

    On a circle of radius ``rho`` the skid ``P_1 = (skid_x, -h)`` lies on the circle and the
    wheel (axle ``H = (wheel_x, -h + R)``) touches it from inside (concave: the axis is on the
    cart's side, ``|H - Omega| = rho - R``) or from outside (convex, ``rho + R``). The axis is
    ``Omega = P_1 + rho (cos a, sin a)``; the direction ``a`` is the root, near straight up
    (concave) or straight down (convex), of ``|H - Omega| - (rho -/+ R)``.
    """
    skid = np.array([skid_x, -height])
    axle = np.array([wheel_x, -height + wheel_radius])
    if math.isinf(surface_radius):
        up = np.array([0.0, 1.0])
        return Contacts(np.array([wheel_x, -height]), skid, up, up, None)
    rho = surface_radius
    target = rho - wheel_radius if concave else rho + wheel_radius

    def miss(a: float) -> float:
        omega = skid + rho * np.array([math.cos(a), math.sin(a)])
        return float(np.hypot(*(axle - omega))) - target

    centre = math.pi / 2 if concave else -math.pi / 2
    # the two circles meet twice, once on each side of the line skid-axle: scan the half-turn
    # on the axis' side of the cart for the one sign change and refine it
    grid = centre + np.linspace(-math.pi / 2, math.pi / 2, 2001)
    values = np.array([miss(a) for a in grid])
    change = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]
    if change.size != 1:
        raise ValueError("the cart does not fit on a circle of this radius")
    k = int(change[0])
    a = brentq(miss, grid[k], grid[k + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    omega = skid + rho * np.array([math.cos(a), math.sin(a)])
    to_axle = (axle - omega) / np.hypot(*(axle - omega))
    wheel = omega + rho * to_axle
    sign = 1.0 if concave else -1.0  # normal towards the axis when concave
    return Contacts(
        wheel=wheel,
        skid=skid,
        wheel_normal=sign * (omega - wheel) / rho,
        skid_normal=sign * (omega - skid) / rho,
        axis=omega,
    )


def _values(robot: Robot, overrides: dict[str, float]) -> dict[str, dict[str, float]]:
    unknown = set(overrides) - set(OVERRIDES)
    if unknown:
        raise KeyError(f"unknown parameter override(s) {sorted(unknown)}")
    out = {
        name: {key: attrgetter(path)(cart) for key, path in CART_FIELDS.items()}
        for name, cart in (("master", robot.master), ("slave", robot.slave))
    }
    field = {path: key for key, path in CART_FIELDS.items()}
    g = robot.gravity_m_s2
    for name, value in overrides.items():
        if name == "gravity":
            g = float(value)
            continue
        for path in OVERRIDES[name]:
            cart, rest = path.split(".", 1)
            out[cart][field[rest]] = float(value)
    out["env"] = {"g": g}
    return out


def reference_point(
    robot: Robot,
    surface: str = "flat",
    thickness: float | None = None,
    theta: float = -math.pi / 2,
    travel: float = 0.0,
    ramp_angle: float = 0.0,
    radius: float | None = None,
    concave: bool | None = None,
    park_offset: float | None = None,
    scan_points: int = SCAN_POINTS,
    ramp_length: float = math.inf,
    **overrides: float,
) -> ReferencePoint:
    """Solve one configuration the slow way (see the module docstring).

    Parameters
    ----------
    robot : Robot
    surface : "flat" or "cylinder"
    thickness : float, m — sheet thickness (default: the design's).
    theta : float, rad — gravity angle (-pi/2 floor, 0 wall, pi/2 ceiling).
    travel, ramp_angle : float, m and rad — ramp travel ``L`` and angle ``gamma`` (flat only).
    radius : float, m — bend radius of the master's face (cylinder; default: the design's).
    concave : bool — master on the concave face (cylinder; default: the design's face).
    park_offset : float, m — parking: the slave is held by the bumper at ``s = -park_offset``.
    ramp_length : float, m — the ramp's length (flat again beyond it; default: no end).
    scan_points : int — grid points of the scan for sign changes of ``F_eps_f``.
    **overrides : float — any of :data:`upsidedown.statics.OVERRIDES`.
    """
    v = _values(robot, overrides)
    m, f, g = v["master"], v["slave"], v["env"]["g"]
    t = robot.sheet.thickness_m if thickness is None else float(thickness)
    gravity = np.array([-math.cos(theta), math.sin(theta)])  # world down, master frame
    mu0 = robot.mu0

    if surface == "flat":
        mc = contacts(m["wheel_x"], m["skid_x"], m["height"], m["wheel_radius"])
        sc = contacts(f["wheel_x"], f["skid_x"], f["height"], f["wheel_radius"])
        cg, sg = math.cos(ramp_angle), math.sin(ramp_angle)
        # Eq. 4 with the signs of docs/model.md, "Frames and signs"
        xi = np.array([-travel, -(m["height"] + t + f["height"] / cg)])

        def pose(q: float):  # Eq. 5-6: slave magnet centre and slave frame rotation
            return xi + q * np.array([cg, -sg]), math.pi - ramp_angle

        aligned = travel / cg
        span = WINDOW_DISTANCES * (m["height"] + t + travel * math.tan(ramp_angle))
        span += WINDOW_DISTANCES * f["height"] / cg
        virtual = np.array([1.0, 0.0])  # F_eps along the slave's own +x'
        length_per_q = 1.0
    elif surface == "cylinder":
        if park_offset is not None or travel != 0 or ramp_angle != 0:
            raise ValueError("parking and ramps are flat-sheet configurations")
        rho = robot.sheet.bend_radius_m if radius is None else float(radius)
        concave = (robot.sheet.face == "concave") if concave is None else concave
        rho_f = rho + t if concave else rho - t
        mc = contacts(m["wheel_x"], m["skid_x"], m["height"], m["wheel_radius"], rho, concave)
        sc = contacts(f["wheel_x"], f["skid_x"], f["height"], f["wheel_radius"], rho_f, not concave)
        omega_r, omega_f = mc.axis, sc.axis

        def pose(q: float):  # Eq. 14: T = Trans(Omega_r) Rot(beta) Trans(-Omega_f)
            beta = math.pi + (q if concave else -q)
            return omega_r + _rot(-omega_f, beta), beta

        # aligned: both magnet centres on one radius through the axis
        beta0 = math.atan2(-omega_r[1], -omega_r[0]) - math.atan2(-omega_f[1], -omega_f[0])
        aligned = (beta0 - math.pi) if concave else (math.pi - beta0)
        aligned = (aligned + math.pi) % (2 * math.pi) - math.pi
        arm = float(np.hypot(*omega_f))
        virtual = np.array([-omega_f[1], omega_f[0]]) / arm  # tangent of Q_f's circle
        if virtual[0] < 0:
            virtual = -virtual
        span = WINDOW_DISTANCES * (m["height"] + t + f["height"]) / arm
        length_per_q = arm
    else:
        raise ValueError(f"surface must be 'flat' or 'cylinder', got {surface!r}")

    m_r = np.array([0.0, -m["moment"], 0.0])  # master moment into the sheet (own frame)

    def magnetics(q: float):
        """Force on the slave (master frame), torque on the slave and on the master."""
        qf, phi = pose(q)
        m_f = np.array([-f["moment"] * math.sin(phi), f["moment"] * math.cos(phi), 0.0])
        r = np.array([qf[0], qf[1], 0.0])
        force = dipole_force(m_r, m_f, r, mu0)
        tau_f = dipole_torque(m_r, m_f, r, mu0)[2]
        tau_r = dipole_torque(m_f, m_r, -r, mu0)[2]
        return qf, phi, force[:2], tau_f, tau_r

    # Eq. 16: columns N0, N1, Fmu0, Fmu1, F_eps (slave frame). Friction along +x' tangents
    # (the slave is dragged along -x'); rows: force x', force y', Coulomb x2, moment at Q_f.
    t0, t1 = sc.wheel_tangent, sc.skid_tangent
    columns = [
        (sc.wheel_normal, sc.wheel),
        (sc.skid_normal, sc.skid),
        (t0, sc.wheel),
        (t1, sc.skid),
        (virtual, np.zeros(2)),
    ]
    a_f = np.zeros((5, 5))
    for j, (direction, point) in enumerate(columns):
        a_f[0, j], a_f[1, j] = direction
        a_f[4, j] = _cross(point, direction)
    a_f[2, :] = [f["wheel_friction"], 0, -1, 0, 0]
    a_f[3, :] = [0, f["skid_friction"], 0, -1, 0]

    def slave_solution(q: float):
        qf, phi, force, tau_f, tau_r = magnetics(q)
        weight = _rot(f["mass"] * g * gravity, -phi)  # into the slave frame
        force_f = _rot(force, -phi)
        com = np.array([f["com_x"], f["com_y"]])
        b_f = np.array(
            [
                -(force_f[0] + weight[0]),
                -(force_f[1] + weight[1]),
                0.0,
                0.0,
                -tau_f - _cross(com, weight),
            ]
        )
        x = np.linalg.solve(a_f, b_f)  # F_mu = mu N: Coulomb's law while both are pressed
        if x[0] < 0 or x[1] < 0:
            x = coulomb(b_f, x)
        return x, (qf, force, tau_r)

    # Coulomb friction mu |N| (Eq. 9), where a normal force is negative (a parked slave held by
    # the slot): fixed-point iteration on the friction forces, each step the balance with the
    # friction forces given, F_mu = mu |N| from the step before
    given_friction = a_f.copy()
    given_friction[2, :] = [0, 0, 1, 0, 0]
    given_friction[3, :] = [0, 0, 0, 1, 0]
    mu = np.array([f["wheel_friction"], f["skid_friction"]])

    def coulomb(b_f: np.ndarray, x: np.ndarray) -> np.ndarray:
        for _ in range(COULOMB_ITERATIONS):
            b = b_f.copy()
            b[2:4] = mu * np.abs(x[:2])
            new = np.linalg.solve(given_friction, b)
            if np.max(np.abs(new - x)) <= 1e-14 * (1.0 + np.max(np.abs(x))):
                return new
            x = new
        raise RuntimeError("Coulomb friction iteration did not converge")  # pragma: no cover

    def f_eps(q: float) -> float:
        return float(slave_solution(q)[0][4])

    flags = 0
    if park_offset is not None:
        q_eq = -float(park_offset)
        found = True
    else:
        grid = aligned + np.linspace(-span, span, scan_points)
        values = np.array([f_eps(q) for q in grid])
        roots = []
        for k in range(scan_points - 1):
            lo_f, hi_f = values[k], values[k + 1]
            if lo_f > 0 and hi_f <= 0:  # decreasing through zero: the restoring root
                if hi_f == 0:
                    roots.append(grid[k + 1])
                else:
                    roots.append(
                        brentq(f_eps, grid[k], grid[k + 1], xtol=1e-14 / length_per_q, rtol=1e-15)
                    )
        if not roots:  # a hump above zero narrower than the scan spacing?
            k = int(np.argmax(values[1:-1])) + 1
            if values[k - 1] <= values[k] >= values[k + 1]:
                peak = minimize_scalar(
                    lambda q: -f_eps(q),
                    bounds=(grid[k - 1], grid[k + 1]),
                    method="bounded",
                    options={"xatol": 1e-13 / length_per_q},
                )
                if -peak.fun > 0 and values[k + 1] <= 0:
                    roots.append(
                        brentq(f_eps, peak.x, grid[k + 1], xtol=1e-14 / length_per_q, rtol=1e-15)
                    )
        found = bool(roots)
        q_eq = min(roots, key=lambda r: abs(r - aligned)) if found else math.nan
        if not found:
            flags |= int(Failure.NO_SLAVE_EQUILIBRIUM)

    # can the configuration exist? at the equilibrium, else at the aligned pose
    qf, phi = pose(q_eq if found else aligned)
    bodies = {}
    for name, cart in (("master", robot.master), ("slave", robot.slave)):
        hw, hl = magnet_half_size_m(cart.magnet, mu0, v[name]["moment"])
        bodies[name] = (float(hw), float(hl))
    gap = geo.bodies_gap(bodies["master"], bodies["slave"], qf, phi)
    if surface == "flat":
        sheet = min(m["height"] - bodies["master"][1], f["height"] - bodies["slave"][1])
        hw, hl = bodies["slave"]
        own = [(-hw, -hl), (hw, -hl), (hw, hl), (-hw, hl), sc.wheel, sc.skid]
        xs = [float((qf + _rot(np.asarray(p), phi))[0]) for p in own]
        xs += [float(mc.wheel[0]), float(mc.skid[0]), 0.0]
        xs += [-bodies["master"][0], bodies["master"][0]]
        thinnest = min(geo.ramp_thickness(x, t, travel, ramp_angle, ramp_length) for x in xs)
    else:
        sheet = min(
            geo.circle_clearance(bodies["master"], mc.axis, rho, inside=concave),
            geo.circle_clearance(bodies["slave"], sc.axis, rho_f, inside=not concave),
        )
        thinnest = t
    geometry = 0
    geometry |= int(Failure.MAGNETS_TOUCH) if gap <= 0 else 0
    geometry |= int(Failure.MAGNET_IN_SHEET) if sheet <= 0 else 0
    geometry |= int(Failure.SHEETS_MEET) if thinnest <= 0 else 0
    clear = {"magnet_clearance_m": gap, "sheet_clearance_m": sheet,
             "sheet_min_thickness_m": thinnest}  # fmt: skip

    nan = math.nan
    if geometry:
        return ReferencePoint(
            q_eq if found else nan,
            (q_eq - aligned) * length_per_q if found else nan,
            *([nan] * 14),
            **clear,
            failures=geometry,
        )
    if not found:
        return ReferencePoint(*([nan] * 16), **clear, failures=flags)

    x_f, (qf, force, tau_r) = slave_solution(q_eq)
    n0f, n1f, fmu0, fmu1, feps = (float(x) for x in x_f)

    # Eq. 11-13: columns N0, N1, Fmu1, R_mu0; skid friction along -t1, traction along +t0
    r_t0, r_t1 = mc.wheel_tangent, mc.skid_tangent
    a_r = np.zeros((4, 4))
    for j, (direction, point) in enumerate(
        [(mc.wheel_normal, mc.wheel), (mc.skid_normal, mc.skid), (-r_t1, mc.skid), (r_t0, mc.wheel)]
    ):
        a_r[0, j], a_r[1, j] = direction
        a_r[3, j] = _cross(point, direction)
    a_r[2, :] = [0, m["skid_friction"], -1, 0]
    w_r = m["mass"] * g * gravity
    f_mr = -force  # third law: the master feels the opposite force, at Q_r (no moment)
    b_r = np.array(
        [
            -(w_r[0] + f_mr[0]),
            -(w_r[1] + f_mr[1]),
            0.0,
            -_cross(np.array([m["com_x"], m["com_y"]]), w_r) - tau_r,
        ]
    )
    n0r, n1r, fmu1r, rmu0 = (float(x) for x in np.linalg.solve(a_r, b_r))
    capacity = m["wheel_friction"] * n0r
    if n0r <= 0:
        margin = nan
    elif capacity > 0:
        margin = 1.0 - abs(rmu0) / capacity
    else:  # a loaded wheel without friction: no margin unless it transmits nothing
        margin = 1.0 if rmu0 == 0 else nan
    torque = abs(rmu0) * m["wheel_radius"]

    if park_offset is None:
        flags |= int(Failure.SLAVE_WHEEL_LIFTED) if n0f <= 0 else 0
        flags |= int(Failure.SLAVE_SKID_LIFTED) if n1f <= 0 else 0
    flags |= int(Failure.MASTER_WHEEL_LIFTED) if n0r <= 0 else 0
    flags |= int(Failure.MASTER_SKID_LIFTED) if n1r <= 0 else 0
    flags |= int(Failure.WHEEL_SLIP) if n0r > 0 and not margin > 0 else 0
    limit = robot.motor_torque_limit_Nm
    flags |= int(Failure.MOTOR_TORQUE) if limit is not None and torque > limit else 0

    return ReferencePoint(
        slave_position=q_eq,
        slave_offset_m=(q_eq - aligned) * length_per_q,
        slave_wheel_normal_N=n0f,
        slave_skid_normal_N=n1f,
        slave_wheel_friction_N=fmu0,
        slave_skid_friction_N=fmu1,
        slave_virtual_force_N=feps,
        magnetic_force_x_N=float(f_mr[0]),
        magnetic_force_y_N=float(f_mr[1]),
        magnetic_torque_master_Nm=float(tau_r),
        master_wheel_normal_N=n0r,
        master_skid_normal_N=n1r,
        master_skid_friction_N=fmu1r,
        wheel_traction_N=rmu0,
        traction_margin=margin,
        wheel_torque_Nm=torque,
        **clear,
        failures=flags,
    )
