"""Property tests of the step limiters (:func:`rotortrim.solver.newton.limit_step`, every mode of ``LIMITERS``).

For random steps, limits and (for "box") random well-conditioned linear models ``r + J dx``:
* no limited change exceeds its limit (the per-component box), for every mode but "none";
* a step inside the limits comes back unchanged, bit for bit, with no variable flagged;
* "uniform" keeps the direction (a positive multiple of the step), "componentwise" keeps every sign;
* "box" is the best step in the box for the linearised residual: no worse than the clipped or the uniformly
  scaled step (both lie in the box), and it reaches the Newton step when that lies inside.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from rotortrim.solver.newton import LIMITERS, limit_step

# no subnormals: scaling 5e-324 by 1/2 underflows to 0, a sign lost to the arithmetic, not to the limiter
VALUE = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, allow_subnormal=False)
LIMIT = st.floats(1e-3, 1e2, allow_nan=False)


@st.composite
def problems(draw, inside: bool | None = None):
    """(dx, max_step, J, r) with dx the Newton step of the linear model: J dx = -r."""
    n = draw(st.integers(1, 6))
    max_step = np.array(draw(st.lists(LIMIT, min_size=n, max_size=n)))
    if inside:
        fractions = np.array(draw(st.lists(st.floats(-1.0, 1.0, allow_subnormal=False), min_size=n, max_size=n)))
        dx = fractions * max_step
    else:
        dx = np.array(draw(st.lists(VALUE, min_size=n, max_size=n)))
    # J = Q diag(s) with singular values 0.1..10: condition <= 100, so the checks below hold to 1e-9
    q, _ = np.linalg.qr(np.array(draw(st.lists(st.lists(st.floats(-1, 1), min_size=n, max_size=n),
                                                   min_size=n, max_size=n))) + 3 * np.eye(n))
    s = np.array(draw(st.lists(st.floats(0.1, 10.0), min_size=n, max_size=n)))
    J = q * s[None, :]
    r = -J @ dx
    return dx, max_step, J, r


def _limit(mode, dx, max_step, J, r):
    return limit_step(dx, max_step, mode, J=J, r=r)


@pytest.mark.parametrize("mode", [m for m in LIMITERS if m != "none"])
@given(problem=problems())
def test_limited_step_stays_in_the_box(mode, problem):
    dx, max_step, J, r = problem
    out, limited = _limit(mode, dx, max_step, J, r)
    assert out.shape == dx.shape and limited.shape == dx.shape and limited.dtype == bool
    assert np.all(np.isfinite(out))
    # box and uniform scale in floating point: at most one rounding beyond the limit
    assert np.all(np.abs(out) <= max_step * (1 + 4e-16)), (out, max_step)
    # a variable that needed limiting is flagged
    assert np.all(limited[np.abs(dx) > max_step])


@pytest.mark.parametrize("mode", LIMITERS)
@given(problem=problems(inside=True))
def test_step_inside_the_limits_is_unchanged(mode, problem):
    dx, max_step, J, r = problem
    out, limited = _limit(mode, dx, max_step, J, r)
    np.testing.assert_array_equal(out, dx)
    assert not limited.any()
    assert out is not dx  # a copy: the caller's array is never aliased


@given(problem=problems())
def test_none_is_the_identity(problem):
    dx, max_step, J, r = problem
    out, limited = limit_step(dx, max_step, "none")
    np.testing.assert_array_equal(out, dx)
    assert not limited.any()


@given(problem=problems())
def test_uniform_keeps_the_direction(problem):
    dx, max_step, _, _ = problem
    out, limited = limit_step(dx, max_step, "uniform")
    ratio = np.max(np.abs(dx) / max_step)
    expected = dx / max(ratio, 1.0)
    np.testing.assert_allclose(out, expected, rtol=1e-15, atol=0)
    if ratio > 1.0:
        # the most-limited variable lands exactly on its limit; nothing changes sign
        k = int(np.argmax(np.abs(dx) / max_step))
        assert abs(out[k]) == pytest.approx(max_step[k], rel=1e-15)
        assert np.all(np.sign(out) == np.sign(dx))
        np.testing.assert_array_equal(limited, dx != 0.0)


@given(problem=problems())
def test_componentwise_clips_each_change_independently(problem):
    dx, max_step, _, _ = problem
    out, limited = limit_step(dx, max_step, "componentwise")
    np.testing.assert_array_equal(out, np.sign(dx) * np.minimum(np.abs(dx), max_step))
    np.testing.assert_array_equal(limited, np.abs(dx) > max_step)


@given(problem=problems())
def test_box_is_the_best_step_in_the_box(problem):
    dx, max_step, J, r = problem
    out, _ = limit_step(dx, max_step, "box", J=J, r=r)

    def residual(step):
        return float(np.linalg.norm(r + J @ step))

    scale = 1e-9 * max(float(np.linalg.norm(r)), 1e-300)  # lsq_linear's tol 1e-12, condition <= 100
    clipped = np.clip(dx, -max_step, max_step)
    uniform = dx / max(float(np.max(np.abs(dx) / max_step)), 1.0)
    assert residual(out) <= residual(clipped) + scale
    assert residual(out) <= residual(uniform) + scale
    if np.all(np.abs(dx) <= max_step):
        np.testing.assert_array_equal(out, dx)


def test_box_needs_the_linear_model():
    with pytest.raises(ValueError, match="needs the Jacobian"):
        limit_step(np.array([2.0]), np.array([1.0]), "box")
    with pytest.raises(ValueError, match="unknown limiter 'clip'.*componentwise"):
        limit_step(np.array([2.0]), np.array([1.0]), "clip")
