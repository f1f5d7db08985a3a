"""Two independent solvers agree: the batched core (statics) and the scalar reference.

The reference (:mod:`upsidedown.reference`) solves one point at a time: its own contact
geometry (the cylinder by root finding, not circle intersection), the 5x5 and 4x4 systems
with ``np.linalg.solve``, the 3-D dipole functions and ``brentq`` on a fine scan. Random valid
designs and poses on flat sheets, ramps, in parking and on both faces of a bend must give the
same failures and the same forces to the solvers' tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from upsidedown.conditions import IMPOSSIBLE_GEOMETRY
from upsidedown.design import prototype
from upsidedown.magnetics import MU0
from upsidedown.reference import reference_point
from upsidedown.statics import Params, solve_cylinder, solve_flat, solve_parked

N_DESIGNS = 5
N_POSES = 4
SCAN = 201  # reference scan points (the core brackets on 25)

FORCES = (
    "slave_wheel_normal_N",
    "slave_skid_normal_N",
    "slave_wheel_friction_N",
    "slave_skid_friction_N",
    "magnetic_force_x_N",
    "magnetic_force_y_N",
    "master_wheel_normal_N",
    "master_skid_normal_N",
    "master_skid_friction_N",
    "wheel_traction_N",
)
TORQUES = ("magnetic_torque_master_Nm", "wheel_torque_Nm")
CLEARANCES = ("magnet_clearance_m", "sheet_clearance_m", "sheet_min_thickness_m")


def random_design(rng: np.random.Generator):
    """A valid design around the prototype: geometry, masses, magnets, frictions all drawn."""
    u = rng.uniform
    slave_flip = 1.0 if rng.random() < 0.7 else -1.0  # sometimes the slave's wheel leads
    changes = {
        "master.mass_kg": u(0.1, 0.6),
        "master.magnet.moment_Am2": u(0.5, 2.0),
        "master.magnet.height_m": u(0.006, 0.014),
        "master.wheel_x_m": u(-0.06, -0.03),
        "master.skid_x_m": u(0.03, 0.06),
        "master.wheel_radius_m": u(0.008, 0.02),
        "master.com_x_m": u(-0.02, 0.02),
        "master.com_y_m": u(0.0, 0.03),
        "master.wheel_friction": u(0.4, 1.0),
        "master.skid_friction": u(0.02, 0.2),
        "slave.mass_kg": u(0.02, 0.1),
        "slave.magnet.moment_Am2": u(0.5, 2.0),
        "slave.magnet.height_m": u(0.004, 0.01),
        "slave.wheel_x_m": slave_flip * u(-0.03, -0.015),
        "slave.skid_x_m": slave_flip * u(0.015, 0.03),
        "slave.wheel_radius_m": u(0.004, 0.01),
        "slave.com_x_m": u(-0.005, 0.005),
        "slave.com_y_m": u(0.0, 0.008),
        "slave.wheel_friction": u(0.0, 0.05),
        "slave.skid_friction": u(0.02, 0.2),
    }
    # the recorded cylinders hold the drawn moment at 1.3 T (6.7 mm long, as wide as needed):
    # a magnet stronger than its size can hold counts as the larger cube that can, which would
    # reach into the sheet (the dipole's forces do not depend on the size; the clearances do)
    for cart in ("master", "slave"):
        volume = changes[f"{cart}.magnet.moment_Am2"] * MU0 / 1.3
        changes[f"{cart}.magnet.diameter_m"] = math.sqrt(4 * volume / (math.pi * 0.0067))
    # the design's own bend, which the tests do not use (they give rho), clears those magnets
    return prototype().replace(**changes, **{"sheet.bend_radius_m": 2.0})


def designs(seed: int):
    rng = np.random.default_rng(seed)
    return [(random_design(rng), np.random.default_rng(seed * 100 + k)) for k in range(N_DESIGNS)]


def compare(eq, index, ref, length_per_q: float = 1.0) -> None:
    """Core point ``index`` of ``eq`` against one reference point."""
    assert int(eq.failures[index]) == ref.failures
    for key in CLEARANCES:  # the closed forms against sampled outlines and minimisation
        got, want = float(getattr(eq, key)[index]), getattr(ref, key)
        if want > 0 or key != "magnet_clearance_m":  # overlap depths are defined differently
            assert got == pytest.approx(want, abs=1e-9), key
        else:
            assert got <= 0, key
    if ref.failures & IMPOSSIBLE_GEOMETRY:  # a configuration that cannot exist has no forces
        for key in FORCES + TORQUES + ("traction_margin", "slave_virtual_force_N"):
            assert np.isnan(getattr(eq, key)[index]) and np.isnan(getattr(ref, key)), key
        return
    if np.isnan(ref.slave_position):
        assert np.isnan(eq.slave_position[index])
        return
    scale = math.hypot(ref.magnetic_force_x_N, ref.magnetic_force_y_N)  # N
    for key in FORCES:
        got, want = float(getattr(eq, key)[index]), getattr(ref, key)
        assert abs(got - want) <= 1e-9 * (abs(want) + scale), key
    for key in TORQUES:
        got, want = float(getattr(eq, key)[index]), getattr(ref, key)
        assert abs(got - want) <= 1e-9 * (abs(want) + scale * 0.02), key
    assert float(eq.slave_position[index]) == pytest.approx(
        ref.slave_position, abs=1e-11 / length_per_q
    )
    assert float(eq.slave_offset_m[index]) == pytest.approx(ref.slave_offset_m, abs=1e-11)
    want = ref.traction_margin
    if np.isnan(want):
        assert np.isnan(eq.traction_margin[index])
    else:
        assert float(eq.traction_margin[index]) == pytest.approx(want, rel=1e-9, abs=1e-9)


def test_flat_sheets_any_inclination():
    for robot, rng in designs(1):
        t = rng.uniform(0.001, 0.008, N_POSES)
        theta = rng.uniform(-math.pi / 2, math.pi / 2, N_POSES)
        eq = solve_flat(Params.from_robot(robot), t, theta)
        for k in range(N_POSES):
            compare(eq, k, reference_point(robot, "flat", t[k], theta[k], scan_points=SCAN))


def test_ramps():
    for robot, rng in designs(2):
        t = rng.uniform(0.001, 0.005, N_POSES)
        theta = rng.uniform(-math.pi / 2, math.pi / 2, N_POSES)
        travel = rng.uniform(0.0, 0.04, N_POSES)
        gamma = rng.uniform(0.02, 0.3, N_POSES)
        eq = solve_flat(Params.from_robot(robot), t, theta, travel, gamma)
        for k in range(N_POSES):
            ref = reference_point(
                robot, "flat", t[k], theta[k], travel[k], gamma[k], scan_points=SCAN
            )
            compare(eq, k, ref)


def test_parking():
    lifted = 0  # parked slaves pressed by the slot's far wall: Coulomb's mu |N| (Eq. 9)
    for robot, rng in designs(3):
        t = rng.uniform(0.008, 0.03, N_POSES)
        theta = rng.uniform(-math.pi / 2, math.pi / 2, N_POSES)
        offset = rng.uniform(0.0, 0.06, N_POSES)
        eq = solve_parked(Params.from_robot(robot), t, theta, offset)
        for k in range(N_POSES):
            ref = reference_point(robot, "flat", t[k], theta[k], park_offset=offset[k])
            compare(eq, k, ref)
            assert float(eq.slave_virtual_force_N[k]) == pytest.approx(
                ref.slave_virtual_force_N, rel=1e-9, abs=1e-12
            )
            lifted += min(ref.slave_wheel_normal_N, ref.slave_skid_normal_N) < 0
    assert lifted >= 5  # the comparison covers the law where it differs from mu N


@pytest.mark.parametrize("concave", [True, False])
def test_cylinders(concave):
    for robot, rng in designs(4 if concave else 5):
        t = rng.uniform(0.001, 0.006, N_POSES)
        theta = rng.uniform(-math.pi / 2, math.pi / 2, N_POSES)
        rho = rng.uniform(0.12, 1.0, N_POSES)
        eq = solve_cylinder(Params.from_robot(robot), t, theta, rho, concave=concave)
        for k in range(N_POSES):
            ref = reference_point(
                robot,
                "cylinder",
                t[k],
                theta[k],
                radius=rho[k],
                concave=concave,
                scan_points=SCAN,
            )
            compare(eq, k, ref, length_per_q=rho[k])  # alpha in rad: arm about rho


def test_overrides_match_design_changes():
    """Batched overrides (master_mass, magnet_moment arrays) equal designs with those values."""
    robot = prototype()
    masses = np.array([0.2, 0.5, 1.0])
    moments = np.array([0.6, 1.0, 1.8])
    eq = solve_flat(Params.from_robot(robot, master_mass=masses, magnet_moment=moments), 0.003, 0.3)
    for k in range(3):
        ref = reference_point(
            robot, "flat", 0.003, 0.3, master_mass=masses[k], magnet_moment=moments[k]
        )
        compare(eq, k, ref)


def test_reference_finds_the_prototype_floor_equilibrium_by_hand():
    """An independent hand check of the reference itself: on the floor with the prototype,
    the slave lags a little behind (its friction), the master carries weight plus pull."""
    robot = prototype()
    ref = reference_point(robot, "flat", 0.003, -math.pi / 2)
    assert ref.failures == 0
    assert -1e-3 < ref.slave_offset_m < 0
    # vertical balance of the master: wheel + skid normals = weight + magnetic pull
    weight = robot.master.mass_kg * robot.gravity_m_s2
    assert ref.master_wheel_normal_N + ref.master_skid_normal_N == pytest.approx(
        weight - ref.magnetic_force_y_N, rel=1e-12
    )
    # coaxial-dipole closed form bounds the pull: nearly aligned, distance h_r + t + h_f
    d = robot.master.magnet.height_m + 0.003 + robot.slave.magnet.height_m
    coaxial = 3 * robot.mu0 * 0.995**2 / (2 * math.pi * d**4)
    assert -ref.magnetic_force_y_N == pytest.approx(coaxial, rel=1e-3)


def test_marginal_equilibrium_between_grid_points_is_found():
    """Regression: F_eps_f rises above zero only on a hump narrower than the core's bracketing
    grid (the slave about to be left behind). The grid alone reported no equilibrium; the
    reference's fine scan finds one, and so must the core."""
    from upsidedown.statics import Balances, flat_track
    from upsidedown.statics.roots import find_equilibrium

    robot, rng = designs(1)[0]
    t = rng.uniform(0.001, 0.008, N_POSES)[2]
    theta = rng.uniform(-math.pi / 2, math.pi / 2, N_POSES)[2]
    params = Params.from_robot(robot)
    solver = Balances(params, flat_track(params, t, 0.0, 0.0), theta)
    tr = solver.track
    grid = tr.aligned + tr.half_window * np.linspace(-1.0, 1.0, 25)
    assert np.all(solver.virtual_force(grid) < 0)  # invisible on the grid
    q, found, converged, _ = find_equilibrium(solver)
    assert found and converged
    ref = reference_point(robot, "flat", t, theta)
    assert ref.failures != 0 and not ref.failures & 1  # an equilibrium exists (master fails)
    compare(solve_flat(params, t, theta), (), ref)


class _OpaqueDipoles:
    """The point-dipole model behind an unknown type: forces the core's generic evaluation
    path (the one finite magnets take) instead of its flattened dipole kernel."""

    def __init__(self, model):
        self.model = model

    def interaction(self, rx, ry, phi):
        return self.model.interaction(rx, ry, phi)


@pytest.mark.parametrize("surface", ["flat", "cylinder"])
def test_generic_model_path_equals_dipole_kernel(surface):
    rng = np.random.default_rng(7)
    params = Params.from_robot(prototype(), master_mass=rng.uniform(0.1, 1.0, (30, 1)))
    opaque = params.with_magnetic_model(_OpaqueDipoles(params.magnets()))
    t = rng.uniform(0.001, 0.008, 12)
    theta = rng.uniform(-math.pi / 2, math.pi / 2, 12)
    if surface == "flat":
        fast, slow = (solve_flat(p, t, theta) for p in (params, opaque))
    else:
        fast, slow = (solve_cylinder(p, t, theta, 0.3) for p in (params, opaque))
    np.testing.assert_array_equal(fast.failures, slow.failures)
    np.testing.assert_array_equal(fast.iterations, slow.iterations)
    for key in FORCES + TORQUES + ("slave_offset_m", "traction_margin"):
        np.testing.assert_allclose(
            getattr(fast, key), getattr(slow, key), rtol=1e-9, atol=1e-12, err_msg=key
        )
