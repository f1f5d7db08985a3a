"""How the compiled loops' results are compared with the NumPy path's, field by field."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np

from upsidedown.statics.roots import find_equilibrium
from upsidedown.statics.tracks import cylinder_track


def _fields(want, got):
    for field in dataclasses.fields(want):
        a = np.asarray(getattr(want, field.name))
        b = np.asarray(getattr(got, field.name))
        assert b.dtype == a.dtype and b.shape == a.shape, field.name
        yield field.name, a, b


def ulps(got, want):
    """``|got - want|`` in units in the last place of ``want`` (0 where both are NaN, NaN where
    only one is)."""
    with np.errstate(invalid="ignore"):
        error = np.abs(got - want) / np.spacing(np.abs(want))
    return np.where(np.isnan(got) & np.isnan(want), 0.0, error)


def assert_same(want, got):
    """Every field the same to the last bit (NaN where NaN)."""
    for name, a, b in _fields(want, got):
        np.testing.assert_array_equal(b, a, err_msg=name)


#: The share of a bent batch's points whose search may take another number of Illinois steps.
STEPS_DIFFER_MAX = 0.01
#: The equilibrium search's tolerance (m of the slave's travel): ``find_equilibrium``'s.
XTOL_M = inspect.signature(find_equilibrium).parameters["xtol_m"].default
#: The slave's position: in units of the track's q (rad on a bend), and in metres.
IN_UNITS_OF_Q = ("slave_position", "slave_angle_rad")
#: a distance to the slave's magnets moves by no more than they do
IN_METRES = ("slave_offset_m", "slave_x_m", "slave_y_m", "magnet_clearance_m")


def assert_close(want, got, length_per_q):
    """A bend's results, the compiled turn's sine and cosine within 1 ulp of NumPy's (the
    track's metres of travel per unit of q ``length_per_q`` broadcasting to them):

    - the same flags, failures and NaNs;
    - the slave's equilibrium (its position, offset, centre, and its magnets' gap to the
      master's) within the search's own tolerance, :data:`XTOL_M` of travel;
    - every other number within 1e-12 relative, or 1e-12 of the largest of its quantity in
      the batch (a quantity that crosses zero, as the traction margin, at its own scale); the
      slave's virtual force at the root, zero but for rounding, at the magnetic force's scale;
    - the Illinois steps: where the virtual force at the root is within rounding of zero,
      rounding can send the last steps to the other end of the bracket, and their number
      differs, on at most :data:`STEPS_DIFFER_MAX` of the points.
    """
    fields = {name: (a, b) for name, a, b in _fields(want, got)}
    force_scale = _scale(fields["magnetic_force_y_N"][0])
    per_q = np.broadcast_to(length_per_q, fields["slave_position"][0].shape)
    for name, (a, b) in fields.items():
        if name == "iterations":
            differ = np.count_nonzero(a != b)
            assert differ <= STEPS_DIFFER_MAX * max(a.size, 1), (name, differ, a.size)
        elif a.dtype.kind != "f":
            np.testing.assert_array_equal(b, a, err_msg=name)
        elif name in IN_UNITS_OF_Q:  # as metres of travel
            np.testing.assert_allclose(b * per_q, a * per_q, rtol=0, atol=XTOL_M, err_msg=name)
        elif name in IN_METRES:
            np.testing.assert_allclose(b, a, rtol=0, atol=XTOL_M, err_msg=name)
        else:
            scale = force_scale if name == "slave_virtual_force_N" else _scale(a)
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * scale, err_msg=name)


def _scale(values):
    """The largest magnitude among the finite ``values`` (1e-300 where there is none)."""
    finite = np.abs(values[np.isfinite(values)])
    return max(float(finite.max()) if finite.size else 0.0, 1e-300)


def travel_per_q(params, thickness, radius, concave):
    """The bend's metres of the slave's travel per unit of q (its track's ``length_per_q``)."""
    track = cylinder_track(params, np.asarray(thickness, float), np.asarray(radius, float), concave)
    return np.asarray(track.length_per_q)
