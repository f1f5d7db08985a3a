"""The report's standard sections: each a function ``builder(ctx) -> str`` returning an HTML
fragment, or ``""`` to leave the section out of this report."""

from __future__ import annotations

import os
from datetime import UTC, datetime
from pathlib import Path

from pydantic import BaseModel

from .. import __version__
from ..design import Robot, assumptions_kept
from ..quantities import field_unit
from .context import FIGURES_DIR, ReportContext, e, fmt_value, html_table

__all__ = [
    "design_rows",
    "header_section",
    "design_section",
    "phases_section",
    "figures_section",
    "experiments_section",
    "magnet_models_section",
    "data_section",
]


def unit_of_field(name: str) -> str:
    """The unit column of the design table (:func:`upsidedown.quantities.field_unit`)."""
    if name == "mu0":
        return "N/A²"
    if "friction" in name:
        return "– (coefficient)"
    return field_unit(name)


def design_rows(robot: Robot) -> list[dict]:
    """Every design parameter: ``path``, ``value``, ``unit``, ``description``, ``assumed``.

    ``assumed`` is the assumption's text from :data:`upsidedown.design.ASSUMPTIONS` (the
    paper's Figure 10 gives no dimensions) where the design keeps the prototype's assumed
    value, else None.
    """
    rows: list[dict] = []
    assumed = assumptions_kept(robot)

    def walk(model: BaseModel, prefix: str, listed: bool = False) -> None:
        for name, info in type(model).model_fields.items():
            value = getattr(model, name)
            path = prefix + name
            if isinstance(value, BaseModel):
                walk(value, path + ".")
                continue
            if isinstance(value, tuple) and value and isinstance(value[0], BaseModel):
                for i, item in enumerate(value):  # a magnet array: one row a field set
                    walk(item, f"{path}[{i}].", listed=True)
                continue
            if listed and value is None:
                continue
            rows.append(
                {
                    "path": path,
                    "value": value,
                    "unit": unit_of_field(name),
                    "description": info.description or "",
                    # an assumed dimension the design file changed is the user's, not ours
                    "assumed": assumed.get(path),
                }
            )

    walk(robot, "")
    return rows


# --------------------------------------------------------------------------- sections


def header_section(ctx: ReportContext) -> str:
    """The report's title, the verdict over every phase and the model used."""
    from ..figures.style import model_label  # noqa: PLC0415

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
        f"{stamp}. All results come from the quasistatic model of the paper (docs/model.md); the "
        "paper's measured points are not reproduced (it gives them only as plots).</p>" + summary
    )


def design_section(ctx: ReportContext) -> str:
    """The report's design table: every field (SI), and whether it is the paper's, the design file's
    or an assumption.
    """
    rows = []
    for r in design_rows(ctx.robot):
        value = r["value"]
        shown = "not set" if value is None else fmt_value(value, 6)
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
        + html_table(["parameter", "value", "unit", "meaning", "source"], rows, "design")
    )


def phases_section(ctx: ReportContext) -> str:
    """The report's table of phases: each verdict, the failing conditions and the worst traction
    margin.
    """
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
                e(fmt_value(p["worst_margin"], 3)),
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
        + html_table(
            ["phase", "what", "verdict", "worst T<sub>μ</sub>", "where", "condition"],
            rows,
            "phases",
        )
    )


def figures_section(ctx: ReportContext) -> str:
    """The report's figures, each with links to its PNG, data files and (if written) SVG."""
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


def experiments_section(ctx: ReportContext) -> str:
    """The report's tables of the paper's experiments (parking: break-free gap, mm; slip: angles,
    degrees).
    """
    park = ctx.analyses.get("experiment_park")
    slip = ctx.analyses.get("experiment_slip")
    parts = []
    if park:
        rows = [
            [
                e(fmt_value(p["master_mass_kg"])),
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
            + html_table(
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
                e(fmt_value(p["master_mass_kg"])),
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
            + html_table(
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


def magnet_models_section(ctx: ReportContext) -> str:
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
        return f"{verdict}, worst T<sub>μ</sub> {e(fmt_value(p['worst_margin'], 3))}{what}"

    rows = [
        [f"<b>{e(d['phase'])}</b>", cell(d), cell(f)] for d, f in zip(dipole, finite, strict=True)
    ]
    park = comparison.get("experiment_park", {})
    park_rows = [
        [
            e(fmt_value(d["master_mass_kg"])),
            "—" if d["t_min_m"] is None else f"{d['t_min_m'] * 1e3:.3f}",
            "—" if f["t_min_m"] is None else f"{f['t_min_m'] * 1e3:.3f}",
        ]
        for d, f in zip(park.get("dipole", []), park.get("finite", []), strict=True)
    ]
    figure = ""
    try:
        from ..figures.dipole_error import dipole_error_map, plot_dipole_error_map  # noqa: PLC0415
        from ..figures.style import save_figure  # noqa: PLC0415

        points = ctx.extras.get("points") or 31
        ds = dipole_error_map(
            ctx.robot, points=max(5, min(int(points), 31)), table_spec=ctx.table_spec
        )
        axes = plot_dipole_error_map(ds)
        files = save_figure(
            axes[0].figure, ctx.out_dir / FIGURES_DIR / "dipole_error", ctx.figure_formats
        )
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
        + html_table(
            ["phase", "point dipoles (paper)", "finite magnets (Magpylib)"], rows, "phases"
        )
        + (
            "<h3>Experiment 1 with both models</h3>"
            + html_table(
                ["master mass (kg)", "t<sub>min</sub> dipole (mm)", "t<sub>min</sub> finite (mm)"],
                park_rows,
                "numbers",
            )
            if park_rows
            else ""
        )
        + figure
    )


def data_section(ctx: ReportContext) -> str:
    """The report's list of the data files written beside it."""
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
    kinds = ["nc", "csv", "png"] + (["svg"] if any("svg" in f.files for f in ctx.figures) else [])
    for f in ctx.figures:
        cells = [f'<a href="#{e(f.name)}">{e(f.name)}</a>', e(f.title.split(" - ", 1)[-1])]
        for kind in kinds:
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
    editing = (
        "SVG for editing."
        if "svg" in kinds
        else "SVG for editing: <code>upsidedown run --svg</code> or <code>upsidedown figures"
        "</code>."
    )
    headers = ["figure", "shows", "NetCDF", "CSV", "PNG", "SVG"][: 2 + len(kinds)]
    table = (
        "<p>Data behind each figure: NetCDF (with units and attributes) and CSV (one row per "
        f"point), SI units; {editing}</p>" + html_table(headers, rows, "files")
        if rows
        else ""
    )
    return f'<h2>Data files</h2><ul class="files">{lis}</ul>{table}'
