"""The model at measured points (calibration.predict, calibration.solvers) against independent
truths: the dipole closed form and energy gradient, the finite force computed directly and
flipped, Experiment 1 and 2 as the analysis modules compute them, the residual of the roots,
batches against single evaluations, and the Jacobian against a central difference at a
ten times larger step (no solver noise in the derivative)."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from upsidedown import prototype
from upsidedown.analysis import break_free_thickness, experiment_slip, make_params
from upsidedown.calibration.fit import model_jacobian
from upsidedown.calibration.measurements import KINDS, Measurements
from upsidedown.calibration.parameters import design_value
from upsidedown.calibration.predict import predictor
from upsidedown.calibration.solvers import OK, worst_margins
from upsidedown.magnetics import MU0, dipole_energy
from upsidedown.magnetics.finite import CACHE_VARIABLE, MagnetBody, TableSpec, direct_forces
from upsidedown.statics import Params, solve_flat, solve_parked

ROBOT = prototype()
COARSE = TableSpec(mesh_level=2)  # the default grid, a coarse Magpylib mesh (fast to build)


@pytest.fixture(scope="module")
def coarse_finite(tmp_path_factory):
    """Force tables (on the coarse grid the tests pass) in a private cache, for this module."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(CACHE_VARIABLE, str(tmp_path_factory.mktemp("calibration-cache")))
        yield


def points(kind, **inputs):
    n = len(next(iter(inputs.values())))
    inputs = {k: np.asarray(v, dtype=float) for k, v in inputs.items()}
    if kind == "pair_force":
        inputs.setdefault("lateral_offset_m", np.zeros(n))
    return Measurements("t.csv", KINDS[kind], np.arange(2, 2 + n), np.ones(n), None, inputs)


GAPS = np.array([0.002, 0.005, 0.01, 0.02, 0.04])
EXP1 = points("break_free", master_mass_kg=[0.2, 0.4, 0.6])
M, T = (a.ravel() for a in np.meshgrid([0.2, 0.4], [0.002, 0.004], indexing="ij"))
EXP2 = points("slip_bend", master_mass_kg=M, t_m=T, rho_m=0 * M + 0.3)
FLAT = points("slip_flat", t_m=[0.002, 0.003, 0.005])


# --------------------------------------------------------------------------- pair force


def test_dipole_pull_is_the_closed_form():
    data = points("pair_force", face_gap_m=GAPS)
    value = predictor(ROBOT, data, "dipole", table_spec=COARSE)({}).value[0]
    m = ROBOT.master.magnet
    d = ROBOT.master.magnet.length_m / 2 + GAPS + ROBOT.slave.magnet.length_m / 2
    expected = 3 * MU0 * m.moment_Am2 * ROBOT.slave.magnet.moment_Am2 / (2 * math.pi * d**4)
    assert np.allclose(value, expected, rtol=1e-13)


def test_dipole_force_off_axis_is_the_energy_gradient():
    x = np.array([0.0, 0.004, 0.012])
    data = points("pair_force", face_gap_m=[0.006] * 3, lateral_offset_m=x)
    value = predictor(ROBOT, data, "dipole", table_spec=COARSE)({}).value[0]
    d = ROBOT.master.magnet.length_m / 2 + 0.006 + ROBOT.slave.magnet.length_m / 2
    m_r = np.array([0.0, -ROBOT.master.magnet.moment_Am2, 0.0])
    m_f = np.array([0.0, -ROBOT.slave.magnet.moment_Am2, 0.0])
    h = 1e-7
    # the pull on the slave towards the master (+y) is -dU/dy at the slave's centre
    u = [dipole_energy(m_r, m_f, np.stack([x, x * 0 - (d - s), 0 * x], -1)) for s in (-h, h)]
    assert np.allclose(value, -(u[1] - u[0]) / (2 * h), rtol=1e-6)
    assert value[2] < value[1] < value[0]  # weaker off the axis


def test_a_flipped_moment_exactly_negates_the_finite_force():
    body_r = MagnetBody.cylinder(0.0135, 0.0067, 0.995)
    body_f = MagnetBody.cylinder(0.0135, 0.0067, 0.995)
    d = np.array([0.012, 0.02])
    attract = direct_forces(body_r, body_f, 0.003 + 0 * d, -d, np.pi + 0 * d, mesh_level=3)
    repel = direct_forces(body_r, body_f, 0.003 + 0 * d, -d, 0 * d, mesh_level=3)
    assert np.allclose(repel.slave_force_y, -attract.slave_force_y, rtol=1e-9)
    assert np.all(attract.slave_force_y > 0)  # a pull towards the master


def test_finite_pull_table_and_direct_agree_and_scale_with_the_polarisations(coarse_finite):
    data = points("pair_force", face_gap_m=GAPS)
    direct = predictor(ROBOT, data, "finite", pair_force_backend="direct", table_spec=COARSE)
    table = predictor(ROBOT, data, "finite", pair_force_backend="table", table_spec=COARSE)
    j0 = design_value(ROBOT, "polarization")
    values = {"polarization": [j0, 1.2]}
    a, b = direct(values).value, table(values).value
    assert np.allclose(a, b, rtol=2e-3)
    assert np.allclose(a[1], a[0] * (1.2 / j0) ** 2, rtol=1e-12)
    dipole = predictor(ROBOT, data, "dipole", table_spec=COARSE)({}).value[0]
    assert np.all(dipole > a[0])  # the point dipole pulls harder close up
    assert dipole[0] / a[0, 0] > 2  # 2 mm face gap: more than twice the finite pull


def test_gap_offset_is_added_to_every_gap(coarse_finite):
    for model, backend in (("dipole", "auto"), ("finite", "table")):
        data = points("pair_force", face_gap_m=GAPS)
        shifted = points("pair_force", face_gap_m=GAPS + 4e-4)
        with_offset = predictor(ROBOT, data, model, ("gap_offset",), backend, table_spec=COARSE)
        plain = predictor(ROBOT, shifted, model, (), backend, table_spec=COARSE)
        assert np.allclose(with_offset({"gap_offset": 4e-4}).value, plain({}).value, rtol=1e-12)
    # robot kinds: the magnets see t + offset, the measured sheet is t
    t_plain = predictor(ROBOT, EXP1, "dipole", table_spec=COARSE)({}).value
    t_offset = predictor(ROBOT, EXP1, "dipole", table_spec=COARSE)({"gap_offset": 3e-4}).value
    assert np.allclose(t_offset, t_plain - 3e-4, atol=1e-11)
    thick = points("slip_flat", t_m=FLAT.inputs["t_m"] + 3e-4)
    a = predictor(ROBOT, FLAT, "dipole", table_spec=COARSE)({"gap_offset": 3e-4}).value
    b = predictor(ROBOT, thick, "dipole", table_spec=COARSE)({}).value
    assert np.allclose(a, b, atol=1e-9)


def test_a_fixed_geometry_predictor_refuses_an_offset(coarse_finite):
    data = points("pair_force", face_gap_m=GAPS)
    with pytest.raises(ValueError, match="fixed geometry"):
        predictor(ROBOT, data, "finite", table_spec=COARSE)({"gap_offset": 1e-4})


# --------------------------------------------------------------------------- Experiment 1


def _dense_worst_margin(params, t):
    """Independent worst margin over the drive-away: a dense scan, then minimize_scalar."""
    d = ROBOT.master.magnet.height_m + t + ROBOT.slave.magnet.height_m
    offsets = np.linspace(0.0, 12 * d, 12001)
    margin = solve_parked(params, t, -math.pi / 2, offsets).traction_margin
    margin = np.where(np.isnan(margin), -1.0, margin)
    k = int(np.argmin(margin))
    res = minimize_scalar(
        lambda s: float(solve_parked(params, t, -math.pi / 2, s).traction_margin[()]),
        bounds=(offsets[max(k - 1, 0)], offsets[k + 1]),
        method="bounded",
        options={"xatol": 1e-13},
    )
    return min(float(res.fun), float(margin[k]))


@pytest.mark.parametrize("model", ["dipole", "finite"])
def test_break_free_gap_is_experiment_1s(model, coarse_finite):
    pred = predictor(ROBOT, EXP1, model, table_spec=COARSE)({})
    assert np.all(pred.status == OK)
    for mass, t in zip(EXP1.inputs["master_mass_kg"], pred.value[0], strict=True):
        # the root of an independently computed worst margin ...
        params = make_params(ROBOT, model, COARSE, master_mass=float(mass))
        assert abs(_dense_worst_margin(params, t)) < 1e-9
        assert _dense_worst_margin(params, t * 0.9999) < 0 < _dense_worst_margin(params, t * 1.0001)
        # ... and the analysis' Experiment 1, which takes the worst margin on a grid of 1201
        # offsets: its root is up to ~1.5e-4 thinner (its grid misses the margin's minimum by
        # up to ~7e-5 with finite magnets)
        reference = break_free_thickness(
            ROBOT, magnet_model=model, table_spec=COARSE, master_mass=float(mass)
        ).thickness_m
        assert t == pytest.approx(reference, rel=3e-4)
        assert t >= reference - 1e-9


def test_break_free_gap_is_a_root_of_the_refined_worst_margin():
    t = predictor(ROBOT, EXP1, "dipole", table_spec=COARSE)({}).value[0]
    masses = {"master_mass": EXP1.inputs["master_mass_kg"]}
    idx = np.arange(t.size)

    def worst(gap):
        return worst_margins(ROBOT, "dipole", masses, gap, idx, -math.pi / 2)

    assert np.all(np.abs(worst(t)) < 1e-9)
    assert np.all(worst(t * 0.999) < 0) and np.all(worst(t * 1.001) > 0)
    for k, mass in enumerate(masses["master_mass"]):  # the refined minimum is the minimum
        params = Params.from_robot(ROBOT, master_mass=float(mass))
        for gap in (t[k], 0.8 * t[k], 1.5 * t[k]):
            assert worst(np.full(t.size, gap))[k] == pytest.approx(
                _dense_worst_margin(params, gap), abs=1e-10
            )


# --------------------------------------------------------------------------- Experiment 2


@pytest.mark.parametrize("model", ["dipole", "finite"])
def test_slip_on_the_bend_is_experiment_2s(model, coarse_finite):
    pred = predictor(ROBOT, EXP2, model, table_spec=COARSE)({})
    reference = experiment_slip(
        ROBOT, masses=[0.2, 0.4], thicknesses=[0.002, 0.004], magnet_model=model, table_spec=COARSE
    )
    expected = [p["theta_slip_deg"] for p in reference.points()]
    assert np.allclose(np.degrees(pred.value[0]), expected, atol=1e-5)


def test_flat_slip_angle_is_where_a_condition_first_fails():
    pred = predictor(ROBOT, FLAT, "dipole", table_spec=COARSE)({})
    ok = pred.status[0] == OK
    assert ok.sum() >= 2  # (the 2 mm sheet reaches the ceiling)
    theta = pred.value[0][ok]
    params = Params.from_robot(ROBOT)
    t = FLAT.inputs["t_m"][ok]
    assert np.all(solve_flat(params, t, theta + 1e-9).failures != 0)
    assert np.all(solve_flat(params, t, theta - 1e-9).failures == 0)
    for k in range(t.size):  # nothing fails on the way up from the floor before it
        below = np.linspace(-math.pi / 2, theta[k] - 1e-9, 400)
        assert np.all(solve_flat(params, t[k], below).failures == 0)


def test_reaching_the_ceiling_is_clamped_and_named():
    light = points("slip_flat", t_m=[0.002], master_mass_kg=[0.2])
    pred = predictor(ROBOT, light, "dipole", table_spec=COARSE)({"master_wheel_friction": 1.9})
    from upsidedown.calibration.solvers import REACHES_TOP

    assert pred.status[0, 0] == REACHES_TOP and pred.value[0, 0] == math.pi / 2


# --------------------------------------------------------------------------- batches


@pytest.mark.parametrize("data", [EXP1, EXP2, FLAT], ids=["break_free", "slip_bend", "slip_flat"])
def test_a_batch_of_parameter_sets_equals_one_at_a_time(data):
    values = {"master_wheel_friction": [0.5, 0.67, 0.8], "magnet_moment": [0.9, 0.995, 1.1]}
    predict = predictor(ROBOT, data, "dipole", table_spec=COARSE)
    batch = predict(values).value
    for k in range(3):
        single = predict({n: v[k] for n, v in values.items()}).value[0]
        assert np.allclose(batch[k], single, rtol=1e-12, atol=1e-15)


# --------------------------------------------------------------------------- Jacobian


def _jacobian(data, names, model, step):
    predict = predictor(ROBOT, data, model, tuple(names), "table", table_spec=COARSE)
    x = np.array([design_value(ROBOT, n) for n in names])

    def models(sets):
        return [predict({n: sets[:, j] for j, n in enumerate(names)})]

    return model_jacobian(models, names, x, relative_step=step)


@pytest.mark.parametrize(
    ("data", "names", "model"),
    [
        (points("pair_force", face_gap_m=GAPS), ["polarization", "gap_offset"], "finite"),
        (points("pair_force", face_gap_m=GAPS), ["magnet_moment", "gap_offset"], "dipole"),
        (EXP1, ["master_wheel_friction", "polarization", "gap_offset"], "dipole"),
        (EXP1, ["master_wheel_friction", "polarization"], "finite"),
        (EXP2, ["master_wheel_friction", "polarization", "master_magnet_height"], "dipole"),
        (EXP2, ["master_wheel_friction", "polarization"], "finite"),
        (FLAT, ["master_wheel_friction", "master_skid_friction", "gap_offset"], "dipole"),
    ],
    ids=[
        "pull-finite",
        "pull-dipole",
        "exp1-dipole",
        "exp1-finite",
        "exp2-dipole",
        "exp2-finite",
        "flat",
    ],
)
def test_jacobian_sees_the_model_not_solver_noise(data, names, model, coarse_finite):
    default = _jacobian(data, names, model, 1e-4)
    larger = _jacobian(data, names, model, 1e-3)
    scale = np.abs(larger).max(axis=0)
    assert np.all(scale > 0)
    assert np.all(np.abs(default - larger) <= 2e-4 * scale), np.abs(default - larger) / scale


def test_pull_jacobian_against_the_analytic_derivative():
    data = points("pair_force", face_gap_m=GAPS)
    jac = _jacobian(data, ["polarization"], "dipole", 1e-4)[:, 0]
    force = predictor(ROBOT, data, "dipole", table_spec=COARSE)({}).value[0]
    j = design_value(ROBOT, "polarization")
    assert np.allclose(jac, 2 * force / j, rtol=1e-8)  # F ~ J_r J_f = J^2
