"""Planar statics (Eq. 4-13, MODEL.md signs) against an independent force/moment balance.

Every check rebuilds the forces on each cart from scratch in the master frame, with the 3-D
``dipole_force`` / ``dipole_torque`` (not the planar fast path the solver uses), gravity from
hand-written directions, the contact normals, the Coulomb friction along the directions MODEL.md
prescribes (the slave is dragged forward so its friction points backward along its track; the
master's skid friction points backward; the wheel traction forward), and then requires the
vector sum of forces and the moments about two different points to vanish.
"""

import math

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.analysis import ramp_travel_to_park
from upsidedown.conditions import Failure
from upsidedown.magnetics import MU0, dipole_force, dipole_torque
from upsidedown.statics import Params, solve_flat, solve_master_alone, solve_parked

ROBOT = prototype()
G = ROBOT.gravity_m_s2
M, S = ROBOT.master, ROBOT.slave
HR, HF = M.magnet.height_m, S.magnet.height_m

#: World-down direction in the master frame, written by hand (MODEL.md "Gravity").
DOWN = {
    "floor": (0.0, -1.0, -math.pi / 2),
    "wall": (-1.0, 0.0, 0.0),
    "ceiling": (0.0, 1.0, math.pi / 2),
    "incline": (-math.sqrt(0.5), -math.sqrt(0.5), -math.pi / 4),
    "overhang": (-math.sqrt(0.5), math.sqrt(0.5), math.pi / 4),
}


def _z(a, b):
    """z-component of the cross product of two planar vectors."""
    return a[0] * b[1] - a[1] * b[0]


def slave_frame(gamma):
    """Unit vectors of the slave in the master frame, derived from MODEL.md's words.

    ``d``: slave track direction (forward, the slave surface direction ``(cos g, -sin g)``);
    ``n``: from the sheet into the slave (``d`` turned clockwise by 90 degrees).
    """
    d = np.array([math.cos(gamma), -math.sin(gamma)])
    n = np.array([d[1], -d[0]])
    return d, n


def slave_points(qf, gamma, robot=ROBOT):
    """Slave wheel/skid contacts and centre of mass, master frame (own-frame x' = -d)."""
    d, n = slave_frame(gamma)
    sl = robot.slave
    hf = sl.magnet.height_m
    p0 = qf - sl.wheel_x_m * d - hf * n
    p1 = qf - sl.skid_x_m * d - hf * n
    g = qf - sl.com_x_m * d + sl.com_y_m * n
    return p0, p1, g


def magnetics(qf, gamma, robot=ROBOT):
    """Force on the slave, torques on slave and master (3-D formulas), master frame."""
    _, n = slave_frame(gamma)
    m_r, m_f = robot.master.magnet.moment_Am2, robot.slave.magnet.moment_Am2
    mr = np.array([0.0, -m_r, 0.0])  # master moment points into the sheet
    mf = np.array([n[0] * m_f, n[1] * m_f, 0.0])  # slave moment along its own y'
    r = np.array([qf[0], qf[1], 0.0])  # Q_f - Q_r with Q_r at the origin
    f = dipole_force(mr, mf, r, MU0)
    tau_f = dipole_torque(mr, mf, r, MU0)[2]
    tau_r = dipole_torque(mf, mr, -r, MU0)[2]
    assert abs(f[2]) < 1e-15
    return f[:2], tau_f, tau_r


def reference_virtual_force(s, t, down, travel=0.0, gamma=0.0):
    """Independent F_eps_f(s): slave balance along n and moment about Q_f, friction mu*N.

    Unknowns N0, N1, F_eps (net forward force the others leave, balanced by a force -F_eps d
    at Q_f). Returns (F_eps, N0, N1).
    """
    d, n = slave_frame(gamma)
    qf = np.array([-travel, -(HR + t + HF / math.cos(gamma))]) + s * d
    p0, p1, gf = slave_points(qf, gamma)
    fm, tau_f, _ = magnetics(qf, gamma)
    w = S.mass_kg * G * np.asarray(down)
    mu0, mu1 = S.wheel_friction, S.skid_friction
    # columns: N0, N1, F_eps ; rows: x, y force balance, moment about Q_f
    a = np.zeros((3, 3))
    col0 = n - mu0 * d
    col1 = n - mu1 * d
    col2 = -d
    a[:2, 0], a[:2, 1], a[:2, 2] = col0, col1, col2
    a[2, 0] = _z(p0 - qf, col0)
    a[2, 1] = _z(p1 - qf, col1)
    a[2, 2] = 0.0
    b = np.array([-(fm + w)[0], -(fm + w)[1], -(tau_f + _z(gf - qf, w))])
    n0, n1, f_eps = np.linalg.solve(a, b)
    return f_eps, n0, n1


def check_slave_balance(eq, idx, t, down, travel=0.0, gamma=0.0, parked=False, robot=ROBOT):
    """Sum of forces and moments about two points on the slave, from reported contact forces."""
    S = robot.slave  # noqa: N806
    hr, hf = robot.master.magnet.height_m, S.magnet.height_m
    d, n = slave_frame(gamma)
    qf = np.array([eq.slave_x_m[idx], eq.slave_y_m[idx]])
    s = eq.slave_position[idx]
    # the reported pose is on the magnet track of Eq. 4-5 (MODEL.md signs)
    xi = np.array([-travel, -(hr + t + hf / math.cos(gamma))])
    np.testing.assert_allclose(qf, xi + s * d, rtol=0, atol=1e-15)
    p0, p1, gf = slave_points(qf, gamma, robot)
    fm, tau_f, _ = magnetics(qf, gamma, robot)
    w = S.mass_kg * robot.gravity_m_s2 * np.asarray(down)
    n0, n1 = eq.slave_wheel_normal_N[idx], eq.slave_skid_normal_N[idx]
    # reported friction = mu |N|, Coulomb (Eq. 9): a parked slave pressed by the slot's far
    # wall (N < 0) still rubs with mu |N|
    assert eq.slave_wheel_friction_N[idx] == pytest.approx(S.wheel_friction * abs(n0), rel=1e-12)
    assert eq.slave_skid_friction_N[idx] == pytest.approx(S.skid_friction * abs(n1), rel=1e-12)
    forces = [
        (qf, fm),
        (gf, w),
        (p0, n0 * n),
        (p1, n1 * n),
        (p0, -S.wheel_friction * abs(n0) * d),  # friction opposes the slave's forward motion
        (p1, -S.skid_friction * abs(n1) * d),
    ]
    if parked:  # the bumper holds the slave back with F_eps (virtual force at Q_f)
        forces.append((qf, -eq.slave_virtual_force_N[idx] * d))
    scale = float(np.hypot(*fm))
    total = sum(f for _, f in forces)
    assert np.all(np.abs(total) < 1e-9 * scale), total
    for pivot in (np.zeros(2), np.array([0.37, -0.21])):
        moment = tau_f + sum(_z(p - pivot, f) for p, f in forces)
        assert abs(moment) < 1e-9 * scale * 0.05, (pivot, moment)
    return fm


def check_master_balance(eq, idx, down, qf, gamma=0.0, robot=ROBOT):
    """Sum of forces and moments about two points on the master (Eq. 11-13 by hand)."""
    M = robot.master  # noqa: N806
    HR, G = M.magnet.height_m, robot.gravity_m_s2  # noqa: N806
    fm, _, tau_r = magnetics(qf, gamma, robot)
    # Newton's third law and the master's torque, as reported
    np.testing.assert_allclose(
        [eq.magnetic_force_x_N[idx], eq.magnetic_force_y_N[idx]], -fm, rtol=1e-10, atol=1e-12
    )
    assert eq.magnetic_torque_master_Nm[idx] == pytest.approx(tau_r, rel=1e-10, abs=1e-14)
    n0, n1 = eq.master_wheel_normal_N[idx], eq.master_skid_normal_N[idx]
    fmu1, r = eq.master_skid_friction_N[idx], eq.wheel_traction_N[idx]
    assert fmu1 == pytest.approx(M.skid_friction * n1, rel=1e-12)
    up = np.array([0.0, 1.0])  # from the sheet into the master
    fwd = np.array([1.0, 0.0])
    pw, ps = np.array([M.wheel_x_m, -HR]), np.array([M.skid_x_m, -HR])
    forces = [
        (np.zeros(2), -fm),
        (np.array([M.com_x_m, M.com_y_m]), M.mass_kg * G * np.asarray(down)),
        (pw, n0 * up),
        (ps, n1 * up),
        (ps, -M.skid_friction * n1 * fwd),
        (pw, r * fwd),
    ]
    scale = float(np.hypot(*fm)) + M.mass_kg * G
    total = sum(f for _, f in forces)
    assert np.all(np.abs(total) < 1e-9 * scale), total
    for pivot in (np.zeros(2), np.array([-0.3, 0.11])):
        moment = tau_r + sum(_z(p - pivot, f) for p, f in forces)
        assert abs(moment) < 1e-9 * scale * 0.05, (pivot, moment)
    if n0 <= 0:  # a lifted wheel has no traction margin (Eq. 19 undefined): NaN, flagged
        assert np.isnan(eq.traction_margin[idx])
        assert eq.failures[idx] & Failure.MASTER_WHEEL_LIFTED
        return
    margin = 1 - abs(r) / (M.wheel_friction * n0)
    assert eq.traction_margin[idx] == pytest.approx(margin, rel=1e-12, abs=1e-14)


PARAMS = Params.from_robot(ROBOT)


@pytest.mark.parametrize("where", ["floor", "incline", "wall", "overhang", "ceiling"])
@pytest.mark.parametrize("t", [0.001, 0.003, 0.006])
def test_flat_balances_of_both_carts(where, t):
    gx, gy, theta = DOWN[where]
    eq = solve_flat(PARAMS, t, theta)
    assert eq.converged[()] and not eq.failures[()] & Failure.NO_SLAVE_EQUILIBRIUM
    check_slave_balance(eq, (), t, (gx, gy))
    check_master_balance(eq, (), (gx, gy), np.array([eq.slave_x_m[()], eq.slave_y_m[()]]))


@pytest.mark.parametrize("gamma_deg, travel", [(5.0, 0.03), (10.0, 0.05), (20.0, 0.02)])
@pytest.mark.parametrize("where", ["floor", "wall"])
def test_ramp_balances_of_both_carts(gamma_deg, travel, where):
    gx, gy, theta = DOWN[where]
    gamma = math.radians(gamma_deg)
    eq = solve_flat(PARAMS, 0.003, theta, travel, gamma)
    assert eq.converged[()]
    qf = check_slave_balance(eq, (), 0.003, (gx, gy), travel, gamma)
    assert qf is not None
    check_master_balance(eq, (), (gx, gy), np.array([eq.slave_x_m[()], eq.slave_y_m[()]]), gamma)


@pytest.mark.parametrize("offset", [0.0, 0.004, 0.012, 0.03])
def test_parked_balances_include_the_bumper(offset):
    gx, gy, theta = DOWN["floor"]
    eq = solve_parked(PARAMS, 0.012, theta, offset)
    assert eq.slave_position[()] == -offset  # slave at s = -park_offset (L = 0, gamma = 0)
    check_slave_balance(eq, (), 0.012, (gx, gy), parked=True)
    check_master_balance(eq, (), (gx, gy), np.array([eq.slave_x_m[()], eq.slave_y_m[()]]))


@pytest.mark.parametrize("where", ["floor", "wall", "ceiling"])
def test_root_matches_independent_virtual_force_and_is_stable(where):
    gx, gy, theta = DOWN[where]
    t = 0.003
    eq = solve_flat(PARAMS, t, theta)
    s_eq = float(eq.slave_position[()])
    f_eq, n0, n1 = reference_virtual_force(s_eq, t, (gx, gy))
    magnet_scale = float(np.hypot(eq.magnetic_force_x_N[()], eq.magnetic_force_y_N[()]))
    assert abs(f_eq) < 1e-9 * magnet_scale
    assert abs(eq.slave_virtual_force_N[()]) < 1e-9 * magnet_scale
    assert n0 == pytest.approx(eq.slave_wheel_normal_N[()], rel=1e-9)
    assert n1 == pytest.approx(eq.slave_skid_normal_N[()], rel=1e-9)
    h = 1e-5
    slope = (
        reference_virtual_force(s_eq + h, t, (gx, gy))[0]
        - reference_virtual_force(s_eq - h, t, (gx, gy))[0]
    ) / (2 * h)
    assert slope < 0  # restoring: ahead of s_eq the net force pushes it back
    # the slave lags behind the master (it is dragged against friction), by less than a gap
    assert -(HR + t + HF) < s_eq < 0


def test_root_is_the_stable_one_nearest_the_aligned_pose():
    """Scan the independent F_eps over a wide window: every sign change + -> - is a stable
    root; the solver must return the one nearest s = 0."""
    gx, gy, theta = DOWN["floor"]
    t = 0.003
    s = np.linspace(-0.1, 0.1, 2001)
    f = np.array([reference_virtual_force(x, t, (gx, gy))[0] for x in s])
    stable = np.nonzero((f[:-1] > 0) & (f[1:] <= 0))[0]
    unstable = np.nonzero((f[:-1] < 0) & (f[1:] >= 0))[0]
    assert stable.size >= 1 and unstable.size >= 1  # the far, repelling region has roots too
    nearest = s[stable[np.argmin(np.abs(s[stable]))]]
    eq = solve_flat(PARAMS, t, theta)
    assert abs(eq.slave_position[()] - nearest) < 1e-4


def test_solver_with_parked_pose_gives_the_same_virtual_force():
    """solve_parked at s = s_eq evaluates F_eps at the root: ~0, and the same forces."""
    t = 0.004
    eq = solve_flat(PARAMS, t, DOWN["ceiling"][2])
    parked = solve_parked(PARAMS, t, DOWN["ceiling"][2], -eq.slave_position)
    assert abs(parked.slave_virtual_force_N[()]) < 1e-9
    assert parked.master_wheel_normal_N[()] == pytest.approx(eq.master_wheel_normal_N[()])


# --------------------------------------------------------------------------- limiting cases


def test_master_alone_carries_its_weight_by_lever_rule():
    eq = solve_master_alone(PARAMS, -math.pi / 2)
    w = M.mass_kg * G
    span = M.skid_x_m - M.wheel_x_m
    n0 = w * (M.skid_x_m - M.com_x_m) / span
    n1 = w * (M.com_x_m - M.wheel_x_m) / span
    assert eq.master_wheel_normal_N[()] == pytest.approx(n0, rel=1e-12)
    assert eq.master_skid_normal_N[()] == pytest.approx(n1, rel=1e-12)
    # traction only overcomes skid friction; both act at the contact height, moments cancel
    assert eq.wheel_traction_N[()] == pytest.approx(M.skid_friction * n1, rel=1e-12)
    margin = 1 - M.skid_friction * n1 / (M.wheel_friction * n0)
    assert eq.traction_margin[()] == pytest.approx(margin, rel=1e-12)
    assert eq.failures[()] == 0


def test_tiny_magnet_master_feels_only_its_weight_and_slave_is_lost():
    weak = Params.from_robot(ROBOT, magnet_moment=1e-6)
    w = M.mass_kg * G
    # the master, held next to a (practically) non-magnetic slave
    parked = solve_parked(weak, 0.003, -math.pi / 2, 0.0)
    total = parked.master_wheel_normal_N[()] + parked.master_skid_normal_N[()]
    assert total == pytest.approx(w, rel=1e-6)
    alone = solve_master_alone(PARAMS, -math.pi / 2)
    assert parked.master_wheel_normal_N[()] == pytest.approx(
        alone.master_wheel_normal_N[()], rel=1e-6
    )
    # the slave finds no stable position, on the floor (it falls) and on the ceiling
    # (friction and nothing to pull it): a named failure, and no numbers pretending otherwise
    for theta in (-math.pi / 2, 0.0, math.pi / 2):
        eq = solve_flat(weak, 0.003, theta)
        assert eq.failures[()] & Failure.NO_SLAVE_EQUILIBRIUM
        assert not eq.ok[()]
        assert np.isnan(eq.traction_margin[()]) and np.isnan(eq.master_wheel_normal_N[()])


def test_wall_traction_carries_master_weight_plus_slave_drag():
    """Both carts together (magnetic forces internal): along the travel direction
    R_mu0r - F_mu1r = m_r g + m_f g + F_mu0f + F_mu1f, and the slave's drag is its pull."""
    eq = solve_flat(PARAMS, 0.003, 0.0)
    slave_drag = eq.slave_wheel_friction_N[()] + eq.slave_skid_friction_N[()]
    lhs = eq.wheel_traction_N[()] - eq.master_skid_friction_N[()]
    rhs = (M.mass_kg + S.mass_kg) * G + slave_drag
    assert lhs == pytest.approx(rhs, rel=1e-9)
    # the pull the slave needs is what the magnet exerts on it forward (= back on the master)
    assert -eq.magnetic_force_x_N[()] == pytest.approx(S.mass_kg * G + slave_drag, rel=1e-9)
    # no gravity across the wall: contact forces = magnetic pull
    normals = eq.master_wheel_normal_N[()] + eq.master_skid_normal_N[()]
    assert normals == pytest.approx(-eq.magnetic_force_y_N[()], rel=1e-12)


@pytest.mark.parametrize("where, sign", [("floor", 1.0), ("ceiling", -1.0)])
def test_floor_and_ceiling_normals(where, sign):
    """Floor: master pressed by pull + weight, slave by pull - weight; ceiling the reverse."""
    eq = solve_flat(PARAMS, 0.003, DOWN[where][2])
    pull = -eq.magnetic_force_y_N[()]  # master pulled towards the sheet (-y)
    assert pull > 0
    master = eq.master_wheel_normal_N[()] + eq.master_skid_normal_N[()]
    slave = eq.slave_wheel_normal_N[()] + eq.slave_skid_normal_N[()]
    assert master == pytest.approx(pull + sign * M.mass_kg * G, rel=1e-12)
    assert slave == pytest.approx(pull - sign * S.mass_kg * G, rel=1e-9)
    assert eq.wheel_traction_N[()] > 0  # the wheel drives forward


def test_ceiling_contact_forces_lower_than_floor():
    floor = solve_flat(PARAMS, 0.003, -math.pi / 2)
    ceiling = solve_flat(PARAMS, 0.003, math.pi / 2)
    assert ceiling.master_wheel_normal_N[()] < floor.master_wheel_normal_N[()]
    assert ceiling.master_skid_normal_N[()] < floor.master_skid_normal_N[()]


# --------------------------------------------------------------------------- ramp


def test_ramp_gap_grows_and_margin_rises_with_travel():
    gamma = math.radians(10.0)
    travel = np.linspace(0.0, 0.08, 9)
    eq = solve_flat(PARAMS, 0.003, -math.pi / 2, travel, gamma)
    distance = np.hypot(eq.slave_x_m, eq.slave_y_m)
    assert np.all(np.diff(distance) > 0)
    assert np.all(np.diff(eq.traction_margin) > 0)
    # the slave's pull toward the master has a component down the diverging ramp, so it lags
    assert np.all(eq.slave_offset_m < 0)


def test_ramp_with_zero_angle_is_the_flat_sheet():
    flat = solve_flat(PARAMS, 0.003, 0.3)
    ramp = solve_flat(PARAMS, 0.003, 0.3, 0.05, 0.0)
    assert ramp.slave_offset_m[()] == pytest.approx(flat.slave_offset_m[()], abs=1e-12)
    assert ramp.traction_margin[()] == pytest.approx(flat.traction_margin[()], rel=1e-9)


def test_steeper_ramp_costs_traction():
    """Lower ramp angles keep a larger traction margin (paper, Fig. 14b)."""
    gammas = np.radians([3.0, 6.0, 10.0, 15.0, 20.0])
    eq = solve_flat(PARAMS, 0.003, -math.pi / 2, 0.02, gammas)
    assert np.all(np.diff(eq.traction_margin) < 0)


def test_ramp_travel_to_park_helper():
    t, tp, g = 0.003, 0.020, math.radians(10.0)
    assert ramp_travel_to_park(t, tp, g) == pytest.approx((tp - t) / math.sin(g), rel=1e-15)
    gs = np.radians([5.0, 10.0, 20.0])
    np.testing.assert_allclose(ramp_travel_to_park(t, tp, gs), (tp - t) / np.sin(gs))
    # geometric meaning: at that travel the slave surface lies t_park - t (1 - cos g) from the
    # master's surface point under Q_r, measured perpendicular to the slave surface
    for gamma in gs:
        L = float(ramp_travel_to_park(t, tp, gamma))
        d, n = slave_frame(gamma)
        qf = np.array([-L, -(HR + t + HF / math.cos(gamma))])  # Xi*, on the magnet track
        surface_point = qf - HF * n
        gap = abs(_z(d, np.array([0.0, -HR]) - surface_point))
        assert gap == pytest.approx(tp - t * (1 - math.cos(gamma)), rel=1e-12)


def test_batched_solve_equals_pointwise():
    t = np.array([0.002, 0.004])[:, None]
    theta = np.radians([-90.0, -20.0, 40.0])
    eq = solve_flat(PARAMS, t, theta)
    assert eq.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            one = solve_flat(PARAMS, float(t[i, 0]), float(theta[j]))
            assert eq.slave_position[i, j] == pytest.approx(one.slave_position[()], abs=1e-11)
            assert eq.traction_margin[i, j] == pytest.approx(one.traction_margin[()], rel=1e-9)


# --------------------------------------------------------------------------- root finder


def test_illinois_vectorised_on_known_roots():
    from upsidedown.statics import illinois

    target = np.array([2.0, 3.0, 10.0, 0.5])

    def fun(x):
        return target - x**3  # decreasing, like F_eps through a stable root

    lo, hi = np.zeros(4), np.full(4, 3.0)
    root, f_root, converged, iterations = illinois(fun, lo, hi, fun(lo), fun(hi), 1e-13)
    np.testing.assert_allclose(root, np.cbrt(target), rtol=0, atol=1e-12)
    assert np.all(converged) and np.all(np.abs(f_root) < 1e-10)
    assert np.all(iterations < 60)  # superlinear, not bisection-slow


def test_no_equilibrium_point_is_reported_not_hidden():
    """A sheet too thick for the magnets on the floor: the slave falls off (named failure),
    and the master's numbers are undefined rather than made up."""
    eq = solve_flat(PARAMS, 0.06, -math.pi / 2)
    lost = Failure.NO_SLAVE_EQUILIBRIUM | Failure.SLAVE_WHEEL_LIFTED | Failure.SLAVE_SKID_LIFTED
    assert eq.failures[()] & lost and not eq.ok[()]
    if eq.failures[()] & Failure.NO_SLAVE_EQUILIBRIUM:
        assert np.isnan(eq.slave_offset_m[()]) and np.isnan(eq.traction_margin[()])


# --------------------------------------------------------------------------- failure flags


def test_flags_agree_with_the_numbers_over_a_sweep():
    """Eq. 20 and the slave's contact, flag by flag, on a grid of sheets and inclinations."""
    t = np.linspace(0.001, 0.03, 12)[:, None]
    theta = np.radians(np.linspace(-90.0, 90.0, 13))
    eq = solve_flat(PARAMS, t, theta)
    flags = eq.failures
    found = ~(flags & Failure.NO_SLAVE_EQUILIBRIUM).astype(bool)
    assert found.any() and (~found).any()  # the sweep covers both

    def has(flag):
        return (flags & flag).astype(bool)

    with np.errstate(invalid="ignore"):
        np.testing.assert_array_equal(
            has(Failure.MASTER_WHEEL_LIFTED), found & (eq.master_wheel_normal_N <= 0)
        )
        np.testing.assert_array_equal(
            has(Failure.MASTER_SKID_LIFTED), found & (eq.master_skid_normal_N <= 0)
        )
        np.testing.assert_array_equal(
            has(Failure.SLAVE_WHEEL_LIFTED), found & (eq.slave_wheel_normal_N <= 0)
        )
        np.testing.assert_array_equal(
            has(Failure.SLAVE_SKID_LIFTED), found & (eq.slave_skid_normal_N <= 0)
        )
        slip = found & (eq.master_wheel_normal_N > 0) & (eq.traction_margin <= 0)
        np.testing.assert_array_equal(has(Failure.WHEEL_SLIP), slip)
    assert has(Failure.WHEEL_SLIP).any()
    np.testing.assert_array_equal(eq.ok, flags == 0)
    # where every condition holds the margin is positive and both carts are pressed
    good = eq.ok
    assert np.all(eq.traction_margin[good] > 0)
    assert np.all(eq.slave_wheel_normal_N[good] > 0) and np.all(eq.master_skid_normal_N[good] > 0)


def test_lifted_skid_and_motor_torque_are_flagged():
    import dataclasses

    # centre of mass behind the driven wheel, magnet negligible: the master tips back
    tipping = Params.from_robot(ROBOT, magnet_moment=1e-6, master_com_x=-0.06)
    eq = solve_parked(tipping, 0.003, -math.pi / 2, 0.0)
    assert eq.master_skid_normal_N[()] < 0
    assert eq.failures[()] & Failure.MASTER_SKID_LIFTED
    # a motor too weak for the wall
    weak_motor = dataclasses.replace(PARAMS, motor_torque_limit=0.01)
    eq = solve_flat(weak_motor, 0.003, 0.0)
    assert eq.wheel_torque_Nm[()] == pytest.approx(abs(eq.wheel_traction_N[()]) * M.wheel_radius_m)
    assert eq.wheel_torque_Nm[()] > 0.01 and eq.failures[()] & Failure.MOTOR_TORQUE
    assert not solve_flat(PARAMS, 0.003, 0.0).failures[()] & Failure.MOTOR_TORQUE


# --------------------------------------------------------------------------- random designs


def _random_robot(data):
    from hypothesis import assume
    from hypothesis import strategies as st
    from pydantic import ValidationError

    f = lambda lo, hi: data.draw(st.floats(lo, hi))  # noqa: E731
    changes = {
        "master.mass_kg": f(0.05, 1.5),
        "slave.mass_kg": f(0.01, 0.3),
        "master.magnet.moment_Am2": f(0.3, 3.0),
        "slave.magnet.moment_Am2": f(0.3, 3.0),
        "master.magnet.polarization_T": None,
        "slave.magnet.polarization_T": None,
        "master.magnet.height_m": f(0.005, 0.015),
        "slave.magnet.height_m": f(0.004, 0.012),
        "master.com_x_m": f(-0.025, 0.025),
        "master.com_y_m": f(0.0, 0.03),
        "slave.com_x_m": f(-0.01, 0.01),
        "slave.com_y_m": f(0.0, 0.01),
        "master.wheel_friction": f(0.3, 1.0),
        "master.skid_friction": f(0.01, 0.3),
        "slave.wheel_friction": f(0.001, 0.1),
        "slave.skid_friction": f(0.01, 0.3),
    }
    for cart in ("master", "slave"):  # a cylinder 6.7 mm long that holds the moment at 1.3 T
        volume = changes[f"{cart}.magnet.moment_Am2"] * ROBOT.mu0 / 1.3
        changes[f"{cart}.magnet.diameter_m"] = math.sqrt(4 * volume / (math.pi * 0.0067))
    try:
        robot = ROBOT.replace(**changes)
    except (ValidationError, ValueError):
        assume(False)
    return robot


def test_balances_hold_for_random_designs_and_poses():
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(
        data=st.data(),
        where=st.sampled_from(sorted(DOWN)),
        t=st.floats(0.0005, 0.01),
        gamma=st.floats(0.0, math.radians(25.0)),
        travel=st.floats(0.0, 0.05),
        offset=st.floats(0.0, 0.05),
    )
    def check(data, where, t, gamma, travel, offset):
        robot = _random_robot(data)
        params = Params.from_robot(robot)
        gx, gy, theta = DOWN[where]
        eq = solve_flat(params, t, theta, travel, gamma)
        if not eq.failures[()] & Failure.NO_SLAVE_EQUILIBRIUM:
            assert eq.converged[()]
            check_slave_balance(eq, (), t, (gx, gy), travel, gamma, robot=robot)
            qf = np.array([eq.slave_x_m[()], eq.slave_y_m[()]])
            check_master_balance(eq, (), (gx, gy), qf, gamma, robot=robot)
        parked = solve_parked(params, t, theta, offset)
        check_slave_balance(parked, (), t, (gx, gy), parked=True, robot=robot)
        qf = np.array([parked.slave_x_m[()], parked.slave_y_m[()]])
        check_master_balance(parked, (), (gx, gy), qf, robot=robot)

    check()
