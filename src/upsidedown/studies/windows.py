"""Around a design search's optimum: each parameter's feasible window and what binds.

Used by :func:`upsidedown.studies.optimize.search_design`; values are SI (angles in radians).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..conditions import failure_names
from ..quantities import DESIGN_VARIABLES
from ..route import RouteResult

__all__ = ["Window", "feasible_windows", "binding_reasons", "format_value"]


@dataclass(frozen=True)
class Window:
    """The feasible interval of one parameter around the optimum (others held there).

    ``below``/``above`` say what ends it: the failures just outside, or ``"range"`` when the
    search range ends first.
    """

    name: str
    low: float
    high: float
    optimum: float
    below: list[str]
    above: list[str]

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def format_value(name: str, value: float) -> str:
    """``name = value`` with the value as a person reads it (mm, degrees, the SI unit)."""
    var = DESIGN_VARIABLES[name]
    return f"{name} = {var.show(value, 4 if var.kind == 'number' else 3)}"


def feasible_windows(best, bounds, free, batch_of, resolution, points, bisections: int = 10):
    """Feasible interval of each free variable around ``best``, others held at ``best``.

    ``batch_of(columns, resolution)`` evaluates design batches along the route (returns the
    :class:`~upsidedown.route.BatchResult` and the derived-limit violation); ``bounds`` are the
    search box, ``points`` the scan's points per variable, each edge bisected ``bisections``
    times. Returns one :class:`Window` per free variable.
    """
    if not free:
        return []

    def feasible_and_flags(cols):
        batch, derived = batch_of(cols, resolution)
        return batch.ok & (derived == 0), batch.flags

    d = len(free)
    grids = {k: np.linspace(*bounds[k], points) for k in free}
    for k in free:  # a count is scanned and bisected in whole numbers
        if DESIGN_VARIABLES[k].integer:
            grids[k] = np.round(grids[k])
    cols = {k: np.repeat(best[k], d * points) for k in best}
    for i, k in enumerate(free):
        cols[k] = cols[k].copy()
        cols[k][i * points : (i + 1) * points] = grids[k]
    ok, flags = feasible_and_flags(cols)
    ok = ok.reshape(d, points)
    flags = flags.reshape(d, points)
    # bracket the edges of the feasible run holding the optimum
    lo_in, lo_out, hi_in, hi_out = {}, {}, {}, {}
    for i, k in enumerate(free):
        g = grids[k]
        j = int(np.argmin(np.abs(g - best[k])))
        if not ok[i, j]:  # the optimum sits between grid points of a narrow window
            lo_in[k] = hi_in[k] = best[k]
            below, above = g[g < best[k]], g[g > best[k]]
            lo_out[k] = below[-1] if below.size else None
            hi_out[k] = above[0] if above.size else None
            continue
        a = j
        while a > 0 and ok[i, a - 1]:
            a -= 1
        b = j
        while b < points - 1 and ok[i, b + 1]:
            b += 1
        lo_in[k], lo_out[k] = g[a], (g[a - 1] if a > 0 else None)
        hi_in[k], hi_out[k] = g[b], (g[b + 1] if b < points - 1 else None)
    # vectorised bisection of every open edge at once
    edges = [(k, side) for k in free for side in ("lo", "hi")]
    state = {(k, "lo"): [lo_in[k], lo_out[k]] for k in free} | {
        (k, "hi"): [hi_in[k], hi_out[k]] for k in free
    }
    open_edges = [e for e in edges if state[e][1] is not None]
    reason: dict[tuple[str, str], list[str]] = {e: ["range"] for e in edges}
    for _ in range(bisections):
        if not open_edges:
            break
        m = len(open_edges)
        cols = {k: np.repeat(best[k], m) for k in best}
        for r, (k, side) in enumerate(open_edges):
            cols[k] = cols[k].copy()
            inside, outside = state[(k, side)]
            mid = 0.5 * (inside + outside)
            if DESIGN_VARIABLES[k].integer:  # towards the inside: stops next to the edge
                mid = inside + math.trunc((outside - inside) / 2)
            cols[k][r] = mid
        ok_m, flags_m = feasible_and_flags(cols)
        for r, e in enumerate(open_edges):
            mid = cols[e[0]][r]
            if ok_m[r]:
                state[e][0] = mid
            else:
                state[e][1] = mid
                reason[e] = failure_names(int(flags_m[r])) or ["user_limit"]
    for e in open_edges:
        if reason[e] == ["range"]:  # never bisected onto a failure: use the grid's
            k, side = e
            i = free.index(k)
            g = grids[k]
            j = int(np.argmin(np.abs(g - state[e][1])))
            reason[e] = failure_names(int(flags[i, j])) or ["user_limit"]
    return [
        Window(
            name=k,
            low=float(state[(k, "lo")][0]),
            high=float(state[(k, "hi")][0]),
            optimum=float(best[k]),
            below=reason[(k, "lo")],
            above=reason[(k, "hi")],
        )
        for k in free
    ]


def binding_reasons(result: RouteResult, batch, best, bounds, free, windows) -> list[str]:
    """What limits the optimum, in words: the weakest point(s), bounds hit, tight conditions
    and window edges near it."""
    out = []
    worst = result.worst_margin
    w = result.weakest_segment
    out.append(
        f"traction margin {worst:.3f} at its weakest point: segment {w.index} ({w.name}), "
        f"{w.weakest}"
    )
    for seg in result.segments:
        if seg is w or seg.worst_margin is None:
            continue
        if seg.worst_margin - worst < 0.02:
            out.append(
                f"traction margin nearly as low ({seg.worst_margin:.3f}) in segment "
                f"{seg.index} ({seg.name}), {seg.weakest}: the optimum trades the two off"
            )
    for k in free:
        lo, hi = bounds[k]
        span = hi - lo
        if best[k] - lo <= 1e-3 * span:
            out.append(f"{k} at the lower end of its range ({format_value(k, lo)})")
        elif hi - best[k] <= 1e-3 * span:
            out.append(f"{k} at the upper end of its range ({format_value(k, hi)})")
    names = {
        "master_wheel_normal": "master wheel normal force",
        "master_skid_normal": "master skid normal force",
        "slave_wheel_normal": "slave wheel normal force",
        "slave_skid_normal": "slave skid normal force",
        "motor_torque": "motor torque",
    }
    for key, label in names.items():
        s = float(batch.slack[key][0])
        if math.isfinite(s) and s < 0.05:
            what = "of the limit left" if key == "motor_torque" else "of the cart's weight"
            out.append(f"{label} nearly binding: {s:.1%} {what} at its lowest")
    for win in windows:
        span = bounds[win.name][1] - bounds[win.name][0]
        for edge, why in ((win.low, win.below), (win.high, win.above)):
            if why != ["range"] and abs(edge - win.optimum) <= 0.02 * span:
                out.append(
                    f"{win.name} sits at the edge of its feasible window "
                    f"({format_value(win.name, edge)}, beyond: {', '.join(why)})"
                )
    return out
