"""The scalar reference's clearances (docs/model.md, "Impossible geometry"), computed the slow
way: sampled outlines, point-in-rectangle tests and numerical minimisation, one configuration
at a time. The batched core's closed forms (:mod:`upsidedown.statics.clearance`) are tested
against these (:mod:`upsidedown.reference`).

A magnet's body is the rectangle ``|x| <= hw``, ``|y| <= hl`` of its cart's own frame (SI).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import lsq_linear, minimize_scalar

__all__ = ["outline", "bodies_gap", "circle_clearance", "ramp_thickness", "SAMPLES"]

#: Points per edge of a sampled outline.
SAMPLES = 400


def _corners(hw: float, hl: float) -> list[np.ndarray]:
    return [np.array(c) for c in ((-hw, -hl), (hw, -hl), (hw, hl), (-hw, hl))]


def outline(hw: float, hl: float, samples: int = SAMPLES) -> np.ndarray:
    """``(4 samples, 2)`` points on the rectangle's boundary (own frame), corners included."""
    corners = _corners(hw, hl)
    s = np.linspace(0.0, 1.0, samples, endpoint=False)[:, None]
    return np.vstack([corners[i] + s * (corners[(i + 1) % 4] - corners[i]) for i in range(4)])


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _inside_depth(points: np.ndarray, centre, angle: float, hw: float, hl: float) -> float:
    """How deep the deepest of ``points`` (master frame) lies inside the rectangle at
    ``centre`` turned by ``angle``; <= 0 when none is inside."""
    local = (points - np.asarray(centre)) @ _rotation(angle)  # rows times R: R^T p
    depth = np.minimum(hw - np.abs(local[:, 0]), hl - np.abs(local[:, 1]))
    return float(depth.max())


def _convex_distance(master_half, slave_half, centre: np.ndarray, rot: np.ndarray) -> float:
    """Distance between the two filled rectangles: the smallest ``|p - (centre + rot v)|`` over
    ``p`` in the master's box and ``v`` in the slave's, a bounded linear least-squares problem
    solved exactly by :func:`scipy.optimize.lsq_linear` (bounded-variable least squares)."""
    (hw_r, hl_r), (hw_f, hl_f) = master_half, slave_half
    a = np.hstack([np.eye(2), -rot])
    res = lsq_linear(
        a, centre, bounds=([-hw_r, -hl_r, -hw_f, -hl_f], [hw_r, hl_r, hw_f, hl_f]), method="bvls"
    )
    return float(np.hypot(*(a @ res.x - centre)))


def bodies_gap(master_half, slave_half, slave_centre, phi: float) -> float:
    """Free gap between the master's body (at the origin) and the slave's (at ``slave_centre``,
    its frame turned by ``phi``), m. Overlapping bodies (a sampled boundary point of one inside
    the other) give minus the deepest such point's depth."""
    rot = _rotation(phi)
    centre = np.asarray(slave_centre, dtype=float)
    a = outline(*master_half)
    b = outline(*slave_half) @ rot.T + centre
    depth = max(
        _inside_depth(a, centre, phi, *slave_half), _inside_depth(b, (0.0, 0.0), 0.0, *master_half)
    )
    if depth >= 0:
        return -depth
    return _convex_distance(master_half, slave_half, centre, rot)


def circle_clearance(half, axis, radius: float, inside: bool) -> float:
    """Clearance of a body from a circle of ``radius`` about ``axis`` (own frame, m): inside
    the circle, ``radius`` minus the farthest boundary point's distance; outside, the nearest
    point's distance minus ``radius`` (each edge minimised numerically)."""
    omega = np.asarray(axis, dtype=float)
    distance = np.hypot(*(outline(*half) - omega).T)
    if inside:
        return radius - float(distance.max())  # the outline's corners are sampled exactly
    corners = _corners(*half)
    nearest = float(distance.min())
    for i in range(4):
        p0, p1 = corners[i], corners[(i + 1) % 4]
        res = minimize_scalar(
            lambda s, p0=p0, p1=p1: float(np.hypot(*(p0 + s * (p1 - p0) - omega))),
            bounds=(0.0, 1.0),
            method="bounded",
            options={"xatol": 1e-12},
        )
        nearest = min(nearest, float(res.fun))
    return nearest - radius


def ramp_thickness(x: float, thickness: float, travel: float, gamma: float, length: float):
    """The ramp's sheet thickness at ``x`` (master frame, m): flat ``t`` behind the ramp's
    start at ``x = -L``, then sloping at ``gamma`` for ``length``, then flat again."""
    along = x + travel
    if along <= 0:
        return thickness
    return thickness + min(along, length) * math.tan(gamma)
