"""How the compiled loops' results are compared with the NumPy path's, field by field."""

from __future__ import annotations

import dataclasses

import numpy as np


def _fields(want, got):
    for field in dataclasses.fields(want):
        a = np.asarray(getattr(want, field.name))
        b = np.asarray(getattr(got, field.name))
        assert b.dtype == a.dtype and b.shape == a.shape, field.name
        yield field.name, a, b


def assert_same(want, got):
    """Every field the same to the last bit (NaN where NaN)."""
    for name, a, b in _fields(want, got):
        np.testing.assert_array_equal(b, a, err_msg=name)


def assert_close(want, got):
    """The same flags, counters and NaNs; every number within 1e-12 (relative)."""
    for name, a, b in _fields(want, got):
        if a.dtype.kind == "f":
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-300, err_msg=name)
        else:
            np.testing.assert_array_equal(b, a, err_msg=name)
