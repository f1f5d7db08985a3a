"""The cosine and sine of a bend's turn, compiled (Numba), without a call to libm.

On a cylinder the slave's turn ``beta = pi +- q`` changes at every evaluation of the virtual
force, and libm's ``sincos`` (one call a lane and Illinois step) took about 40 % of the bent
loop's time: a call keeps the lanes' loop (:mod:`.compiled_lanes`) from vectorising. Here the
same function is written out so that the compiler vectorises it: fdlibm's reduction by pi/2
(the four-part Cody-Waite split of pi/2 into numbers of 33 bits or fewer, so that ``n * part``
is exact, and the error of each subtraction carried in a tail) and fdlibm's polynomials on
``[-pi/4, pi/4]`` (``__kernel_sin``, ``__kernel_cos``), the quadrant chosen without a branch.

Its results are within 1 ulp of libm's (about 3 % of them differ in the last bit; tested on
millions of angles in ``tests/consistency/test_compiled_trig.py``) for ``|x| <=``
:data:`REDUCED_MAX`; beyond that, :func:`cos_sin` calls libm, and the lanes do for the lanes
beyond it. The bent loops' results agree with the NumPy path's (libm's ``sin`` and ``cos``)
within the search's tolerance (1e-12 m of travel) and 1e-12 of each quantity's scale, with
the same flags (docs/model.md, "Numerical method").
"""

from __future__ import annotations

import numpy as np

from .compiled import CONCAVE

__all__ = ["REDUCED_MAX", "cos_sin_reduced", "cos_sin", "turn", "turn_cos_sin", "point_functions"]

#: The largest ``|x|`` (rad) :func:`cos_sin_reduced` reduces exactly: the quadrant's number
#: ``n`` stays below 2**17, so that ``n`` times the first part of pi/2 (33 bits) is exact.
REDUCED_MAX = 2.0e5

# pi/2 = PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T (fdlibm's e_rem_pio2.c: 33 + 33 + 33 + 53 bits)
PIO2_1 = 1.57079632673412561417e00
PIO2_2 = 6.07710050630396597660e-11
PIO2_3 = 2.02226624871116645580e-21
PIO2_3T = 8.47842766036889956997e-32
TWO_OVER_PI = 6.36619772367581382433e-01
# fdlibm's k_sin.c and k_cos.c: sin and cos on [-pi/4, pi/4] within 1 ulp
S1, S2, S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
S4, S5, S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
C1, C2, C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
C4, C5, C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


def cos_sin_reduced(x):
    """``(cos x, sin x)`` of an angle ``x`` (rad, ``|x| <=`` :data:`REDUCED_MAX`), each within
    1 ulp of libm's, with no branch and no call (so that a loop over many angles vectorises);
    NaN for NaN or an infinite ``x``. Beyond :data:`REDUCED_MAX` the result is wrong: callers
    check (:func:`cos_sin`; docs/model.md, "Numerical method")."""
    n = np.floor(x * TWO_OVER_PI + 0.5)  # the nearest multiple of pi/2
    # x - n pi/2 as hi + lo: n * PIO2_1 is exact and so is x minus it (x is near it); the
    # rounding error of each later subtraction goes into the tail lo
    r = x - n * PIO2_1
    w = n * PIO2_2
    y = r - w
    lo = (r - y) - w
    w = n * PIO2_3
    hi = y - w
    lo = lo + ((y - hi) - w) - n * PIO2_3T
    z = hi * hi
    v = z * hi
    s = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))
    sin_r = hi - ((z * (0.5 * lo - v * s) - lo) - v * S1)
    zz = z * z
    c = z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6))
    half_z = 0.5 * z
    one = 1.0 - half_z
    cos_r = one + (((1.0 - one) - half_z) + (z * c - hi * lo))
    # the quadrant n mod 4: (cos, sin) of r turned by n quarter turns
    quadrant = n - 4.0 * np.floor(n * 0.25)
    swap = (quadrant == 1.0) | (quadrant == 3.0)
    cos_x = sin_r if swap else cos_r
    sin_x = cos_r if swap else sin_r
    cos_x = -cos_x if (quadrant == 1.0) | (quadrant == 2.0) else cos_x
    sin_x = -sin_x if quadrant >= 2.0 else sin_x
    return cos_x, sin_x


def cos_sin(x):
    """``(cos x, sin x)`` of an angle ``x`` (rad): :func:`cos_sin_reduced`, and libm's beyond
    :data:`REDUCED_MAX` (a bend's turns are a few radians: a point's own functions call this,
    the lanes' loops call :func:`cos_sin_reduced` and check; docs/model.md, "Numerical
    method")."""
    if abs(x) > REDUCED_MAX:
        return np.cos(x), np.sin(x)
    return _REDUCED(x)


def turn(kind, q):
    """The slave's turn on a bend of ``kind`` at its position ``q`` (rad):
    ``beta = pi + q`` on the concave face, ``pi - q`` on the convex one (Eq. 14-18;
    docs/model.md, "Numerical method")."""
    return np.pi + (q if kind == CONCAVE else -q)


def turn_cos_sin(kind, q):
    """``(cos beta, sin beta)`` of the slave's :func:`turn` at ``q`` (rad), by :func:`cos_sin`
    (docs/model.md, "Numerical method")."""
    return _COS_SIN(_TURN(kind, q))


_REDUCED = _COS_SIN = _TURN = _TURN_COS_SIN = None


def point_functions():
    """Compile (once a process) :func:`cos_sin_reduced` (inlined where called, so that the
    lanes' loop vectorises), :func:`cos_sin` (called: inlined at every point's turn, it made
    the loops' first compile a quarter to a half longer), :func:`turn` and
    :func:`turn_cos_sin` (inlined; ``_TURN``, ``_TURN_COS_SIN``); returns the first two."""
    global _REDUCED, _COS_SIN, _TURN, _TURN_COS_SIN
    if _COS_SIN is None:
        from .compiled import point_function  # noqa: PLC0415

        _REDUCED = point_function(cos_sin_reduced, inline=True)
        _COS_SIN = point_function(cos_sin)
        _TURN = point_function(turn, inline=True)
        _TURN_COS_SIN = point_function(turn_cos_sin, inline=True)
    return _REDUCED, _COS_SIN
