"""A second campaign of bad input, through the real entry point (:func:`upsidedown.cli.main`).

Every refusal must: exit 2, say on stderr in one line what is wrong (a design or route file's
message is its header line plus one line per problem: here exactly one), naming the field or
option and the value given, print nothing on stdout, never a traceback or an "internal error",
and leave the folder exactly as it was (no file lost, changed or added). The cases are new:
fields, options and files the first campaign (``test_cli_errors.py``, ``test_validation.py``,
``test_fuzz.py``, ``test_options.py``, ``test_safe_output.py``, ...) did not try. Impossible
geometry is refused or is a named failure, never "works"; a valid point at the edge of what is
possible gets the library's verdict, to the bit.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from upsidedown.analysis import operating_point
from upsidedown.calibration.examples import data_path
from upsidedown.cli import main
from upsidedown.design import prototype
from upsidedown.io import to_jsonable

PULL = data_path("example_pull.csv").read_text(encoding="utf-8")
CYLINDER = 'shape = "cylinder"\ndiameter_m = 0.01\nlength_m = 0.004\ny_m = 0.008\n'
BLOCK = 'shape = "block"\nwidth_m = 0.01\ndepth_m = 0.01\nlength_m = 0.004\ny_m = 0.008\n'
SLIP_HEADER = "master_mass_kg,t_m,rho_m,theta_slip_deg\n"
WALL_ROUTE = '[[segment]]\nkind = "straight"\ntheta_deg = 0\nlength_m = 0.1\n'


@dataclass(frozen=True)
class Bad:
    """One bad input: the command line (``FILE`` files are written first, relative to a fresh
    folder that is the current one) and the words the one-line message must contain."""

    name: str
    args: tuple[str, ...]
    words: tuple[str, ...]
    files: dict[str, str] = field(default_factory=dict)


def design(name: str, text: str, *words: str) -> Bad:
    """A design file ``text`` given to ``point``."""
    return Bad(name, ("point", "--design", "d.toml", "--json"), words, {"d.toml": text})


def route_file(name: str, text: str, *words: str) -> Bad:
    return Bad(name, ("route", "--out", "out", "r.toml"), words, {"r.toml": text})


def measured(name: str, text: str, *words: str) -> Bad:
    return Bad(name, ("validate", "m.csv"), words, {"m.csv": text})


def options(name: str, *args: str, words: tuple[str, ...], files=None) -> Bad:
    return Bad(name, args, words, files or {})


DESIGN_FILES = [
    # a number field takes a number, a whole number a whole number, true/false a boolean
    design("row count as text", '[master.magnet_row]\ncount = "3"\n',
           "master.magnet_row.count", "whole number", "'3'"),
    design("row count true", "[slave.magnet_row]\ncount = true\n",
           "slave.magnet_row.count", "the boolean true"),
    design("alternate as text", '[master.magnet_row]\ncount = 2\nalternate = "yes"\n',
           "master.magnet_row.alternate", "true or false", "'yes'"),
    design("alternate as 1", "[master.magnet_row]\ncount = 2\nalternate = 1\n",
           "master.magnet_row.alternate", "true or false", "got 1"),
    # the magnets of one cart never share space
    design("row pitch under the diameter", "[master.magnet_row]\ncount = 3\npitch_m = 0.005\n",
           "master.magnet_row.pitch_m = 0.005", "overlap", "13.5 mm", "0.0135 m"),
    design("row across under the block's depth",
           '[slave.magnet]\nshape = "block"\nwidth_m = 0.01\ndepth_m = 0.02\nlength_m = 0.004\n'
           'moment_Am2 = 0.5\n[slave.magnet_row]\ncount = 2\npitch_m = 0.015\naxis = "z"\n',
           "slave.magnet_row.pitch_m = 0.015", "20 mm across along z"),
    design("array cylinders overlapping",
           f"[[master.magnets]]\n{CYLINDER}x_m = 0.0\n[[master.magnets]]\n{CYLINDER}x_m = 0.009\n",
           "master.magnets.1", "0.009", "overlaps magnets.0"),
    design("array block and cylinder overlapping at a corner",
           f"[[slave.magnets]]\n{BLOCK}\n[[slave.magnets]]\n{CYLINDER}x_m = 0.008\nz_m = 0.008\n",
           "slave.magnets.1", "(0.008, 0.008, 0.008)", "overlaps magnets.0"),
    design("array dipoles at one point",
           "[[master.magnets]]\nx_m = 0.01\n[[master.magnets]]\nx_m = 0.01\n",
           "master.magnets.1", "(0.01, 0.008, 0)", "overlaps magnets.0"),
    design("array and a row together",
           "[master.magnet_row]\ncount = 2\n[[master.magnets]]\nx_m = 0.0\n",
           "master.magnet_row.count = 2", "either the row or the array"),
    # an array's own mistakes: one message each, the key named
    design("array table with an unknown key", "[[master.magnets]]\nbogus = 1\n",
           "master.magnets.0.bogus", "unknown key"),
    design("array magnet at nan", "[[slave.magnets]]\nx_m = nan\n",
           "slave.magnets.0.x_m", "finite", "nan"),
    design("array magnet tilted too far", "[[master.magnets]]\nangle_deg = 1000\n",
           "master.magnets.0.angle_deg = 1000", "<= 360"),
    design("empty array", "[master]\nmagnets = []\n", "master.magnets", "[[master.magnets]]", "[]"),
    design("array as text", '[master]\nmagnets = "two"\n', "master.magnets", "'two'"),
    # fields no campaign tried
    design("gravity zero", "gravity_m_s2 = 0\n", "gravity_m_s2 = 0", "> 0"),
    design("gravity astronomical", "gravity_m_s2 = 1e300\n", "gravity_m_s2 = 1e+300", "<= 100"),
    design("torque with a unit", 'motor_torque_limit_Nm = "1.2Nm"\n',
           "motor_torque_limit_Nm", "'1.2Nm'"),
    design("torque negative", "motor_torque_limit_Nm = -1\n", "motor_torque_limit_Nm = -1"),
    design("track width zero", "[master]\ntrack_width_m = 0\n", "master.track_width_m = 0"),
    design("side grip nan", "[slave]\nside_friction = nan\n", "slave.side_friction", "nan"),
    design("polarisation of no magnet", "[slave.magnet]\npolarization_T = 50\n",
           "slave.magnet.polarization_T = 50", "<= 2"),
    design("magnet height in metres by mistake", "[master.magnet]\nheight_m = 1e10\n",
           "master.magnet.height_m", "<= 1"),
    design("mass overflowing to inf", "[slave]\nmass_kg = 1e309\n", "slave.mass_kg", "inf"),
    design("a 26-digit mass", "[master]\nmass_kg = 99999999999999999999999999\n",
           "master.mass_kg = 99999999999999999999999999", "<= 1000"),
    design("skid across in millimetres", "[master]\nskid_z_m = 5\n",
           "master.skid_z_m = 5", "did you mean 0.005"),
    design("a date for a thickness", "[sheet]\nthickness_m = 1979-05-27\n",
           "sheet.thickness_m", "1979"),
    design("face capitalised", '[sheet]\nface = "Convex"\n', "sheet.face", "'Convex'"),
    design("lists nested 100,000 deep", "name = " + "[" * 100_000, "d.toml", "nested too deeply"),
]  # fmt: skip

ROUTE_FILES = [
    route_file("length as text", '[[segment]]\nkind = "floor"\nlength_m = "0.3"\n',
               "segment[0] (floor).length_m", "the text '0.3'", "expected a number"),
    route_file("thickness true", '[[segment]]\nkind = "floor"\nthickness_m = true\n',
               "segment[0] (floor).thickness_m", "the boolean true"),
    route_file("points as text", '[[segment]]\nkind = "floor"\npoints = "5"\n',
               "segment[0] (floor).points", "'5'", "whole number"),
    route_file("points fractional", '[[segment]]\nkind = "straight"\ntheta_deg = 0\npoints = 5.5\n',
               "segment[0] (straight).points = 5.5", "whole number"),
    route_file("length nan", '[[segment]]\nkind = "floor"\nlength_m = nan\n',
               "segment[0] (floor).length_m = nan", "finite"),
    route_file("theta inf", '[[segment]]\nkind = "straight"\ntheta_deg = inf\n',
               "segment[0] (straight).theta_deg = inf", "finite"),
    route_file("park distance nan", '[[segment]]\nkind = "park"\ndistance_m = nan\n',
               "segment[0] (park).distance_m = nan", "finite"),
    route_file("bend into the slave's magnet",
               '[[segment]]\nkind = "bend"\ntheta_from_deg = -90\ntheta_to_deg = 90\n'
               "radius_m = 0.07\n",
               "segment[0] (bend)", "radius_m = 0.07", "slave's magnet", "0.07083"),
    route_file("convex bend into the master's magnet",
               '[[segment]]\nkind = "bend"\ntheta_from_deg = 90\ntheta_to_deg = -90\n'
               'radius_m = 0.15\nface = "convex"\n',
               "segment[0] (bend)", "radius_m = 0.15", "master's magnet", "0.1665"),
    route_file("ramp ending thinner than it starts",
               '[[segment]]\nkind = "ramp"\nend_thickness_m = 0.001\n',
               "segment[0] (ramp)", "end_thickness_m (0.001 m)"),
    route_file("heading and a turn together",
               '[[segment]]\nkind = "straight"\ntheta_deg = 0\nheading_deg = 10\n'
               "heading_from_deg = 0\nheading_to_deg = 90\n",
               "segment[0] (straight)", "heading_deg or heading_from_deg"),
    route_file("a turn without its end",
               '[[segment]]\nkind = "straight"\ntheta_deg = 0\nheading_from_deg = 0\n',
               "segment[0] (straight)", "heading_from_deg and heading_to_deg"),
    Bad("heading with finite magnets",
        ("route", "--magnet-model", "finite", "--out", "o", "r.toml"),
        ("--magnet-model finite", "segment[0] has a heading"),
        {"r.toml": '[[segment]]\nkind = "straight"\ntheta_deg = 0\nheading_deg = 30\n'}),
    Bad("a heading route with finite magnets, in run",
        ("run", "--route", "headings", "--magnet-model", "finite", "--out", "rep"),
        ("--magnet-model finite", "segment[0] has a heading")),
    route_file("tables nested 100,000 deep", "a = " + "{b = " * 100_000, "r.toml",
               "nested too deeply"),
]  # fmt: skip

MEASUREMENTS = [
    measured("gap of 1e300 m", "face_gap_m,force_N\n1e300,25\n",
             "m.csv:2", "column face_gap_m", "'1e300'"),
    measured("offset of 1e200 m", "face_gap_m,force_N,lateral_offset_m\n0.002,25,1e200\n",
             "m.csv:2", "column lateral_offset_m", "'1e200'"),
    measured("a sheet of half a metre", SLIP_HEADER + "0.2,0.5,0.3,-40\n",
             "m.csv:2", "column t_m", "'0.5'", "sheet.thickness_m"),
    measured("a break-free gap of 5 m", "master_mass_kg,t_min_m\n0.2,5\n",
             "m.csv:2", "column t_min_m", "'5'"),
    measured("a master of 1e9 kg", "master_mass_kg,t_min_m\n1e9,0.005\n",
             "m.csv:2", "column master_mass_kg", "'1e9'", "1000 kg"),
    measured("a bend the carts do not fit", SLIP_HEADER + "0.2,0.003,0.3,-40\n0.2,0.003,0.01,-40\n",
             "m.csv:3", "rho_m", "bend_radius_m = 0.01", "do not fit"),
    measured("a bend into the slave's magnet", SLIP_HEADER + "0.2,0.003,0.05,-40\n",
             "m.csv:2", "rho_m", "bend_radius_m = 0.05", "slave's magnet"),
    measured("semicolons", "master_mass_kg;t_min_m\n0.2;0.007\n",
             "m.csv:1", "master_mass_kg;t_min_m", "fit no kind"),
    measured("a column twice", "master_mass_kg,master_mass_kg\n0.2,0.3\n",
             "m.csv:1", "master_mass_kg appears twice"),
    measured("an interaction sideways", "face_gap_m,force_N,interaction\n0.002,25,sideways\n",
             "m.csv:2", "column interaction", "'sideways'"),
    Bad("a bend the carts do not fit, in run", ("run", "--out", "rep", "--measurements", "m.csv"),
        ("m.csv:2", "rho_m", "bend_radius_m = 0.02"),
        {"m.csv": SLIP_HEADER + "0.2,0.003,0.02,-40\n"}),
    Bad("the magnet model 'all'", ("validate", "--magnet-model", "all", "m.csv"),
        ("--magnet-model", "'all'"), {"m.csv": "master_mass_kg,t_min_m\n0.2,0.007\n"}),
]  # fmt: skip

OPTIONS = [
    options("route resolution nan", "route", "--resolution", "nan", words=("--resolution", "nan")),
    options("route resolution 0", "route", "--resolution", "0", words=("--resolution", "got 0")),
    options("design range of nan", "design", "--vary", "t=nan:3mm",
            words=("--vary t=nan:3mm", "'nan'")),
    options("design range of three", "design", "--vary", "t=1mm:2mm:3mm",
            words=("--vary t=1mm:2mm:3mm", "NAME=LOW:HIGH")),
    options("design limit nan", "design", "--vary", "t=1mm:6mm", "--limit", "master_mass<=nan",
            words=("--limit master_mass<=nan", "'nan'")),
    options("design limit of symbols", "design", "--vary", "t=1mm:6mm", "--limit", "<=<=",
            words=("--limit <=<=", "NAME<=VALUE")),
    options("design writes into a folder", "design", "--vary", "t=1mm:6mm", "--write", "b.toml",
            words=("--write b.toml", "is a folder"), files={"b.toml/mine.txt": "my work"}),
    options("calibrate writes into a folder", "calibrate", "p.csv", "--fit", "polarization",
            "--write", "c", words=("--write c", "is a folder"),
            files={"p.csv": PULL, "c/mine.txt": "my work"}),
    options("init into a folder", "init", "d", "--force", words=("d", "is a folder"),
            files={"d/mine.txt": "my work"}),
    options("robust samples 1.5", "robust", "--tol", "t=0.1mm", "--samples", "1.5",
            words=("--samples", "'1.5'")),
    options("robust distribution", "robust", "--tol", "t=0.1mm", "--distribution", "cauchy",
            words=("--distribution", "'cauchy'")),
    options("robust mass in mm", "robust", "--tol", "mass=3mm", words=("--tol mass=3mm", "'3mm'")),
    options("robust tolerance inf", "robust", "--tol", "t=inf", words=("--tol t=inf", "'inf'")),
    options("robust calibration a list", "robust", "--calibration", "c.json",
            words=("--calibration", "c.json", "'parameters'"), files={"c.json": "[1, 2]"}),
    options("robust calibration nested 100,000 deep", "robust", "--calibration", "c.json",
            words=("--calibration", "c.json", "nested too deeply"),
            files={"c.json": "[" * 100_000}),
    options("robust resolution -1", "robust", "--tol", "t=0.1mm", "--resolution", "-1",
            words=("--resolution", "got -1")),
    options("sweep chunk size -5", "sweep", "--over", "t=1mm:3mm:2", "--chunk-size", "-5",
            "--out", "s.nc", words=("--chunk-size", "got -5")),
    options("sweep count 2.5", "sweep", "--over", "t=1mm:3mm:2.5", "--out", "s.nc",
            words=("--over t", "'2.5'")),
    options("sweep output without a type", "sweep", "--over", "t=1mm:3mm:2", "--out", "s",
            words=("--out s", ".nc or .csv")),
    options("sweep on an unknown Dask", "sweep", "--over", "t=1mm:3mm:2", "--dask", "ftp://x",
            "--out", "s.nc", words=("Dask scheduler address", "'ftp://x'")),
    options("sweep fixed nan", "sweep", "--over", "t=1mm:3mm:2", "--fixed", "master_mass=nan",
            "--out", "s.nc", words=("--fixed master_mass", "'nan'")),
    options("sweep heading on a bend", "sweep", "--over", "heading=0:90:3", "--surface",
            "cylinder", "--out", "s.nc", words=("heading", "flat")),
    options("sweep into a folder", "sweep", "--over", "t=1mm:2mm:2", "--out", "s.nc", "--force",
            words=("--out s.nc", "is a folder"), files={"s.nc/mine.txt": "my work"}),
    options("explore port 70000", "explore", "--port", "70000", "--no-browser",
            words=("--port", "70000")),
    options("check margin inf", "check", "--min-margin", "inf", words=("--min-margin", "inf")),
    options("point heading 400", "point", "--heading", "400", words=("--heading", "'400'")),
    options("point heading finite", "point", "--heading", "30", "--theta", "0",
            "--magnet-model", "finite", words=("--heading", "point dipoles")),
    options("point theta in mm", "point", "--theta", "3mm", words=("--theta", "'mm'")),
    options("point thickness as a list", "point", "--t", "[3mm]", words=("--t", "'[3mm]'")),
    options("climb bend into the slave's magnet", "climb", "--rho", "0.05",
            words=("--rho", "bend_radius_m = 0.05", "slave's magnet")),
    options("slip on a convex bend into the master's magnet", "experiment", "slip", "--rho",
            "0.12", "--face", "convex", words=("--rho", "bend_radius_m = 0.12", "master's magnet")),
    options("example data over a folder", "example-data", "d", "--force",
            words=("example_exp1.csv", "is a folder"),
            files={"d/example_exp1.csv/mine.txt": "my work"}),
    options("calibrate out is a file", "calibrate", "p.csv", "--fit", "polarization", "--out",
            "c", words=("--out c", "is a file"), files={"p.csv": PULL, "c": "my work"}),
    options("dipole-error out is a file", "dipole-error", "--out", "f.png",
            words=("--out f.png", "is a file"), files={"f.png": "my work"}),
]  # fmt: skip

CASES = DESIGN_FILES + ROUTE_FILES + MEASUREMENTS + OPTIONS


def _tree(folder: Path) -> dict[str, bytes | str]:
    """Every path under ``folder`` with its bytes (folders and links as their kind)."""
    out: dict[str, bytes | str] = {}
    for path in sorted(folder.rglob("*")):
        key = str(path.relative_to(folder))
        if path.is_symlink():
            out[key] = "link -> " + os.readlink(path)
        elif path.is_dir():
            out[key] = "folder"
        else:
            out[key] = path.read_bytes()
    return out


def _run(capsys, args) -> tuple[int, str, str]:
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err and "internal error" not in out + err, out + err
    return status, out, err


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_input_is_refused_in_one_line_naming_it(capsys, tmp_path, monkeypatch, case):
    monkeypatch.chdir(tmp_path)
    for name, text in case.files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text, encoding="utf-8")
    before = _tree(tmp_path)
    status, out, err = _run(capsys, case.args)
    assert status == 2, out + err
    assert out == "", out
    lines = [line.strip() for line in err.splitlines() if line.strip()]
    problems = (
        lines[1:] if lines and lines[0].endswith(("invalid design", "invalid route")) else lines
    )
    assert len(problems) == 1, err
    message = " ".join(lines)
    for word in case.words:
        assert word in message, (word, message)
    assert _tree(tmp_path) == before  # nothing lost, changed or left behind


def test_there_are_at_least_fifty_new_cases():
    assert len(CASES) >= 50 and len({c.name for c in CASES}) == len(CASES)


def test_a_search_range_without_the_design_s_own_value(capsys, tmp_path, monkeypatch):
    """``design --vary master_wheel_friction=0.3:0.4`` (the design's is 0.67): a search, not
    SciPy's 'x0 lay outside the specified bounds'."""
    monkeypatch.chdir(tmp_path)
    Path("wall.toml").write_text(WALL_ROUTE, encoding="utf-8")
    status, out, err = _run(
        capsys, ["design", "wall.toml", "--vary", "master_wheel_friction=0.3:0.4", "--popsize",
                 "4", "--maxiter", "2", "--resolution", "0.2", "--json"],
    )  # fmt: skip
    assert status in (0, 1), err  # found, or no design in the range works (exit 1)
    found = json.loads(out)
    assert 0.3 <= found["values"]["master_wheel_friction"] <= 0.4, found


def test_a_sweep_of_converging_ramps_past_the_sheet_names_every_point(capsys, tmp_path):
    """Sheets that have crossed are ``sheets_meet`` at every point, never a force or 'works'."""
    import xarray as xr

    out = tmp_path / "g.nc"
    status, text, err = _run(
        capsys, ["sweep", "--over", "gamma=-10:-5:3", "--fixed", "travel=0.05", "--out", out]
    )
    assert status == 0, err
    with xr.open_dataset(out) as ds:
        assert not ds["ok"].values.any()
        names = ds["failures"].attrs["flag_meanings"].split()
        mask = int(ds["failures"].attrs["flag_masks"][names.index("sheets_meet")])
        assert np.all(ds["failures"].values & mask)
        assert np.isnan(ds["magnetic_force_y_N"].values).all()
    assert "sheets_meet" in text


#: Valid points at the edge of what is possible (SI, angles in degrees): the command line's
#: verdict and numbers are the library's, to the bit.
EDGES = [
    ("a slightly converging ramp", {"gamma_deg": -1.0}),
    ("a steep ramp driven far", {"gamma_deg": 89.0, "travel": 1.0}),
    ("upside down", {"theta_deg": 180.0}),
    ("the other way upside down", {"theta_deg": -180.0}),
    ("parked 2 m behind", {"park_offset": 2.0}),
    ("the thickest sheet", {"t": 0.2}),
    ("a micrometre sheet", {"t": 1e-6}),
    ("a convex bend just clearing the master's magnet",
     {"surface": "cylinder", "rho": 0.1666, "face": "convex", "theta_deg": 0.0}),
    ("a concave bend just clearing the slave's magnet",
     {"surface": "cylinder", "rho": 0.0709, "face": "concave", "theta_deg": 0.0}),
]  # fmt: skip


def _point_arguments(p: dict) -> list[str]:
    args = ["--theta", repr(p.get("theta_deg", -90.0)), "--surface", p.get("surface", "flat")]
    for option, key in (("--t", "t"), ("--rho", "rho"), ("--face", "face"),
                        ("--park-offset", "park_offset")):  # fmt: skip
        if key in p:
            args += [option, p[key] if isinstance(p[key], str) else repr(p[key])]
    if "gamma_deg" in p:
        args += ["--gamma", repr(p["gamma_deg"]), "--travel", repr(p.get("travel", 0.0))]
    return args


@pytest.mark.parametrize(("name", "p"), EDGES, ids=[n for n, _ in EDGES])
def test_edge_points_get_the_library_s_verdict(capsys, name, p):
    library = operating_point(
        prototype(),
        theta_rad=math.radians(p.get("theta_deg", -90.0)),
        thickness_m=p.get("t"),
        surface=p.get("surface", "flat"),
        bend_radius_m=p.get("rho"),
        face=p.get("face"),
        ramp_angle_rad=math.radians(p.get("gamma_deg", 0.0)),
        travel_m=p.get("travel", 0.0),
        park_offset_m=p.get("park_offset"),
    ).to_dict()
    library = json.loads(json.dumps(to_jsonable(library), allow_nan=False))
    status, out, err = _run(capsys, ["point", *_point_arguments(p), "--json"])
    assert status == 0, err
    shown = json.loads(out)
    assert {k: shown[k] for k in library} == library
    if not library["ok"]:
        assert library["failures"], "a point that does not work names why"
