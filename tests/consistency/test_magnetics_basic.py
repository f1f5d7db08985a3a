"""Point-dipole magnetics against independent truths (Eq. 1-3)."""

import numpy as np
import pytest

from upsidedown.magnetics import (
    MU0,
    dipole_energy,
    dipole_field,
    dipole_force,
    dipole_torque,
    planar_dipole_interaction,
)

rng = np.random.default_rng(1)


def random_config(n=50):
    ms = rng.normal(size=(n, 3))
    mt = rng.normal(size=(n, 3))
    r = rng.normal(size=(n, 3)) * 0.02
    r += 0.01 * r / np.linalg.norm(r, axis=-1, keepdims=True)
    return ms, mt, r


def test_force_is_minus_energy_gradient():
    ms, mt, r = random_config()
    h = 1e-7
    grad = np.zeros_like(r)
    for k in range(3):
        dr = np.zeros(3)
        dr[k] = h
        grad[:, k] = (dipole_energy(ms, mt, r + dr) - dipole_energy(ms, mt, r - dr)) / (2 * h)
    np.testing.assert_allclose(dipole_force(ms, mt, r), -grad, rtol=1e-6, atol=1e-9)


def test_third_law_and_angular_momentum_balance():
    ms, mt, r = random_config()
    f_t = dipole_force(ms, mt, r)
    f_s = dipole_force(mt, ms, -r)
    np.testing.assert_allclose(f_s, -f_t, rtol=1e-10, atol=1e-12)
    tau_t = dipole_torque(ms, mt, r)
    tau_s = dipole_torque(mt, ms, -r)
    np.testing.assert_allclose(tau_t + tau_s + np.cross(r, f_t), 0, atol=1e-10)


def test_coaxial_closed_form():
    d = np.array([0.01, 0.017, 0.05])
    m = np.array([0.0, 0.0, 0.995])
    r = np.stack([np.zeros(3), np.zeros(3), d], axis=-1)
    f = dipole_force(m, m, r)
    np.testing.assert_allclose(f[:, 2], -3 * MU0 * 0.995**2 / (2 * np.pi * d**4), rtol=1e-12)
    np.testing.assert_allclose(f[:, :2], 0, atol=1e-15)


def test_torque_is_minus_energy_derivative_of_rotation():
    ms, mt, r = random_config(20)
    axis = np.array([0.0, 0.0, 1.0])
    h = 1e-6

    def rot(v, a):
        c, s = np.cos(a), np.sin(a)
        return np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], v[:, 2]], -1)

    d_u = (dipole_energy(ms, rot(mt, h), r) - dipole_energy(ms, rot(mt, -h), r)) / (2 * h)
    np.testing.assert_allclose(dipole_torque(ms, mt, r) @ axis, -d_u, rtol=1e-6, atol=1e-10)


def test_field_on_axis_closed_form():
    b = dipole_field([0, 0, 1.0], [0, 0, 0.02])
    np.testing.assert_allclose(b, [0, 0, MU0 * 2 / (4 * np.pi * 0.02**3)], rtol=1e-12)


def test_planar_matches_3d():
    n = 40
    s = rng.normal(size=(n, 2))
    t = rng.normal(size=(n, 2))
    r = rng.normal(size=(n, 2)) * 0.02
    fx, fy, tau_t, tau_s = planar_dipole_interaction(s.T, t.T, r[:, 0], r[:, 1])
    pad = lambda a: np.concatenate([a, np.zeros((n, 1))], axis=1)  # noqa: E731
    f3 = dipole_force(pad(s), pad(t), pad(r))
    np.testing.assert_allclose(np.stack([fx, fy], -1), f3[:, :2], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(tau_t, dipole_torque(pad(s), pad(t), pad(r))[:, 2], rtol=1e-10)
    np.testing.assert_allclose(tau_s, dipole_torque(pad(t), pad(s), -pad(r))[:, 2], rtol=1e-10)


def test_bad_shape_is_a_clear_error():
    with pytest.raises(ValueError, match="last axis of length 3"):
        dipole_field([1.0, 0.0], [0.0, 0.01])
