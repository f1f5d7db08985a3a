"""The report's section on headings: the three-dimensional model's verdict on a wall and the
worst heading at each inclination (docs/model.md, "Heading and the lateral direction
(three-dimensional model)"). It formats :func:`upsidedown.spatial.wall_verdict` and
:meth:`upsidedown.spatial.HeadingMap.worst_by_inclination`; no physics here."""

from __future__ import annotations

from ..design import Robot
from .context import ReportContext, e, fmt_value, html_table

__all__ = ["compute_headings", "headings_section"]

#: Inclinations the report's table lists, degrees (floor, wall, ceiling and between).
TABLE_THETAS_DEG = (-90.0, -60.0, -30.0, 0.0, 30.0, 60.0, 90.0)


def compute_headings(robot: Robot) -> dict:
    """The verdict on a wall and the worst heading per inclination, as plain data."""
    import numpy as np  # noqa: PLC0415

    from ..spatial import SIDE_SPLIT_MODEL, SLAVE_MODEL, heading_map, wall_verdict  # noqa: PLC0415

    hmap = heading_map(robot, thetas_rad=np.radians(TABLE_THETAS_DEG), points=37)
    return {
        "wall": wall_verdict(robot).to_dict(),
        "worst": hmap.worst(),
        "by_inclination": hmap.worst_by_inclination(),
        "models": {"side_split": SIDE_SPLIT_MODEL, "slave": SLAVE_MODEL},
    }


def headings_section(ctx: ReportContext) -> str:
    """The report's section on headings (the wall's verdict and each angle's worst heading); empty
    without a headings analysis.
    """
    data = ctx.analyses.get("headings")
    if not data:
        return ""
    wall = data["wall"]
    verdict = '<span class="ok">works</span>' if wall["works"] else '<span class="bad">FAILS</span>'
    rows = [
        [
            f"{r['theta_deg']:+.0f}",
            f"{r['worst_heading_deg']:g}",
            e(fmt_value(r["worst_margin"], 3)),
            "every condition holds"
            if not r["failures"]
            else e(", ".join(n.replace("_", " ") for n in r["failures"])),
        ]
        for r in data["by_inclination"]
    ]
    worst = data["worst"]
    return (
        "<h2>Any heading on a flat sheet (three-dimensional model, point dipoles)</h2>"
        f"<p>On a wall at t = {wall['thickness_m'] * 1e3:g} mm: {verdict}: "
        f"{e(wall['verdict'])} (headings {wall['step_deg']:g}° apart; worst heading "
        f"{wall['worst_heading_deg']:g}°, T<sub>μ</sub> = {e(fmt_value(wall['worst_margin'], 3))})."
        f" Worst over the heading map: ψ = {worst['heading_deg']:g}°, ϑ = "
        f"{worst['theta_deg']:g}°. The traction margin is the worst driven wheel's "
        f"({e(data['models']['side_split'])}); {e(data['models']['slave'])}. The heading map "
        "is among the figures.</p>"
        + html_table(
            ["ϑ (deg)", "worst heading (deg)", "worst T<sub>μ</sub>", "condition there"],
            rows,
            "numbers",
        )
    )
