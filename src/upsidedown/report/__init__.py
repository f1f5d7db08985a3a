"""The HTML report of ``upsidedown run``: one self-contained page, readable offline.

``index.html`` holds the design table (every parameter with its unit, assumed dimensions
flagged), a verdict per phase, every figure of the paper (PNG files in ``figures/`` beside the
page, linked relatively, with their data and, if asked for, their SVG), the model side of the
two experiments as tables, and links to every data file. No script, no external resource: it
opens from disk.

The page is a sequence of sections passed to :func:`build_report` (default
:data:`DEFAULT_SECTIONS`), each a function ``builder(ctx) -> str`` (an HTML fragment, or ``""``
to leave it out) of a :class:`ReportContext`. Add one with :func:`with_section`, e.g. a route's
results (``upsidedown run --route``)::

    from upsidedown.report import DEFAULT_SECTIONS, build_report, with_section

    def route_section(ctx):
        return "<h2>Route</h2>..."

    sections = with_section(DEFAULT_SECTIONS, "route", route_section, after="experiments")
    build_report(robot, "report", sections=sections)

Builders receive ``ctx.analyses`` (what ``run`` computed, :func:`compute_analyses`) and may put
files in ``ctx.out_dir`` and list them with :meth:`ReportContext.add_data_file`.

Modules: :mod:`.context` (the context and HTML helpers), :mod:`.analyses`, :mod:`.sections`
(the standard sections), :mod:`.page` (the page).
"""

from .analyses import compares_magnet_models, compute_analyses
from .context import FIGURES_DIR, ReportContext, SectionBuilder
from .page import DEFAULT_SECTIONS, Section, build_report, report_started, with_section
from .sections import design_rows

__all__ = [
    "ReportContext",
    "SectionBuilder",
    "Section",
    "DEFAULT_SECTIONS",
    "with_section",
    "build_report",
    "report_started",
    "compute_analyses",
    "compares_magnet_models",
    "design_rows",
    "FIGURES_DIR",
]
