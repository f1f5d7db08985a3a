"""Consistency of the cylindrical-sheet model (paper Eq. 14-18, Section 3.3).

Checks ``statics.solve_cylinder`` and ``geometry.cart_contacts`` against independent truths:

* the flat limit: a bend of very large radius is a flat sheet (error shrinks like ``1/rho``);
* contact geometry against hand-built 3-4-5 triangle cases (skid on the circle, wheel tangent
  to it, normals radial), and for random carts;
* the slave equilibrium: ``F_eps_f = 0`` along the whole path, and it is the stable root;
* full force AND moment balance of the slave and of the master at the solution, with every
  force recomputed here from the contact points/normals and the 3-D dipole formulas
  (``magnetics.dipole_force`` / ``dipole_torque``), moments taken about two different points.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from upsidedown.design import prototype
from upsidedown.geometry import cart_contacts, gravity_direction, rotate
from upsidedown.magnetics import dipole_force, dipole_torque
from upsidedown.statics import Params, solve_cylinder, solve_flat

THETA = np.radians(np.linspace(-90.0, 90.0, 37))
ROBOT = prototype()
PARAMS = Params.from_robot(ROBOT)


# --------------------------------------------------------------------------- flat limit

FLAT_KEYS = (
    "traction_margin",
    "master_wheel_normal_N",
    "master_skid_normal_N",
    "wheel_traction_N",
    "slave_wheel_normal_N",
    "slave_skid_normal_N",
    "slave_offset_m",
    "magnetic_force_x_N",
    "magnetic_force_y_N",
)


@pytest.mark.parametrize("concave", [True, False])
def test_flat_limit_large_radius(concave):
    """rho -> inf: the bend is a flat sheet; every quantity matches ``solve_flat``."""
    t = np.array([0.002, 0.004])[:, None]
    flat = solve_flat(PARAMS, t, THETA)
    bent = solve_cylinder(PARAMS, t, THETA, 1e6, concave=concave)
    assert np.array_equal(flat.failures, bent.failures)
    for key in FLAT_KEYS:
        a, b = getattr(flat, key), getattr(bent, key)
        scale = 1e-3 if key == "slave_offset_m" else 1.0
        np.testing.assert_allclose(b, a, rtol=0, atol=2e-6 * scale, err_msg=key)


def test_flat_limit_converges_like_one_over_rho():
    """The curvature effects are first order in ``1/rho``: 10x the radius, 1/10 the error."""
    flat = solve_flat(PARAMS, 0.003, THETA)
    errors = []
    for rho in (1e2, 1e3, 1e4):
        bent = solve_cylinder(PARAMS, 0.003, THETA, rho)
        errors.append(np.max(np.abs(bent.master_wheel_normal_N - flat.master_wheel_normal_N)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 10.0, rtol=0.02)


# --------------------------------------------------------------------------- contact geometry


def test_contacts_concave_hand_case():
    """Circle of radius 5 cm about (0, 0): skid at (3, -4), wheel R = 2.5 touching at (-4, -3).

    Built backwards from the circle: the axle (-2, -1.5) lies 2.5 cm from the contact along
    the radius, and 2.5 cm above the skid's level, so in the cart frame h = 4 cm.
    """
    c = cart_contacts(-0.02, 0.03, 0.04, 0.025, 0.05, concave=True)
    np.testing.assert_allclose(c.axis, (0.0, 0.0), atol=1e-15)
    np.testing.assert_allclose(c.skid, (0.03, -0.04), atol=1e-15)
    np.testing.assert_allclose(c.wheel, (-0.04, -0.03), atol=1e-15)
    np.testing.assert_allclose(c.skid_normal, (-0.6, 0.8), atol=1e-14)  # towards the axis
    np.testing.assert_allclose(c.wheel_normal, (0.8, 0.6), atol=1e-14)
    np.testing.assert_allclose(c.skid_tangent, (0.8, 0.6), atol=1e-14)  # along +x
    np.testing.assert_allclose(c.wheel_tangent, (0.6, -0.8), atol=1e-14)


def test_contacts_convex_hand_case():
    """Cart on the outside of a 5 cm circle about (0, -4 cm): skid at (4, -1), wheel R = 5 cm
    with its axle at (-6, 4) touching at (-3, 0); normals point away from the axis."""
    c = cart_contacts(-0.06, 0.04, 0.01, 0.05, 0.05, concave=False)
    np.testing.assert_allclose(c.axis, (0.0, -0.04), atol=1e-15)
    np.testing.assert_allclose(c.wheel, (-0.03, 0.0), atol=1e-15)
    np.testing.assert_allclose(c.skid_normal, (0.8, 0.6), atol=1e-14)
    np.testing.assert_allclose(c.wheel_normal, (-0.6, 0.8), atol=1e-14)
    np.testing.assert_allclose(c.skid_tangent, (0.6, -0.8), atol=1e-14)
    np.testing.assert_allclose(c.wheel_tangent, (0.8, 0.6), atol=1e-14)


def test_contacts_flat_sheet():
    c = cart_contacts(-0.04, 0.04, 0.008, 0.016)
    assert c.axis is None
    np.testing.assert_allclose(c.wheel, (-0.04, -0.008))
    np.testing.assert_allclose(c.skid, (0.04, -0.008))
    np.testing.assert_allclose(c.wheel_normal, (0.0, 1.0))
    np.testing.assert_allclose(c.skid_tangent, (1.0, 0.0))


@settings(max_examples=60, deadline=None)
@given(
    wheel_x=st.floats(-0.08, -0.02),
    skid_x=st.floats(0.02, 0.08),
    height=st.floats(0.003, 0.02),
    wheel_radius=st.floats(0.002, 0.015),
    radius=st.floats(0.1, 2.0),
    concave=st.booleans(),
    wheel_in_front=st.booleans(),
)
def test_contacts_on_the_circle(
    wheel_x, skid_x, height, wheel_radius, radius, concave, wheel_in_front
):
    """Skid on the circle, wheel contact on it and on the axle's radius, normals radial."""
    if wheel_in_front:
        wheel_x, skid_x = -wheel_x, -skid_x
    c = cart_contacts(wheel_x, skid_x, height, wheel_radius, radius, concave=concave)
    ox, oy = c.axis
    sign = 1.0 if concave else -1.0
    assert sign * oy > 0  # the axis lies on the cart's side only when it rides inside
    for (px, py), (nx, ny), (tx, ty) in (
        (c.skid, c.skid_normal, c.skid_tangent),
        (c.wheel, c.wheel_normal, c.wheel_tangent),
    ):
        assert math.hypot(px - ox, py - oy) == pytest.approx(radius, rel=1e-12)
        # normal radial: towards the axis (concave) or away from it (convex), unit length
        np.testing.assert_allclose(
            (nx, ny), (sign * (ox - px) / radius, sign * (oy - py) / radius), atol=1e-12
        )
        assert tx * nx + ty * ny == pytest.approx(0.0, abs=1e-12)
        assert tx > 0  # tangent along the cart's +x
    # the axle lies one wheel radius from its contact, along the normal into the cart
    (px, py), (nx, ny) = c.wheel, c.wheel_normal
    axle = (wheel_x, -height + wheel_radius)
    np.testing.assert_allclose(
        (px + wheel_radius * nx, py + wheel_radius * ny), axle, rtol=0, atol=1e-12
    )
    assert c.skid == pytest.approx((skid_x, -height))


def test_carts_on_their_surfaces_in_the_master_frame():
    """Mapped into the master frame, master contacts lie on rho and slave contacts on rho +/- t,
    both about the same axis, whatever the misalignment alpha."""
    from upsidedown.geometry import cylinder_slave_pose

    p, t, rho = PARAMS, 0.003, 0.3
    for concave, slave_rho in ((True, rho + t), (False, rho - t)):
        m, s = p.master, p.slave
        mc = cart_contacts(m.wheel_x, m.skid_x, m.height, m.wheel_radius, rho, concave)
        sc = cart_contacts(s.wheel_x, s.skid_x, s.height, s.wheel_radius, slave_rho, not concave)
        alpha = np.linspace(-0.1, 0.1, 5)
        qx, qy, beta = cylinder_slave_pose(alpha, mc.axis, sc.axis, concave)
        for px, py in (sc.wheel, sc.skid):
            wx, wy = rotate(px, py, beta)
            d = np.hypot(qx + wx - mc.axis[0], qy + wy - mc.axis[1])
            np.testing.assert_allclose(d, slave_rho, rtol=1e-12)
        # positive alpha puts the slave ahead (+x) of the master
        assert np.all(np.diff(qx) > 0)


# --------------------------------------------------------------------------- balances


def _slave_frame_contacts(p: Params, t, rho, concave):
    s = p.slave
    slave_rho = rho + t if concave else rho - t
    return cart_contacts(s.wheel_x, s.skid_x, s.height, s.wheel_radius, slave_rho, not concave)


def _balances(eq, p: Params, t, theta, rho, concave):
    """Net force (x, y) and moments about two points, slave and master, recomputed here.

    Returns a dict of arrays (N and N·m) that must all vanish at a true equilibrium. The
    virtual force ``F_eps_f`` is deliberately left out: at equilibrium it must be zero.
    """
    m, s = p.master, p.slave
    g = p.gravity
    gx, gy = gravity_direction(theta)
    mc = cart_contacts(m.wheel_x, m.skid_x, m.height, m.wheel_radius, rho, concave)
    sc = _slave_frame_contacts(p, t, rho, concave)
    from upsidedown.geometry import cylinder_slave_pose

    qx, qy, beta = cylinder_slave_pose(eq.slave_angle_rad, mc.axis, sc.axis, concave)

    def to_master(v, point=True):
        x, y = rotate(v[0], v[1], beta)
        return (qx + x, qy + y) if point else (x, y)

    # magnets: 3-D dipole formulas; master moment (0, -m_r), slave moment (0, m_f) turned by beta
    zero = np.zeros_like(qx)
    m_r = np.stack(np.broadcast_arrays(zero, -m.moment + zero, zero), axis=-1)
    mfx, mfy = rotate(0.0, s.moment, beta)
    m_f = np.stack(np.broadcast_arrays(mfx, mfy, zero), axis=-1)
    r = np.stack(np.broadcast_arrays(qx, qy, zero), axis=-1)
    f_on_slave = dipole_force(m_r, m_f, r, p.mu0)
    tau_slave = dipole_torque(m_r, m_f, r, p.mu0)[..., 2]
    tau_master = dipole_torque(m_f, m_r, -r, p.mu0)[..., 2]

    # slave forces (master frame) and their application points
    n0, n1 = eq.slave_wheel_normal_N, eq.slave_skid_normal_N
    forces = [
        (to_master(sc.wheel), to_master(sc.wheel_normal, False), n0),
        (to_master(sc.skid), to_master(sc.skid_normal, False), n1),
        (to_master(sc.wheel), to_master(sc.wheel_tangent, False), s.wheel_friction * n0),
        (to_master(sc.skid), to_master(sc.skid_tangent, False), s.skid_friction * n1),
        (to_master((s.com_x, s.com_y)), (gx, gy), s.mass * g),
        ((qx, qy), (1.0, 0.0), f_on_slave[..., 0]),
        ((qx, qy), (0.0, 1.0), f_on_slave[..., 1]),
    ]
    out = {}
    out["slave_fx"] = sum(mag * d[0] for _, d, mag in forces)
    out["slave_fy"] = sum(mag * d[1] for _, d, mag in forces)
    for name, (ax, ay) in (("Q_f", (qx, qy)), ("axis", mc.axis)):
        out[f"slave_moment_{name}"] = tau_slave + sum(
            (pt[0] - ax) * mag * d[1] - (pt[1] - ay) * mag * d[0] for pt, d, mag in forces
        )

    # master: wheel normal + traction, skid normal + friction (opposing travel), weight, magnets
    r0, r1, rmu0 = eq.master_wheel_normal_N, eq.master_skid_normal_N, eq.wheel_traction_N
    forces = [
        (mc.wheel, mc.wheel_normal, r0),
        (mc.skid, mc.skid_normal, r1),
        (mc.wheel, mc.wheel_tangent, rmu0),
        (mc.skid, mc.skid_tangent, -m.skid_friction * r1),
        ((m.com_x, m.com_y), (gx, gy), m.mass * g),
        ((0.0, 0.0), (1.0, 0.0), -f_on_slave[..., 0]),
        ((0.0, 0.0), (0.0, 1.0), -f_on_slave[..., 1]),
    ]
    out["master_fx"] = sum(mag * d[0] for _, d, mag in forces)
    out["master_fy"] = sum(mag * d[1] for _, d, mag in forces)
    for name, (ax, ay) in (("Q_r", (0.0, 0.0)), ("wheel", mc.wheel)):
        out[f"master_moment_{name}"] = tau_master + sum(
            (pt[0] - ax) * mag * d[1] - (pt[1] - ay) * mag * d[0] for pt, d, mag in forces
        )
    # the solver's reported magnetic force and skid friction agree with the recomputation
    out["magnetic_x"] = eq.magnetic_force_x_N + f_on_slave[..., 0]
    out["magnetic_y"] = eq.magnetic_force_y_N + f_on_slave[..., 1]
    out["skid_friction_law"] = eq.master_skid_friction_N - m.skid_friction * r1
    out["slave_wheel_friction_law"] = eq.slave_wheel_friction_N - s.wheel_friction * n0
    return out


# the prototype's master magnet clears a convex face only from rho = 0.166 m on
@pytest.mark.parametrize(
    ("rho", "concave"),
    [(0.15, True), (0.3, True), (1.0, True), (0.17, False), (0.3, False), (1.0, False)],
)
def test_force_and_moment_balance_along_the_path(concave, rho):
    t = np.array([0.002, 0.005])[:, None]
    eq = solve_cylinder(PARAMS, t, THETA, rho, concave=concave)
    found = np.isfinite(eq.slave_angle_rad)
    assert found.all()
    balances = _balances(eq, PARAMS, t, THETA, rho, concave)
    for name, value in balances.items():
        assert np.all(np.isfinite(value)), name
        np.testing.assert_allclose(value, 0.0, atol=1e-9, err_msg=name)
    # the balance actually tests something: moving the slave off its equilibrium breaks it
    shifted = type(eq)(**{**eq.as_dict(), "slave_angle_rad": eq.slave_angle_rad + 1e-3})
    off = _balances(shifted, PARAMS, t, THETA, rho, concave)
    assert np.max(np.abs(off["slave_fx"]) + np.abs(off["slave_fy"])) > 1e-3


@pytest.mark.parametrize("concave", [True, False])
def test_virtual_force_vanishes_and_root_is_stable(concave):
    """``F_eps_f(alpha_eq) = 0`` along the whole path, and ``dF_eps_f/dalpha < 0`` there."""
    from upsidedown.statics import Balances, cylinder_track

    t = np.array([0.002, 0.003, 0.005])[:, None]
    eq = solve_cylinder(PARAMS, t, THETA, 0.3, concave=concave)
    assert eq.converged.all()
    np.testing.assert_allclose(eq.slave_virtual_force_N, 0.0, atol=1e-9)
    solver = Balances(PARAMS, cylinder_track(PARAMS, t, 0.3, concave), THETA)
    h = 1e-6
    lo = solver.virtual_force(eq.slave_angle_rad - h)
    hi = solver.virtual_force(eq.slave_angle_rad + h)
    assert np.all(lo > 0) and np.all(hi < 0)


def test_slave_sits_near_the_aligned_pose():
    """The slave lags by a fraction of a millimetre, not a whole magnet distance."""
    eq = solve_cylinder(PARAMS, 0.003, THETA, 0.3)
    assert np.all(np.abs(eq.slave_offset_m) < 0.005)


@pytest.mark.parametrize("concave", [True, False])
def test_virtual_force_is_the_energy_gradient_without_friction(concave):
    """Frictionless slave: normals are radial (no moment about the axis), so
    ``F_eps_f * |Q_f - Omega| = -dU/dalpha`` with ``U = -m_f . B_r(Q_f) - m_f g . G_f``."""
    from upsidedown.geometry import cylinder_slave_pose
    from upsidedown.magnetics import dipole_energy
    from upsidedown.statics import Balances, cylinder_track

    params = Params.from_robot(ROBOT, slave_wheel_friction=0.0, slave_skid_friction=0.0)
    t, rho = 0.003, 0.3
    theta = np.radians([-90.0, -30.0, 0.0, 60.0, 90.0])[:, None]
    track = cylinder_track(params, t, rho, concave)
    solver = Balances(params, track, theta)
    alpha = track.aligned + np.linspace(-0.03, 0.03, 7)
    s, m = params.slave, params.master
    gx, gy = gravity_direction(theta)

    def energy(a):
        qx, qy, beta = cylinder_slave_pose(
            a, track.master_contacts.axis, track.slave_contacts.axis, concave
        )
        zero = np.zeros_like(qx + theta)
        mfx, mfy = rotate(0.0, s.moment, beta)
        m_f = np.stack(np.broadcast_arrays(mfx + zero, mfy + zero, zero), axis=-1)
        m_r = np.stack(np.broadcast_arrays(zero, -m.moment + zero, zero), axis=-1)
        r = np.stack(np.broadcast_arrays(qx + zero, qy + zero, zero), axis=-1)
        gxf, gyf = rotate(s.com_x, s.com_y, beta)
        weight = s.mass * params.gravity
        return dipole_energy(m_r, m_f, r, params.mu0) - weight * (gx * (qx + gxf) + gy * (qy + gyf))

    h = 1e-6
    gradient = -(energy(alpha + h) - energy(alpha - h)) / (2 * h)
    arm = np.hypot(*track.slave_contacts.axis)
    np.testing.assert_allclose(solver.virtual_force(alpha) * arm, gradient, rtol=1e-6, atol=1e-9)
