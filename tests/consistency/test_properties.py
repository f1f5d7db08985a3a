"""Property-based physics checks over random valid designs and poses (Hypothesis).

Designs are the prototype perturbed within plausible ranges through ``Robot.replace`` (so every
one passes the design validation); poses are sheet thicknesses, gravity angles and slave
offsets. The properties are those a correct quasistatic model must satisfy whatever the design:
Newton's third law and angular-momentum balance of the magnets, a vanishing and restoring
virtual force at the slave equilibrium, force and moment balance of the master and the slave,
mirror symmetry, and continuity of the margins in the sheet thickness.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from upsidedown.analysis import make_params
from upsidedown.conditions import IMPOSSIBLE_GEOMETRY, Failure
from upsidedown.design import Robot, prototype
from upsidedown.geometry import gravity_direction, planar_slave_pose
from upsidedown.magnetics import DipoleModel, dipole_force, dipole_torque, planar_dipole_interaction
from upsidedown.statics import solve_cylinder, solve_flat, solve_parked

SETTINGS = settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)


def _u(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


#: Perturbations of the prototype that stay valid (SI).
DESIGN_CHANGES = st.fixed_dictionaries(
    {
        "master.mass_kg": _u(0.05, 1.0),
        "slave.mass_kg": _u(0.01, 0.2),
        "master.magnet.moment_Am2": _u(0.3, 1.1),
        "slave.magnet.moment_Am2": _u(0.3, 1.1),
        "master.magnet.height_m": _u(0.005, 0.015),
        "slave.magnet.height_m": _u(0.004, 0.012),
        "master.wheel_x_m": _u(-0.06, -0.025),
        "master.skid_x_m": _u(0.025, 0.06),
        "slave.wheel_x_m": _u(-0.03, -0.012),
        "slave.skid_x_m": _u(0.012, 0.03),
        "master.com_x_m": _u(-0.015, 0.015),
        "master.com_y_m": _u(0.0, 0.02),
        "slave.com_x_m": _u(-0.005, 0.005),
        "slave.com_y_m": _u(0.0, 0.008),
        "master.wheel_friction": _u(0.3, 1.2),
        "master.skid_friction": _u(0.0, 0.3),
        "slave.wheel_friction": _u(0.0, 0.05),
        "slave.skid_friction": _u(0.0, 0.3),
    }
)
# the designs' own bend (which these tests do not use: they give rho) gentle enough for the
# lowest magnets: a 6.7 mm magnet 4 mm above its surface clears a convex face of 1 m
DESIGNS = DESIGN_CHANGES.map(
    lambda changes: prototype().replace(**changes, **{"sheet.bend_radius_m": 1.0})
)
THICKNESS = _u(0.001, 0.008)
THETA_DEG = _u(-90.0, 90.0)


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


# ---------------------------------------------------------------- magnetics


@SETTINGS
@given(robot=DESIGNS, t=THICKNESS, s=_u(-0.05, 0.05), gamma_deg=_u(0.0, 30.0), travel=_u(0, 0.05))
def test_third_law_and_angular_momentum_balance_of_the_magnets(robot, t, s, gamma_deg, travel):
    """F_r = -F_f and tau_r + tau_f + (Q_f - Q_r) x F_f = 0 at any pose, ramps included."""
    m, f = robot.master.magnet, robot.slave.magnet
    gamma = math.radians(gamma_deg)
    qx, qy, phi = planar_slave_pose(s, t, m.height_m, f.height_m, travel, gamma)
    fx, fy, tau_f, tau_r = DipoleModel(m.moment_Am2, f.moment_Am2, robot.mu0).interaction(
        qx, qy, phi
    )
    # the force on the master, computed the other way round (slave as the source)
    slave_m = (-f.moment_Am2 * np.sin(phi), f.moment_Am2 * np.cos(phi))
    gx, gy, tau_r2, tau_f2 = planar_dipole_interaction(
        slave_m, (0.0, -m.moment_Am2), -qx, -qy, robot.mu0
    )
    scale = math.hypot(fx, fy)
    np.testing.assert_allclose([gx, gy], [-fx, -fy], rtol=1e-10, atol=1e-12 * scale)
    np.testing.assert_allclose([tau_r2, tau_f2], [tau_r, tau_f], rtol=1e-10, atol=1e-14)
    lever = math.hypot(qx, qy) * scale
    assert abs(tau_r + tau_f + _cross(qx, qy, fx, fy)) <= 1e-10 * lever


@SETTINGS
@given(
    ms=st.lists(_u(-2, 2), min_size=3, max_size=3),
    mt=st.lists(_u(-2, 2), min_size=3, max_size=3),
    r=st.lists(_u(-0.05, 0.05), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.005),
)
def test_third_law_and_torque_balance_in_3d(ms, mt, r):
    ms, mt, r = (np.array(v) for v in (ms, mt, r))
    f_t = dipole_force(ms, mt, r)
    f_s = dipole_force(mt, ms, -r)
    scale = np.linalg.norm(ms) * np.linalg.norm(mt) * 3e-7 / np.linalg.norm(r) ** 4 + 1e-300
    np.testing.assert_allclose(f_s, -f_t, atol=1e-10 * scale)
    balance = dipole_torque(ms, mt, r) + dipole_torque(mt, ms, -r) + np.cross(r, f_t)
    np.testing.assert_allclose(balance, 0.0, atol=1e-10 * scale * np.linalg.norm(r))


# ---------------------------------------------------------------- slave equilibrium


@SETTINGS
@given(robot=DESIGNS, t=THICKNESS, theta=THETA_DEG)
def test_virtual_force_vanishes_and_restores_at_the_equilibrium(robot, t, theta):
    """F_eps_f(s_eq) = 0 and dF_eps/ds < 0 there (a stable root), checked through the parked
    solver, an independent path that evaluates F_eps at a slave position we choose."""
    params = make_params(robot)
    th = math.radians(theta)
    eq = solve_flat(params, t, th)
    if int(eq.failures) & Failure.NO_SLAVE_EQUILIBRIUM:
        return
    s_eq = float(eq.slave_position)
    weight = (robot.master.mass_kg + robot.slave.mass_kg) * robot.gravity_m_s2
    magnetic = math.hypot(float(eq.magnetic_force_x_N), float(eq.magnetic_force_y_N))
    scale = weight + magnetic
    assert abs(float(eq.slave_virtual_force_N)) <= 1e-6 * scale
    delta = 1e-5
    around = solve_parked(params, t, th, -np.array([s_eq - delta, s_eq, s_eq + delta]))
    f_before, f_at, f_after = around.slave_virtual_force_N
    assert abs(f_at) <= 1e-6 * scale, "the parked solver agrees that F_eps vanishes there"
    assert f_before > f_at > f_after, "restoring: pushed forward before, back after"


@SETTINGS
@given(robot=DESIGNS, t=THICKNESS, theta=THETA_DEG)
def test_master_and_slave_force_and_moment_balance(robot, t, theta):
    """Every force on the master and on the slave at the solution sums to zero (Eq. 8-13).

    Flat sheet, master frame: contacts at (x, -h), normal +y, tangent +x. Skid friction on
    the master acts along -x (it is dragged forward), the traction R_mu0r along its sign; the
    slave frame is the master frame turned by pi, the slave dragged along -x'.
    """
    eq = solve_flat(make_params(robot), t, math.radians(theta))
    if int(eq.failures) & Failure.NO_SLAVE_EQUILIBRIUM:
        return
    v = {k: float(a) for k, a in eq.as_dict().items() if np.ndim(a) == 0}
    m, f, g = robot.master, robot.slave, robot.gravity_m_s2
    gx, gy = (float(c) for c in gravity_direction(math.radians(theta)))
    scale = (m.mass_kg + f.mass_kg) * g + math.hypot(
        v["magnetic_force_x_N"], v["magnetic_force_y_N"]
    )
    # master
    n0, n1, fmu1, rmu0 = (
        v["master_wheel_normal_N"],
        v["master_skid_normal_N"],
        v["master_skid_friction_N"],
        v["wheel_traction_N"],
    )
    fx, fy, tau = v["magnetic_force_x_N"], v["magnetic_force_y_N"], v["magnetic_torque_master_Nm"]
    wx, wy = m.mass_kg * g * gx, m.mass_kg * g * gy
    h = m.magnet.height_m
    assert abs(rmu0 - fmu1 + wx + fx) <= 1e-9 * scale
    assert abs(n0 + n1 + wy + fy) <= 1e-9 * scale
    moment = (
        _cross(m.wheel_x_m, -h, rmu0, n0)
        + _cross(m.skid_x_m, -h, -fmu1, n1)
        + _cross(m.com_x_m, m.com_y_m, wx, wy)
        + tau
    )
    assert abs(moment) <= 1e-9 * scale * 0.1
    assert abs(fmu1 - m.skid_friction * n1) <= 1e-9 * scale
    # slave, in its own frame (turned by pi: x' = -x, y' = -y)
    sx, sy = fx, fy  # force on the slave = -force on the master, then rotated by pi: x' = -x
    swx, swy = -f.mass_kg * g * gx, -f.mass_kg * g * gy
    n0f, n1f = v["slave_wheel_normal_N"], v["slave_skid_normal_N"]
    f0f, f1f, feps = (
        v["slave_wheel_friction_N"],
        v["slave_skid_friction_N"],
        v["slave_virtual_force_N"],
    )
    assert abs(f0f + f1f + feps + sx + swx) <= 1e-9 * scale
    assert abs(n0f + n1f + sy + swy) <= 1e-9 * scale
    assert abs(f0f - f.wheel_friction * n0f) <= 1e-9 * scale
    assert abs(f1f - f.skid_friction * n1f) <= 1e-9 * scale


# ---------------------------------------------------------------- mirror symmetry


def _mirrored(robot: Robot) -> Robot:
    """Mirror image of the design in the plane x = 0, wheel and skid exchanging places."""
    changes = {}
    for cart in ("master", "slave"):
        c = getattr(robot, cart)
        changes[f"{cart}.wheel_x_m"] = -c.skid_x_m
        changes[f"{cart}.skid_x_m"] = -c.wheel_x_m
        changes[f"{cart}.com_x_m"] = -c.com_x_m
    return robot.replace(**changes)


FRICTIONLESS = {
    "master.skid_friction": 0.0,
    "slave.wheel_friction": 0.0,
    "slave.skid_friction": 0.0,
}


@SETTINGS
@given(changes=DESIGN_CHANGES, t=THICKNESS, theta=THETA_DEG)
def test_mirror_symmetry(changes, t, theta):
    """What mirroring means here. Reflecting the plane of motion in x -> -x maps the master-frame
    gravity (-cos theta, sin theta) to (cos theta, sin theta), i.e. theta -> pi - theta: the
    floor (theta = -90 deg) and the ceiling are their own mirror images, a wall climbed upward
    becomes a wall driven downward. Friction opposes the motion, which the model fixes along +x
    (the master drives forward, the slave is dragged): the mirror image of a robot moving
    forward moves backward, so mirroring is a symmetry of the model only with the friction laws
    switched off (skid and slave coefficients 0; the master's wheel friction only enters the
    traction margin). Then the mirrored design (wheel at -skid_x, skid at -wheel_x: the
    contacts are points on a flat sheet) has the mirrored solution: slave offset -s, wheel and
    skid normal forces exchanged, the x-components of force and the torques reversed.
    """
    robot = prototype().replace(**{**changes, **FRICTIONLESS, "sheet.bend_radius_m": 1.0})
    mirror = _mirrored(robot)
    th = math.radians(theta)
    a = solve_flat(make_params(robot), t, th)
    b = solve_flat(make_params(mirror), t, math.pi - th)
    assert int(a.failures) & Failure.NO_SLAVE_EQUILIBRIUM == int(b.failures) & (
        Failure.NO_SLAVE_EQUILIBRIUM
    )
    if int(a.failures) & Failure.NO_SLAVE_EQUILIBRIUM:
        return
    scale = float(np.hypot(a.magnetic_force_x_N, a.magnetic_force_y_N)) + 10.0
    pairs = [
        (b.slave_offset_m, -a.slave_offset_m, 1e-9),
        (b.master_wheel_normal_N, a.master_skid_normal_N, 1e-8 * scale),
        (b.master_skid_normal_N, a.master_wheel_normal_N, 1e-8 * scale),
        (b.slave_wheel_normal_N, a.slave_skid_normal_N, 1e-8 * scale),
        (b.slave_skid_normal_N, a.slave_wheel_normal_N, 1e-8 * scale),
        (b.wheel_traction_N, -a.wheel_traction_N, 1e-8 * scale),
        (b.magnetic_force_x_N, -a.magnetic_force_x_N, 1e-8 * scale),
        (b.magnetic_force_y_N, a.magnetic_force_y_N, 1e-8 * scale),
        (b.magnetic_torque_master_Nm, -a.magnetic_torque_master_Nm, 1e-9 * scale),
    ]
    for got, want, tol in pairs:
        assert abs(float(got) - float(want)) <= tol, (float(got), float(want))


def test_mirror_without_symmetry_breaking_friction_is_not_trivial():
    """The mirror test compares different numbers: wheel and skid loads differ."""
    robot = prototype().replace(**{**FRICTIONLESS, "master.com_x_m": -0.01})
    a = solve_flat(make_params(robot), 0.003, 0.0)
    assert abs(float(a.master_wheel_normal_N) - float(a.master_skid_normal_N)) > 0.1
    assert abs(float(a.slave_offset_m)) > 1e-5


# ---------------------------------------------------------------- continuity in t


@SETTINGS
@given(robot=DESIGNS, t=THICKNESS, theta=THETA_DEG)
def test_margins_are_continuous_in_the_sheet_thickness(robot, t, theta):
    """A small change dt gives a small change of the margin and forces where no flag flips."""
    dt = 1e-6
    eq = solve_flat(make_params(robot), np.array([t, t + dt, t + 2 * dt]), math.radians(theta))
    flags = np.asarray(eq.failures)
    if not np.all(flags == flags[0]) or flags[0] & Failure.NO_SLAVE_EQUILIBRIUM:
        return
    margin = np.asarray(eq.traction_margin)
    if np.all(np.isfinite(margin)):
        # T_mu = 1 - |R|/(mu N) changes like (1 - T_mu)^2 dN/N: steep where the wheel unloads
        size = (1.0 + abs(margin[0])) ** 2
        assert abs(margin[1] - margin[0]) <= 1e-3 * size
        # smooth, not just bounded: equal steps give nearly equal changes
        assert abs((margin[2] - margin[1]) - (margin[1] - margin[0])) <= 1e-6 * size**1.5
    for key in ("master_wheel_normal_N", "master_skid_normal_N", "slave_wheel_normal_N"):
        values = np.asarray(getattr(eq, key))
        scale = 1.0 + np.max(np.abs(values))
        assert abs(values[1] - values[0]) <= 1e-2 * scale, key


@SETTINGS
@given(
    robot=DESIGNS,
    t=THICKNESS,
    theta=THETA_DEG,
    rho=_u(0.15, 2.0),
    concave=st.booleans(),
)
def test_virtual_force_vanishes_on_a_bend(robot, t, theta, rho, concave):
    """F_eps_f(alpha_eq) = 0 on the cylinder too (Eq. 15-18), either face."""
    eq = solve_cylinder(make_params(robot), t, math.radians(theta), rho, concave=concave)
    if int(eq.failures) & IMPOSSIBLE_GEOMETRY:  # the bend curves into a magnet: no forces
        assert np.isnan(eq.slave_virtual_force_N) and np.isnan(eq.traction_margin)
        return
    if int(eq.failures) & Failure.NO_SLAVE_EQUILIBRIUM:
        return
    weight = (robot.master.mass_kg + robot.slave.mass_kg) * robot.gravity_m_s2
    scale = weight + math.hypot(float(eq.magnetic_force_x_N), float(eq.magnetic_force_y_N))
    assert abs(float(eq.slave_virtual_force_N)) <= 1e-6 * scale
    assert abs(float(eq.slave_offset_m)) < 3 * (
        robot.master.magnet.height_m + t + robot.slave.magnet.height_m
    ), "the slave rides near the master, not somewhere far along the bend"
