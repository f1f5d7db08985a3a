"""The report puts point dipoles and finite magnets side by side."""

from upsidedown import prototype
from upsidedown.report import ReportContext, compares_magnet_models
from upsidedown.report.sections import magnet_models_section


def test_comparison_only_when_finite_magnets_are_in_play():
    robot = prototype()
    assert not compares_magnet_models(robot, "dipole")
    assert compares_magnet_models(robot, "finite")
    cylinders = robot.replace(
        **{"master.magnet.shape": "cylinder", "slave.magnet.shape": "cylinder"}
    )
    assert compares_magnet_models(cylinders, "dipole")


def _phase(name, works, margin, failures=()):
    return {"phase": name, "works": works, "worst_margin": margin, "failures": list(failures)}


def test_section_shows_both_models_and_the_error_map(tmp_path):
    robot = prototype()
    comparison = {
        "dipole": [_phase("wall", False, -0.003, ["wheel_slip"]), _phase("floor", True, 0.87)],
        "finite": [_phase("wall", False, -0.41, ["wheel_slip"]), _phase("floor", True, 0.88)],
        "experiment_park": {
            "dipole": [{"master_mass_kg": 0.2, "t_min_m": 0.0085}],
            "finite": [{"master_mass_kg": 0.2, "t_min_m": 0.0070}],
        },
    }
    ctx = ReportContext(
        robot=robot,
        out_dir=tmp_path,
        magnet_model="finite",
        analyses={"magnet_model_comparison": comparison},
        extras={"points": 5},
    )
    html = magnet_models_section(ctx)
    assert "point dipoles (paper)" in html and "finite magnets (Magpylib)" in html
    assert "-0.41" in html and "-0.00" in html
    assert "8.500" in html and "7.000" in html
    png = tmp_path / "figures" / "dipole_error.png"
    assert png.stat().st_size > 10_000
    assert 'src="figures/dipole_error.png"' in html


def test_section_absent_without_comparison(tmp_path):
    ctx = ReportContext(robot=prototype(), out_dir=tmp_path, magnet_model="dipole", analyses={})
    assert magnet_models_section(ctx) == ""
