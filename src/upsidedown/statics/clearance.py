"""Whether a configuration can exist: the clearances of the magnets and the sheet (m).

Three distances, each ``<= 0`` for a configuration that cannot exist (docs/model.md,
"Impossible geometry"):

* ``magnet_clearance_m``: the free gap between the two magnets' bodies at the slave's pose
  (:func:`~upsidedown.geometry.rectangle_gap`), ``MAGNETS_TOUCH``;
* ``sheet_clearance_m``: the smaller clearance of a magnet's body from its own cart's face of
  the sheet: ``h - a`` on a flat sheet, the body against the face's circle on a bend
  (:func:`~upsidedown.geometry.rectangle_circle_clearance`), ``MAGNET_IN_SHEET``;
* ``sheet_min_thickness_m``: the sheet's thinnest point under the robot, at the contacts and
  the magnets' bodies of both carts (the sheet's thickness ``t`` on a bend;
  :func:`~upsidedown.geometry.ramp_sheet_thickness` on a ramp), ``SHEETS_MEET``.

A magnet's body is its rectangle in the plane of motion (:class:`~.params.MagnetBodies`): its
given dimensions, or the size its moment needs for a bare point dipole.
"""

from __future__ import annotations

from functools import reduce

import numpy as np
from numpy.typing import NDArray

from ..conditions import Failure
from ..geometry import ramp_sheet_thickness, rectangle_circle_clearance, rectangle_gap
from .compiled import use_compiled
from .compiled_geometry import rectangle_gap as compiled_gap
from .params import Params
from .tracks import Track

__all__ = [
    "Clearances",
    "clearances",
    "master_sheet_clearance",
    "bent_sheet_clearance",
    "geometry_flags",
]

Array = NDArray[np.float64]


class Clearances(tuple):
    """``(magnet_clearance_m, sheet_clearance_m, sheet_min_thickness_m)``, arrays (m)."""

    __slots__ = ()

    def __new__(cls, magnet: Array, sheet: Array, thickness: Array):
        return super().__new__(cls, (magnet, sheet, thickness))

    magnet = property(lambda self: self[0])
    sheet = property(lambda self: self[1])
    thickness = property(lambda self: self[2])


def _last(a: Array, axes: int = 1) -> Array:
    """The smallest value over the last ``axes`` axes (the magnets of one or both carts)."""
    a = np.asarray(a)
    for _ in range(axes):
        a = a[..., 0] if a.shape[-1] == 1 else a.min(axis=-1)
    return a


def _above_surface(height, bodies) -> Array:
    """Each body's clearance from its cart's flat surface, ``h + y - a`` (m), ``(..., K)``."""
    return np.asarray(height)[..., None] + bodies.y - bodies.half_length


def master_sheet_clearance(p: Params) -> Array:
    """The master's magnets' smallest clearance from the flat master surface (docs/model.md,
    "Impossible geometry"), ``h_r - a_r``
    for a single magnet (m)."""
    return _last(_above_surface(p.master.height, p.magnet_bodies.master))


def bent_sheet_clearance(p: Params, track: Track) -> Array:
    """On a bent sheet (a :func:`~.tracks.cylinder_track`), the smaller clearance (m) of a
    magnet's body from its own cart's face of the sheet, the body against the face's circle
    (docs/model.md, "Impossible geometry"); it does not change with the slave's position."""
    mb, sb = p.magnet_bodies.master, p.magnet_bodies.slave
    sheet, concave = track.sheet, bool(track.sheet["concave"])

    def on_circle(bodies, axis, radius, inside):
        ox, oy = (np.asarray(a, dtype=float)[..., None] for a in axis)
        return _last(rectangle_circle_clearance(
            bodies.half_width, bodies.half_length, (ox - bodies.x, oy - bodies.y),
            np.asarray(radius)[..., None], inside=inside,
        ))  # fmt: skip

    master = on_circle(mb, track.master_contacts.axis, sheet["radius"], concave)
    slave = on_circle(sb, track.slave_contacts.axis, sheet["slave_radius"], not concave)
    return np.minimum(master, slave)


def clearances(p: Params, track: Track, qx, qy, phi) -> Clearances:
    """The clearances (m; docs/model.md, "Impossible geometry") with the slave's reference
    point at ``(qx, qy)`` and its frame turned
    by ``phi`` (the pose in the master frame, m and rad; arrays that broadcast with the batch),
    over every magnet of both carts (:class:`~.params.MagnetBodies`)."""
    sheet = track.sheet
    mb, sb = p.magnet_bodies.master, p.magnet_bodies.slave
    qx, qy, phi = (np.asarray(a, dtype=float) for a in (qx, qy, phi))
    c, sn = np.cos(phi), np.sin(phi)
    pair = lambda a: a[..., None, None]  # noqa: E731 - a pose array against (master, slave)
    mx, my, mw, ml = (a[..., :, None] for a in (mb.x, mb.y, mb.half_width, mb.half_length))
    fx, fy, fw, fl = (a[..., None, :] for a in (sb.x, sb.y, sb.half_width, sb.half_length))
    # each slave body's centre in the master frame, from each master body's centre
    rx = pair(qx) + (pair(c) * fx - pair(sn) * fy) - mx
    ry = pair(qy) + (pair(sn) * fx + pair(c) * fy) - my
    # a bent sheet turns the slave with its position: the general gap, compiled where it can be
    gap_of = compiled_gap if track.is_angle and use_compiled(rx.size) else rectangle_gap
    gap = _last(gap_of((mw, ml), (fw, fl), rx, ry, pair(phi)), 2)
    if track.is_angle:
        thickness = sheet["thickness"] + np.zeros_like(gap)
        return Clearances(gap, bent_sheet_clearance(p, track) + np.zeros_like(gap), thickness)
    master = master_sheet_clearance(p)
    slave = _last(_above_surface(p.slave.height, sb))
    args = (sheet["thickness"], sheet["travel"], sheet["gamma"], sheet["ramp_length"])
    if not np.any(sheet["gamma"]):  # no ramp: t + run tan(0) is t, wherever the carts are
        thickness = np.asarray(sheet["thickness"], dtype=float) + np.zeros_like(gap)
        return Clearances(gap, np.minimum(master, slave) + np.zeros_like(gap), thickness)
    # the sheet's thickness changes monotonically along x on a ramp: its thinnest point under
    # the robot is under the foremost or the hindmost contact or body corner of either cart
    mc, sc = track.master_contacts, track.slave_contacts
    one = lambda a: a[..., None]  # noqa: E731 - a pose array against a cart's magnets
    corners = [(sb.x + i * sb.half_width, sb.y + j * sb.half_length)
               for i, j in ((-1, -1), (1, -1), (1, 1), (-1, 1))]  # fmt: skip
    xs = [one(qx) + one(c) * x - one(sn) * y for x, y in corners]  # slave corners, master frame
    xs += [one(qx + c * sc.wheel[0] - sn * sc.wheel[1]), one(qx + c * sc.skid[0] - sn * sc.skid[1])]
    xs += [one(mc.wheel[0]), one(mc.skid[0]), mb.x - mb.half_width, mb.x + mb.half_width]
    low = reduce(np.minimum, (_last(x) for x in xs))
    high = reduce(np.maximum, (-_last(-np.asarray(x)) for x in xs))
    thickness = np.minimum(*(ramp_sheet_thickness(x, *args) for x in (low, high)))
    return Clearances(
        gap, np.minimum(master, slave) + np.zeros_like(gap), thickness + np.zeros_like(gap)
    )


def geometry_flags(c: Clearances) -> NDArray[np.int64]:
    """The impossible-geometry flags (docs/model.md, "Impossible geometry") of
    :class:`Clearances` (each where its distance, m, is
    ``<= 0``)."""
    flags = np.where(c.magnet <= 0, int(Failure.MAGNETS_TOUCH), 0)
    flags = flags | np.where(c.sheet <= 0, int(Failure.MAGNET_IN_SHEET), 0)
    return flags | np.where(c.thickness <= 0, int(Failure.SHEETS_MEET), 0)
