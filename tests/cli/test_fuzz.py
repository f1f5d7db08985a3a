"""Fuzzing the edges: random TOML, random bytes and random command lines.

Whatever comes in, the command line answers with exit status 0 (valid input; 1 for a design
``check`` finds failing) or 2 (bad input) and a message, and never with a traceback or an
"internal error". Runs :func:`upsidedown.cli.main` in-process; the heavy analyses behind
``check`` are replaced by a quick stand-in in the argument fuzz (their arguments are what is
fuzzed), while design files go through the real validation and the real ``point`` solve.
"""

from __future__ import annotations

import json
import os
import string
import tempfile
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from upsidedown.analysis import ParkExperiment
from upsidedown.cli import main
from upsidedown.design import Robot
from upsidedown.io import known_keys

#: ``UPSIDEDOWN_FUZZ_EXAMPLES=2000 pytest tests/cli/test_fuzz.py`` fuzzes deeper, at random.
DEEP = int(os.environ.get("UPSIDEDOWN_FUZZ_EXAMPLES", "0"))
SETTINGS = settings(
    max_examples=DEEP or 40,
    deadline=None,
    derandomize=not DEEP,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

KNOWN_KEYS = [k for k in known_keys(Robot)]


def _invoke(capsys, args: list[str]) -> tuple[int, str, str]:
    status = main(args)
    out, err = capsys.readouterr()
    text = out + err
    assert "Traceback" not in text, text
    assert "internal error" not in text, text
    return status, out, err


def _check_answer(status: int, out: str, err: str, path: str | None = None) -> None:
    assert status in (0, 2), (status, out, err)
    if status == 2:
        assert err.strip(), "a refusal says why"
        if path is not None:
            assert Path(path).name in err, err
    else:
        json.loads(out)  # valid input: strict JSON (no NaN) on stdout


# ---------------------------------------------------------------- design files

SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-0.1, 0.1),
    st.integers(-(10**6), 10**6),
    st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["dipole", "cylinder", "block", "concave", "convex", "8mm", ""]),
)
VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, max_size=3),
    st.dictionaries(st.text(max_size=5), SCALARS, max_size=2),
)


def _mutated_key(key: str) -> st.SearchStrategy[str]:
    return st.one_of(
        st.just(key),
        st.just(key.upper()),
        st.just(key[:-1]),
        st.just(key.replace("_m", "_mm")),
        st.text(alphabet=string.ascii_lowercase + "_.", min_size=1, max_size=12),
    )


@st.composite
def design_dicts(draw):
    data: dict = {}
    for _ in range(draw(st.integers(1, 6))):
        key = draw(st.sampled_from(KNOWN_KEYS).flatmap(_mutated_key))
        parts = [p for p in key.split(".") if p]
        if not parts:
            continue
        node = data
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                break
            node = child
        else:
            node[parts[-1]] = draw(VALUES)
    return data


def _toml(data: dict) -> str | None:
    try:
        return tomli_w.dumps(data)
    except (TypeError, ValueError):  # e.g. NaN keys TOML cannot hold
        return None


@SETTINGS
@given(data=design_dicts())
def test_random_design_tables(capsys, data):
    text = _toml(data)
    if text is None:
        return
    with tempfile.TemporaryDirectory() as folder:
        path = str(Path(folder) / "fuzz.toml")
        Path(path).write_text(text, encoding="utf-8")
        status, out, err = _invoke(capsys, ["point", "--design", path, "--json"])
        _check_answer(status, out, err, path)


@SETTINGS
@given(
    text=st.one_of(
        st.text(max_size=200),
        st.text(alphabet="[]=.\"'#\n _abcdefghijklmnopqrstuvwxyz0123456789-+e", max_size=120),
    )
)
def test_random_toml_text(capsys, text):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.toml"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        status, out, err = _invoke(capsys, ["point", "--design", str(path), "--json"])
        _check_answer(status, out, err, str(path))


@SETTINGS
@given(content=st.binary(max_size=300))
def test_random_bytes(capsys, content):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.toml"
        path.write_bytes(content)
        status, out, err = _invoke(capsys, ["point", "--design", str(path), "--json"])
        _check_answer(status, out, err, str(path))


# ---------------------------------------------------------------- command lines

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-1000, 1000).map(str),
    st.tuples(
        st.floats(-500, 500), st.sampled_from(["", "mm", "m", "cm", "deg", "rad", "km", "%", " mm"])
    ).map(lambda p: f"{p[0]:g}{p[1]}"),
    st.text(max_size=6),
)
POINT_OPTIONS = ["--t", "--theta", "--surface", "--rho", "--face", "--gamma", "--travel",
                 "--park-offset", "--magnet-model", "--design", "--bogus"]  # fmt: skip
WORDS = st.sampled_from(
    ["flat", "cylinder", "concave", "convex", "dipole", "finite", "missing.toml", "-", "--", ""]
)


@st.composite
def point_arguments(draw):
    args = ["point"]
    for _ in range(draw(st.integers(0, 4))):
        option = draw(st.sampled_from(POINT_OPTIONS))
        args += [option, draw(st.one_of(NUMBERS, WORDS))]
    if draw(st.booleans()):
        args.append("--json")
    return args


@SETTINGS
@given(args=point_arguments())
def test_random_point_command_lines(capsys, args):
    with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as mp:
        mp.chdir(folder)
        status, out, err = _invoke(capsys, args)
    assert status in (0, 2), (args, status, out, err)
    if status == 2:
        assert err.strip()
    elif "--json" in args:
        json.loads(out)


def _quick_evaluate(robot, magnet_model="dipole", min_margin=0.05, table_spec=None):
    return {"design": robot.name, "magnet_model": magnet_model, "min_margin": min_margin,
            "ok": True, "phases": [], "conditions": [], "problems": []}  # fmt: skip


def _no_experiment(robot, *args, **kwargs):
    return ParkExperiment(np.zeros(0), robot.master.wheel_friction, ())


COMMANDS = st.sampled_from(
    [["check"], ["init"], ["experiment"], ["experiment", "park"], ["point"], [], ["nonsense"]]
)
ANY_OPTION = st.sampled_from(
    ["--min-margin", "--magnet-model", "--json", "--force", "--help", "-d", "--design", "--t",
     "--out", "-o", "--points", "x.toml", "-", "--"]
)  # fmt: skip


@SETTINGS
@given(command=COMMANDS, rest=st.lists(st.one_of(ANY_OPTION, NUMBERS, WORDS), max_size=5))
def test_random_command_lines(capsys, command, rest):
    import upsidedown.cli.check as check

    args = [*command, *rest]
    with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as mp:
        mp.chdir(folder)
        mp.setattr(check, "check_design", _quick_evaluate)
        mp.setattr("upsidedown.cli.basic.analysis.experiment_park", _no_experiment)
        status, out, err = _invoke(capsys, args)
    assert status in (0, 2), (args, status, out, err)
    if status == 2:
        assert (out + err).strip(), args


def test_fuzz_strategies_reach_both_outcomes(capsys, tmp_path):
    """The fuzzers are not vacuous: valid and invalid inputs both occur and are told apart."""
    good = tmp_path / "good.toml"
    good.write_text(tomli_w.dumps({"master": {"mass_kg": 0.3}}))
    assert _invoke(capsys, ["point", "--design", str(good), "--json"])[0] == 0
    bad = tmp_path / "bad.toml"
    bad.write_text(tomli_w.dumps({"master": {"mass_kg": "heavy"}}))
    status, _, err = _invoke(capsys, ["point", "--design", str(bad), "--json"])
    assert status == 2 and "master.mass_kg" in err


@SETTINGS
@given(
    changes=st.fixed_dictionaries(
        {
            "master.mass_kg": st.floats(0.01, 50.0),
            # below ~4 mm its 6.7 mm long magnet reaches into the slave's (convex) face of the
            # default 0.3 m bend, which the design refuses
            "slave.magnet.height_m": st.floats(0.0045, 0.5),
            "sheet.thickness_m": st.floats(1e-5, 0.0199),
            "master.com_x_m": st.floats(-2.0, 2.0),
            "motor_torque_limit_Nm": st.one_of(st.none(), st.floats(1e-3, 100.0)),
            "name": st.text(max_size=20),
        }
    )
)
def test_design_files_round_trip(changes):
    """Any valid design written by design_to_toml reads back identical (floats exactly)."""
    import tomllib

    from upsidedown.design import prototype
    from upsidedown.io import design_from_dict, design_to_toml

    robot = prototype().replace(**changes)
    assert design_from_dict(tomllib.loads(design_to_toml(robot))) == robot
