"""Magnets of one cart that would share space: a row closer than a magnet's size, array
magnets whose bodies overlap (sizes in m, in the cart's frame)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._models import Cart, Magnet

__all__ = ["row_spacing_m"]


def _footprint(magnet: Magnet) -> tuple[str, float, float]:
    """A magnet's body seen along its axis (the cart's ``y``): ``("circle", r, r)`` of a
    cylinder (or a dipole recording a diameter), ``("box", half x, half z)`` of a block, or
    ``("point", 0, 0)`` when no size is given, m."""
    if magnet.diameter_m is not None and magnet.shape != "block":
        return "circle", magnet.diameter_m / 2, magnet.diameter_m / 2
    if magnet.width_m is not None and magnet.depth_m is not None and magnet.shape != "cylinder":
        return "box", magnet.width_m / 2, magnet.depth_m / 2
    return "point", 0.0, 0.0


def _bodies_overlap(a: Magnet, pa: tuple[float, ...], b: Magnet, pb: tuple[float, ...]) -> bool:
    """Whether the bodies of magnets ``a`` and ``b`` centred at ``pa``, ``pb`` (x, y, z in the
    cart's frame, m) share volume (touching is fine); two magnets without sizes overlap only
    at the same point."""
    dx, dy, dz = (abs(u - v) for u, v in zip(pa, pb, strict=True))
    if dy >= ((a.length_m or 0.0) + (b.length_m or 0.0)) / 2 and dy > 0:
        return False
    (ka, ax, az), (kb, bx, bz) = _footprint(a), _footprint(b)
    if ka == kb == "point":
        return dx == dz == 0
    if "box" not in (ka, kb) or "circle" not in (ka, kb):  # circles, or boxes and points
        if "circle" in (ka, kb):
            return math.hypot(dx, dz) < ax + bx
        return dx < ax + bx and dz < az + bz
    (hx, hz), r = ((ax, az), bx) if ka == "box" else ((bx, bz), ax)  # a box and a circle
    return math.hypot(max(dx - hx, 0.0), max(dz - hz, 0.0)) < r


def row_spacing_m(magnet: Magnet, axis: str = "x") -> float:
    """The least pitch (m) of a row of ``magnet`` along the cart's ``axis`` ("x" or "z") at
    which neighbours do not overlap: its diameter, or its block's width (x) or depth (z); 0
    for a magnet without sizes."""
    _, half_x, half_z = _footprint(magnet)
    return 2 * (half_z if axis == "z" else half_x)


def _check_magnets_apart(cart: Cart) -> None:
    """Refuse a cart whose own magnets overlap: a row's ``pitch_m`` closer than a magnet's
    size along the row, two ``[[cart.magnets]]`` bodies that share volume (or, without sizes,
    the same place), and a row given together with an array (the array replaces it)."""
    row = cart.magnet_row
    if cart.magnets is not None:
        if row.count > 1:
            raise ValueError(
                f"magnet_row.count = {row.count}: a cart with [[magnets]] tables ignores its "
                "magnet_row; give either the row or the array"
            )
        for j, b in enumerate(cart.magnets):
            for i, a in enumerate(cart.magnets[:j]):
                pa, pb = (a.x_m, a.y_m, a.z_m), (b.x_m, b.y_m, b.z_m)
                if _bodies_overlap(a, pa, b, pb):
                    where = ", ".join(f"{v:g}" for v in pb)
                    raise ValueError(
                        f"magnets.{j} = (x, y, z) ({where}) m: overlaps magnets.{i} at "
                        f"({', '.join(f'{v:g}' for v in pa)}) m; two magnets cannot share "
                        "space: move them apart by at least their size"
                    )
        return
    if row.count == 1:
        return
    size = row_spacing_m(cart.magnet, row.axis)
    if row.pitch_m < size:
        raise ValueError(
            f"magnet_row.pitch_m = {row.pitch_m!r}: the row's magnets ({size * 1e3:g} mm "
            f"across along {row.axis}) would overlap; expected a pitch of at least {size:g} m"
        )
