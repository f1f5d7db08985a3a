"""Bad command-line input: a clear, specific message, exit status 2, never a traceback.

Runs the real entry point :func:`upsidedown.cli.main` in-process (fast), plus a couple of
subprocess runs of the installed script for the exit statuses the shell sees.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from upsidedown.cli import main
from upsidedown.io import FOLDER_MARKER

WORKING_DESIGN = """
name = "works"
[master]
wheel_friction = 0.9
[sheet]
thickness_m = 0.002
park_thickness_m = 0.012
ramp_angle_deg = 10.0
"""


def run(capsys, *args: str) -> tuple[int, str, str]:
    status = main(list(args))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return status, out, err


@pytest.fixture
def files(tmp_path):
    def write(name: str, text: str | bytes):
        path = tmp_path / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
        return str(path)

    return write


# (arguments, words the error must contain)
BAD_ARGUMENTS = [
    (["point", "--theta", "200"], "--theta: '200' is out of range [-180, 180]"),
    (["point", "--theta", "abc"], "--theta: 'abc' is not a number"),
    (["point", "--theta", "45km"], "unknown unit 'km'"),
    (["point", "--t", "3"], "did you mean 3mm?"),
    (["point", "--t", "-2mm"], "--t: must be > 0"),
    (["point", "--t", "0"], "--t: must be > 0"),
    (["point", "--t", "3 furlongs"], "unknown unit 'furlongs'"),
    (["point", "--surface", "sphere"], "--surface: expected 'flat' or 'cylinder'"),
    (["point", "--face", "convex"], "--rho and --face apply to --surface cylinder only"),
    (["point", "--surface", "cylinder", "--face", "inside"], "--face: expected 'concave'"),
    (["point", "--surface", "cylinder", "--rho", "1cm"], "sheet.bend_radius_m = 0.01"),
    (["point", "--surface", "cylinder", "--gamma", "5"], "apply to flat sheets only"),
    (["point", "--gamma", "95"], "--gamma: '95' is out of range"),
    (["point", "--gamma", "5", "--park-offset", "1cm"], "cannot be combined"),
    (["point", "--travel", "-1"], "--travel: must be >= 0"),
    (["point", "--magnet-model", "magic"], "--magnet-model: expected 'dipole' or 'finite'"),
    (["point", "--design", "missing.toml"], "missing.toml: design file not found"),
    (["point", "--bogus"], "No such option: --bogus"),
    (["point", "--t"], "requires an argument"),
    (["bogus"], "No such command 'bogus'"),
    (["check", "--min-margin", "2"], "--min-margin: expected a traction margin from 0"),
    (["check", "--min-margin", "-0.1"], "--min-margin"),
    (["check", "--min-margin", "lots"], "--min-margin"),
    (["check", "--magnet-model", "magic"], "--magnet-model"),
    (["check", "missing.toml"], "missing.toml: design file not found"),
    (["check", "a.toml", "b.toml"], "unexpected extra argument"),
    (["check", "a.toml", "--design", "b.toml"], "two design files given"),
    (["check", "-d", "missing.toml"], "missing.toml: design file not found"),
    (["run", "--out", "/proc/upsidedown-test"], "--out /proc/upsidedown-test: cannot write in"),
    (["init"], "Missing argument"),
    (["init", "/proc/nope.toml"], "/proc/nope.toml: cannot write in /proc"),
    (["experiment", "park", "--design", "missing.toml"], "design file not found"),
    (["experiment", "nope"], "No such command 'nope'"),
]


@pytest.mark.parametrize(
    ("args", "words"), BAD_ARGUMENTS, ids=[" ".join(a) for a, _ in BAD_ARGUMENTS]
)
def test_bad_arguments_exit_2_with_a_specific_message(capsys, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    status, out, err = run(capsys, *args)
    assert status == 2, out + err
    assert words in " ".join(err.replace("│", " ").split()), err


def test_folder_given_as_design(capsys, tmp_path):
    for command in (["point", "--design"], ["check"], ["run", "--design"]):
        status, _, err = run(capsys, *command, str(tmp_path))
        assert status == 2
        words = " ".join(err.replace("│", " ").split())  # the error panel wraps long paths
        assert "is a directory" in words or "is a folder" in words


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("[sheet]\nthickness_m = 3\n", "did you mean 0.003"),
        ("[master.magnet]\nheight_m = 8\n", "master.magnet.height_m = 8"),
        ("[sheet]\nthicknes_m = 0.003\n", "did you mean 'sheet.thickness_m'?"),
        ("", "sets nothing"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "not a UTF-8 text file"),
        ("[master\n", "not valid TOML"),
    ],
)
def test_bad_design_files_in_every_command(capsys, files, content, words):
    path = files("bad.toml", content)
    for command in (
        ["point", "--design", path],
        ["check", path],
        ["run", "--design", path, "--out", path + ".out"],
        ["experiment", "park", "--design", path],
    ):
        status, _, err = run(capsys, *command)
        assert status == 2, command
        assert "bad.toml" in err and words in err, (command, err)


@pytest.mark.parametrize(
    "command",
    [["point", "--design"], ["check"], ["run", "--out", "rep", "--design"],
     ["experiment", "park", "--design"], ["climb", "--design"]],
)  # fmt: skip
def test_finite_model_needs_magnet_dimensions(capsys, files, tmp_path, monkeypatch, command):
    monkeypatch.chdir(tmp_path)
    bare = files("bare.toml", '[master.magnet]\nlength_m = "none"\n')
    status, _, err = run(capsys, *command, bare, "--magnet-model", "finite")
    assert status == 2, err
    assert "dimensions" in err and "internal error" not in err
    assert not (tmp_path / "rep").exists()


def test_help_exits_0_and_no_arguments_shows_help(capsys):
    status, out, _ = run(capsys, "--help")
    assert status == 0 and "point" in out and "check" in out
    status, out, err = run(capsys, "check", "--help")
    assert status == 0 and "--min-margin" in out
    status, out, err = run(
        capsys,
    )
    assert status == 2
    assert "Usage" in out + err and "Commands" in out + err


# ---------------------------------------------------------------- check


def test_check_exit_statuses(capsys, files):
    good = files("good.toml", WORKING_DESIGN)
    status, out, _ = run(capsys, "check", good, "--min-margin", "0.05")
    assert status == 0, out
    assert "every operating condition holds" in out
    status, out, _ = run(capsys, "check")  # the prototype slips on a wall (the paper's finding)
    assert status == 1
    assert "wheel slips" in " ".join(out.split())


def test_check_min_margin_decides(capsys, files):
    thin = files("t4.toml", WORKING_DESIGN.replace("0.002", "0.004").replace("0.9", "1.2"))
    status, out, _ = run(capsys, "check", thin, "--json", "--min-margin", "0.05")
    data = json.loads(out)
    assert status == 1 and not data["ok"]
    assert any("below the required 0.05" in p for p in data["problems"])
    status, out, _ = run(capsys, "check", thin, "--json", "--min-margin", "0.01")
    assert status == 0 and json.loads(out)["ok"]


def test_check_json_is_strict_json_with_conditions(capsys):
    status, out, _ = run(capsys, "check", "--json")
    assert status == 1
    data = json.loads(out)  # strict: no NaN literal would parse into a float here
    assert "NaN" not in out and "Infinity" not in out
    names = {c["condition"] for c in data["conditions"]}
    assert {"traction", "master_wheel_pressed", "slave_pressed", "magnets_clear"} <= names
    phases = {p["phase"] for p in data["phases"]}
    assert {"floor", "wall", "ceiling", "ramp", "parking", "bend"} <= phases
    wall = next(p for p in data["phases"] if p["phase"] == "wall")
    assert "wheel_slip" in wall["failures"]


# ---------------------------------------------------------------- failures as results


def test_point_without_equilibrium_prints_undefined_and_null(capsys):
    args = ("point", "--t", "20mm", "--theta", "0")
    status, out, _ = run(capsys, *args)
    assert status == 0  # a failing design is a result, not an error
    assert "undefined" in out and "nan" not in out.lower()
    assert "no_slave_equilibrium" in out
    status, out, _ = run(capsys, *args, "--json")
    data = json.loads(out)
    assert data["failures"] == ["no_slave_equilibrium"]
    assert data["traction_margin"] is None and data["master_wheel_normal_N"] is None
    assert "left behind" in data["explanations"][0]


def test_point_reports_magnets_touching(capsys, files):
    path = files("big.toml", "[master.magnet]\nmoment_Am2 = 40\n[slave.magnet]\nmoment_Am2 = 20\n")
    status, out, err = run(capsys, "point", "--design", path, "--json")
    assert status == 0
    data = json.loads(out)
    assert "magnets_touch" in data["failures"] and not data["ok"]
    assert data["magnet_clearance_m"] < 0
    assert "overlap the sheet" in err  # and the design warned about it


# ---------------------------------------------------------------- safe output


def test_run_refuses_to_overwrite_without_force(capsys, tmp_path, monkeypatch):
    import upsidedown.cli.basic as basic

    calls = []
    monkeypatch.setattr(basic, "run_analyses", lambda *a: calls.append(a) or _fail())
    out = tmp_path / "report"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    status, _, err = run(capsys, "run", "--out", str(out))
    assert status == 2 and "--force" in err and "not empty" in err
    assert not calls, "refused before any computing"
    assert (out / "keep.txt").read_text() == "mine"
    (tmp_path / "afile").write_text("x")
    status, _, err = run(capsys, "run", "--out", str(tmp_path / "afile"))
    assert status == 2 and "not a folder" in err
    status, _, err = run(capsys, "run", "--out", str(out), "--force")
    assert status == 2 and "not written by upsidedown" in " ".join(err.split())
    assert (out / "keep.txt").read_text() == "mine" and not calls


def _fail():
    raise AssertionError("must not be called")


@pytest.mark.parametrize("where", ["analyses", "writing"])
def test_interrupted_run_leaves_nothing_and_exits_130(capsys, tmp_path, monkeypatch, where):
    import upsidedown.cli.basic as basic

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    if where == "analyses":
        monkeypatch.setattr(basic, "run_analyses", interrupt)
    else:
        monkeypatch.setattr(basic, "run_analyses", lambda *a: {"phases": []})
        monkeypatch.setattr(basic, "_write_phase_csv", interrupt)
    out = tmp_path / "report"
    status, _, err = run(capsys, "run", "--out", str(out))
    assert status == 130
    assert "interrupted" in err
    assert list(tmp_path.iterdir()) == [], "no report folder, no temporary files"


def test_interrupted_forced_run_keeps_the_old_report(capsys, tmp_path, monkeypatch):
    import upsidedown.cli.basic as basic

    out = tmp_path / "report"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    (out / FOLDER_MARKER).write_text("")

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(basic, "run_analyses", interrupt)
    status, _, _ = run(capsys, "run", "--out", str(out), "--force")
    assert status == 130
    assert sorted(p.name for p in out.iterdir()) == [FOLDER_MARKER, "summary.json"]
    assert [p.name for p in tmp_path.iterdir()] == ["report"]


def test_internal_error_is_a_short_message(capsys, monkeypatch):
    import upsidedown.cli.basic as basic

    def boom(*args, **kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(basic.analysis, "operating_point", boom)
    monkeypatch.delenv("UPSIDEDOWN_DEBUG", raising=False)
    status, _, err = run(capsys, "point")
    assert status == 70, "an internal error has its own exit status: 1 means a condition fails"
    assert "internal error: RuntimeError: solver exploded" in err
    monkeypatch.setenv("UPSIDEDOWN_DEBUG", "1")
    with pytest.raises(RuntimeError):
        main(["point"])


# ---------------------------------------------------------------- the real script


def test_installed_script_exit_statuses(tmp_path):
    exe = [sys.executable, "-m", "upsidedown"]
    bad = subprocess.run([*exe, "point", "--t", "3"], capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode == 2
    assert "did you mean 3mm?" in bad.stderr and "Traceback" not in bad.stderr
    ok = subprocess.run([*exe, "--help"], capture_output=True, text=True, cwd=tmp_path)
    assert ok.returncode == 0
