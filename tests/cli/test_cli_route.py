"""Commands ``route``, ``design``, ``robust`` (in-process): JSON parses, files, exit codes."""

import json

import pytest
from typer.testing import CliRunner

from upsidedown.cli import app, main

runner = CliRunner()

FAST_DESIGN = ["--popsize", "5", "--maxiter", "4", "--resolution", "0.25"]


def run(*args):
    return runner.invoke(app, list(args))


def run_main(capsys, *args) -> tuple[int, str]:
    """The real entry point: exit status and everything printed (errors: one plain line)."""
    status = main(list(args))
    captured = capsys.readouterr()
    return status, captured.out + captured.err


def test_route_json_parses_and_writes_plot_csv_summary(tmp_path):
    result = run("route", "--json", "--out", str(tmp_path))
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["route"] == "figure2" and data["ok"] is False
    assert data["first_failure"]["segment"] == 1
    assert data["first_failure"]["failures"] == ["slave_skid_lifted"]
    assert len(data["segments"]) == 11
    assert (tmp_path / "route.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "route_profile.csv").read_text().startswith("s_m,segment")
    assert json.loads((tmp_path / "route.json").read_text())["verdict"] == data["verdict"]


def test_route_table_names_the_first_failure(tmp_path):
    result = run("route", "--out", str(tmp_path))
    assert result.exit_code == 0, result.output
    assert "fails first in segment 1" in " ".join(result.output.split())


def test_route_file_and_design_file(tmp_path):
    route = tmp_path / "wall.toml"
    route.write_text('name = "wall"\n[[segment]]\nkind = "straight"\ntheta_deg = 0\n')
    design = tmp_path / "d.toml"
    design.write_text("[sheet]\nthickness_m = 0.001\n")
    result = run(
        "route", str(route), "--design", str(design), "--json", "--out", str(tmp_path / "out")
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["route"] == "wall" and data["ok"] is True


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[[segment]]\nkind = "floor"\nlenght_m = 1\n', "did you mean 'length_m'"),
        ('[[segment]]\nkind = "bend"\ntheta_from_deg = 90\ntheta_to_deg = -90\n',
         "gravity angle grows"),
        ("[[segment]\n", "not valid TOML"),
    ],
)  # fmt: skip
def test_bad_route_file_exits_2_with_the_field(tmp_path, capsys, text, message):
    route = tmp_path / "bad.toml"
    route.write_text(text)
    status, output = run_main(capsys, "route", str(route), "--out", str(tmp_path / "o"))
    assert status == 2
    assert message in output and output.startswith("error: ")
    assert "Traceback" not in output


def test_route_file_not_found_exits_2(tmp_path, capsys):
    status, output = run_main(capsys, "route", str(tmp_path / "nope.toml"))
    assert status == 2 and "not found" in output


def test_design_json_finds_a_feasible_optimum(tmp_path):
    out = tmp_path / "best.toml"
    result = run(
        "design", "--vary", "t=1mm:6mm", "--vary", "magnet_moment=0.5:2",
        "--limit", "motor_torque=1.2", "--seed", "3", "--write", str(out), "--json", *FAST_DESIGN,
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["feasible"] is True and data["margin"] > data["prototype_margin"]
    assert 0.001 <= data["values"]["t"] <= 0.006
    assert {w["name"] for w in data["windows"]} == {"t", "magnet_moment"}
    assert "thickness_m" in out.read_text()


def test_design_infeasible_exits_1_with_closest():
    result = run("design", "--vary", "master_mass=3:5", "--json", *FAST_DESIGN)
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["feasible"] is False
    assert "no design in these ranges satisfies every condition; closest" in data["message"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vary", "tt=1mm:2mm"], "did you mean 't'"),
        (["--vary", "t=3mm:1mm"], "LOW must be less than HIGH"),
        (["--vary", "t=1mm"], "NAME=LOW:HIGH"),
        (["--vary", "ramp_angle=0:30"], "between 0 and 90"),
        (["--vary", "master_mass=-1:1"], "master_mass must be > 0"),
        (["--vary", "rho=1cm:1m"], "do not fit on a bend"),
        (["--vary", "t=1mm:2mm", "--limit", "motor_torque<=1"], "with '='"),
        (["--vary", "t=1mm:2mm", "--limit", "mass<=1"], "unknown parameter"),
        ([], "at least one --vary"),
    ],
)
def test_design_bad_arguments_exit_2(capsys, args, message):
    status, output = run_main(capsys, "design", *args)
    assert status == 2, output
    assert message in output


def test_robust_json_parses_and_is_reproducible():
    args = ["robust", "--tol", "friction=10%", "--tol", "t=0.2mm", "--tol", "magnet_moment=5%",
            "--tol", "mass=5%", "--samples", "200", "--seed", "1", "--resolution", "0.25",
            "--json"]  # fmt: skip
    a, b = run(*args), run(*args)
    assert a.exit_code == 0, a.output
    da, db = json.loads(a.stdout), json.loads(b.stdout)
    assert da["samples"] == 200 and da["probability"] == db["probability"] == 0.0
    assert da["first_where"] == db["first_where"]
    assert da["most_common_failure"] == "slave_skid_lifted"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--tol", "frcition=10%"], "did you mean 'friction'"),
        (["--tol", "t=-1mm"], "must be >= 0"),
        (["--tol", "mass=150%"], "below 100%"),
        (["--tol", "mass=5%", "--samples", "0"], "--samples"),
        (["--tol", "mass=5%", "--distribution", "cauchy"], "uniform"),
    ],
)
def test_robust_bad_arguments_exit_2(capsys, args, message):
    status, output = run_main(capsys, "robust", *args)
    assert status == 2, output
    assert message in output


def test_run_route_adds_the_route_to_the_report(tmp_path):
    # what ``upsidedown run --route`` does, with a report without the paper's figures
    from upsidedown import prototype
    from upsidedown.cli.route import route_for_run
    from upsidedown.report import DEFAULT_SECTIONS, build_report, with_section
    from upsidedown.route import builtin_route

    robot = prototype()
    routed = route_for_run(robot, builtin_route(), tmp_path)
    assert routed["summary"]["route"] == "figure2"
    sections = with_section(DEFAULT_SECTIONS, "route", routed["section"], after="experiments")
    page = build_report(
        robot, tmp_path, figures=[], extras={"route": routed["result"]}, sections=sections
    )
    html = page.read_text()
    assert "<h2>Route: figure2</h2>" in html and 'src="route.png"' in html
    assert 'href="route_profile.csv"' in html
    assert (tmp_path / "route.png").exists()
