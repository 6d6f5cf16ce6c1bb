"""Cheaper ``atan2`` and ``sin``/``cos`` for the kernels (compiled, inlined where called).

The inflow angle phi = atan2(U_P, U_T) of a blade section is the largest single cost of the station loop
when the library's ``atan2`` computes it (a call that also makes the loop save every live floating-point
register around it; docs/performance.md), and it was still called for the stations beyond 33 deg (1-2 % of a
bell206 right-hand side at 30 m/s, measured with ``perf``). Almost every station of a rotor in its flight envelope has
U_T > 0 and |U_P| <= 0.66 U_T (an inflow angle within 33.4 deg); there :func:`atan2_fast` evaluates

    atan(t) = t + t z P(z) / Q(z),    t = U_P / U_T,   z = t^2,

Moshier's rational approximation of the Cephes library (``atan.c``: P of degree 4, Q of degree 5, its
branch for |t| <= 0.66, peak relative error 2.2e-16 there; evaluated homogeneously in U_P^2 and U_T^2 with
one division); everywhere else (reverse flow, large inflow angles, U_T <= 0: the inboard stations of a retreating
blade, a surface in the rotor's wash, the wake's skew) :func:`atan2_fast` first applies Cephes' own argument
reductions (``atan.c``, ``atan2.c``: tan(3 pi / 8), pi/4, the quadrant), so the library's ``atan2`` is called only
for zeros, inf, NaN and magnitudes beyond 1e-30..5e29. Measured against ``numpy.arctan2`` over 2,000,000 random
points of the direct domain: at most 3 ulp apart (0.43 ulp on average), i.e. |error| <= 6.7e-16 |phi| <= 3.9e-16
rad; over every quadrant, within 3 ulp as well (``tests/test_model_angles.py`` checks both).

:func:`cos_sin_near` gives cos and sin of an angle within pi/4 of zero (a blade's flap, the fuselage attitude)
by the polynomial kernels of fdlibm (``k_cos.c``, ``k_sin.c``: Sun Microsystems, as in FreeBSD's libm; the
polynomials' own error below 2^-58 there), and the library's ``cos``, ``sin`` beyond; within 1 ulp of the
library's (tested). Both save a call to the library, which costs more than its arithmetic in these kernels.
No allocation.
"""

import math

from rotortrim._jit import njit

# Cephes atan.c (S. L. Moshier), atan(x) = x + x z P(z)/Q(z) for |x| <= 0.66, z = x^2
_P0 = -8.750608600031904122785e-1
_P1 = -1.615753718733365076637e1
_P2 = -7.500855792314704667340e1
_P3 = -1.228866684490136173410e2
_P4 = -6.485021904942025371773e1
_Q0 = 2.485846490142306297962e1
_Q1 = 1.650270098316988542046e2
_Q2 = 4.328810604912902668951e2
_Q3 = 4.853903996359136964868e2
_Q4 = 1.945506571482613964425e2
#: |y| / x up to which :func:`atan2_fast` uses the rational approximation (Cephes' own bound for it).
NEAR = 0.66


#: tan(3 pi / 8): above it, Cephes reduces atan(t) to pi/2 - atan(1/t); between NEAR and it, to pi/4 + atan((t-1)/(t+1)).
T3P8 = 2.41421356237309504880
_MOREBITS = 6.123233995736765886130e-17  # pi/2 - fl(pi/2) (Cephes)
_PIO2 = 1.5707963267948966
_PIO4 = 0.7853981633974483
_PI = 3.141592653589793


@njit(cache=True, fastmath={"contract", "nsz", "arcp"}, error_model="numpy", inline="always")
def atan_ratio(n, d):
    """atan(n / d) for |n| <= 0.66 d, 1e-30 <= d <= 1e30 (:func:`atan2_fast`'s direct domain; elsewhere a number, inf
    or NaN that means nothing, which a branch-free loop may compute and then replace): t + t z P(z) / Q(z) with
    t = n / d, z = t^2, evaluated as n (Q_h + u P_h) / (d Q_h) with the homogeneous P_h = v^4 P(u / v),
    Q_h = v^5 Q(u / v), u = n^2, v = d^2: one division instead of two (a division costs as much as the rest);
    d within 1e-30..1e30 keeps d^10 finite and normal."""
    u = n * n
    v = d * d
    v2 = v * v
    v3 = v2 * v
    v4 = v2 * v2
    ph = (((_P0 * u + _P1 * v) * u + _P2 * v2) * u + _P3 * v3) * u + _P4 * v4
    qh = ((((u + _Q0 * v) * u + _Q1 * v2) * u + _Q2 * v3) * u + _Q3 * v4) * u + _Q4 * v4 * v
    return n * (qh + u * ph) / (d * qh)


@njit(cache=True, fastmath={"contract", "nsz", "arcp"}, error_model="numpy", inline="always")
def atan2_fast(y, x):
    """atan2(``y``, ``x``) [rad] in every quadrant, within 3 ulp of the library's (module docstring): the rational
    approximation directly where 1e-30 <= x <= 1e30 and |y| <= 0.66 x (a blade section's inflow angle, almost
    always), after Cephes' reductions elsewhere (pi/2 - atan(|x| / |y|) above tan(3 pi / 8), pi/4 + atan((|y| - |x|)
    / (|y| + |x|)) between, pi minus the angle where x < 0, the sign of y). The library's ``atan2`` only where the
    larger of |x|, |y| is below 1e-30 or above 5e29 (zeros, inf and NaN included)."""
    if 1e-30 <= x <= 1e30 and abs(y) <= NEAR * x:
        return atan_ratio(y, x)
    ax = abs(x)
    ay = abs(y)
    big = ax if ax > ay else ay
    if not 1e-30 <= big <= 5e29:  # NaN fails the test too
        return math.atan2(y, x)
    if ay <= NEAR * ax:
        a = atan_ratio(ay, ax)
    elif ay > T3P8 * ax:
        a = _PIO2 + (_MOREBITS - atan_ratio(ax, ay))
    else:
        a = _PIO4 + (0.5 * _MOREBITS + atan_ratio(ay - ax, ay + ax))
    if x < 0.0:
        a = _PI + (2.0 * _MOREBITS - a)
    return math.copysign(a, y)


# fdlibm k_sin.c / k_cos.c: sin(x) = x + x^3 (S1 + x^2 R(x^2)), cos(x) = 1 - x^2/2 + x^4 C(x^2) for |x| <= pi/4
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11
#: |x| [rad] up to which :func:`cos_sin_near` uses the polynomials (fdlibm's own bound for them).
QUARTER_PI = 0.7853981633974483


@njit(cache=True, error_model="numpy", inline="always")
def cos_sin_near(x):
    """(cos x, sin x) of ``x`` [rad]: fdlibm's polynomial kernels for |x| <= pi/4 (module docstring), the
    library's ``cos`` and ``sin`` elsewhere (NaN included)."""
    if abs(x) <= QUARTER_PI:
        z = x * x
        s = x + z * x * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
        r = z * (_C1 + z * (_C2 + z * _C3)) + (z * z) * (z * z) * (_C4 + z * (_C5 + z * _C6))
        hz = 0.5 * z
        w = 1.0 - hz
        return w + (((1.0 - w) - hz) + z * r), s
    return math.cos(x), math.sin(x)


# fdlibm e_rem_pio2.c: pi/2 = PIO2_1 + PIO2_1T, PIO2_1 its first 33 bits (k PIO2_1 is exact for |k| < 2^20)
_PIO2_1 = 1.57079632673412561417e+00
_PIO2_1T = 6.07710050650619224932e-11
_TWO_OVER_PI = 6.36619772367581382433e-01
#: |x| [rad] up to which :func:`cos_sin_reduced` reduces by multiples of pi/2 itself.
REDUCED_MAX = 1e5


@njit(cache=True, error_model="numpy", inline="always")
def cos_sin_reduced(x):
    """(cos x, sin x) of any ``x`` [rad] up to :data:`REDUCED_MAX` in magnitude (a blade azimuth): x = k pi/2 + r
    with |r| <= pi/4 by fdlibm's two-part pi/2 (exact products, the reduction's error below 1e-21 rad there),
    :func:`cos_sin_near` of r and the quadrant k mod 4; within 2.2e-16 of the library's (tested). The library's
    ``cos`` and ``sin`` beyond (inf and NaN included)."""
    if abs(x) <= REDUCED_MAX:
        k = math.floor(x * _TWO_OVER_PI + 0.5)
        c, s = cos_sin_near((x - k * _PIO2_1) - k * _PIO2_1T)
        q = int(k) & 3
        if q == 0:
            return c, s
        if q == 1:
            return -s, c
        if q == 2:
            return -c, -s
        return s, -c
    return math.cos(x), math.sin(x)
