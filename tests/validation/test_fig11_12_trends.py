"""Trends of the paper's Figures 11-13 on the curved sheet (Section 4), model side.

* Fig. 11: traction margin and contact forces vs sheet thickness ``t`` along the bend:
  thicker sheet -> magnets farther apart -> lower contact forces and margin.
* Fig. 12: vs bend radius ``rho``: smaller ``rho`` -> magnets farther apart (the master has
  the larger footprint) -> weaker magnetic force and lower margin; the effect fades as
  ``rho`` grows, towards the flat sheet.
* Fig. 13 vs Fig. 11: contact forces on the ceiling are lower than on a vertical wall at the
  same ``t``.
"""

from __future__ import annotations

import numpy as np

from upsidedown.analysis import climb_profile
from upsidedown.design import prototype
from upsidedown.statics import Params, solve_cylinder, solve_flat

ROBOT = prototype()
PARAMS = Params.from_robot(ROBOT)
THETA = np.radians(np.linspace(-90.0, 90.0, 37))
RHO = np.geomspace(0.1, 3.2, 6)  # doubling radii, m


def _margin(eq):
    """Traction margin with a lifted wheel (NaN) counted as the worst possible."""
    return np.where(np.isnan(eq.traction_margin), -np.inf, eq.traction_margin)


def test_fig11_thicker_sheet_lowers_contact_forces_and_margin():
    t = np.linspace(0.001, 0.006, 11)[:, None]
    eq = solve_cylinder(PARAMS, t, THETA, 0.3)
    assert np.all(np.diff(eq.master_wheel_normal_N, axis=0) < 0)
    assert np.all(np.diff(eq.master_skid_normal_N, axis=0) < 0)
    assert np.all(np.diff(eq.slave_wheel_normal_N, axis=0) < 0)
    # the margin falls with t wherever traction is needed (not on the floor itself, where
    # the wheel only drags the slave along and T_mu is near 1 for every t)
    climbing = np.degrees(THETA) > -89.0
    assert np.all(np.diff(_margin(eq), axis=0)[:, climbing] < 0)


def test_fig12_smaller_radius_puts_the_magnets_farther_apart():
    eq = solve_cylinder(PARAMS, 0.003, THETA, RHO[:, None])
    distance = np.hypot(eq.slave_x_m, eq.slave_y_m)
    flat = solve_flat(PARAMS, 0.003, THETA)
    flat_distance = np.hypot(flat.slave_x_m, flat.slave_y_m)
    assert np.all(np.diff(distance, axis=0) < 0)
    assert np.all(distance > flat_distance)
    force = np.hypot(eq.magnetic_force_x_N, eq.magnetic_force_y_N)
    assert np.all(np.diff(force, axis=0) > 0)


def test_fig12_smaller_radius_lowers_the_margin_on_the_way_up():
    """From the wall to the ceiling, where traction matters, T_mu grows with rho."""
    eq = solve_cylinder(PARAMS, 0.003, THETA, RHO[:, None])
    upper = np.degrees(THETA) > 1.0
    assert np.all(np.diff(_margin(eq), axis=0)[:, upper] > 0)
    worst = climb_profile(ROBOT, rho=RHO, t=0.003).worst_margin
    assert np.all(np.diff(worst) > 0)


def test_fig12_effect_of_radius_fades_as_it_grows():
    """Each doubling of rho changes the margin less; the gap to the flat sheet shrinks ~1/rho."""
    worst = climb_profile(ROBOT, rho=RHO[1:], t=0.003).worst_margin  # rho = 0.1 lifts a wheel
    steps = np.diff(worst)
    assert np.all(steps > 0)
    assert np.all(np.diff(steps) < 0)
    flat = solve_flat(PARAMS, 0.003, THETA)
    big = solve_cylinder(PARAMS, 0.003, THETA, np.array([1.6, 3.2, 6.4])[:, None])
    gap = np.max(np.abs(big.master_wheel_normal_N - flat.master_wheel_normal_N), axis=1)
    np.testing.assert_allclose(gap[:-1] / gap[1:], 2.0, rtol=0.1)


def test_fig13_ceiling_contact_forces_lower_than_on_the_wall():
    """Section 4: at the same t, contact forces on the ceiling are below those on the wall."""
    t = np.linspace(0.001, 0.006, 6)[:, None]
    for eq in (
        solve_flat(PARAMS, t, np.radians([0.0, 90.0])),
        solve_cylinder(PARAMS, t, np.radians([0.0, 90.0]), 0.3),
    ):
        for force in (eq.master_wheel_normal_N, eq.master_skid_normal_N):
            wall, ceiling = force[:, 0], force[:, 1]
            assert np.all(ceiling < wall)


def test_fig13_heavier_master_lower_ceiling_margin():
    masses = np.array([0.2, 0.4, 0.6])[:, None]
    params = Params.from_robot(ROBOT, master_mass=masses)
    eq = solve_flat(params, np.array([0.002, 0.003]), np.pi / 2)
    assert np.all(np.diff(_margin(eq), axis=0) < 0)
