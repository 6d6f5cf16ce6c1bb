"""The kernels' cheaper atan2 and cos/sin (rotortrim.model.angles) against the library's.

Bounds: atan2_fast's rational approximation is within 3 ulp of a correctly rounded atan2 on its direct domain
and, after Cephes' reductions, in every quadrant (measured over 2,000,000 random points; the reference
numpy.arctan2 may itself be 1 ulp off on another platform's libm, hence 4 ulp here), cos_sin_near's fdlibm kernels
within 1 ulp (2 here, for the same reason). Outside their domains (atan2_fast: zeros, inf, NaN, magnitudes
beyond 1e-30..5e29; cos_sin_near: beyond pi/4) both return the library's value itself.
"""

import math

import numpy as np
import pytest

from rotortrim._jit import njit
from rotortrim.model.angles import (
    NEAR,
    QUARTER_PI,
    REDUCED_MAX,
    T3P8,
    atan2_fast,
    cos_sin_near,
    cos_sin_reduced,
)


@njit(cache=False)
def _atan2_all(y, x, out):
    for i in range(x.shape[0]):
        out[i] = atan2_fast(y[i], x[i])


@njit(cache=False)
def _cos_sin_all(a, c, s):
    for i in range(a.shape[0]):
        c[i], s[i] = cos_sin_near(a[i])


def _ulps(got, ref):
    return np.abs(got - ref) / np.spacing(np.maximum(np.abs(ref), np.finfo(float).tiny))


def test_atan2_fast_within_4_ulp_on_its_direct_domain():
    rng = np.random.default_rng(21)
    x = 10.0 ** rng.uniform(-6.0, 3.0, 200_000)  # U_T from 1 um/s to 1 km/s
    y = x * rng.uniform(-NEAR, NEAR, x.size)
    out = np.empty_like(x)
    _atan2_all(y, x, out)
    assert _ulps(out, np.arctan2(y, x)).max() <= 4.0
    # the edges of the domain and zero
    x = np.array([1.0, 1.0, 1.0, 3.0, 1e-6])
    y = np.array([NEAR, -NEAR, 0.0, 0.0, -NEAR * 1e-6])
    out = np.empty_like(x)
    _atan2_all(y, x, out)
    assert _ulps(out, np.arctan2(y, x)).max() <= 4.0
    assert out[2] == 0.0 and out[3] == 0.0


def test_atan2_fast_within_4_ulp_in_every_quadrant():
    """Reverse flow, large inflow angles, U_T <= 0, the wake's skew: every direction, magnitudes 1e-25..1e25, and the
    edges of Cephes' reductions (|y| / |x| = 0.66 and tan(3 pi / 8) on either side, x = 0 with y of either sign)."""
    rng = np.random.default_rng(23)
    n = 400_000
    phi = rng.uniform(-math.pi, math.pi, n)
    r = 10.0 ** rng.uniform(-25.0, 25.0, n)
    y = np.concatenate([r * np.sin(phi), rng.uniform(-1.0, 1.0, n)])
    x = np.concatenate([r * np.cos(phi), rng.uniform(-1.0, 1.0, n)])
    edges = np.array([NEAR, np.nextafter(NEAR, 1.0), T3P8, np.nextafter(T3P8, 0.0), np.nextafter(T3P8, 3.0), 1.0])
    y = np.concatenate([y, edges, -edges, edges, -edges, [1.0, -1.0, 3e-30, -3e-30]])
    x = np.concatenate([x, np.ones(6), np.ones(6), -np.ones(6), -np.ones(6), [0.0, 0.0, -0.0, 0.0]])
    out = np.empty_like(x)
    _atan2_all(y, x, out)
    assert _ulps(out, np.arctan2(y, x)).max() <= 4.0
    assert np.all(np.sign(out) == np.sign(np.arctan2(y, x)))  # the quadrant, and atan2's sign of zero's halves
    assert out[-4] == math.pi / 2 and out[-3] == -math.pi / 2


@pytest.mark.parametrize(
    "y, x",
    [(0.0, -2.0), (-0.0, -2.0), (0.0, 0.0), (-0.0, -0.0), (1e-32, 1e-31), (-1e-31, -1e-32), (1.0, 1e31), (1e30, -1.0),
     (math.nan, 1.0), (1.0, math.nan), (math.inf, 1.0), (1.0, math.inf), (-math.inf, -math.inf)],
)
def test_atan2_fast_is_the_library_beyond_its_range(y, x):
    got = atan2_fast(y, x)
    ref = math.atan2(y, x)
    assert (math.isnan(got) and math.isnan(ref)) or (got == ref and math.copysign(1.0, got) == math.copysign(1.0, ref))


def test_cos_sin_near_within_2_ulp_and_the_library_beyond():
    rng = np.random.default_rng(22)
    a = np.concatenate([rng.uniform(-QUARTER_PI, QUARTER_PI, 200_000), [0.0, -0.0, 1e-300, QUARTER_PI, -QUARTER_PI]])
    c = np.empty_like(a)
    s = np.empty_like(a)
    _cos_sin_all(a, c, s)
    assert _ulps(c, np.cos(a)).max() <= 2.0
    assert _ulps(s, np.sin(a)).max() <= 2.0
    assert c[-5] == 1.0 and s[-5] == 0.0
    for v in (0.8, -1.0, 3.0, 100.0, 1e6, math.inf, math.nan):
        got_c, got_s = cos_sin_near(v)
        if not math.isfinite(v):  # the kernels' cos and sin of inf are NaN (Python's raise)
            assert math.isnan(got_c) and math.isnan(got_s)
            continue
        assert got_c == math.cos(v) and got_s == math.sin(v)


@njit(cache=False)
def _cos_sin_reduced_all(a, c, s):
    for i in range(a.shape[0]):
        c[i], s[i] = cos_sin_reduced(a[i])


def test_cos_sin_reduced_within_2e16_of_the_library_and_the_library_beyond():
    """cos_sin_reduced (the blade azimuth's cos and sin, any angle up to 1e5 rad) against the library's:
    absolute differences, as its results near zero are where its quadrants meet."""
    rng = np.random.default_rng(23)
    a = np.concatenate([rng.uniform(-10.0, 10.0, 100_000), rng.uniform(-REDUCED_MAX, REDUCED_MAX, 100_000),
                        np.arange(-8, 9) * (math.pi / 4.0), [0.0, -0.0, REDUCED_MAX, -REDUCED_MAX]])
    c = np.empty_like(a)
    s = np.empty_like(a)
    _cos_sin_reduced_all(a, c, s)
    assert np.max(np.abs(c - np.cos(a))) <= 2.3e-16
    assert np.max(np.abs(s - np.sin(a))) <= 2.3e-16
    for v in (1.5e5, -3e7, math.inf, math.nan):
        got_c, got_s = cos_sin_reduced(v)
        if not math.isfinite(v):
            assert math.isnan(got_c) and math.isnan(got_s)
            continue
        assert got_c == math.cos(v) and got_s == math.sin(v)
