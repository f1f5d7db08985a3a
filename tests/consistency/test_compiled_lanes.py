"""The lanes' search (statics.compiled_lanes) against the NumPy path's virtual force and the
one-point compiled search, lane by lane."""

from __future__ import annotations

import numpy as np
import pytest

import upsidedown as ud
from upsidedown.statics import compiled, compiled_lanes
from upsidedown.statics.balances import Balances
from upsidedown.statics.evaluators import evaluator_for
from upsidedown.statics.tracks import cylinder_track, flat_track

pytest.importorskip("numba")

LANES = compiled_lanes.LANES


def _evaluator(kind: str):
    rng = np.random.default_rng(7)
    n = 3 * LANES + 5  # blocks and a part block
    params = ud.Params.from_robot(
        ud.prototype(), magnet_moment=rng.uniform(0.3, 1.5, n), slave_mass=rng.uniform(0.02, 0.4, n)
    )
    t = rng.uniform(0.0005, 0.008, n)
    theta = rng.uniform(-np.pi, np.pi, n)
    if kind == "flat":
        track = flat_track(params, t, rng.uniform(-0.01, 0.01, n), rng.uniform(0.0, 0.3, n))
    else:
        track = cylinder_track(params, t, rng.uniform(0.05, 1.0, n), kind == "concave")
    return evaluator_for(Balances(params, track, theta))


def _inputs(ev):
    """The arguments of compiled_lanes.search_blocks before the scratch, as dipole_search."""
    n = ev.size
    kind, keys = (compiled.FLAT, compiled.FLAT_KEYS) if ev.flat else (
        compiled.CONCAVE if ev.concave else compiled.CONVEX, compiled.BENT_KEYS)  # fmt: skip
    lines = compiled.point_lines(ev.v, keys + ("aligned", "half", "length_per_q"), (n,))
    design, (rows, alts) = compiled.by_design(
        ev.shape, (ev.design_rows, 1), (ev.design_alternatives, 2)
    )
    return kind, lines[: len(keys)], rows, alts, design, *lines[len(keys) :]


def _fill(ev, start: int):
    """The lanes holding the points ``start`` to ``start + LANES`` (the kernel's own fill)."""
    compiled_lanes.point_functions()
    kind, d, rows, alts, design, aligned, half, length_per_q = _inputs(ev)
    lanes, state, values = compiled_lanes.lane_scratch(25)
    for lane in range(LANES):
        i = start + lane
        compiled_lanes._FILL(lanes, state, lane, tuple(float(x[i]) for x in d), int(design[i]),
                             rows[design[i]], alts[design[i]], aligned[i], half[i],
                             length_per_q[i])  # fmt: skip
    return kind, lanes, state, values, aligned, half


@pytest.mark.parametrize("kind", ["flat", "concave", "convex"])
def test_the_virtual_force_of_every_lane_is_the_numpy_paths(kind):
    ev = _evaluator(kind)
    rng = np.random.default_rng(3)
    for start in (0, LANES, 2 * LANES):
        kind_code, lanes, _, _, aligned, half = _fill(ev, start)
        points = np.arange(start, start + LANES)
        # positions over the whole search window, where contacts lift (other sign patterns)
        q = aligned[points] + half[points] * rng.uniform(-1.0, 1.0, LANES)
        lanes[compiled_lanes.Q : compiled_lanes.Q + LANES] = q
        lanes[compiled_lanes.WANTED : compiled_lanes.WANTED + LANES] = 1.0
        compiled_lanes._VIRTUAL(kind_code, lanes, compiled._PATTERNS, *_constants(ev))
        got = lanes[compiled_lanes.F : compiled_lanes.F + LANES]
        want = ev(q, points)
        if kind == "flat":
            np.testing.assert_array_equal(got, want)
        else:
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-300)
        pulls = lanes[compiled_lanes.PULLS : compiled_lanes.PULLS + LANES]
        assert 0 < pulls.sum() < LANES  # both kinds of lanes were checked


def _constants(ev):
    """The lanes' last arguments: the dipoles' constants, and no force table (point dipoles)."""
    mu0 = float(ev.mu0)
    return 3 * mu0 / (4 * np.pi), mu0 / (4 * np.pi), np.zeros(48), np.zeros(18)


def _one_by_one(ev):
    """compiled.search_point point by point (its own loop), the reference of the lanes."""
    compiled.point_functions()
    kind, d, rows, alts, design, aligned, half, length_per_q = _inputs(ev)
    offsets, order = compiled._grid(25)
    out = []
    for i in range(ev.size):
        r = int(design[i])
        out.append(compiled._POINT(
            kind, tuple(float(x[i]) for x in d), rows[r], alts[r], aligned[i], half[i],
            length_per_q[i], *_constants(ev)[:2], compiled._PATTERNS, offsets, order, 1e-12, 100,
            np.empty(25), np.zeros(25, dtype=bool),
        ))  # fmt: skip
    return [np.array(column) for column in zip(*out, strict=True)]


@pytest.mark.parametrize("kind", ["flat", "concave", "convex"])
def test_lanes_give_the_one_point_search_to_the_last_bit(kind):
    ev = _evaluator(kind)
    got = compiled.dipole_search(ev)  # the lanes' loop
    want = _one_by_one(ev)
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)
    assert got[1].any() and not got[1].all()  # found and not found


def test_a_grid_of_ordinary_points_needs_no_fallback():
    """Every lane of ordinary points brackets its root on the grid itself: the fall-back on
    the one-point search is for humps and slaves that fall off, not a hidden slow path."""
    params = ud.Params.from_robot(ud.prototype())
    for track in (flat_track(params, 0.003, 0.0, 0.0), cylinder_track(params, 0.003, 0.3, True)):
        theta = np.linspace(-1.2, 1.2, LANES)
        ev = evaluator_for(Balances(params, track, theta))
        kind, lanes, state, values, _, _ = _fill(ev, 0)
        offsets, order = compiled._grid(25)
        compiled_lanes._LANES(kind, LANES, lanes, state, values, np.zeros(25, dtype=bool),
                              compiled._PATTERNS, offsets, order, 1e-12, 100,
                              *_constants(ev))  # fmt: skip
        assert not state[compiled_lanes.FALLBACK : compiled_lanes.FALLBACK + LANES].any()
        position = lanes[compiled_lanes.LOW : compiled_lanes.LOW + LANES]
        np.testing.assert_array_equal(position, _one_by_one(ev)[0])
