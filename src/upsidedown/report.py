"""The HTML report of ``upsidedown run``: one self-contained page, readable offline.

``index.html`` holds the design table (every parameter with its unit, assumed dimensions
flagged), a verdict per phase, every figure of the paper (PNG files in ``figures/`` beside the
page, linked relatively, with their SVG and data), the model side of the two experiments as
tables, and links to every data file. No script, no external resource: it opens from disk.

The page is a list of sections, :data:`SECTIONS`, each a function ``builder(ctx) -> str``
(an HTML fragment, or ``""`` to leave it out) of a :class:`ReportContext`. Add one with
:func:`register_section`, e.g. the finite-magnet comparison or a route's results::

    from upsidedown.report import register_section

    def route_section(ctx):
        return "<h2>Route</h2>..."

    register_section("route", route_section, after="experiments")

Builders receive ``ctx.analyses`` (what ``run`` computed, see
:func:`upsidedown.cli.basic.run_analyses`) and may put files in ``ctx.out_dir`` and list them
with :meth:`ReportContext.add_data_file`.
"""

from __future__ import annotations

import html
import math
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel

from . import __version__
from .design import ASSUMPTIONS, Robot
from .io import atomic_write

if TYPE_CHECKING:
    from .magnetics.finite import TableSpec

__all__ = [
    "ReportContext",
    "SECTIONS",
    "register_section",
    "build_report",
    "compute_analyses",
    "compares_magnet_models",
    "design_rows",
    "FIGURES_DIR",
]

#: Sub-folder of the report holding the figures and their data.
FIGURES_DIR = "figures"

SectionBuilder = Callable[["ReportContext"], str]


@dataclass
class ReportContext:
    """What the section builders see."""

    robot: Robot
    out_dir: Path
    magnet_model: str
    analyses: dict
    figures: list = field(default_factory=list)  # figures.FigureOutput
    data_files: list[tuple[str, str]] = field(default_factory=list)  # (label, relative path)
    extras: dict[str, Any] = field(default_factory=dict)
    table_spec: TableSpec | None = None  # the finite magnets' force-table grid

    def add_data_file(self, path: str | os.PathLike, label: str) -> None:
        """List a file written under ``out_dir`` in the data section (relative link)."""
        rel = Path(os.path.relpath(Path(path), self.out_dir)).as_posix()
        self.data_files.append((label, rel))


# --------------------------------------------------------------------------- helpers

e = html.escape


def _fmt(value: Any, digits: int = 4) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "—"
        return f"{value:.{digits}g}"
    return str(value)


def _table(headers: Iterable[str], rows: Iterable[Iterable[str]], cls: str = "") -> str:
    head = "".join(f"<th>{h}</th>" for h in headers)
    body = "\n".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>\n{body}\n</tbody></table>'


_UNIT_SUFFIXES = (
    ("_m_s2", "m/s²"),
    ("_Am2", "A·m²"),
    ("_Nm", "N·m"),
    ("_kg", "kg"),
    ("_deg", "deg"),
    ("_T", "T"),
    ("_m", "m"),
)


def _unit(name: str) -> str:
    if name == "mu0":
        return "N/A²"
    if "friction" in name:
        return "– (coefficient)"
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return ""


def design_rows(robot: Robot) -> list[dict]:
    """Every design parameter: ``path``, ``value``, ``unit``, ``description``, ``assumed``.

    ``assumed`` is the assumption's text from :data:`upsidedown.design.ASSUMPTIONS` (the
    paper's Figure 10 gives no dimensions) where the design keeps the prototype's assumed
    value, else None.
    """
    from .design import prototype  # noqa: PLC0415

    rows: list[dict] = []
    reference = {}

    def flat(model: BaseModel, prefix: str) -> None:
        for name in type(model).model_fields:
            value = getattr(model, name)
            if isinstance(value, BaseModel):
                flat(value, prefix + name + ".")
            else:
                reference[prefix + name] = value

    flat(prototype(), "")

    def walk(model: BaseModel, prefix: str) -> None:
        for name, info in type(model).model_fields.items():
            value = getattr(model, name)
            path = prefix + name
            if isinstance(value, BaseModel):
                walk(value, path + ".")
                continue
            rows.append(
                {
                    "path": path,
                    "value": value,
                    "unit": _unit(name),
                    "description": info.description or "",
                    # an assumed dimension the design file changed is the user's, not ours
                    "assumed": ASSUMPTIONS.get(path) if reference.get(path) == value else None,
                }
            )

    walk(robot, "")
    return rows


def compute_analyses(
    robot: Robot, magnet_model: str = "dipole", table_spec: TableSpec | None = None
) -> dict:
    """The analyses of ``upsidedown run`` (phases, both experiments) as plain data;
    ``table_spec`` is the finite magnets' force-table grid (default: the full grid)."""
    from . import analysis  # noqa: PLC0415

    def phases(model: str) -> list[dict]:
        verdicts = analysis.flat_phases(robot, magnet_model=model, table_spec=table_spec)
        verdicts += analysis.bend_phases(robot, magnet_model=model, table_spec=table_spec)
        return [v.to_dict() for v in verdicts]

    def park(model: str) -> list[dict]:
        return analysis.experiment_park(robot, magnet_model=model, table_spec=table_spec)

    result = {
        "phases": phases(magnet_model),
        "experiment_park": park(magnet_model),
        "experiment_slip": {
            "rho_m": analysis.EXPERIMENT2_RHO_M,
            "points": analysis.experiment_slip(
                robot, magnet_model=magnet_model, table_spec=table_spec
            ),
        },
    }
    if compares_magnet_models(robot, magnet_model):
        other = "dipole" if magnet_model == "finite" else "finite"
        result["magnet_model_comparison"] = {
            magnet_model: result["phases"],
            other: phases(other),
            "experiment_park": {
                magnet_model: result["experiment_park"],
                other: park(other),
            },
        }
    return result


def compares_magnet_models(robot: Robot, magnet_model: str) -> bool:
    """Whether the report shows dipole and finite magnets side by side (issue 7): when the
    finite model is in use, or the design describes its magnets as cylinders or blocks."""
    finite_shapes = {robot.master.magnet.shape, robot.slave.magnet.shape} - {"dipole"}
    return magnet_model == "finite" or bool(finite_shapes)


# --------------------------------------------------------------------------- sections


def _header(ctx: ReportContext) -> str:
    from .figures._style import model_label  # noqa: PLC0415

    phases = ctx.analyses.get("phases", [])
    failing = [p for p in phases if not p["works"]]
    if not phases:
        summary = ""
    elif failing:
        names = ", ".join(e(p["phase"]) for p in failing)
        summary = (
            f'<p class="verdict fails">The design fails in {len(failing)} of {len(phases)} '
            f"phases: {names}.</p>"
        )
    else:
        summary = f'<p class="verdict works">The design works in all {len(phases)} phases.</p>'
    stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    return (
        f"<h1>upsidedown report: {e(ctx.robot.name)}</h1>"
        f'<p class="meta">{e(model_label(ctx.magnet_model))} · upsidedown {e(__version__)} · '
        f"{stamp}. All results come from the quasistatic model of the paper (MODEL.md); the "
        "paper's measured points are not reproduced (it gives them only as plots).</p>" + summary
    )


def _design_section(ctx: ReportContext) -> str:
    rows = []
    for r in design_rows(ctx.robot):
        value = r["value"]
        shown = "not set" if value is None else _fmt(value, 6)
        flag = (
            f'<span class="assumed">assumed</span> {e(r["assumed"])}'
            if r["assumed"]
            else "paper (Table 1) or design file"
        )
        if r["assumed"] is None and r["path"] in ("name",):
            flag = ""
        rows.append(
            [
                f"<code>{e(r['path'])}</code>",
                e(shown),
                e(r["unit"]),
                e(r["description"]),
                flag,
            ]
        )
    n_assumed = sum(1 for r in design_rows(ctx.robot) if r["assumed"])
    return (
        "<h2>Design</h2>"
        f"<p>Every parameter, SI units. {n_assumed} dimensions are <b>assumed</b>: the paper's "
        "Figure 10 gives no numbers; change them in the design file.</p>"
        + _table(["parameter", "value", "unit", "meaning", "source"], rows, "design")
    )


def _phases_section(ctx: ReportContext) -> str:
    phases = ctx.analyses.get("phases")
    if not phases:
        return ""
    rows = []
    for p in phases:
        works = p["works"]
        verdict = '<span class="ok">works</span>' if works else '<span class="bad">FAILS</span>'
        if works:
            why = "every operating condition holds"
        else:
            why = "<br>".join(
                f"<b>{e(n.replace('_', ' '))}</b>: {e(t)}"
                for n, t in zip(p["failures"], p["explanations"], strict=False)
            )
        rows.append(
            [
                f"<b>{e(p['phase'])}</b>",
                e(p["description"]),
                verdict,
                e(_fmt(p["worst_margin"], 3)),
                e(p["where"]),
                why,
            ]
        )
    return (
        "<h2>Verdict by phase</h2>"
        "<p>The design works in a phase when, at every equilibrium of it, the traction margin "
        "T<sub>μ</sub> &gt; 0 and the master's wheel and skid stay pressed on the sheet "
        "(Eq. 20), the slave stays on its surface, and in parking the master can drive away. "
        "Worst margin: the lowest T<sub>μ</sub> over the phase (— where it is undefined).</p>"
        + _table(
            ["phase", "what", "verdict", "worst T<sub>μ</sub>", "where", "condition"],
            rows,
            "phases",
        )
    )


def _figures_section(ctx: ReportContext) -> str:
    if not ctx.figures:
        return ""
    toc = " · ".join(f'<a href="#{f.name}">{e(f.name)}</a>' for f in ctx.figures)
    blocks = []
    for f in ctx.figures:
        rel = {k: Path(os.path.relpath(p, ctx.out_dir)).as_posix() for k, p in f.files.items()}
        links = " · ".join(
            f'<a href="{e(rel[k])}">{label}</a>'
            for k, label in (("svg", "SVG"), ("png", "PNG"), ("nc", "NetCDF"), ("csv", "CSV"))
            if k in rel
        )
        blocks.append(
            f'<figure id="{e(f.name)}"><a href="{e(rel["png"])}">'
            f'<img src="{e(rel["png"])}" alt="{e(f.title)}" loading="eager"></a>'
            f"<figcaption><b>{e(f.title)}.</b> {e(f.caption)} "
            f'<span class="files">Files: {links}</span></figcaption></figure>'
        )
    return (
        "<h2>Figures of the paper, from the model</h2>"
        f"<p>{toc}</p>"
        "<p>Thickness, offsets and travel are plotted in mm; the data files are SI.</p>"
        + "\n".join(blocks)
    )


def _experiments_section(ctx: ReportContext) -> str:
    park = ctx.analyses.get("experiment_park")
    slip = ctx.analyses.get("experiment_slip")
    parts = []
    if park:
        rows = [
            [
                e(_fmt(p["master_mass_kg"])),
                "never (up to 200 mm)" if p["t_min_m"] is None else f"{p['t_min_m'] * 1e3:.3f}",
                "—" if p["index"] is None else f"{p['index'] * 1e3:.3f}",
            ]
            for p in park
        ]
        mu = ctx.robot.master.wheel_friction
        parts.append(
            "<h3>Experiment 1: break-free thickness in parking (Fig. 16)</h3>"
            "<p>Smallest parking gap at which the master breaks free of the parked slave "
            f"(traction margin positive over the whole drive-away), μ<sub>0r</sub> = {mu:g}."
            "</p>"
            + _table(
                ["master mass (kg)", "t<sub>min</sub> (mm)", "index t/μ<sub>0r</sub> (mm)"],
                rows,
                "numbers",
            )
        )
    if slip:
        points = slip["points"] if isinstance(slip, dict) else slip
        rho = slip.get("rho_m", 0.3) if isinstance(slip, dict) else 0.3
        rows = [
            [
                e(_fmt(p["master_mass_kg"])),
                f"{p['t_m'] * 1e3:g}",
                "reaches the ceiling"
                if p["theta_slip_deg"] is None
                else f"{p['theta_slip_deg']:+.1f}",
                e((p.get("failure") or "—").replace("_", " ")),
            ]
            for p in points
        ]
        parts.append(
            f"<h3>Experiment 2: slip angle climbing the bend ρ = {rho:g} m (Fig. 17)</h3>"
            "<p>Gravity angle ϑ at which the master first fails, climbing from the floor "
            "(ϑ = −90°) towards the ceiling (+90°).</p>"
            + _table(
                ["master mass (kg)", "t (mm)", "ϑ<sub>slip</sub> (deg)", "failure"], rows, "numbers"
            )
        )
    if not parts:
        return ""
    return (
        "<h2>The paper's experiments, model side</h2>"
        "<p>Model values only; the paper's measurements exist only as plots and are not "
        "reproduced here.</p>" + "".join(parts)
    )


def _magnet_models_section(ctx: ReportContext) -> str:
    """Point dipoles (the paper) and finite magnets (Magpylib) side by side, and the error map."""
    comparison = ctx.analyses.get("magnet_model_comparison")
    if not comparison:
        return ""
    dipole, finite = comparison["dipole"], comparison["finite"]

    def cell(p: dict) -> str:
        verdict = (
            '<span class="ok">works</span>' if p["works"] else '<span class="bad">FAILS</span>'
        )
        what = (
            "" if p["works"] else " — " + e(", ".join(n.replace("_", " ") for n in p["failures"]))
        )
        return f"{verdict}, worst T<sub>μ</sub> {e(_fmt(p['worst_margin'], 3))}{what}"

    rows = [
        [f"<b>{e(d['phase'])}</b>", cell(d), cell(f)] for d, f in zip(dipole, finite, strict=True)
    ]
    park = comparison.get("experiment_park", {})
    park_rows = [
        [
            e(_fmt(d["master_mass_kg"])),
            "—" if d["t_min_m"] is None else f"{d['t_min_m'] * 1e3:.3f}",
            "—" if f["t_min_m"] is None else f"{f['t_min_m'] * 1e3:.3f}",
        ]
        for d, f in zip(park.get("dipole", []), park.get("finite", []), strict=True)
    ]
    figure = ""
    try:
        from .figures._style import save_figure  # noqa: PLC0415
        from .figures.dipole_error import dipole_error_map, plot_dipole_error_map  # noqa: PLC0415

        points = ctx.extras.get("points") or 31
        ds = dipole_error_map(
            ctx.robot, points=max(5, min(int(points), 31)), table_spec=ctx.table_spec
        )
        axes = plot_dipole_error_map(ds)
        files = save_figure(axes[0].figure, ctx.out_dir / FIGURES_DIR / "dipole_error")
        rel = Path(os.path.relpath(files["png"], ctx.out_dir)).as_posix()
        figure = (
            f'<figure id="dipole_error"><a href="{e(rel)}"><img src="{e(rel)}" '
            'alt="dipole model error map" loading="eager"></a><figcaption><b>Where the point '
            "dipole can be trusted.</b> Ratio of the point-dipole force to the finite-magnet "
            "force (Magpylib) over the gap between the magnet faces and the lateral offset, and "
            "the traction-margin error. Full-resolution data: <code>upsidedown dipole-error"
            "</code>.</figcaption></figure>"
        )
    except ValueError as err:  # magnets without dimensions: no map, say why
        figure = f"<p>No error map: {e(str(err))}</p>"
    return (
        "<h2>Point dipoles vs finite magnets</h2>"
        "<p>The paper models each magnet as a point dipole. The same analyses with the magnets' "
        "real shape (finite cylinders or blocks, forces from Magpylib) show where that matters."
        "</p>"
        + _table(["phase", "point dipoles (paper)", "finite magnets (Magpylib)"], rows, "phases")
        + (
            "<h3>Experiment 1 with both models</h3>"
            + _table(
                ["master mass (kg)", "t<sub>min</sub> dipole (mm)", "t<sub>min</sub> finite (mm)"],
                park_rows,
                "numbers",
            )
            if park_rows
            else ""
        )
        + figure
    )


def _data_section(ctx: ReportContext) -> str:
    standard = [
        (label, name)
        for name, label in (
            ("summary.json", "summary of the analyses and the design (JSON)"),
            ("phases.csv", "verdicts by phase (CSV)"),
        )
        if (ctx.out_dir / name).exists() and all(rel != name for _, rel in ctx.data_files)
    ]
    items = standard + list(ctx.data_files)
    rows = []
    for f in ctx.figures:
        cells = [f'<a href="#{e(f.name)}">{e(f.name)}</a>', e(f.title.split(" - ", 1)[-1])]
        for kind in ("nc", "csv", "png", "svg"):
            if kind in f.files:
                rel = Path(os.path.relpath(f.files[kind], ctx.out_dir)).as_posix()
                cells.append(f'<a href="{e(rel)}">{e(rel)}</a>')
            else:
                cells.append("—")
        rows.append(cells)
    if not items and not rows:
        return ""
    lis = "\n".join(
        f'<li><a href="{e(rel)}">{e(rel)}</a> — {e(label)}</li>' for label, rel in items
    )
    table = (
        "<p>Data behind each figure: NetCDF (with units and attributes) and CSV (one row per "
        "point), SI units; SVG for editing.</p>"
        + _table(["figure", "shows", "NetCDF", "CSV", "PNG", "SVG"], rows, "files")
        if rows
        else ""
    )
    return f'<h2>Data files</h2><ul class="files">{lis}</ul>{table}'


#: The report's sections in order: (name, builder). Extend with :func:`register_section`.
SECTIONS: list[tuple[str, SectionBuilder]] = [
    ("header", _header),
    ("design", _design_section),
    ("phases", _phases_section),
    ("figures", _figures_section),
    ("experiments", _experiments_section),
    ("magnet_models", _magnet_models_section),
    ("data", _data_section),
]


def register_section(
    name: str,
    builder: SectionBuilder,
    *,
    before: str | None = None,
    after: str | None = None,
) -> None:
    """Add (or replace) a section; by default just before the data files.

    ``builder(ctx)`` returns an HTML fragment (escape user text with :func:`html.escape`)
    or ``""`` to leave the section out of this report.
    """
    if before is not None and after is not None:
        raise ValueError("give before= or after=, not both")
    names = [n for n, _ in SECTIONS]
    if name in names:
        SECTIONS[names.index(name)] = (name, builder)
        return
    anchor = before or after or "data"
    if anchor not in names:
        raise KeyError(f"no section {anchor!r}; sections: {', '.join(names)}")
    index = names.index(anchor) + (1 if after is not None else 0)
    SECTIONS.insert(index, (name, builder))


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Arial,sans-serif;margin:0 auto;
max-width:1280px;padding:1.5em 2em;color:#1a1a1a;line-height:1.45}
h1{margin-bottom:.2em} h2{border-bottom:2px solid #ccc;padding-bottom:.2em;margin-top:2em}
.meta{color:#555} nav a{margin-right:1em}
table{border-collapse:collapse;margin:.8em 0;font-size:.92em}
th,td{border:1px solid #bbb;padding:.3em .6em;vertical-align:top;text-align:left}
th{background:#eee} table.numbers td{text-align:right}
.assumed{background:#ffe08a;border-radius:3px;padding:0 .3em;font-size:.85em;font-weight:bold}
.ok{color:#0a6b2d;font-weight:bold} .bad{color:#b00020;font-weight:bold}
.verdict{font-size:1.1em;padding:.5em .8em;border-radius:4px}
.verdict.works{background:#e3f4e8} .verdict.fails{background:#fde4e4}
figure{margin:1.5em 0;padding:0;border-top:1px solid #ddd;padding-top:1em}
figure img{max-width:100%;height:auto;display:block;margin:0 auto}
figcaption{margin-top:.5em;font-size:.92em} .files{color:#555}
code{font-size:.95em}
@media print{figure{page-break-inside:avoid}}
"""


def _nav(ctx: ReportContext, sections: list[tuple[str, str]]) -> str:
    titles = {
        "design": "Design",
        "phases": "Verdicts",
        "figures": "Figures",
        "experiments": "Experiments",
        "magnet_models": "Dipole vs finite",
        "data": "Data files",
    }
    links = [
        f'<a href="#{e(name)}">{e(titles.get(name, name))}</a>'
        for name, body in sections
        if name != "header" and body
    ]
    return "<nav>" + "".join(links) + "</nav>"


def build_report(
    robot: Robot,
    out_dir: str | os.PathLike,
    magnet_model: str = "dipole",
    *,
    analyses: dict | None = None,
    figures: Iterable[str] | None = None,
    points: int | None = None,
    progress: bool = False,
    extras: dict[str, Any] | None = None,
    table_spec: TableSpec | None = None,
) -> Path:
    """Write ``out_dir/index.html`` and the figures (``out_dir/figures/``); returns the page.

    Parameters
    ----------
    robot : Robot — the design.
    out_dir : path — the report folder (created if needed).
    magnet_model : ``"dipole"`` or ``"finite"``.
    analyses : dict — what ``run`` computed (``phases``, ``experiment_park``,
        ``experiment_slip``, ...); computed with :func:`compute_analyses` when None.
    figures : figure names (default: every figure of :data:`upsidedown.figures.FIGURES`);
        an empty list makes a report without figures.
    points : int — grid points per axis of the figures (None: their defaults).
    progress : bool — progress bars in the sweeps.
    extras : dict — anything extra for added sections (``ctx.extras``).
    table_spec : TableSpec — the finite magnets' force-table grid (default: the full grid).
    """
    from .figures import make_figures  # noqa: PLC0415

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if analyses is None:
        analyses = compute_analyses(robot, magnet_model, table_spec)
    names = None if figures is None else list(figures)
    outputs = []
    if names is None or names:
        outputs = make_figures(
            robot,
            out / FIGURES_DIR,
            only=names,
            magnet_model=magnet_model,
            progress=progress,
            points=points,
            table_spec=table_spec,
        )
    ctx = ReportContext(
        robot=robot,
        out_dir=out,
        magnet_model=magnet_model,
        analyses=analyses,
        figures=outputs,
        extras={"points": points, **(extras or {})},
        table_spec=table_spec,
    )
    bodies = [(name, builder(ctx) or "") for name, builder in SECTIONS]
    header = next((b for n, b in bodies if n == "header"), "")
    rest = "\n".join(
        f'<section id="{e(n)}">{b}</section>' for n, b in bodies if n != "header" and b
    )
    page = (
        "<!DOCTYPE html>\n"
        '<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>upsidedown report: {e(robot.name)}</title>"
        f"<style>{_CSS}</style></head><body>"
        f"<header>{header}{_nav(ctx, bodies)}</header>\n{rest}\n"
        "</body></html>\n"
    )
    path = out / "index.html"
    with atomic_write(path, "w") as fh:
        fh.write(page)
    return path
