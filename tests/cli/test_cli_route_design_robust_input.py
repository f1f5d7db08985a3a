"""Bad input to route, design, robust, figures and ``run --points``: one clear line, exit 2.

In-process through :func:`upsidedown.cli.main`, like ``test_cli_refuses_before_computing.py``;
the long computations behind a refused command are replaced by a stand-in that fails the test if
it is reached, so that "refused before computing" is what is checked.
"""

from __future__ import annotations

import errno
import math
from typing import Annotated

import pytest
from pydantic import TypeAdapter, ValidationError

import upsidedown.figures
import upsidedown.studies.optimize
import upsidedown.studies.robust
from upsidedown import prototype
from upsidedown.cli import main
from upsidedown.cli.route import parse_vary
from upsidedown.design import Robot
from upsidedown.route import DESIGN_VARIABLES, builtin_route

BARE = '[master.magnet]\nlength_m = "none"\n'


def run(capsys, *args: str) -> tuple[int, str]:
    status = main(list(args))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert "internal error" not in out + err
    return status, " ".join((out + err).replace("│", " ").split())


def _never(*args, **kwargs):
    raise AssertionError("must be refused before this is computed")


@pytest.fixture
def no_search(monkeypatch):
    monkeypatch.setattr(upsidedown.studies.optimize, "search_design", _never)


@pytest.fixture
def no_monte_carlo(monkeypatch):
    monkeypatch.setattr(upsidedown.studies.robust, "monte_carlo", _never)


# ------------------------------------------------------------- --vary bounds = design fields


def _field(path: str):
    model: type = Robot
    *parents, leaf = path.split(".")
    for key in parents:
        model = model.model_fields[key].annotation
    return leaf, model.model_fields[leaf]


def _field_accepts(path: str, value_si: float) -> bool:
    leaf, info = _field(path)
    value = math.degrees(value_si) if leaf.endswith("_deg") else value_si
    try:
        TypeAdapter(Annotated[float, *info.metadata]).validate_python(value)
    except ValidationError:
        return False
    return True


@pytest.mark.parametrize("name", list(DESIGN_VARIABLES))
def test_every_vary_name_accepts_what_its_design_field_accepts(name):
    var = DESIGN_VARIABLES[name]
    for bound in (var.low, var.high):
        assert bound is not None, name  # every design field of a variable is bounded
    span = var.high - var.low
    probes = [var.low - 0.01 * span, var.low, var.low + 0.01 * span, var.low + 0.5 * span,
              var.high - 0.01 * span, var.high, var.high + 0.01 * span]  # fmt: skip
    for value in probes:
        accepted = _field_accepts(var.path, value)
        if name == "master_wheel_friction" and value == 0:
            accepted = False  # the whole design refuses a master wheel without friction
        assert (var.check(value) is None) == accepted, (name, value, var.check(value))


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("master_com_x=-0.03:0.03", (-0.03, 0.03)),
        ("master_com_x=-30mm:-5mm", (-0.03, -0.005)),
        ("master_com_y=-5mm:20mm", (-0.005, 0.02)),
        ("slave_skid_friction=0:1", (0.0, 1.0)),
    ],
)
def test_vary_accepts_negative_and_zero_where_a_design_file_does(text, expected):
    name, (lo, hi) = parse_vary(text)
    assert name == text.split("=")[0]
    assert (lo, hi) == pytest.approx(expected)


def test_design_searches_a_negative_centre_of_mass_range(capsys, monkeypatch):
    seen = {}

    def stand_in(route, robot, ranges, limits, **kwargs):
        seen.update(ranges)
        raise ValueError("stop here")

    monkeypatch.setattr(upsidedown.studies.optimize, "search_design", stand_in)
    status, text = run(capsys, "design", "--vary", "master_com_x=-0.03:0.03")
    assert seen == {"master_com_x": pytest.approx((-0.03, 0.03))}
    assert status == 2 and "must be >= 0" not in text


@pytest.mark.parametrize(
    ("vary", "message"),
    [
        ("magnet_moment=0.5:2000", "magnet_moment must be <= 1000 A·m², got 2000 A·m²"),
        ("slave_skid_friction=0:3", "slave_skid_friction must be <= 2, got 3"),
        ("master_wheel_friction=0:1", "master_wheel_friction must be > 0, got 0"),
        ("master_mass=-1:1", "master_mass must be > 0 kg, got -1 kg"),
        ("master_magnet_height=1mm:2m", "more than the plausible 1 m"),
        ("t=6mm:1mm", "LOW must be less than HIGH, got 6 mm .. 1 mm"),
        ("t=abc:6mm", "'abc' is not a number"),
    ],
)
def test_vary_outside_what_a_design_file_accepts_is_refused(capsys, no_search, vary, message):
    status, text = run(capsys, "design", "--vary", vary)
    assert status == 2 and f"--vary {vary}: " in text and message in text, text


def test_vary_range_the_whole_design_refuses_names_vary(capsys):
    status, text = run(capsys, "design", "--vary", "rho=1cm:1m")
    assert status == 2
    assert text.startswith("error: --vary rho = 10 mm (end of its range) makes the design")


def test_vary_given_twice_names_the_parameter(capsys, no_search):
    status, text = run(capsys, "design", "--vary", "t=1mm:6mm", "--vary", "t=2mm:3mm")
    assert status == 2 and "--vary: t is given twice" in text


# ---------------------------------------------------------------------------- seeds, counts


@pytest.mark.parametrize(
    "command",
    [["design", "--vary", "t=1mm:6mm"], ["robust", "--tol", "mass=5%"]],
    ids=lambda c: c[0],
)
def test_negative_seed_names_the_option(capsys, no_search, no_monte_carlo, command):
    status, text = run(capsys, *command, "--seed", "-1")
    assert (status, text) == (2, "error: --seed: must be a whole number >= 0, got -1")


def test_library_refuses_a_negative_seed():
    route, robot = builtin_route(), prototype()
    with pytest.raises(ValueError, match="seed must be a whole number >= 0, got -1"):
        upsidedown.studies.optimize.search_design(route, robot, {"t": (0.001, 0.006)}, seed=-1)
    with pytest.raises(ValueError, match="seed must be a whole number >= 0, got -1"):
        upsidedown.studies.robust.monte_carlo(
            route,
            robot,
            [upsidedown.studies.robust.Tolerance("mass", 0.05, True)],
            samples=2,
            seed=-1,
        )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--popsize", "100000"], "--popsize: must be between 4 and 100, got 100000"),
        (["--popsize", "3"], "--popsize: must be between 4 and 100, got 3"),
        (["--maxiter", "5000"], "--maxiter: must be between 1 and 1000, got 5000"),
        (["--maxiter", "0"], "--maxiter: must be between 1 and 1000, got 0"),
        (["--limit", "total_mass<=-1"], "--limit total_mass<=-1: the total mass must be > 0 kg"),
        (["--limit", "master_mass<=-1"], "master_mass must be > 0 kg, got -1 kg"),
        (["--resolution", "nan"], "--resolution must lie between 0.05 and 4, got nan"),
    ],
)
def test_design_bad_settings_are_refused_before_searching(capsys, no_search, args, message):
    status, text = run(capsys, "design", "--vary", "t=1mm:6mm", *args)
    assert status == 2 and message in text, text


def test_design_write_into_a_file_is_refused_before_searching(capsys, no_search, tmp_path):
    blocker = tmp_path / "afile.txt"
    blocker.write_text("x")
    target = blocker / "best.toml"
    status, text = run(capsys, "design", "--vary", "t=1mm:6mm", "--write", str(target))
    assert status == 2 and f"--write {target}: cannot write there" in text
    assert "is a file, not a folder" in text


@pytest.mark.parametrize(
    ("samples", "shown"),
    [("0", "0"), ("-5", "-5"), ("1e12", "1e12"), ("abc", "'abc'"), ("2.5", "'2.5'")],
)
def test_robust_samples_out_of_range_or_not_whole(capsys, no_monte_carlo, samples, shown):
    status, text = run(capsys, "robust", "--tol", "mass=5%", "--samples", samples)
    assert status == 2
    assert f"--samples: must be a whole number between 1 and 10,000,000, got {shown}" in text


def test_robust_samples_in_exponent_form_are_accepted(capsys, monkeypatch):
    seen = {}

    def stand_in(route, robot, tolerances, samples, **kwargs):
        seen["samples"] = samples
        raise ValueError("stop here")

    monkeypatch.setattr(upsidedown.studies.robust, "monte_carlo", stand_in)
    status, _ = run(capsys, "robust", "--tol", "mass=5%", "--samples", "1e3")
    assert status == 2 and seen == {"samples": 1000}


# ---------------------------------------------------------------------------- tolerances


@pytest.mark.parametrize(
    ("tols", "message"),
    [
        (["friction=10%", "friction=5%"],
         "--tol: friction is given two tolerances (friction=10% and friction=5%); keep one"),
        (["t=0.2mm", "t=0.1mm"],
         "--tol: t is given two tolerances (t=0.2 mm and t=0.1 mm); keep one"),
        (["friction=10%", "master_wheel_friction=0.05"],
         "--tol: friction=10% and master_wheel_friction=0.05 give master_wheel_friction two "
         "tolerances (the group friction is master_wheel_friction, master_skid_friction, "
         "slave_wheel_friction, slave_skid_friction); keep one of them"),
    ],
)  # fmt: skip
def test_repeated_tolerance_is_named_not_a_python_dict(capsys, no_monte_carlo, tols, message):
    args = [x for t in tols for x in ("--tol", t)]
    status, text = run(capsys, "robust", *args)
    assert (status, text) == (2, f"error: {message}")
    assert "{" not in text


def test_tolerance_beyond_what_a_design_file_accepts_names_tol(capsys):
    status, text = run(capsys, "robust", "--tol", "friction=3", "--samples", "10")
    assert status == 2
    assert "--tol: the tolerance of friction draws master_wheel_friction above 2" in text


def test_negative_centre_of_mass_tolerance_says_tolerance(capsys, no_monte_carlo):
    status, text = run(capsys, "robust", "--tol", "master_com_x=-1mm")
    assert status == 2 and "--tol master_com_x=-1mm: a tolerance must be >= 0" in text


def test_unknown_tolerance_lists_each_name_once(capsys, no_monte_carlo):
    status, text = run(capsys, "robust", "--tol", "foo=1")
    assert status == 2 and text.count("magnet_moment,") + text.count("magnet_moment ") == 1


# ---------------------------------------------------------------------------- route files


def test_route_out_that_is_a_file_says_so_before_computing(capsys, monkeypatch, tmp_path):
    import upsidedown.cli.route as cli_route

    monkeypatch.setattr(cli_route, "evaluate_route", _never)
    blocker = tmp_path / "afile.txt"
    blocker.write_text("x")
    status, text = run(capsys, "route", "--out", str(blocker))
    assert status == 2
    assert text == f"error: --out {blocker}: is a file, not a folder; give a folder to write into"


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "is a folder, expected a TOML route file"),
     (b"", "invalid route"),
     (b"\xff\xfe\x00\x81binary", "not a UTF-8 text file (byte 0xff at offset 0)"),
     (b"[[segment]\n", "not valid TOML")],
)  # fmt: skip
def test_bad_route_files_name_the_file(capsys, tmp_path, content, message):
    path = tmp_path / "track.toml"
    if content is None:
        path.mkdir()
    else:
        path.write_bytes(content)
    status, text = run(capsys, "route", str(path), "--out", str(tmp_path / "out"))
    assert status == 2 and f"error: {path}: {message}" in text
    assert "Invalid value" not in text  # not click's message naming an internal parameter
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------------------- figure grids


@pytest.mark.parametrize("points", ["100000", "402", "5"])
def test_figures_points_are_capped_before_anything_runs(capsys, monkeypatch, tmp_path, points):
    monkeypatch.setattr(upsidedown.figures, "make_figures", _never)
    out = tmp_path / "figs"
    status, text = run(capsys, "figures", "--points", points, "--out", str(out))
    assert (status, text) == (
        2,
        f"error: --points: must be at least 6 and at most 401 per axis, got {points}",
    )
    assert not out.exists()


def test_run_points_are_capped_before_anything_runs(capsys, monkeypatch, tmp_path):
    import upsidedown.cli.basic as basic

    monkeypatch.setattr(basic, "run_analyses", _never)
    out = tmp_path / "report"
    status, text = run(capsys, "run", "--points", "100000", "--out", str(out))
    assert status == 2 and "--points: must be at least 6 and at most 401 per axis" in text
    assert not out.exists()


@pytest.mark.parametrize("command", ["figures", "run"])
def test_points_help_gives_the_range(capsys, command):
    status, text = run(capsys, command, "--help")
    assert status == 0 and "6..401" in text


def test_figures_finite_without_magnet_dimensions_leaves_no_folder(capsys, tmp_path):
    design = tmp_path / "bare.toml"
    design.write_text(BARE)
    out = tmp_path / "figs"
    status, text = run(
        capsys, "figures", "-d", str(design), "--magnet-model", "finite", "--out", str(out)
    )
    assert status == 2 and "--magnet-model finite: the magnets need dimensions" in text
    assert not out.exists()


def _fails_after_writing(robot, out_dir, **kwargs):
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "fig3.png").write_bytes(b"half")
    raise OSError(errno.ENOSPC, "No space left on device")


def test_figures_failing_midway_removes_the_folder_it_made(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(upsidedown.figures, "make_figures", _fails_after_writing)
    out = tmp_path / "new" / "figs"
    status, text = run(capsys, "figures", "--out", str(out))
    assert status == 2 and f"cannot write to {out}: No space left on device" in text
    assert not (tmp_path / "new").exists()


def test_figures_failing_keeps_a_folder_that_was_there(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(upsidedown.figures, "make_figures", _fails_after_writing)
    out = tmp_path / "figs"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    status, _ = run(capsys, "figures", "--out", str(out))
    assert status == 2 and (out / "mine.txt").read_text() == "keep"


@pytest.mark.parametrize("only", ["", " , "])
def test_figures_only_without_a_name_is_refused(capsys, monkeypatch, tmp_path, only):
    monkeypatch.setattr(upsidedown.figures, "make_figures", _never)
    status, text = run(capsys, "figures", "--only", only, "--out", str(tmp_path / "f"))
    assert status == 2 and text.startswith("error: --only: give at least one figure name; valid:")
    assert not (tmp_path / "f").exists()


@pytest.mark.parametrize(
    ("content", "message"),
    [("segment = 3\n", "segment = 3: expected one or more segments; list them in driving order "
      "as [[segment]] tables"),
     ("segment = []\n", "segment = []: expected one or more segments"),
     ("name = \"x\"\n", "segment: the route has no segments; list them"),
     ("segment = [3]\n", "segment[0] = 3: expected a segment table"),
     ("[segment]\nkind = \"floor\"\n", "segment: a single [segment] table; write [[segment]]"),
     ("name = 3\n[[segment]]\nkind = \"floor\"\n", "name = 3: expected text in quotes")],
)  # fmt: skip
def test_malformed_segment_lists_explain_the_tables(capsys, tmp_path, content, message):
    path = tmp_path / "track.toml"
    path.write_text(content)
    status, text = run(capsys, "route", str(path), "--out", str(tmp_path / "out"))
    assert status == 2 and message in text, text
    assert "Input should be" not in text


@pytest.mark.parametrize(
    ("limits", "message"),
    [(["motor_torque=1.2", "motor_torque=2"],
      "--limit: motor_torque= is given twice (motor_torque=1.2 and motor_torque=2); keep one"),
     (["t<=5mm", "t<=4mm"], "--limit: t<= is given twice (t<=5mm and t<=4mm); keep one")],
)  # fmt: skip
def test_repeated_limit_is_refused(capsys, no_search, limits, message):
    args = [x for lim in limits for x in ("--limit", lim)]
    status, text = run(capsys, "design", "--vary", "t=1mm:6mm", *args)
    assert (status, text) == (2, f"error: {message}")


def test_a_lower_and_an_upper_limit_on_one_name_are_fine(capsys, monkeypatch):
    seen = []

    def stand_in(route, robot, ranges, limits, **kwargs):
        seen.extend(lim.text() for lim in limits)
        raise ValueError("stop here")

    monkeypatch.setattr(upsidedown.studies.optimize, "search_design", stand_in)
    run(capsys, "design", "--vary", "t=1mm:6mm", "--limit", "t>=2mm", "--limit", "t<=5mm")
    assert seen == ["t >= 0.002", "t <= 0.005"]
