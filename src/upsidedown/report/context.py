"""What the report's section builders see, and the small HTML helpers they share."""

from __future__ import annotations

import html
import math
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..design import Robot

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "FIGURES_DIR",
    "SectionBuilder",
    "ReportContext",
    "e",
    "fmt_value",
    "html_table",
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
    figure_formats: tuple[str, ...] = ("png",)  # the formats figures are written in

    def add_data_file(self, path: str | os.PathLike, label: str) -> None:
        """List a file written under ``out_dir`` in the data section (relative link)."""
        rel = Path(os.path.relpath(Path(path), self.out_dir)).as_posix()
        self.data_files.append((label, rel))


#: Escape user text for HTML.
e = html.escape


def fmt_value(value: Any, digits: int = 4) -> str:
    """``value`` for a report table: ``digits`` significant digits (in its own unit), yes/no, or a
    dash for None and non-finite values.
    """
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "—"
        return f"{value:.{digits}g}"
    return str(value)


def html_table(headers: Iterable[str], rows: Iterable[Iterable[str]], cls: str = "") -> str:
    """An HTML table of ``headers`` and ``rows`` (cells already escaped HTML), with the CSS class
    ``cls``.
    """
    head = "".join(f"<th>{h}</th>" for h in headers)
    body = "\n".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>\n{body}\n</tbody></table>'
