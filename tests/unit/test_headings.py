"""The three-dimensional model's analyses: a point at a heading, the heading map and the
verdict on a wall (``upsidedown.spatial.headings``), and its command line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from upsidedown.cli import main
from upsidedown.design import prototype
from upsidedown.spatial import (
    SpatialParams,
    heading_map,
    heading_point,
    heading_span,
    mirror_symmetric,
    solve_heading,
    wall_verdict,
)


def trailing(thickness=0.002):
    return prototype().replace(
        **{"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02, "sheet.thickness_m": thickness}
    )


def test_the_wall_verdict_names_the_failing_headings_from_the_solver():
    robot = trailing()
    verdict = wall_verdict(robot)
    headings = heading_span(SpatialParams.from_robot(robot), 181)
    eq = solve_heading(SpatialParams.from_robot(robot), robot.sheet.thickness_m, 0.0, headings)
    failing = np.degrees(headings[eq.failures != 0])
    assert not verdict.works and len(verdict.failing) == 1
    r = verdict.failing[0]
    assert (r.start_deg, r.end_deg) == (failing.min(), failing.max())
    assert failing.size == round(r.end_deg - r.start_deg) + 1  # one contiguous run
    assert verdict.text == f"fails on a wall at headings {r.text()}"
    assert "wheel_slip" in r.failures
    k = int(np.argmin(np.where(np.isnan(eq.traction_margin), -np.inf, eq.traction_margin)))
    assert verdict.worst_heading_deg == pytest.approx(math.degrees(headings[k]))


def test_a_design_that_works_at_every_heading_says_so():
    robot = trailing(0.002).replace(
        **{"master.wheel_friction": 1.5, "master.side_friction": 1.5, "master.mass_kg": 0.1}
    )
    verdict = wall_verdict(robot)
    assert verdict.works and verdict.text == "works at every heading on a wall"
    assert verdict.worst_margin is not None and verdict.worst_margin > 0


def test_the_prototype_fails_at_every_heading_and_says_why():
    verdict = wall_verdict(prototype())
    assert verdict.text.startswith("fails at every heading on a wall")
    assert "slave_yaw_unstable" in verdict.text  # its slave's wheel leads its magnet


def test_mirror_symmetry_decides_the_heading_span():
    p = SpatialParams.from_robot(prototype())
    assert mirror_symmetric(p)
    assert np.degrees(heading_span(p, 37))[[0, -1]].tolist() == [0.0, 180.0]
    skewed = SpatialParams.from_robot(prototype().replace(**{"master.com_z_m": 0.005}))
    assert not mirror_symmetric(skewed)
    span = np.degrees(heading_span(skewed, 37))
    assert span[[0, -1]].tolist() == [-180.0, 180.0] and span.size == 73


def test_heading_map_worst_point_and_rows():
    hmap = heading_map(trailing(), points=13)
    assert hmap.margin.shape == (13, 13)
    worst = hmap.worst()
    assert worst["margin"] == pytest.approx(np.nanmin(hmap.margin))
    rows = hmap.worst_by_inclination()
    assert [r["theta_deg"] for r in rows] == pytest.approx(np.linspace(-90, 90, 13))
    floor = rows[0]
    assert floor["worst_margin"] == pytest.approx(np.nanmin(hmap.margin[:, 0]))


def test_heading_point_is_the_solver_at_one_point():
    robot = trailing()
    result = heading_point(robot, 0.0, math.radians(90))
    eq = solve_heading(SpatialParams.from_robot(robot), 0.002, 0.0, math.radians(90))
    assert result["traction_margin"] == pytest.approx(float(eq.traction_margin))
    assert result["lateral"]["master_side_force_N"] == pytest.approx(float(eq.master_side_force_N))
    assert result["inputs"]["heading_deg"] == pytest.approx(90.0)
    assert "most favourable" in result["models"]["side_split"]


def test_cli_point_heading_json_and_table(capsys):
    status = main(["point", "--heading", "90", "--theta", "0", "--json"])
    out = capsys.readouterr().out
    assert status == 0
    data = json.loads(out)
    robot = prototype()
    expected = heading_point(robot, 0.0, math.radians(90))
    assert data["traction_margin"] == pytest.approx(expected["traction_margin"])
    assert data["failures"] == expected["failures"]
    status = main(["point", "--heading", "45", "--theta", "0"])
    out = capsys.readouterr().out
    assert status == 0 and "across the track" in out and "most favourable" in out


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--heading", "90", "--surface", "cylinder"], "flat sheets only"),
        (["--heading", "90", "--gamma", "5"], "flat sheets only"),
        (["--heading", "400"], "--heading"),
        (["--heading", "ninety"], "--heading"),
        (["--heading", "90", "--magnet-model", "finite"], "point dipoles"),
    ],
)
def test_cli_point_heading_refuses_what_it_cannot_do(args, words, capsys):
    status = main(["point", *args])
    err = capsys.readouterr().err
    assert status == 2 and words in err and "Traceback" not in err


def test_cli_sweep_over_heading(tmp_path, capsys):
    import xarray as xr

    out = tmp_path / "h.nc"
    status = main(["sweep", "--over", "heading=0:180:7", "--fixed", "theta=0", "--out", str(out)])
    assert status == 0, capsys.readouterr()
    ds = xr.open_dataset(out)
    assert ds.attrs["model"] == "three-dimensional"
    assert "most favourable" in ds.attrs["side_split"] and "free wheels" in ds.attrs["slave_model"]
    assert np.degrees(ds["heading"].values).tolist() == pytest.approx(
        [0, 30, 60, 90, 120, 150, 180]
    )
    eq = solve_heading(SpatialParams.from_robot(prototype()), 0.003, 0.0, ds["heading"].values)
    assert np.allclose(ds["traction_margin"].values, eq.traction_margin, equal_nan=True)
    assert "master_side_force_N" in ds
    ds.close()


DOCS = __import__("pathlib").Path(__file__).resolve().parents[2] / "docs"
#: The headings guide and the Python guide (the heading material moved there from the README).
HEADINGS_GUIDE = DOCS / "howto" / "headings.md"
PYTHON_GUIDE = DOCS / "howto" / "python.md"


def _guide_text() -> str:
    return " ".join(HEADINGS_GUIDE.read_text(encoding="utf-8").split())


def test_the_guides_verdicts_at_any_heading_are_the_models():
    text = _guide_text()
    assert f"The prototype: {wall_verdict(prototype()).text}." in text
    swapped = prototype().replace(
        **{"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02, "sheet.thickness_m": 0.002}
    )
    verdict = wall_verdict(swapped)
    words = verdict.text.removeprefix("fails on a wall at headings ")
    assert f"2 mm sheet it fails on a wall at headings {words}, worst at" in text
    assert f"worst at {verdict.worst_heading_deg:g}°." in text


def test_the_python_guides_example_of_the_three_dimensional_model_runs():
    import re

    section = PYTHON_GUIDE.read_text(encoding="utf-8").split("## Python", 1)[1]
    blocks = re.findall(r"```\{python\}\n(.*?)```", section, re.S)
    namespace: dict = {}
    for code in blocks[:2]:  # the planar example defines robot, np; then the 3-D one
        exec(compile(code, str(PYTHON_GUIDE), "exec"), namespace)  # noqa: S102 - our docs
    across = namespace["across"]
    assert across.traction_margin.shape == (2, 3)
    assert np.all(np.abs(across.master_side_force_N[:, 0]) < 1e-9)  # straight up: no side load
    assert np.all(np.abs(across.master_side_force_N[:, 2]) > 1.0)


_TRAILING = {"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02}
#: A design and a point (inclination, heading in degrees) provoking each 3-D condition.
AT_A_HEADING = {
    "wheel_side_slip": ({**_TRAILING, "sheet.thickness_m": 0.002}, 0.0, 45.0),
    "master_tips_sideways": ({**_TRAILING, "sheet.thickness_m": 0.008}, 0.0, 90.0),
    "slave_side_slip": ({**_TRAILING, "slave.side_friction": 0.0001}, 0.0, 90.0),
    "slave_tips_sideways": ({**_TRAILING, "slave.track_width_m": 0.0015}, 0.0, 90.0),
    "slave_yaw_unstable": ({}, 0.0, 30.0),
}


@pytest.mark.parametrize("name", sorted(AT_A_HEADING))
def test_each_condition_at_a_heading_through_the_library_and_the_cli(name, tmp_path, capsys):
    from upsidedown.io import write_design

    changes, theta, heading = AT_A_HEADING[name]
    robot = prototype().replace(**changes)
    library = heading_point(robot, math.radians(theta), math.radians(heading))
    assert name in library["failures"]
    design = tmp_path / "design.toml"
    write_design(robot, design)
    args = ["point", "--design", str(design), "--theta", f"{theta:g}", "--heading", f"{heading:g}"]
    assert main([*args, "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert cli["failures"] == library["failures"]
    assert cli["traction_margin"] == pytest.approx(library["traction_margin"], nan_ok=True)
