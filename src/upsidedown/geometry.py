"""Frames, contact points and slave poses (paper Eq. 4-7 and Eq. 14), batched.

Every function works on NumPy arrays that broadcast against each other, in SI units.

A cart's contact geometry is computed in the cart's own frame (origin at its magnet centre,
``y`` from the sheet into the cart). It does not depend on where the cart sits along the
sheet, only on the cart and the surface: on a flat sheet the contacts are ``(x, -h)`` with
normal ``(0, 1)``; on a circle of radius ``rho`` the point-like skid lies on the circle and the
wheel of radius ``R`` is tangent to it (Section 3.3), which fixes the projection ``Omega`` of
the cylinder axis in the cart frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "CartContacts",
    "cart_contacts",
    "gravity_direction",
    "rotate",
    "planar_slave_pose",
    "cylinder_slave_pose",
    "aligned_slave_angle",
    "rectangle_corners",
    "rectangle_gap",
    "rectangle_circle_clearance",
    "ramp_sheet_thickness",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CartContacts:
    """Contact geometry of a cart in its own frame (arrays broadcast over design batches).

    Attributes
    ----------
    wheel, skid : tuple (x, y) of arrays, m
        Contact points ``P_0`` (wheel) and ``P_1`` (skid).
    wheel_normal, skid_normal : tuple (x, y) of arrays
        Unit normals of the surface at the contacts, pointing from the sheet into the cart.
    wheel_tangent, skid_tangent : tuple (x, y) of arrays
        Unit tangents at the contacts pointing along the cart's own +x.
    axis : tuple (x, y) of arrays, m, or None
        Projection ``Omega`` of the cylinder axis (None on a flat sheet).
    """

    wheel: tuple[Array, Array]
    skid: tuple[Array, Array]
    wheel_normal: tuple[Array, Array]
    skid_normal: tuple[Array, Array]
    wheel_tangent: tuple[Array, Array]
    skid_tangent: tuple[Array, Array]
    axis: tuple[Array, Array] | None


def rotate(x: ArrayLike, y: ArrayLike, angle: ArrayLike) -> tuple[Array, Array]:
    """Rotate the vector(s) ``(x, y)`` counter-clockwise by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return c * x - s * y, s * x + c * y


def gravity_direction(theta: ArrayLike) -> tuple[Array, Array]:
    """World-down unit vector in the master frame for the path angle ``theta`` (rad).

    ``theta = -pi/2``: master upright on a floor, gravity ``(0, -1)``; ``theta = 0``: vertical
    wall, master climbing, gravity ``(-1, 0)``; ``theta = +pi/2``: ceiling, gravity ``(0, 1)``.
    """
    theta = np.asarray(theta, dtype=float)
    return -np.cos(theta), np.sin(theta)


def _tangent(nx: Array, ny: Array) -> tuple[Array, Array]:
    return ny, -nx


def cart_contacts(
    wheel_x: ArrayLike,
    skid_x: ArrayLike,
    height: ArrayLike,
    wheel_radius: ArrayLike,
    surface_radius: ArrayLike = np.inf,
    concave: bool = True,
) -> CartContacts:
    """Contact points and normals of a cart on a flat or circular surface (own frame).

    Parameters
    ----------
    wheel_x, skid_x : arrays, m
        x of the wheel axle / contact and of the point-like skid, as on a flat sheet.
    height : array, m
        Magnet centre height ``h`` above the flat surface; the skid is at ``(skid_x, -h)`` and
        the wheel axle at ``(wheel_x, -h + R)``.
    wheel_radius : array, m
    surface_radius : array, m
        Radius of the surface the cart touches; ``inf`` for a flat sheet.
    concave : bool
        True when the centre of curvature is on the cart's side (the cart rides inside the
        cylinder), False when the cart rides on the outside.
    """
    given_radius = np.asarray(surface_radius, dtype=float)
    wheel_x, skid_x, height, wheel_radius, radius = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (wheel_x, skid_x, height, wheel_radius)),
        given_radius,
    )
    one = np.ones_like(height)
    zero = np.zeros_like(height)
    # flat or curved is decided by the radii given, not by the (possibly empty) batch: an
    # empty array of radii is a curved surface with no points (empty arrays, axis included)
    if given_radius.size and np.all(np.isinf(given_radius)):
        tangent = (one, zero)
        normal = (zero, one)
        return CartContacts(
            wheel=(wheel_x, -height),
            skid=(skid_x, -height),
            wheel_normal=normal,
            skid_normal=normal,
            wheel_tangent=tangent,
            skid_tangent=tangent,
            axis=None,
        )
    if np.any(np.isinf(given_radius)):
        raise ValueError("surface_radius must be all finite or all infinite in one call")

    # Skid on the circle: |P1 - Omega| = rho. Wheel tangent to it: |H - Omega| = rho -/+ R.
    skid_px, skid_py = skid_x, -height
    axle_x, axle_y = wheel_x, -height + wheel_radius
    r1 = radius
    r2 = radius - wheel_radius if concave else radius + wheel_radius
    dx, dy = axle_x - skid_px, axle_y - skid_py
    dist = np.hypot(dx, dy)
    # distance from the skid, along skid->axle, to the chord of the two intersections
    a = ((r1 - r2) * (r1 + r2) + dist * dist) / (2 * dist)
    half_chord = np.sqrt(np.maximum((r1 - a) * (r1 + a), 0.0))
    ex, ey = dx / dist, dy / dist
    mid_x, mid_y = skid_px + a * ex, skid_py + a * ey
    # perpendicular to skid->axle; pick the intersection on the cart side (+y) if concave
    px, py = -ey, ex
    side = np.where(py >= 0, 1.0, -1.0) * (1.0 if concave else -1.0)
    ox = mid_x + side * half_chord * px
    oy = mid_y + side * half_chord * py
    # contact of the wheel: from Omega through the axle, at distance rho
    ax, ay = axle_x - ox, axle_y - oy
    alen = np.hypot(ax, ay)
    wheel_cx = ox + radius * ax / alen
    wheel_cy = oy + radius * ay / alen
    sign = 1.0 if concave else -1.0  # normal points towards the axis when concave
    wn = (sign * (ox - wheel_cx) / radius, sign * (oy - wheel_cy) / radius)
    sn = (sign * (ox - skid_px) / radius, sign * (oy - skid_py) / radius)
    return CartContacts(
        wheel=(wheel_cx, wheel_cy),
        skid=(skid_px, skid_py),
        wheel_normal=wn,
        skid_normal=sn,
        wheel_tangent=_tangent(*wn),
        skid_tangent=_tangent(*sn),
        axis=(ox, oy),
    )


def planar_slave_pose(
    s: ArrayLike,
    thickness: ArrayLike,
    master_height: ArrayLike,
    slave_height: ArrayLike,
    travel: ArrayLike = 0.0,
    ramp_angle: ArrayLike = 0.0,
) -> tuple[Array, Array, Array]:
    """Slave magnet centre and frame rotation on flat sheets (Eq. 4-6; the signs of
    docs/model.md, "Frames and signs").

    ``Q_f = Xi* + s (cos g, -sin g)`` with ``Xi* = (-L, -(h_r + t + h_f / cos g))``; the slave
    frame is the master frame turned by ``pi - g``. The paper prints ``+h_f/cos g`` and
    ``pi + g`` with its own sign of ``g``; docs/model.md, "Departures from the printed paper",
    fixes them as used here.

    Returns ``(Q_fx, Q_fy, phi)`` in m, m, rad.
    """
    gamma = np.asarray(ramp_angle, dtype=float)
    s = np.asarray(s, dtype=float)
    cg, sg = np.cos(gamma), np.sin(gamma)
    xi_x = -np.asarray(travel, dtype=float)
    xi_y = -(np.asarray(master_height) + np.asarray(thickness) + np.asarray(slave_height) / cg)
    return xi_x + s * cg, xi_y - s * sg, np.pi - gamma + np.zeros_like(s)


def cylinder_slave_pose(
    alpha: ArrayLike,
    master_axis: tuple[ArrayLike, ArrayLike],
    slave_axis: tuple[ArrayLike, ArrayLike],
    concave: bool = True,
) -> tuple[Array, Array, Array]:
    """Slave pose on a cylinder, Eq. 14: ``T = Trans(Omega_r) Rot(beta) Trans(-Omega_f)``.

    ``beta = pi + alpha`` for a master on the concave face and ``pi - alpha`` on the convex
    face, so that a positive misalignment ``alpha`` always puts the slave ahead (+x) of where
    it would be at ``alpha = 0`` (slave frame turned by exactly ``pi``).

    Returns ``(Q_fx, Q_fy, beta)``: the slave magnet centre in the master frame and the slave
    frame rotation.
    """
    alpha = np.asarray(alpha, dtype=float)
    beta = np.pi + (alpha if concave else -alpha)
    ox_f, oy_f = (np.asarray(c, dtype=float) for c in slave_axis)
    qx, qy = rotate(-ox_f, -oy_f, beta)
    return np.asarray(master_axis[0]) + qx, np.asarray(master_axis[1]) + qy, beta


def aligned_slave_angle(
    master_axis: tuple[ArrayLike, ArrayLike],
    slave_axis: tuple[ArrayLike, ArrayLike],
    concave: bool = True,
) -> Array:
    """Misalignment ``alpha`` (rad) at which both magnet centres lie on one radius of the axis."""
    ang_r = np.arctan2(-np.asarray(master_axis[1]), -np.asarray(master_axis[0]))
    ang_f = np.arctan2(-np.asarray(slave_axis[1]), -np.asarray(slave_axis[0]))
    beta = ang_r - ang_f
    alpha = (beta - np.pi) if concave else (np.pi - beta)
    return (alpha + np.pi) % (2 * np.pi) - np.pi


# --------------------------------------------------------------------------- clearances
# Each magnet's body, in the plane of motion, is a rectangle centred at its cart's origin
# ``Q`` and aligned with the cart's frame: ``half_width`` along the cart's x, ``half_length``
# along its y (the magnet's axis). docs/model.md, "Impossible geometry".


def rectangle_corners(
    half_width: ArrayLike, half_length: ArrayLike, cx: ArrayLike, cy: ArrayLike, angle: ArrayLike
) -> tuple[Array, Array]:
    """Corners ``(x, y)``, each of shape ``(..., 4)``, of rectangles centred at ``(cx, cy)`` (m)
    whose own frame is turned by ``angle`` (rad); ``half_width`` along their own x,
    ``half_length`` along their own y (m). Counter-clockwise, from ``(-hw, -hl)``."""
    hw, hl = np.asarray(half_width, dtype=float), np.asarray(half_length, dtype=float)
    local_x = np.stack(np.broadcast_arrays(-hw, hw, hw, -hw), axis=-1)
    local_y = np.stack(np.broadcast_arrays(-hl, -hl, hl, hl), axis=-1)
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    x = np.asarray(cx, dtype=float)[..., None] + c * local_x - s * local_y
    y = np.asarray(cy, dtype=float)[..., None] + s * local_x + c * local_y
    return x, y


def _corner_list(hw, hl, cx, cy, c, s) -> list[tuple[Array, Array]]:
    """The four corners ``(x, y)`` of :func:`rectangle_corners`, as separate arrays, for a
    rotation with cosine ``c`` and sine ``s``."""
    return [(cx + c * x - s * y, cy + s * x + c * y) for x, y in
            ((-hw, -hl), (hw, -hl), (hw, hl), (-hw, hl))]  # fmt: skip


def rectangle_gap(
    first: tuple[ArrayLike, ArrayLike],
    second: tuple[ArrayLike, ArrayLike],
    rx: ArrayLike,
    ry: ArrayLike,
    phi: ArrayLike,
) -> Array:
    """Distance between two rectangles in the plane, m; ``<= 0`` when they touch or overlap.

    ``first = (half_width, half_length)`` is centred at the origin, unturned (the master's
    magnet in the master frame); ``second`` is centred at ``(rx, ry)`` and turned by ``phi``
    (the slave's magnet: its centre and frame rotation in the master frame). Sizes in m
    broadcast with the poses.

    Separated rectangles: the smallest distance of a corner of one from the other (the closest
    points of two disjoint convex polygons include a corner), each a point-to-box distance in
    the other's frame. Overlapping ones (no separating edge normal): the negative
    separating-axis depth. Parallel rectangles (``phi = pi`` everywhere) take the same values
    as two aligned boxes, computed directly.
    """
    rx, ry, phi = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(rx, ry, phi))
    (hw_a, hl_a), (hw_b, hl_b) = (
        tuple(np.asarray(h, dtype=float) for h in pair) for pair in (first, second)
    )
    if np.all(phi == np.pi):  # parallel, as on a flat sheet: two aligned boxes
        out_x = np.abs(rx) - (hw_a + hw_b)  # > 0: apart along x
        out_y = np.abs(ry) - (hl_a + hl_b)
        apart = np.hypot(np.maximum(out_x, 0.0), np.maximum(out_y, 0.0))
        separation = np.maximum(out_x, out_y)
        return np.where(separation > 0, apart, separation)
    c, s = np.cos(phi), np.sin(phi)
    # the second's corners in the first's frame, the first's corners in the second's frame
    b = _corner_list(hw_b, hl_b, rx, ry, c, s)
    a = [(c * (x - rx) + s * (y - ry), c * (y - ry) - s * (x - rx))
         for x, y in _corner_list(hw_a, hl_a, 0.0, 0.0, 1.0, 0.0)]  # fmt: skip

    def apart(values, half):  # gap between the corners' projections and [-half, half]
        low, high = reduce(np.minimum, values), reduce(np.maximum, values)
        return np.maximum(low - half, -half - high)

    separation = reduce(
        np.maximum,
        (apart([x for x, _ in b], hw_a), apart([y for _, y in b], hl_a),
         apart([x for x, _ in a], hw_b), apart([y for _, y in a], hl_b)),
    )  # fmt: skip

    def to_box(points, hw, hl):  # the corners' smallest squared distance from the box
        squares = []
        for x, y in points:  # |x| <= hw, |y| <= hl
            ox, oy = np.maximum(np.abs(x) - hw, 0.0), np.maximum(np.abs(y) - hl, 0.0)
            squares.append(ox * ox + oy * oy)
        return reduce(np.minimum, squares)

    dist = np.sqrt(np.minimum(to_box(b, hw_a, hl_a), to_box(a, hw_b, hl_b)))
    return np.where(separation > 0, dist, separation)


def rectangle_circle_clearance(
    half_width: ArrayLike,
    half_length: ArrayLike,
    axis: tuple[ArrayLike, ArrayLike],
    radius: ArrayLike,
    inside: bool,
) -> Array:
    """Signed clearance (m) of a magnet's body from its cart's face of a bent sheet.

    The body is the rectangle ``|x| <= half_width``, ``|y| <= half_length`` of the cart's own
    frame; the face is the circle of ``radius`` (m) about ``axis`` (the cylinder axis
    ``Omega`` in the cart frame, :func:`cart_contacts`). On a concave face (``inside``: the
    cart rides inside the circle, the sheet lies outside) the clearance is ``radius`` minus
    the body's farthest distance from the axis (a corner); on a convex face (the cart outside,
    the sheet inside) the body's nearest distance from the axis minus ``radius``. ``<= 0``:
    the body reaches into the sheet. A zero-size body gives the magnet centre's clearance.
    """
    hw, hl = np.asarray(half_width, dtype=float), np.asarray(half_length, dtype=float)
    ax, ay = (np.abs(np.asarray(a, dtype=float)) for a in axis)
    radius = np.asarray(radius, dtype=float)
    if inside:
        return radius - np.hypot(ax + hw, ay + hl)
    return np.hypot(np.maximum(ax - hw, 0.0), np.maximum(ay - hl, 0.0)) - radius


def ramp_sheet_thickness(
    x: ArrayLike,
    thickness: ArrayLike,
    travel: ArrayLike,
    ramp_angle: ArrayLike,
    ramp_length: ArrayLike = np.inf,
) -> Array:
    """Thickness of the sheet (m) at ``x`` (m, master frame) on a ramp (Phase D).

    The master surface is flat; the slave surface is flat at ``thickness`` behind the ramp's
    start (``x < -travel``), rises or falls along the ramp at ``ramp_angle`` (rad; > 0
    diverging) for ``ramp_length`` (m of master travel; ``inf``: a ramp without end) and is
    flat again beyond: ``t + clip(x + L, 0, ramp_length) tan(gamma)``. ``<= 0``: the two faces
    of the sheet have met (a converging ramp run out of sheet).
    """
    x = np.asarray(x, dtype=float)
    run = np.clip(x + np.asarray(travel, dtype=float), 0.0, np.asarray(ramp_length, dtype=float))
    return np.asarray(thickness, dtype=float) + run * np.tan(np.asarray(ramp_angle, dtype=float))
