"""The finite magnets' table coordinates' arctangent and logarithm, compiled (Numba), without a
branch or a call, so that a loop over the lanes vectorises.

The table's direction ``psi = arctan2(rx, -ry)`` of a slave below the master and its radial
coordinate ``w = ln(1 + (1 - xi) expm1(k)) / k`` (docs/model.md, "Finite magnets") are
computed at every evaluation of the interaction. The lanes' loop
(:mod:`.compiled_finite_lanes`) is bound by the processor's divider (a square root or a
division takes it some 2-3 cycles a lane), and libm's logarithm, which it called before, is a
call for each lane.

- :func:`direction` is fdlibm's ``atan`` (s_atan.c: its breakpoints, its ``atan`` values at
  0.5, 1, 1.5 and infinity in two parts, its polynomial of degree 11) with the reduced
  argument formed from the two sides ``rx`` and ``-ry`` in one division: the quotient
  ``rx / -ry`` and then the reduction's division were two, and the Cephes rational
  approximation used before divided a third time.
- :func:`logarithm` is fdlibm's ``log`` (e_log.c) for ``1 <= x <`` :data:`LOG_MAX`, the power
  of two taken out by comparisons.

Both are within one unit in the last place of libm's (``tests/consistency/
test_compiled_math.py``, against NumPy's); the compiled one-point search and the lanes call
the same functions, so they agree to the last bit.
"""

from __future__ import annotations

__all__ = ["LOG_MAX", "direction", "logarithm"]

#: fdlibm's s_atan.c: ``atan`` at 0.5, 1, 1.5 and infinity in a high and a low part (rad),
#: and the polynomial of ``(atan(x) - x) / x`` in ``x^2`` on ``|x| <= 7/16``.
_ATAN_HI = (4.63647609000806093515e-01, 7.85398163397448278999e-01,
            9.82793723247329054082e-01, 1.57079632679489655800e00)  # fmt: skip
_ATAN_LO = (2.26987774529616870924e-17, 3.06161699786838301793e-17,
            1.39033110312309984516e-17, 6.12323399573676603587e-17)  # fmt: skip
_AT = (3.33333333333329318027e-01, -1.99999999998764832476e-01, 1.42857142725034663711e-01,
       -1.11111104054623557880e-01, 9.09088713343650656196e-02, -7.69187620504482999495e-02,
       6.66107313738753120669e-02, -5.83357013379057348645e-02, 4.97687799461593236017e-02,
       -3.65315727442169155270e-02, 1.62858201153657823623e-02)  # fmt: skip

#: fdlibm's e_log.c: ln 2 in two parts, and the polynomial of log((1 + s) / (1 - s)) in s^2.
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
_LG = (6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01,
       2.222219843214978396e-01, 1.818357216161805012e-01, 1.531383769920937332e-01,
       1.479819860511658591e-01)  # fmt: skip
#: :func:`logarithm` is fdlibm's for ``1 <= x <`` this (the powers of two it takes out);
#: :func:`.compiled_table.constants` refuses a table whose ``w`` would need more.
LOG_MAX = 64.0
_SQRT2 = 1.41421356237309504880


def direction(y, x):
    """``arctan(y / x)`` (rad) for ``x > 0``, ``arctan2(y, x)`` within one unit in the last
    place: fdlibm's ``atan``, its reduced argument ``(y - c x) / (x + c y)`` for its
    breakpoint ``c`` (0, 0.5, 1, 1.5) or ``-x / y`` beyond 2.4375 formed in one division,
    every reduction computed and one kept (the same operations for every lane: no branch).
    Wrong for ``x <= 0``, where the callers call libm (docs/model.md, "Finite magnets")."""
    sign = -1.0 if y < 0 else 1.0
    y = abs(y)
    # fdlibm's ranges of |y / x|: below 7/16, 11/16, 19/16, 39/16, and beyond
    r0 = y >= 0.4375 * x
    r1 = y >= 0.6875 * x
    r2 = y >= 1.1875 * x
    r3 = y >= 2.4375 * x
    # (2y - x) / (2x + y), (y - x) / (y + x), (y - 1.5x) / (x + 1.5y), -x / y
    top = -x if r3 else (y - 1.5 * x if r2 else (y - x if r1 else (2.0 * y - x if r0 else y)))
    bottom = y if r3 else (x + 1.5 * y if r2 else (y + x if r1 else (2.0 * x + y if r0 else x)))
    t = top / bottom
    hi = _ATAN_HI[3] if r3 else (_ATAN_HI[2] if r2 else (_ATAN_HI[1] if r1 else _ATAN_HI[0]))
    lo = _ATAN_LO[3] if r3 else (_ATAN_LO[2] if r2 else (_ATAN_LO[1] if r1 else _ATAN_LO[0]))
    hi = hi if r0 else 0.0
    lo = lo if r0 else 0.0
    z = t * t
    w = z * z
    a = _AT
    s1 = z * (a[0] + w * (a[2] + w * (a[4] + w * (a[6] + w * (a[8] + w * a[10])))))
    s2 = w * (a[1] + w * (a[3] + w * (a[5] + w * (a[7] + w * a[9]))))
    # fdlibm: hi - ((t (s1 + s2) - lo) - t); with hi = lo = 0 it is t - t (s1 + s2)
    return sign * (hi - ((t * (s1 + s2) - lo) - t))


def logarithm(x):
    """``ln x`` for ``1 <= x <`` :data:`LOG_MAX` (the table's ``1 + (1 - xi) expm1(k)``)
    within one unit in the last place of libm's, without a branch or a call: fdlibm's
    ``log``, ``x = 2^k m`` with ``m`` in ``(sqrt(2)/2, sqrt(2)]`` by comparisons (exact), one
    division. Wrong elsewhere: the table's argument stays below ``e^k``, which
    :func:`.compiled_table.constants` checks (docs/model.md, "Finite magnets")."""
    k = 0.0
    scale = 1.0
    for j in range(6):
        above = x > _SQRT2 * 2.0**j
        k = k + 1.0 if above else k
        scale = scale * 0.5 if above else scale
    f = x * scale - 1.0
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG[1] + w * (_LG[3] + w * _LG[5]))
    t2 = z * (_LG[0] + w * (_LG[2] + w * (_LG[4] + w * _LG[6])))
    r = t2 + t1
    half_f2 = 0.5 * f * f
    return k * _LN2_HI - ((half_f2 - (s * (half_f2 + r) + k * _LN2_LO)) - f)
