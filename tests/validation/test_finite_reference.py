"""Finite magnets (Magpylib) against an independent reference: the magnetic-charge model.

A uniformly magnetised cylinder with axis z is equivalent (for the field outside it and the
force on it) to two uniformly charged discs on its end faces, surface density ``sigma = +-M``.
The interaction energy of two coaxial-parallel charged discs of radii ``a``, ``b`` at axial
distance ``z`` and lateral offset ``delta`` follows from the Hankel representation of
``1/|r|`` and Graf's addition theorem (``J0`` averaged over a disc is ``2 J1(kb)/(kb)``)::

    U(z, delta) = mu0 s1 s2 pi a b  int_0^inf J0(k delta) J1(k a) J1(k b) e^{-k z} dk / k^2

so the axial and lateral forces ``-dU/dz`` and ``-dU/ddelta`` are single integrals, computed
here with scipy quadrature. Summing the four face pairs gives the force between the magnets,
with no Magpylib involved. (The limit ``z -> 0``, ``a = b`` gives the pressure ``mu0 s^2 / 2``
of two charge sheets; checked below.)

The same tests record what docs/howto/finite-magnets.md computes: how much the point dipole
over-estimates the pull of the prototype's magnets, and that it gets the sign of the normal force
wrong for a 10 mm x 5 mm pair at 1 mm gap and 5 mm lateral offset.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import j0, j1

from upsidedown.magnetics import MU0, DipoleModel
from upsidedown.magnetics.finite import MagnetBody, direct_forces

pytestmark = pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")

PROTOTYPE = MagnetBody.cylinder(0.0135, 0.0067, 0.995)


def _disc_integrals(a, b, z, delta):
    """(int J0 J1 J1 e^-kz / k, int J1(k delta) J1 J1 e^-kz / k) over k in (0, inf)."""
    kmax = 60.0 / z  # e^-60: the rest of the integrand is below double precision

    def axial(k):
        return j0(k * delta) * j1(k * a) * j1(k * b) * math.exp(-k * z) / k

    def lateral(k):
        return j1(k * delta) * j1(k * a) * j1(k * b) * math.exp(-k * z) / k

    opts = dict(limit=4000, epsabs=0.0, epsrel=1e-10)
    return quad(axial, 0.0, kmax, **opts)[0], quad(lateral, 0.0, kmax, **opts)[0]


def charge_model_force(lower: MagnetBody, upper: MagnetBody, gap, delta):
    """Force (lateral, axial) on ``upper`` from ``lower``, N; both magnetised along +z.

    ``upper`` sits ``gap`` beyond ``lower``'s top face, its axis offset by ``delta`` (m).
    """
    a, b = lower.width_m / 2, upper.width_m / 2
    s1, s2 = lower.magnetization_A_m, upper.magnetization_A_m
    l1, l2 = lower.length_m, upper.length_m
    pref = MU0 * s1 * s2 * math.pi * a * b
    # face pairs: (distance, sign of the charge product); the upper's bottom face is -s2
    pairs = [(gap, -1.0), (gap + l2, 1.0), (gap + l1, 1.0), (gap + l1 + l2, -1.0)]
    f_axial = f_lateral = 0.0
    for z, sign in pairs:
        i_ax, i_lat = _disc_integrals(a, b, z, delta)
        # a like-charge pair (sign +) repels: +z on the upper, away along +delta
        f_axial += sign * pref * i_ax
        f_lateral += sign * pref * i_lat
    return f_lateral, f_axial


def magpylib_force(lower, upper, gap, delta, mesh_level):
    """The same configuration in the project's frames: the slave below the master.

    Both moments point along -y (into the sheet from the master), so "beyond the top face
    along the moment" is ``-y``: the slave at ``ry = -(gap + (l1 + l2)/2)``, ``rx = delta``.
    Returns (lateral, axial) in the reference's orientation.
    """
    ry = -(gap + (lower.length_m + upper.length_m) / 2)
    p = direct_forces(lower, upper, delta, ry, math.pi, mesh_level=mesh_level)
    return float(p.slave_force_x), -float(p.slave_force_y)


def test_charge_sheet_limit_of_the_reference():
    """Two touching equal discs: the pressure of two charge sheets, mu0 sigma^2 / 2."""
    a = 0.01
    i_ax, _ = _disc_integrals(a, a, 1e-6, 0.0)
    assert i_ax == pytest.approx(0.5, rel=2e-3)  # int J1^2/k = 1/2


@pytest.mark.parametrize("gap_mm", [1.0, 5.0, 10.0, 20.0])
def test_coaxial_prototype_cylinders(gap_mm):
    gap = gap_mm * 1e-3
    _, ref = charge_model_force(PROTOTYPE, PROTOTYPE, gap, 0.0)
    lateral, axial = magpylib_force(PROTOTYPE, PROTOTYPE, gap, 0.0, mesh_level=8)
    assert ref < 0  # attraction
    assert axial == pytest.approx(ref, rel=3e-3)
    assert abs(lateral) < 1e-9 * abs(ref)


def test_point_dipole_overestimates_the_prototype_pull():
    """Dipole / finite ~ 4x at 1 mm, 2.4x at 5 mm, 1.6x at 10 mm, 1.2x at 20 mm (the finite-magnet
    guide computes the same ratios with Magpylib)."""
    dip = DipoleModel(PROTOTYPE.moment_Am2, PROTOTYPE.moment_Am2)
    ratios = []
    for gap in (1e-3, 5e-3, 10e-3, 20e-3, 100e-3, 300e-3):
        _, ref = charge_model_force(PROTOTYPE, PROTOTYPE, gap, 0.0)
        d = gap + PROTOTYPE.length_m
        _, fy, _, _ = dip.interaction(0.0, -d, math.pi)
        ratios.append(float(fy) / -ref)
    ratios = np.array(ratios)
    assert np.all(np.diff(ratios) < 0)  # the error shrinks with distance
    np.testing.assert_allclose(ratios[:4], [4.35, 2.40, 1.64, 1.23], rtol=0.02)
    # the octupole correction fades as (size / distance)^2: 1.3 % at 0.1 m, 0.2 % at 0.3 m
    assert 1.005 < ratios[-2] < 1.03
    assert ratios[-1] == pytest.approx(1.0, abs=3e-3)


@pytest.mark.parametrize(
    ("gap_mm", "offset_mm"), [(1.0, 5.0), (7.0, 5.0), (3.0, 12.0), (10.0, 15.0), (8.0, 25.0)]
)
def test_offset_prototype_cylinders(gap_mm, offset_mm):
    gap, delta = gap_mm * 1e-3, offset_mm * 1e-3
    ref = np.array(charge_model_force(PROTOTYPE, PROTOTYPE, gap, delta))
    got = np.array(magpylib_force(PROTOTYPE, PROTOTYPE, gap, delta, mesh_level=8))
    # relative to the size of the force: a component may pass through zero
    assert np.linalg.norm(got - ref) <= 5e-3 * np.linalg.norm(ref)


def test_dipole_gets_the_normal_force_sign_wrong_for_small_magnets():
    """10 mm x 5 mm cylinders, 1 mm gap, 5 mm lateral offset."""
    small = MagnetBody.cylinder(0.010, 0.005, 0.5)
    gap, delta = 1e-3, 5e-3
    _, ref_axial = charge_model_force(small, small, gap, delta)
    _, got_axial = magpylib_force(small, small, gap, delta, mesh_level=8)
    d = gap + small.length_m
    _, fy, _, _ = DipoleModel(0.5, 0.5).interaction(delta, -d, math.pi)
    dipole_axial = -float(fy)
    assert dipole_axial > 0  # the dipoles repel (weakly)...
    assert ref_axial < 0  # ...the real magnets attract, and strongly
    assert -ref_axial > 10 * dipole_axial
    assert got_axial == pytest.approx(ref_axial, rel=0.02)


def test_block_far_field_matches_the_dipole():
    """A cube's field is not a cylinder's up close, but both converge to the dipole."""
    cube = MagnetBody.block(0.01, 0.01, 0.01, 0.8)
    p = direct_forces(cube, cube, 0.0, -0.2, math.pi, mesh_level=4)
    _, fy, _, _ = DipoleModel(0.8, 0.8).interaction(0.0, -0.2, math.pi)
    assert float(p.slave_force_y) == pytest.approx(float(fy), rel=1e-3)


def test_mesh_convergence_towards_the_reference():
    """Magpylib's force converges to the reference as the target mesh is refined (about
    second order in the cell size: halving the cells divides the error by ~4)."""
    gap, delta = 1e-3, 5e-3
    ref = np.array(charge_model_force(PROTOTYPE, PROTOTYPE, gap, delta))
    errors = []
    for level in (2, 4, 8):
        got = np.array(magpylib_force(PROTOTYPE, PROTOTYPE, gap, delta, mesh_level=level))
        errors.append(np.linalg.norm(got - ref) / np.linalg.norm(ref))
    assert errors[0] > errors[1] > errors[2]
    assert errors[1] / errors[2] > 2.5
    assert errors[2] < 5e-3
