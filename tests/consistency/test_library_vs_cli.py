"""The library and every command line that reports a design give the same verdict.

A table of designs and operating points (:data:`CASES`) runs through the library and through
``upsidedown point --json``, ``check --json``, ``run`` (its ``summary.json``) and
``route --json``; the failure lists and every margin must be identical, to the bit (JSON keeps a
float's shortest round-trip text). Where two commands report the same configuration (a point on
the floor and the floor phase, the parking phase and the route's park segment, the ramp phase and
the route's ramp up, the bend phase and the route's climb) they must say the same too. Each row
also names failures it must provoke somewhere, so that the table cannot quietly stop covering a
condition. ``run`` builds its figures with a stand-in page: ``summary.json``, written before the
report, is what is compared (the report itself is tested in ``tests/unit/test_report.py``).

To add a row, append a :class:`Case` to :data:`CASES`: a name, the design's changes to the
prototype (dotted paths, SI), optionally the magnet model, the operating points (:class:`Point`,
SI with angles in degrees, as typed on the command line) and the failures it provokes.
"""

from __future__ import annotations

import contextlib
import json
import math
from dataclasses import dataclass, field

import pytest

from upsidedown.analysis import (
    DEFAULT_MIN_MARGIN,
    bend_phases,
    check_design,
    experiment_park,
    experiment_slip,
    flat_phases,
    operating_point,
)
from upsidedown.conditions import Failure
from upsidedown.design import prototype
from upsidedown.io import to_jsonable, write_design
from upsidedown.route import builtin_route, evaluate_route

FLOOR, WALL, CEILING = -90.0, 0.0, 90.0


@dataclass(frozen=True)
class Point:
    """One operating point, as ``upsidedown point`` takes it (SI; angles in degrees)."""

    theta_deg: float = FLOOR
    t: float | None = None  # sheet thickness, m (None: the design's)
    surface: str = "flat"
    rho: float | None = None  # bend radius, m (cylinder)
    face: str | None = None  # concave / convex (cylinder)
    gamma_deg: float = 0.0  # ramp angle (flat)
    travel: float = 0.0  # ramp travel L, m (flat)
    park_offset: float | None = None  # master ahead of the parked slave, m

    def library(self) -> dict:
        """The keyword arguments of :func:`upsidedown.analysis.operating_point`."""
        return {
            "theta_rad": math.radians(self.theta_deg),
            "thickness_m": self.t,
            "surface": self.surface,
            "bend_radius_m": self.rho,
            "face": self.face,
            "ramp_angle_rad": math.radians(self.gamma_deg),
            "travel_m": self.travel,
            "park_offset_m": self.park_offset,
        }

    def arguments(self) -> list[str]:
        """The same point as options of ``upsidedown point``."""
        args = ["--theta", repr(self.theta_deg), "--surface", self.surface]
        for option, value in (("--t", self.t), ("--rho", self.rho), ("--face", self.face),
                              ("--park-offset", self.park_offset)):  # fmt: skip
            if value is not None:
                args += [option, value if isinstance(value, str) else repr(value)]
        if self.surface == "flat" and self.park_offset is None:
            args += ["--gamma", repr(self.gamma_deg), "--travel", repr(self.travel)]
        return args


@dataclass(frozen=True)
class Case:
    """A design (changes to the prototype), its magnet model, points, and what it provokes."""

    name: str
    changes: dict = field(default_factory=dict)
    points: tuple[Point, ...] = (Point(),)
    magnet_model: str = "dipole"
    provokes: frozenset[str] = frozenset()  # failure names that must appear somewhere

    def robot(self):
        return prototype().replace(**self.changes) if self.changes else prototype()


COMMON = (Point(FLOOR), Point(WALL), Point(CEILING), Point(FLOOR, gamma_deg=10.0, travel=0.05),
          Point(FLOOR, park_offset=0.015), Point(-30.0, surface="cylinder", rho=0.3))  # fmt: skip

CASES = [
    Case("prototype", points=COMMON,
         provokes=frozenset({"wheel_slip", "slave_skid_lifted", "slave_wheel_lifted"})),
    Case("heavy master", {"master.mass_kg": 1.2}, COMMON, provokes=frozenset({"wheel_slip"})),
    Case("thick parking gap: the slave is not pulled", {"sheet.park_thickness_m": 0.1},
         (Point(FLOOR, park_offset=0.0), Point(FLOOR, park_offset=0.03)),
         provokes=frozenset({"slave_not_pulled", "no_slave_equilibrium"})),
    Case("thin parking gap: the master cannot drive away", {"sheet.park_thickness_m": 0.004},
         (Point(FLOOR, park_offset=0.005),), provokes=frozenset({"cannot_drive_away"})),
    Case("the master's wheel slips before the bumper", {"master.wheel_friction": 0.0005},
         (Point(FLOOR), Point(FLOOR, park_offset=0.01)),
         provokes=frozenset({"wheel_slip", "cannot_drive_away"})),
    Case("the slave is lost on a thick sheet", points=(Point(WALL, t=0.02), Point(FLOOR, t=0.02)),
         provokes=frozenset({"no_slave_equilibrium"})),
    Case("a 30 mm sheet: the slave drops off the floor's underside",
         {"sheet.thickness_m": 0.03, "sheet.park_thickness_m": 0.04}, (Point(FLOOR),),
         provokes=frozenset({"slave_wheel_lifted", "slave_skid_lifted"})),
    Case("centre of mass far ahead: the master's wheel lifts",
         {"master.mass_kg": 1.0, "master.com_x_m": 0.1}, (Point(FLOOR), Point(WALL)),
         provokes=frozenset({"master_wheel_lifted"})),
    Case("centre of mass far behind: the master's skid lifts",
         {"master.mass_kg": 1.0, "master.com_x_m": -0.1}, (Point(FLOOR),),
         provokes=frozenset({"master_skid_lifted"})),
    Case("a feeble motor", {"motor_torque_limit_Nm": 0.001}, (Point(FLOOR), Point(WALL)),
         provokes=frozenset({"motor_torque"})),
    Case("a heavy slave runs ahead on the way down the bend", {"slave.mass_kg": 0.5},
         (Point(115.0, surface="cylinder"), Point(WALL)),
         provokes=frozenset({"no_slave_equilibrium"})),
    Case("finite magnets (coarse table)", points=COMMON, magnet_model="finite",
         provokes=frozenset({"wheel_slip"})),
    # bare dipoles 4 mm up: the size their moment needs (a 9.9 mm cube) reaches 0.94 mm into
    # the sheet from either side, and across a 1 mm sheet into each other (free gap -0.87 mm)
    Case("bare dipoles too low: the magnets touch across a thin sheet",
         {**{f"{c}.magnet.{k}": None for c in ("master", "slave")
             for k in ("length_m", "diameter_m")},
          "master.magnet.height_m": 0.004, "slave.magnet.height_m": 0.004,
          "sheet.thickness_m": 0.001},
         (Point(FLOOR), Point(WALL), Point(FLOOR, park_offset=0.0)),
         provokes=frozenset({"magnets_touch", "magnet_in_sheet"})),
]  # fmt: skip

#: Failure names no row provokes yet (a row for each is welcome); ``sheets_meet`` needs a
#: converging ramp, which design files refuse and ``point`` refuses to solve where the sheet
#: runs out (exit 2: :func:`test_an_impossible_point_is_refused_where_the_library_names_it`).
NOT_PROVOKED = {"not_converged", "sheets_meet"}

#: The three-dimensional model's conditions (a heading): the library and ``point --heading``
#: provoke each one in tests/unit/test_headings.py.
AT_A_HEADING = {
    "wheel_side_slip",
    "slave_side_slip",
    "master_tips_sideways",
    "slave_tips_sideways",
    "slave_yaw_unstable",
}


def _json(result) -> dict:
    assert result.exit_code in (0, 1), result.output
    return json.loads(result.stdout)


def _plain(value):
    """What the command line prints for a library value: JSON's own round trip."""
    return json.loads(json.dumps(to_jsonable(value), allow_nan=False))


@pytest.fixture
def design_file(tmp_path):
    def write(case: Case):
        path = tmp_path / "design.toml"
        write_design(case.robot(), path)
        return path

    return write


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_library_and_command_line_agree(
    case, cli, coarse_table, design_file, tmp_path, monkeypatch
):
    """``cli`` runs the command line on the coarse force table (``coarse_table``)."""
    robot = case.robot()
    path = design_file(case)
    model = ["--magnet-model", case.magnet_model]
    spec = coarse_table if case.magnet_model == "finite" else None
    models = {"magnet_model": case.magnet_model, "table_spec": spec}
    seen: set[str] = set()

    # upsidedown point --json
    points_shown = {}
    for point in case.points:
        library = _plain(operating_point(robot, **point.library(), **models).to_dict())
        shown = _json(cli("point", "--design", path, *model, *point.arguments(), "--json"))
        assert {k: shown[k] for k in library} == library, point
        seen.update(library["failures"])
        points_shown[point] = shown

    # upsidedown check --json
    checked = _json(cli("check", "--design", path, *model, "--json"))
    assert checked == _plain(check_design(robot, min_margin=DEFAULT_MIN_MARGIN, **models))
    phases = _plain(
        [v.to_dict() for v in flat_phases(robot, **models) + bend_phases(robot, **models)]
    )
    assert checked["phases"] == phases
    seen.update(name for p in phases for name in p["failures"])

    # upsidedown run: summary.json (the figures of the report are not what is compared)
    monkeypatch.setattr("upsidedown.report.report_started", _index_only)
    out = tmp_path / "report"
    result = cli("run", "--design", path, *model, "--out", out, "--points", "6")
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["phases"] == phases
    park = experiment_park(robot, **models)
    assert summary["experiment_park"] == _plain(park.points())
    assert summary["experiment_slip"] == _plain(experiment_slip(robot, **models).to_dict())

    # upsidedown route --json (the built-in Figure 2 track)
    routed = _json(cli("route", "--design", path, *model, "--out", tmp_path / "route", "--json"))
    routed.pop("files")
    library = _plain(evaluate_route(builtin_route(), robot, **models).to_dict())
    assert routed == library
    seen.update(name for s in library["segments"] for name in s["failures"])

    assert case.provokes <= seen, f"{case.name}: provokes {sorted(seen)}"
    _same_configurations(case, checked, routed, points_shown)


#: Points on the design's flat sheet that are one phase's only configuration.
PHASE_OF_POINT = {FLOOR: "floor", WALL: "wall", CEILING: "ceiling"}


def _same_configurations(case: Case, checked: dict, routed: dict, points: dict) -> None:
    """Where two commands report the same configuration they agree."""
    phases = {p["phase"]: p for p in checked["phases"]}
    segments = {s["name"]: s for s in routed["segments"]}
    for point, shown in points.items():
        default = point == Point(point.theta_deg)
        if default and point.theta_deg in PHASE_OF_POINT:
            phase = phases[PHASE_OF_POINT[point.theta_deg]]
            assert phase["failures"] == shown["failures"], point
            assert phase["worst_margin"] == shown["traction_margin"], point
    for phase, segment in (("floor", "floor, coupled"), ("ceiling", "ceiling"),
                           ("free floor", "free floor, master alone")):  # fmt: skip
        assert phases[phase]["failures"] == segments[segment]["failures"], phase
        assert phases[phase]["worst_margin"] == segments[segment]["worst_margin"], phase
    # parking: one translation of the balances to Section 3.4
    assert phases["parking"]["failures"] == segments["park the slave"]["failures"]
    # the ramp: one extent and one root-found first failure
    ramp, up = phases["ramp"], segments["ramp up to the slot"]
    assert ramp["works"] == up["works"] and ramp["failures"] == up["failures"]
    if not ramp["works"]:
        where = ramp["where"].removeprefix("first fails at ")
        assert up["first_failure"]["position"] == f"ramp travel {where}"
    # the bend: the same first failure on the way up (each to its own tolerance)
    bend, climb = phases["bend"], segments["climb the bend"]
    assert bend["works"] == climb["works"]
    if not bend["works"]:
        angle = float(bend["where"].split("theta = ")[1].split(" deg")[0])
        assert climb["first_failure"]["parameter"] == pytest.approx(angle, abs=0.005)
        assert set(climb["first_failure"]["failures"]) <= set(bend["failures"])


@contextlib.contextmanager
def _index_only(robot, out_dir, *args, **kwargs):
    """A stand-in for the report (no figures): ``run`` writes summary.json before its page."""

    def finish(analyses, **options):
        (out_dir / "index.html").write_text("<html></html>")
        return out_dir / "index.html"

    yield finish


def test_the_table_provokes_every_condition():
    provoked = set().union(*(case.provokes for case in CASES))
    every = {flag.name.lower() for flag in Failure}
    assert every - provoked == NOT_PROVOKED | AT_A_HEADING


@pytest.mark.parametrize(
    ("point", "option", "failure"),
    [
        (Point(FLOOR, gamma_deg=-10.0, travel=0.05), "--gamma", "sheets_meet"),
        (Point(FLOOR, t=0.02, gamma_deg=-10.0, travel=0.08), "--travel", "sheets_meet"),
    ],
)
def test_an_impossible_point_is_refused_where_the_library_names_it(cli, point, option, failure):
    """A single configuration an option made impossible: the library names the failure (no
    forces), ``point`` refuses it (exit 2) naming the option; never "works"."""
    op = operating_point(prototype(), **point.library())
    assert op.failures == [failure] and op.to_dict()["traction_margin"] is None
    result = cli("point", *point.arguments(), "--json")
    assert result.exit_code == 2 and result.stdout == ""
    assert f"{option} " in result.output and "cannot exist" in result.output
