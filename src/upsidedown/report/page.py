"""The report page: its sections in order, the navigation and the writing of ``index.html``."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..design import Robot
from ..io import atomic_write
from ..progress import ProgressCallback
from .analyses import compute_analyses
from .context import FIGURES_DIR, ReportContext, SectionBuilder, e
from .headings import headings_section
from .sections import (
    data_section,
    design_section,
    experiments_section,
    figures_section,
    header_section,
    magnet_models_section,
    phases_section,
)

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["Section", "DEFAULT_SECTIONS", "with_section", "build_report", "report_started"]

#: A section of the page: its name (the HTML ``id``) and its builder.
Section = tuple[str, SectionBuilder]

#: The report's standard sections, in order (a tuple: pass another sequence to
#: :func:`build_report`, e.g. from :func:`with_section`, to change them).
DEFAULT_SECTIONS: tuple[Section, ...] = (
    ("header", header_section),
    ("design", design_section),
    ("phases", phases_section),
    ("headings", headings_section),
    ("figures", figures_section),
    ("experiments", experiments_section),
    ("magnet_models", magnet_models_section),
    ("data", data_section),
)


def with_section(
    sections: Sequence[Section],
    name: str,
    builder: SectionBuilder,
    *,
    before: str | None = None,
    after: str | None = None,
) -> tuple[Section, ...]:
    """``sections`` with one added (or replaced, if the name is taken); by default just before
    the data files. ``sections`` itself is not changed.

    ``builder(ctx)`` returns an HTML fragment (escape user text with :func:`html.escape`)
    or ``""`` to leave the section out of this report.
    """
    if before is not None and after is not None:
        raise ValueError("give before= or after=, not both")
    out = list(sections)
    names = [n for n, _ in out]
    if name in names:
        out[names.index(name)] = (name, builder)
        return tuple(out)
    anchor = before or after or "data"
    if anchor not in names:
        raise KeyError(f"no section {anchor!r}; sections: {', '.join(names)}")
    index = names.index(anchor) + (1 if after is not None else 0)
    out.insert(index, (name, builder))
    return tuple(out)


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
    progress: ProgressCallback | None = None,
    extras: dict[str, Any] | None = None,
    table_spec: TableSpec | None = None,
    sections: Sequence[Section] = DEFAULT_SECTIONS,
    svg: bool = False,
) -> Path:
    """Write ``out_dir/index.html`` and the figures (``out_dir/figures/``); returns the page.

    Parameters
    ----------
    robot : Robot — the design.
    out_dir : path — the report folder (created if needed).
    magnet_model : ``"dipole"`` or ``"finite"``.
    analyses : dict — what ``run`` computed (``phases``, ``experiment_park``,
        ``experiment_slip``, ...); computed with :func:`compute_analyses` when None (while the
        figures are made in worker processes).
    figures : figure names (default: every figure of :data:`upsidedown.figures.FIGURES`);
        an empty list makes a report without figures.
    points : int — grid points per axis of the figures (None: their defaults).
    progress : callable or None — receives the figures' progress (:mod:`upsidedown.progress`;
        None: the callback installed, if any).
    extras : dict — anything extra for added sections (``ctx.extras``).
    table_spec : TableSpec — the finite magnets' force-table grid (default: the full grid).
    sections : the page's sections in order (default :data:`DEFAULT_SECTIONS`; add one with
        :func:`with_section`).
    svg : bool — also write every figure as SVG (for editing) beside its PNG, which the page
        shows (the SVG costs about as much again).
    """
    with report_started(
        robot,
        out_dir,
        magnet_model,
        figures=figures,
        points=points,
        progress=progress,
        table_spec=table_spec,
        svg=svg,
    ) as finish:
        if analyses is None:
            analyses = compute_analyses(robot, magnet_model, table_spec)
        return finish(analyses, extras=extras, sections=sections)


@contextlib.contextmanager
def report_started(
    robot: Robot,
    out_dir: str | os.PathLike,
    magnet_model: str = "dipole",
    *,
    figures: Iterable[str] | None = None,
    points: int | None = None,
    progress: ProgressCallback | None = None,
    table_spec: TableSpec | None = None,
    svg: bool = False,
) -> Iterator[Callable[..., Path]]:
    """:func:`build_report` in two steps: the figures start (in worker processes, see
    :func:`upsidedown.figures.figures_started`) when the block is entered, the block computes
    the analyses meanwhile, and the function it receives, ``finish(analyses, extras=None,
    sections=DEFAULT_SECTIONS)``, waits for the figures and writes the page (returns its
    path). The parameters are those of :func:`build_report`::

        with report_started(robot, "report") as finish:
            page = finish(compute_analyses(robot))
    """
    from ..figures import figures_started  # noqa: PLC0415

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = None if figures is None else list(figures)
    formats = ("png", "svg") if svg else ("png",)
    starting = (
        figures_started(
            robot,
            out / FIGURES_DIR,
            only=names,
            magnet_model=magnet_model,
            progress=progress,
            points=points,
            table_spec=table_spec,
            formats=formats,
        )
        if names is None or names
        else contextlib.nullcontext(list)  # no figures: finish() makes none
    )
    with starting as made:

        def finish(
            analyses: dict,
            *,
            extras: dict[str, Any] | None = None,
            sections: Sequence[Section] = DEFAULT_SECTIONS,
        ) -> Path:
            outputs = made()
            ctx = ReportContext(
                robot=robot,
                out_dir=out,
                magnet_model=magnet_model,
                analyses=analyses,
                figures=outputs,
                extras={"points": points, **(extras or {})},
                table_spec=table_spec,
                figure_formats=formats,
            )
            return _write_page(ctx, sections)

        yield finish


def _write_page(ctx: ReportContext, sections: Sequence[Section]) -> Path:
    bodies = [(name, builder(ctx) or "") for name, builder in sections]
    header = next((b for n, b in bodies if n == "header"), "")
    rest = "\n".join(
        f'<section id="{e(n)}">{b}</section>' for n, b in bodies if n != "header" and b
    )
    page = (
        "<!DOCTYPE html>\n"
        '<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>upsidedown report: {e(ctx.robot.name)}</title>"
        f"<style>{_CSS}</style></head><body>"
        f"<header>{header}{_nav(ctx, bodies)}</header>\n{rest}\n"
        "</body></html>\n"
    )
    path = ctx.out_dir / "index.html"
    with atomic_write(path, "w") as fh:
        fh.write(page)
    return path
