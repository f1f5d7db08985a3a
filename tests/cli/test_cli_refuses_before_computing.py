"""Bad input and a refusing machine: one clear line, exit status 2, never a traceback.

In-process through :func:`upsidedown.cli.main`, like ``test_cli_errors.py``; the long
computations behind a refused command are replaced by a stand-in that fails the test if it is
reached, so that "refused before computing" is what is checked.
"""

from __future__ import annotations

import errno
import subprocess
import sys
from importlib.metadata import entry_points

import pytest

from upsidedown.cli import main

BARE = '[master.magnet]\nlength_m = "none"\n'


def run(capsys, *args: str) -> tuple[int, str, str]:
    status = main(list(args))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert "internal error" not in out + err
    return status, out, err


def words(text: str) -> str:
    return " ".join(text.replace("│", " ").split())


def _never(*args, **kwargs):
    raise AssertionError("must be refused before this is computed")


@pytest.fixture
def bare(tmp_path, monkeypatch):
    """A design whose master magnet has no length (a bare point dipole), in a fresh folder."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bare.toml").write_text(BARE)
    return "bare.toml"


# ---------------------------------------------------------------- magnets without dimensions


@pytest.mark.parametrize(
    "command",
    [
        ["figures", "--magnet-model", "finite", "--out", "figs", "--only", "fig3"],
        ["sweep", "--over", "t=1mm:3mm:3", "--out", "s.nc", "--magnet-model", "finite"],
        ["experiment", "slip", "--magnet-model", "finite"],
        ["finite-table"],
        ["dipole-error", "--out", "map"],
        ["route", "--magnet-model", "finite"],
    ],
    ids=lambda c: " ".join(c[:2]),
)
def test_finite_magnets_without_dimensions_name_the_field(capsys, bare, tmp_path, command):
    status, _, err = run(capsys, *command, "--design", bare)
    assert status == 2, err
    assert "master.magnet.length_m" in err and "dimensions" in err
    written = [p.name for p in tmp_path.rglob("*") if p.is_file() and p.name != "bare.toml"]
    assert written == []  # ('figures' leaves its empty --out folder behind: not this issue)


# ---------------------------------------------------------------- counts, seeds and sizes


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["finite-table", "--seed", "-1"], "--seed: must be a whole number >= 0, got -1"),
        (["finite-table", "--samples", "0"], "--samples: must be between 1 and 10,000"),
        (["finite-table", "--samples", "100000000"], "got 100,000,000"),
        (["dipole-error", "--points", "4"], "--points: must be at least 5, got 4"),
        (["dipole-error", "--points", "100000"], "must be at most 201 per axis"),
        (
            ["sweep", "--over", "t=1mm:6mm:1000000000", "--out", "s.nc"],
            "--over t: COUNT 1,000,000,000 is more than an axis's limit of 20,000,000 values",
        ),
        (
            [
                "sweep",
                "--over",
                "t=1mm:6mm:100000",
                "--over",
                "theta=-90:90:100000",
                "--out",
                "s.nc",
            ],
            "10,000,000,000 points (t 100,000 x theta 100,000), more than the limit of "
            "2,000,000,000",
        ),
    ],
    ids=lambda a: " ".join(a) if isinstance(a, list) else None,
)
def test_counts_and_seeds_are_checked_before_computing(
    capsys, tmp_path, monkeypatch, args, message
):
    import upsidedown.magnetics.finite as finite
    import upsidedown.studies.sweep as sweep_mod
    from upsidedown.figures import dipole_error

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(finite, "finite_model", _never)
    monkeypatch.setattr(finite, "table_accuracy", _never)
    monkeypatch.setattr(sweep_mod, "_solve_chunk", _never)
    monkeypatch.setattr(dipole_error, "dipole_error_map", _never)
    status, _, err = run(capsys, *args)
    assert status == 2, err
    assert message in words(err)
    assert len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_a_huge_sweep_says_how_to_split_it(capsys, tmp_path):
    status, _, err = run(
        capsys, "sweep", "--over", "t=1mm:6mm:50000", "--over", "theta=-90:90:50000", "--out",
        str(tmp_path / "s.nc"),
    )  # fmt: skip
    assert status == 2
    assert "split it into several sweeps over parts of a range" in err
    assert "about 372 GB of its file" in err  # 2.5e9 points, 149 bytes each (18 quantities)


# ---------------------------------------------------------------- bends and options


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["climb", "--rho", "1cm"], "--t/--rho/--face do not fit the design: sheet.bend_radius_m"),
        (["climb", "--rho", "-30cm"], "--rho: must be > 0, got '-30cm'"),
        (["climb", "--face", "convx"], "--face: expected 'concave' or 'convex', got 'convx'"),
        (["climb", "--points", "0"], "--points: must be between 2 and 100000, got 0"),
        (["climb", "--step", "0"], "--step: must be > 0 degrees, got '0'"),
        (["climb", "--t", "3"], "did you mean 3mm?"),
        (["experiment", "slip", "--rho", "1cm"], "--rho/--face do not fit the design"),
        (["experiment", "slip", "--rho", "2cm", "--face", "convex"], "do not fit on a bend"),
        (["experiment", "slip", "--rho", "-1"], "--rho: must be > 0"),
        (["experiment", "slip", "--face", "up"], "--face: expected 'concave' or 'convex'"),
        (
            ["sweep", "--over", "t=1mm:3mm:3", "--surface", "cylinder", "--rho", "1cm"],
            "--over t, --rho, --face do not fit the design: sheet.bend_radius_m = 0.01",
        ),
        (
            ["sweep", "--over", "rho=1cm:1m:5", "--surface", "cylinder"],
            "--over rho, --face do not fit the design",
        ),
        (
            ["sweep", "--over", "master_mass=0:1:5"],
            "--over master_mass: 0 kg is out of range (0, 1000]",
        ),
        (
            ["sweep", "--over", "t=1mm:3mm:3", "--fixed", "master_wheel_friction=3"],
            "--fixed master_wheel_friction: 3 is out of range (0, 2]",
        ),
        (["sweep", "--over", "gamma=0:95:5"], "--over gamma: 95 degrees is out of range [-89, 89]"),
        (
            ["sweep", "--over", "t=1mm:3mm:3", "--fixed", "face=convex"],
            "--fixed: 'face' is not a numeric parameter; choose it with --face",
        ),
    ],
    ids=lambda a: " ".join(a) if isinstance(a, list) else None,
)
def test_bend_and_option_checks(capsys, tmp_path, monkeypatch, args, message):
    import upsidedown.analysis as climb_mod
    import upsidedown.studies.sweep as sweep_mod

    monkeypatch.setattr(climb_mod, "climb_profile", _never)
    monkeypatch.setattr(climb_mod, "experiment_slip", _never)
    monkeypatch.setattr(sweep_mod, "_solve_chunk", _never)
    if args[0] == "sweep":
        args = [*args, "--out", str(tmp_path / "s.nc")]
    status, _, err = run(capsys, *args)
    assert status == 2, err
    assert message in words(err)
    assert len(err.strip().splitlines()) == 1


def test_climb_on_a_bend_that_fits_still_works(capsys):
    status, out, _ = run(capsys, "climb", "--rho", "30cm", "--points", "7", "--json")
    assert status == 0 and '"reaches_top"' in out


# ---------------------------------------------------------------- output locations


def test_outputs_that_cannot_be_written_are_refused_before_computing(capsys, tmp_path, monkeypatch):
    import upsidedown.studies.sweep as sweep_mod
    from upsidedown.figures import dipole_error

    monkeypatch.setattr(sweep_mod, "_solve_chunk", _never)
    monkeypatch.setattr(dipole_error, "dipole_error_map", _never)
    blocker = tmp_path / "afile"
    blocker.write_text("")
    status, _, err = run(
        capsys, "sweep", "--over", "t=1mm:2mm:2", "--out", str(blocker / "deeper" / "x.nc")
    )
    assert status == 2
    assert f"cannot write there: {blocker} is a file, not a folder" in words(err)
    status, _, err = run(capsys, "dipole-error", "--out", str(blocker / "map"))
    assert status == 2 and "is a file, not a folder" in words(err)
    status, _, err = run(capsys, "dipole-error", "--out", "/proc/upsidedown-test")
    assert status == 2 and "--out /proc/upsidedown-test" in words(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


# ---------------------------------------------------------------- the machine says no


def test_out_of_memory_is_a_clear_message(capsys, monkeypatch):
    import upsidedown.cli.basic as basic

    def huge(*args, **kwargs):
        raise MemoryError("Unable to allocate 74.5 GiB")

    monkeypatch.setattr(basic.analysis, "operating_point", huge)
    status, _, err = run(capsys, "point")
    assert status == 2
    assert "not enough memory for this request (Unable to allocate 74.5 GiB)" in err
    assert "ask for fewer points" in err


def test_a_full_disk_is_a_clear_message_and_other_os_errors_are_bugs(capsys, monkeypatch):
    import upsidedown.cli.basic as basic

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", "report/summary.json")

    monkeypatch.setattr(basic.analysis, "operating_point", full)
    monkeypatch.delenv("UPSIDEDOWN_DEBUG", raising=False)
    status, _, err = run(capsys, "point")
    assert status == 2
    assert "error: report/summary.json: No space left on device; check the path" in err

    def odd(*args, **kwargs):
        raise OSError(errno.EBADF, "Bad file descriptor")

    monkeypatch.setattr(basic.analysis, "operating_point", odd)
    status = main(["point"])
    assert status == 70
    assert "internal error: OSError" in capsys.readouterr().err


# ---------------------------------------------------------------- Ctrl-C while importing

# A subprocess whose import of a module (as if Ctrl-C arrived then) raises KeyboardInterrupt.
_INTERRUPTED_IMPORT = """
import sys

class CtrlC:
    def find_spec(self, name, path=None, target=None):
        if name == {module!r}:
            raise KeyboardInterrupt
        return None

sys.meta_path.insert(0, CtrlC())
{start}
"""


@pytest.mark.parametrize(
    ("module", "start"),
    [
        ("numpy", "import _upsidedown_entry; sys.exit(_upsidedown_entry.main())"),
        ("typer", "import _upsidedown_entry; sys.exit(_upsidedown_entry.main())"),
        ("typer", "import runpy; runpy.run_module('upsidedown', run_name='__main__')"),
    ],
    ids=["script-package-import", "script-cli-import", "python-m"],
)
def test_ctrl_c_while_importing_exits_130_without_traceback(tmp_path, module, start):
    code = _INTERRUPTED_IMPORT.format(module=module, start=start)
    done = subprocess.run(
        [sys.executable, "-c", code, "point"], capture_output=True, text=True, cwd=tmp_path
    )
    assert done.returncode == 130, done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.strip() == "interrupted while starting up: nothing was done"


def test_console_script_starts_from_the_interrupt_safe_entry():
    (script,) = entry_points(group="console_scripts", name="upsidedown")
    assert script.value == "_upsidedown_entry:main"
    import _upsidedown_entry

    assert _upsidedown_entry.main.__module__ == "_upsidedown_entry"


def test_sweep_help_states_the_limit(capsys):
    from upsidedown.studies.sweep import MAX_STREAMED_POINTS

    status, out, _ = run(capsys, "sweep", "--help")
    assert status == 0
    assert f"at most {MAX_STREAMED_POINTS:,} points" in words(out)


@pytest.mark.parametrize(
    "args",
    [["point", "--t", "1,5mm"], ["climb", "--step", "2,5"], ["point", "--theta", "12,5"]],
    ids=" ".join,
)
def test_a_decimal_comma_gets_a_hint(capsys, args):
    status, _, err = run(capsys, *args)
    assert status == 2
    assert f"{args[1]}: {args[2]!r} is not a number" in err
    assert "use a point as the decimal separator" in err


@pytest.mark.parametrize(
    "command",
    [["point"], ["climb", "--points", "3"], ["sweep", "--over", "t=1mm:2mm:2", "--out", "s.nc"]],
    ids=lambda c: c[0],
)
def test_finite_model_without_magpylib_says_which_extra_to_install(
    capsys, tmp_path, monkeypatch, command
):
    import upsidedown.magnetics.finite as finite

    monkeypatch.chdir(tmp_path)
    # a fresh cache folder: the table must be built (the process's memory is per folder)
    monkeypatch.setenv(finite.CACHE_VARIABLE, str(tmp_path / "cache"))

    monkeypatch.setitem(sys.modules, "magpylib", None)  # as if it were not installed
    status, _, err = run(capsys, *command, "--magnet-model", "finite")
    assert status == 2, err
    assert "needs the optional package 'magpylib'" in err
    assert "pip install 'upsidedown[finite]'" in err
    assert not (tmp_path / "s.nc").exists()
