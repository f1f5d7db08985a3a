"""Frames and poses on flat sheets (Eq. 4-7, MODEL.md signs), against hand computations."""

import math

import numpy as np
import pytest

from upsidedown.geometry import cart_contacts, gravity_direction, planar_slave_pose, rotate

HR, HF, T = 0.008, 0.006, 0.003


def test_flat_contacts_in_own_frame():
    c = cart_contacts(-0.04, 0.04, HR, 0.016)
    assert c.wheel == (pytest.approx(-0.04), pytest.approx(-HR))
    assert c.skid == (pytest.approx(0.04), pytest.approx(-HR))
    for normal in (c.wheel_normal, c.skid_normal):
        assert tuple(map(float, normal)) == (0.0, 1.0)  # from the sheet into the cart
    for tangent in (c.wheel_tangent, c.skid_tangent):
        assert tuple(map(float, tangent)) == (1.0, 0.0)  # along the cart's own +x
    assert c.axis is None


def test_flat_contacts_broadcast():
    c = cart_contacts(np.array([-0.04, -0.03]), 0.04, np.array([[0.008], [0.01]]), 0.016)
    assert np.shape(c.wheel[0]) == (2, 2)
    np.testing.assert_array_equal(c.wheel[1], -np.array([[0.008, 0.008], [0.01, 0.01]]))


@pytest.mark.parametrize(
    "theta, down",
    [
        (-math.pi / 2, (0.0, -1.0)),  # floor: straight into the sheet
        (-math.pi / 4, (-math.sqrt(0.5), -math.sqrt(0.5))),  # 45 deg incline, climbing
        (0.0, (-1.0, 0.0)),  # wall: straight back along the travel
        (math.pi / 4, (-math.sqrt(0.5), math.sqrt(0.5))),  # overhang
        (math.pi / 2, (0.0, 1.0)),  # ceiling: away from the sheet
    ],
)
def test_gravity_direction_floor_wall_ceiling(theta, down):
    gx, gy = gravity_direction(theta)
    assert float(gx) == pytest.approx(down[0], abs=1e-15)
    assert float(gy) == pytest.approx(down[1], abs=1e-15)


def test_gravity_direction_turns_with_the_path():
    theta = np.linspace(-math.pi / 2, math.pi / 2, 7)
    gx, gy = gravity_direction(theta)
    np.testing.assert_allclose(np.hypot(gx, gy), 1.0)
    # climbing (theta < pi/2) gravity always pulls back along the travel direction
    assert np.all(gx[1:-1] < 0)
    # the component across the sheet goes from "into the sheet" (floor) to "away" (ceiling)
    assert np.all(np.diff(gy) > 0)


def test_rotate_counter_clockwise():
    x, y = rotate(1.0, 0.0, math.pi / 2)
    assert (float(x), float(y)) == (pytest.approx(0.0, abs=1e-16), pytest.approx(1.0))
    x, y = rotate(0.3, -0.2, math.pi)
    assert (float(x), float(y)) == (pytest.approx(-0.3), pytest.approx(0.2))


def test_slave_pose_flat_is_under_the_master_turned_by_pi():
    qx, qy, phi = planar_slave_pose(0.0, T, HR, HF)
    assert float(qx) == 0.0
    assert float(qy) == pytest.approx(-(HR + T + HF))  # magnet beyond the sheet, Eq. 4 fixed
    assert float(phi) == pytest.approx(math.pi)
    # s is simply the horizontal misalignment when L = 0 and gamma = 0
    qx, qy, _ = planar_slave_pose(np.array([-0.002, 0.005]), T, HR, HF)
    np.testing.assert_allclose(qx, [-0.002, 0.005])
    np.testing.assert_allclose(qy, -(HR + T + HF))


def test_slave_frame_axes_flat():
    """Turned by pi: the slave's y' points from the sheet into the slave (down, -y)."""
    *_, phi = planar_slave_pose(0.0, T, HR, HF)
    yx, yy = rotate(0.0, 1.0, phi)
    assert (float(yx), float(yy)) == (pytest.approx(0.0, abs=1e-15), pytest.approx(-1.0))
    # its contacts (x', -h_f) land on the slave surface y = -(h_r + t)
    for x_own in (-0.02, 0.02):
        px, py = rotate(x_own, -HF, phi)
        assert float(py) + float(planar_slave_pose(0.0, T, HR, HF)[1]) == pytest.approx(-(HR + T))
        assert float(px) == pytest.approx(-x_own)


@pytest.mark.parametrize("gamma_deg", [5.0, 10.0, 30.0])
def test_slave_pose_on_ramp_hand_computed(gamma_deg):
    g = math.radians(gamma_deg)
    L, s = 0.04, 0.013
    qx, qy, phi = planar_slave_pose(s, T, HR, HF, L, g)
    # Xi* = Q_r + (-L, -(h_r + t + h_f / cos g)); Q_f = Xi* + s (cos g, -sin g)
    assert float(qx) == pytest.approx(-L + s * math.cos(g), rel=1e-14)
    assert float(qy) == pytest.approx(-(HR + T + HF / math.cos(g)) - s * math.sin(g), rel=1e-14)
    assert float(phi) == pytest.approx(math.pi - g, rel=1e-14)


@pytest.mark.parametrize("gamma_deg", [0.0, 7.0, 20.0])
def test_slave_track_direction_and_surface(gamma_deg):
    """The slave moves along (cos g, -sin g); its y' is the slave-surface normal, and its
    contacts lie on the slave surface through (-L, -(h_r + t)) with that direction."""
    g = math.radians(gamma_deg)
    L = 0.05
    s = np.array([0.0, 0.02, 0.06])
    qx, qy, phi = planar_slave_pose(s, T, HR, HF, L, g)
    step = np.array([qx[2] - qx[0], qy[2] - qy[0]]) / (s[2] - s[0])
    np.testing.assert_allclose(step, [math.cos(g), -math.sin(g)], atol=1e-14)
    # slave x' is opposite to the track direction (turned by pi - g), y' normal to it
    xx, xy = rotate(1.0, 0.0, phi[0])
    yx, yy = rotate(0.0, 1.0, phi[0])
    np.testing.assert_allclose([xx, xy], [-math.cos(g), math.sin(g)], atol=1e-15)
    np.testing.assert_allclose([yx, yy], [-math.sin(g), -math.cos(g)], atol=1e-15)
    # contacts on the slave surface line, on the far side of the sheet from the master
    for x_own in (-0.02, 0.02):
        px, py = rotate(x_own, -HF, phi)
        px, py = qx + px, qy + py
        surface_y = -(HR + T) - (px + L) * math.tan(g)
        np.testing.assert_allclose(py, surface_y, atol=1e-15)
    # the gap under the master (x = 0) grows with the travel for g > 0
    gaps = [T + travel * math.tan(g) for travel in (0.0, 0.05)]
    _, qy0, _ = planar_slave_pose(0.0, T, HR, HF, 0.0, g)
    _, qy1, _ = planar_slave_pose(0.05 / math.cos(g), T, HR, HF, 0.05, g)
    assert -float(qy0) - HR - HF / math.cos(g) == pytest.approx(gaps[0])
    assert -float(qy1) - HR - HF / math.cos(g) == pytest.approx(gaps[1])


def test_slave_under_master_at_s_L_over_cos_gamma():
    g = math.radians(12.0)
    L = 0.03
    qx, _, _ = planar_slave_pose(L / math.cos(g), T, HR, HF, L, g)
    assert float(qx) == pytest.approx(0.0, abs=1e-16)
