"""Impossible geometry: the core's closed-form clearances against independent computations.

The core (:mod:`upsidedown.statics.clearance`, :mod:`upsidedown.geometry`) decides whether a
configuration can exist from three distances (docs/model.md, "Impossible geometry"). Here each
formula meets a computation that shares nothing with it: densely sampled outlines, the
reference's own contact geometry (its cylinder axis found by root finding), a bounded
least-squares distance between the filled bodies, and a hand-written sheet profile.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from upsidedown import reference_geometry as ref
from upsidedown.conditions import IMPOSSIBLE_GEOMETRY, Failure
from upsidedown.design import magnet_half_size_m, prototype
from upsidedown.geometry import (
    cart_contacts,
    ramp_sheet_thickness,
    rectangle_circle_clearance,
    rectangle_gap,
)
from upsidedown.reference import contacts as reference_contacts
from upsidedown.statics import Params, solve_cylinder, solve_flat, solve_parked

ROBOT = prototype()
BODY = (0.00675, 0.00335)  # the prototype's 13.5 x 6.7 mm cylinders, halved


def test_rectangle_gap_equals_the_least_squares_distance_of_the_filled_bodies():
    rng = np.random.default_rng(11)
    overlapping = separated = 0
    for _ in range(400):
        a, b = rng.uniform(0.001, 0.01, 2), rng.uniform(0.001, 0.01, 2)
        centre, phi = rng.uniform(-0.025, 0.025, 2), rng.uniform(-math.pi, math.pi)
        core = float(rectangle_gap(tuple(a), tuple(b), centre[0], centre[1], phi))
        independent = ref.bodies_gap(tuple(a), tuple(b), centre, phi)
        if independent > 0:
            separated += 1
            assert core == pytest.approx(independent, abs=1e-12)
        else:  # a sampled boundary point of one lies inside the other
            overlapping += 1
            assert core <= 0
    assert overlapping > 40 and separated > 40  # both cases were exercised


def test_parallel_rectangles_take_the_general_formula_s_values():
    """``phi = pi`` everywhere (a flat sheet) is computed as two aligned boxes: the same values
    as the general corner-to-box formula a hair off parallel, overlapping or not."""
    rng = np.random.default_rng(5)
    a, b = rng.uniform(0.001, 0.01, (2, 500, 1)), rng.uniform(0.001, 0.01, (2, 500, 1))
    rx, ry = rng.uniform(-0.025, 0.025, (2, 500, 1))
    parallel = rectangle_gap((a[0], a[1]), (b[0], b[1]), rx, ry, np.full((500, 1), math.pi))
    general = rectangle_gap((a[0], a[1]), (b[0], b[1]), rx, ry, np.full((500, 1), math.pi + 1e-13))
    assert np.any(parallel <= 0) and np.any(parallel > 0)
    np.testing.assert_allclose(parallel, general, rtol=0, atol=1e-14)


def test_rectangle_gap_of_aligned_magnets_is_the_free_gap_across_the_sheet():
    """Coaxial, parallel bodies: (h_r - a_r) + t + (h_f - a_f), the flat sheet's free gap."""
    distance = 0.008 + 0.003 + 0.006
    gap = rectangle_gap(BODY, BODY, 0.0, -distance, math.pi)
    assert float(gap) == pytest.approx(distance - 2 * BODY[1], abs=1e-15)
    # beside each other, corner to corner, and the slave turned by 90 degrees
    corner = rectangle_gap(BODY, BODY, 0.02, -0.012, math.pi)
    assert float(corner) == pytest.approx(math.hypot(0.02 - 2 * BODY[0], 0.012 - 2 * BODY[1]))
    turned = rectangle_gap(BODY, BODY, BODY[0] + BODY[1] + 1e-3, 0.0, math.pi / 2)
    assert float(turned) == pytest.approx(1e-3, rel=1e-9)


@pytest.mark.parametrize("concave", [True, False])
@pytest.mark.parametrize("cart", ["master", "slave"])
@pytest.mark.parametrize("rho", [0.05, 0.12, 0.3, 1.5])
def test_bend_clearance_against_sampled_outline_and_reference_axis(cart, concave, rho):
    c = getattr(ROBOT, cart)
    args = (c.wheel_x_m, c.skid_x_m, c.magnet.height_m, c.wheel_radius_m, rho)
    core_axis = cart_contacts(*args, concave=concave).axis
    their_axis = reference_contacts(*args, concave=concave).axis  # brentq on the direction
    np.testing.assert_allclose(core_axis, their_axis, atol=1e-12)
    core = float(rectangle_circle_clearance(*BODY, core_axis, rho, inside=concave))
    points = ref.outline(*BODY, samples=20_000) - np.asarray(their_axis)
    distance = np.hypot(*points.T)
    sampled = rho - distance.max() if concave else distance.min() - rho
    assert core == pytest.approx(sampled, abs=1e-9)
    assert core == pytest.approx(ref.circle_clearance(BODY, their_axis, rho, concave), abs=1e-12)


def _master_convex(rho: float, half) -> float:
    m = ROBOT.master
    axis = cart_contacts(
        m.wheel_x_m, m.skid_x_m, m.magnet.height_m, m.wheel_radius_m, rho, concave=False
    ).axis
    return float(rectangle_circle_clearance(*half, axis, rho, inside=False))


def test_the_prototype_master_clears_a_convex_face_from_0_166_m_and_its_centre_from_0_096_m():
    body = brentq(lambda r: _master_convex(r, BODY), 0.05, 1.0, xtol=1e-9)
    centre = brentq(lambda r: _master_convex(r, (0.0, 0.0)), 0.05, 1.0, xtol=1e-9)
    assert body == pytest.approx(0.1665, abs=5e-4)
    assert centre == pytest.approx(0.096, abs=5e-4)
    # the sagitta by hand: the circle through the skid and tangent to the wheel rises between
    # them; at the magnet's face it must stay below -h + a (on a convex face, below the body)
    m = ROBOT.master
    axis = cart_contacts(m.wheel_x_m, m.skid_x_m, 0.008, m.wheel_radius_m, body, False).axis
    top = axis[1] + math.sqrt(body**2 - (max(abs(axis[0]) - BODY[0], 0.0)) ** 2)
    assert top == pytest.approx(-BODY[1], abs=1e-9)


def test_ramp_sheet_thickness_by_hand():
    t, L, g, length = 0.02, 0.05, math.radians(-10), 0.0964
    x = np.array([-0.2, -L, -0.01, 0.0, 0.04, 1.0])
    want = [t, t, t + 0.04 * math.tan(g), t + L * math.tan(g), t + 0.09 * math.tan(g)]
    want.append(t + length * math.tan(g))  # flat again beyond the ramp's end
    got = ramp_sheet_thickness(x, t, L, g, length)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
    for xi, gi in zip(x, got, strict=True):
        assert gi == pytest.approx(ref.ramp_thickness(xi, t, L, g, length), abs=1e-15)


def test_converging_ramp_that_runs_out_of_sheet_is_named_and_has_no_forces():
    """The issue's point: 3 mm, converging at 10 degrees, 50 mm in: the gap under the master is
    t + L tan(gamma) = -5.8 mm. Sweeping the travel, every point beyond the limit is
    `sheets_meet` (never 'works'), with NaN forces; before it the numbers are the ramp's."""
    params = Params.from_robot(ROBOT)
    gamma = math.radians(-10)
    travel = np.linspace(0.0, 0.1, 41)
    eq = solve_flat(params, 0.02, -math.pi / 2, travel, gamma)
    meet = (eq.failures & int(Failure.SHEETS_MEET)) != 0
    # the master's skid, 40 mm ahead, is the foremost point: the sheet ends under it first
    limit = 0.02 / math.tan(-gamma) - 0.04
    np.testing.assert_array_equal(meet, travel > limit)
    assert np.all(eq.failures[meet] == int(Failure.SHEETS_MEET))
    assert np.all(np.isnan(eq.traction_margin[meet]) & np.isnan(eq.magnetic_force_y_N[meet]))
    assert np.all(np.isfinite(eq.traction_margin[~meet]))
    np.testing.assert_allclose(
        eq.sheet_min_thickness_m, 0.02 + (travel + 0.04) * math.tan(gamma), atol=1e-15
    )
    crossed = solve_flat(params, 0.003, -math.pi / 2, 0.05, gamma)
    assert int(crossed.failures) == int(Failure.SHEETS_MEET)
    assert 0.003 + 0.05 * math.tan(gamma) == pytest.approx(-0.0058, abs=1e-4)


def test_a_ramp_with_an_end_keeps_its_sheet():
    """A route's ramp down ends at the thin sheet: beyond it the sheet is flat again, so the
    slave's wheel and the master's skid ahead of the end are on sheet."""
    params = Params.from_robot(ROBOT)
    gamma, thick, thin = math.radians(10), 0.02, 0.003
    length = (thick - thin) / math.tan(gamma)
    end = solve_flat(params, thick, -math.pi / 2, length, -gamma, length)
    assert float(end.sheet_min_thickness_m) == pytest.approx(thin, rel=1e-12)
    assert not int(end.failures) & IMPOSSIBLE_GEOMETRY
    endless = solve_flat(params, thick, -math.pi / 2, length, -gamma)
    assert int(endless.failures) == int(Failure.SHEETS_MEET)


def test_convex_bend_that_curves_into_the_master_magnet_is_named_per_point():
    params = Params.from_robot(ROBOT)
    rho = np.array([0.06, 0.1, 0.16, 0.17, 0.3])
    eq = solve_cylinder(params, 0.003, 0.0, rho, concave=False)
    in_sheet = (eq.failures & int(Failure.MAGNET_IN_SHEET)) != 0
    np.testing.assert_array_equal(in_sheet, rho < 0.1665)
    assert np.all(np.isnan(eq.master_wheel_normal_N[in_sheet]))
    for k, r in enumerate(rho):
        assert float(eq.sheet_clearance_m[k]) == pytest.approx(
            min(_master_convex(r, BODY), _slave_clearance(r, 0.003, concave=True)), abs=1e-15
        )


def _slave_clearance(rho: float, t: float, concave: bool) -> float:
    s = ROBOT.slave
    radius = rho - t if concave else rho + t
    axis = cart_contacts(
        s.wheel_x_m, s.skid_x_m, s.magnet.height_m, s.wheel_radius_m, radius, concave
    ).axis
    return float(rectangle_circle_clearance(*BODY, axis, radius, inside=concave))


def test_the_magnets_clearance_on_a_bend_is_the_bodies_gap_at_the_pose():
    """The free gap between the magnets is measured at the solved pose: on the default concave
    bend they are farther apart than on a flat sheet (10.3 mm)."""
    params = Params.from_robot(ROBOT)
    eq = solve_cylinder(params, 0.003, -math.pi / 2, 0.3, concave=True)
    qx, qy = float(eq.slave_x_m), float(eq.slave_y_m)
    phi = math.pi + float(eq.slave_angle_rad)
    independent = ref.bodies_gap(BODY, BODY, np.array([qx, qy]), phi)
    assert float(eq.magnet_clearance_m) == pytest.approx(independent, abs=1e-12)
    assert float(eq.magnet_clearance_m) > 0.0103 + 1e-3


def test_bare_dipoles_size_scales_with_the_moment_in_a_batch():
    """A bare dipole's body is the cube that holds its moment at 1.3 T; a moment sweep scales
    it as moment^(1/3), and the clearances follow."""
    bare = ROBOT.replace(**{f"{c}.magnet.{k}": None for c in ("master", "slave")
                            for k in ("length_m", "diameter_m")})  # fmt: skip
    moments = np.array([0.5, 1.0, 2.0])
    params = Params.from_robot(bare, magnet_moment=moments)
    half_w, half_l = magnet_half_size_m(bare.master.magnet, bare.mu0, moments)
    np.testing.assert_allclose(half_l, (moments * bare.mu0 / 1.3) ** (1 / 3) / 2, rtol=1e-15)
    np.testing.assert_allclose(half_w, half_l, rtol=0)
    eq = solve_parked(params, 0.003, -math.pi / 2, 0.0)
    np.testing.assert_allclose(eq.magnet_clearance_m, 0.008 + 0.003 + 0.006 - 2 * half_l)
    np.testing.assert_allclose(eq.sheet_clearance_m, 0.006 - half_l)
