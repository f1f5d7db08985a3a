"""Route output at the edge: the margin plot, the profile CSV and the report section.

Matplotlib is imported only when drawing.
"""

from __future__ import annotations

import math
import os

import numpy as np
from numpy.typing import NDArray

from ..conditions import failure_names
from .evaluate import SLAVE_STATES, RouteResult
from .solve import PROFILE_KEYS

__all__ = [
    "plot_route",
    "write_profile_csv",
    "route_report_section",
]

Array = NDArray[np.float64]


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Index ranges ``[a, b]`` of consecutive True values."""
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if not m and start is not None:
            out.append((start, i - 1))
            start = None
    if start is not None:
        out.append((start, len(mask) - 1))
    return out


def plot_route(result: RouteResult, path: str | os.PathLike | None = None, ax=None):
    """Traction margin (top) and contact forces (bottom) along the route; failures shaded.

    Segment boundaries are dashed lines with the segment numbers; failing stretches are shaded
    red. Writes a PNG to ``path`` when given; returns the Matplotlib figure. Matplotlib is
    imported here only.
    """
    import matplotlib  # noqa: PLC0415 - only when drawing

    if path is not None and ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt  # noqa: PLC0415

    from ..figures.style import MARGIN_FLOOR  # noqa: PLC0415 - the figures only when drawing

    prof = result.profile
    s = prof["s_m"]
    if ax is None:
        fig, (ax_m, ax_f) = plt.subplots(
            2, 1, figsize=(11, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 2]}
        )
    else:
        ax_m, ax_f = ax
        fig = ax_m.figure
    # margins clipped as in the surface figures: one spike must not squash the rest
    margin = np.clip(prof["traction_margin"], MARGIN_FLOOR, None)
    clipped = prof["traction_margin"] < MARGIN_FLOOR
    riding = result.slave_state == SLAVE_STATES[0]  # a parked slave's contacts are no condition
    for i in range(len(result.segments)):
        mask = result.segment_index == i
        ax_m.plot(s[mask], margin[mask], color="C0", lw=1.6, marker="." if mask.sum() <= 2 else "")
        ax_f.plot(s[mask], prof["master_wheel_normal_N"][mask], color="C0", lw=1.2)
        ax_f.plot(s[mask], prof["master_skid_normal_N"][mask], color="C1", lw=1.2)
        for key, colour in (("slave_wheel_normal_N", "C2"), ("slave_skid_normal_N", "C3")):
            shown = np.where(riding[mask], prof[key][mask], np.nan)
            ax_f.plot(s[mask], shown, color=colour, lw=1.0, ls="--")
    if np.any(clipped):
        ax_m.axhline(MARGIN_FLOOR, color="C0", ls=":", lw=1.0,
                     label=f"on this line: T_μ below {MARGIN_FLOOR:g} (clipped)")  # fmt: skip
        ax_m.legend(fontsize=8, loc="lower right", framealpha=0.85)
    from matplotlib.lines import Line2D  # noqa: PLC0415

    ax_f.legend(
        [Line2D([], [], color=c, ls=ls) for c, ls in (("C0", "-"), ("C1", "-"), ("C2", "--"),
                                                     ("C3", "--"))],
        ["master wheel R⊥0r", "master skid R⊥1r", "slave wheel F⊥0f", "slave skid F⊥1f"],
        fontsize=8, ncol=4, loc="best", framealpha=0.85,
    )  # fmt: skip
    for a in (ax_m, ax_f):
        for seg in result.segments:
            a.axvline(seg.start_m, color="0.6", ls=":", lw=0.8)
        for lo, hi in _runs(result.failures != 0):
            left, right = s[max(lo - 1, 0)], s[hi]
            short = 0.006 * max(result.length_m, 1e-9)  # keep short failures visible
            if right - left < short:
                mid = 0.5 * (left + right)
                left, right = mid - short / 2, mid + short / 2
            a.axvspan(left, right, color="red", alpha=0.25, lw=0)
        a.axhline(0.0, color="k", lw=0.8)
        a.grid(alpha=0.3)
    top = ax_m.get_ylim()[1]
    for seg in result.segments:
        mid = 0.5 * (seg.start_m + seg.end_m)
        ax_m.text(mid, top, str(seg.index), ha="center", va="bottom", fontsize=8)
    if result.first_failure is not None:
        ax_m.axvline(result.first_failure.s_m, color="red", lw=1.2)
    ax_m.set_ylabel(f"traction margin $T_\\mu$ (clipped at {MARGIN_FLOOR:g})")
    ax_f.set_ylabel("normal force (N)")
    ax_f.set_xlabel("path coordinate s: master travel along the route (m)")
    status = "works" if result.ok else "FAILS (red: failing stretches, line: first failure)"
    ax_m.set_title(
        f"{result.route.name} with {result.robot.name}: {status}; segments numbered above",
        fontsize=10,
        pad=16,
    )
    fig.tight_layout()
    if path is not None:
        from ..io import atomic_write  # noqa: PLC0415

        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png", dpi=110)
        plt.close(fig)
    return fig


def write_profile_csv(result: RouteResult, path: str | os.PathLike) -> None:
    """The profile along the route as CSV (SI units in the column names).

    An empty cell is undefined: the point's ``failures`` say why, or its ``slave`` column
    (``none``: the master alone, no slave quantities; no bumper force but ``parked``).
    """
    import csv  # noqa: PLC0415

    from ..io import atomic_write  # noqa: PLC0415

    keys = [k for k in PROFILE_KEYS if k != "s_m"]
    with atomic_write(path) as fh:
        writer = csv.writer(fh)
        header = ["s_m", "segment", "segment_name", "kind", "position", "slave", *keys]
        writer.writerow([*header, "failures"])
        for j in range(len(result.profile["s_m"])):
            i = int(result.segment_index[j])
            seg = result.route.segment[i]
            row = [f"{result.profile['s_m'][j]:.6g}", i, result.route.label(i), seg.kind]
            row.append(result.labels[j] if result.labels else "")
            row.append(str(result.slave_state[j]))
            for k in keys:
                v = float(result.profile[k][j])
                row.append(f"{v:.6g}" if math.isfinite(v) else "")
            row.append(";".join(failure_names(int(result.failures[j]))))
            writer.writerow(row)


def route_report_section(result: RouteResult, figure: str | None = "route.png") -> str:
    """HTML fragment for the report: verdict, a table of segments, the margin figure.

    ``figure`` is the PNG's path relative to the report page (None: no figure).
    """
    import html  # noqa: PLC0415

    e = html.escape
    rows = []
    for seg in result.segments:
        margin = "undefined" if seg.worst_margin is None else f"{seg.worst_margin:.3f}"
        verdict = "works" if seg.works else "FAILS"
        what = (
            e(seg.first_failure.position + ": " + ", ".join(seg.first_failure.failures))
            if seg.first_failure is not None
            else "weakest: " + e(seg.weakest)
        )
        cls = "ok" if seg.works else "fail"
        rows.append(
            f'<tr class="{cls}"><td>{seg.index}</td><td>{e(seg.name)}</td><td>{e(seg.kind)}</td>'
            f"<td>{seg.start_m:.3f}&ndash;{seg.end_m:.3f}</td><td>{verdict}</td>"
            f"<td>{margin}</td><td>{what}</td></tr>"
        )
    verdict = e(result.verdict())
    head = "works" if result.ok else "fails"
    parts = [
        f"<h2>Route: {e(result.route.name)}</h2>",
        f"<p>{e(result.route.description)}</p>" if result.route.description else "",
        f"<p><strong>The design {head} on this route</strong>"
        f"{'' if result.magnet_model == 'dipole' else ' (finite magnets)'}: {verdict}.</p>",
    ]
    if result.first_failure is not None:
        items = "".join(f"<li>{e(t)}</li>" for t in result.first_failure.explanations)
        parts.append(f"<ul>{items}</ul>")
    parts.append(
        "<table><thead><tr><th>#</th><th>segment</th><th>kind</th><th>s (m)</th>"
        "<th>verdict</th><th>worst T<sub>&mu;</sub></th><th>where / what</th></tr></thead>"
        f"<tbody>{''.join(rows)}</tbody></table>"
    )
    if figure is not None:
        parts.append(
            f'<figure><img src="{e(figure)}" alt="traction margin along the route" '
            'style="max-width:100%"><figcaption>Traction margin and normal forces along the '
            "route (path coordinate: master travel); dotted lines separate the segments, red "
            "shading marks failing stretches.</figcaption></figure>"
        )
    return "\n".join(p for p in parts if p)
