"""Compiled fixed-step integration loops: one run, a batch of independent runs across the cores, and a free
flight with pilot inputs and rate feedback.

Every method is an explicit Runge-Kutta scheme given by its Butcher tableau (:mod:`rotortrim.sim.methods`,
whose method codes the kernels take), run by one stage loop, :func:`rk_advance`, in every kernel here:

    k_i = f(x_n + dt sum_{j<i} A_ij k_j),    x_{n+1} = x_n + dt sum_i B_i k_i

Every step's first stage is evaluated at the step's start, so the outputs sampled there form an equally
spaced series; averaging the last ``n_avg`` samples of a run whose step is a whole fraction of a rotor
revolution is the exact mean over whole revolutions of every harmonic below the sampling limit.

These are numba's kernels (:mod:`rotortrim._jit`): importing this module imports numba. Python calls
:func:`run_chunk`, :func:`batch_chunk` and :func:`flight_kernel` through the entry points of the same names
in :mod:`rotortrim.sim.entries`, which run the extension compiled ahead of time when it serves the call.
"""

import math

import numpy as np
from numba import prange

from rotortrim._jit import njit
from rotortrim.model.aircraft import aircraft_rhs
from rotortrim.sim.methods import N_STAGES_MAX, RK_A, RK_B, RK_STAGES


@njit(cache=True, error_model="numpy", inline="always")
def rk_advance(x, u, en, hold, method, dt, model, k, xt, y, work):
    """The rest of one explicit Runge-Kutta step of tableau ``method`` once ``k[0]`` holds the derivative at
    ``x``: the later stages into ``k[1:]`` (trial states in ``xt``), then ``x += dt sum_m b_m k_m``, in place.
    Returns the right-hand-side evaluations made (the stages after the first) and whether ``x`` stayed finite.
    The one stage loop of every run (:func:`run_chunk`, :func:`flight_kernel`)."""
    nx = x.shape[0]
    n_stages = RK_STAGES[method]
    for i in range(1, n_stages):
        for j in range(nx):
            dx = 0.0
            for m in range(i):
                dx += (dt * RK_A[method, i, m]) * k[m, j]
            xt[j] = x[j] + dx
        aircraft_rhs(xt, u, en, hold, model, k[i], y, work)  # y was sampled at the first stage
    for j in range(nx):
        dx = 0.0
        for m in range(n_stages):
            dx += RK_B[method, m] * k[m, j]
        x[j] += dt * dx
    for j in range(nx):
        if not math.isfinite(x[j]):
            return n_stages - 1, False
    return n_stages - 1, True


# _nrt=False: no reference counting of the stage rows k[i] it hands to the right-hand side (2-3 % of a bell206 run
# in NRT_incref / NRT_decref, measured with perf; docs/performance.md)
@njit(cache=True, error_model="numpy", _nrt=False)
def run_chunk(x, u_ctrl, en, hold, method, dt, n_steps, n_avg, step_begin, step_end, model, y_sum, rec, k, xt, y,
              work):
    """Integrate ``x`` in place over steps ``step_begin`` to ``step_end - 1`` of a run of ``n_steps`` steps of
    ``dt`` seconds with method code ``method`` (a run cut in chunks gives the same bits as one call).

    ``k`` (``(N_STAGES_MAX, n_x)``) holds the stage derivatives and ``xt`` the trial state. ``y_sum`` (zeroed
    by the caller before the first chunk) accumulates the outputs of the last ``n_avg`` steps of the run.
    ``rec`` (shape ``(n_steps + 1, n_x + n_y)`` or ``(0, 0)``) receives the state and outputs at the start of
    every step, and, in the chunk that ends the run, the final state. Returns the number of right-hand-side
    evaluations of the chunk, negated if the state became non-finite (the run then stops and ``y_sum`` is
    NaN).
    """
    nx = x.shape[0]
    ny = y.shape[0]
    record = rec.shape[0] > 0
    n_rhs = 0
    first_avg = n_steps - n_avg
    for step in range(step_begin, step_end):
        aircraft_rhs(x, u_ctrl, en, hold, model, k[0], y, work)
        n_rhs += 1
        if record:
            for j in range(nx):
                rec[step, j] = x[j]
            for j in range(ny):
                rec[step, nx + j] = y[j]
        if step >= first_avg:
            for j in range(ny):
                y_sum[j] += y[j]
        n_more, finite = rk_advance(x, u_ctrl, en, hold, method, dt, model, k, xt, y, work)
        n_rhs += n_more
        if not finite:
            for j in range(ny):
                y_sum[j] = np.nan
            return -n_rhs
    if record and step_end == n_steps:
        aircraft_rhs(x, u_ctrl, en, hold, model, k[0], y, work)
        for j in range(nx):
            rec[n_steps, j] = x[j]
        for j in range(ny):
            rec[n_steps, nx + j] = y[j]
    return n_rhs


@njit(cache=True, error_model="numpy")
def run_chunk_forwarder(x, u_ctrl, en, hold, method, dt, n_steps, n_avg, step_begin, step_end, model, y_sum, rec, k,
                        xt, y, work):
    """:func:`run_chunk` itself: what the compiled-ahead extension exports for it, so that run_chunk compiles with
    its own options (``_nrt=False``; :data:`rotortrim.sim.aot_build.EXPORTED`)."""
    return run_chunk(x, u_ctrl, en, hold, method, dt, n_steps, n_avg, step_begin, step_end, model, y_sum, rec, k, xt,
                     y, work)


@njit(cache=True, error_model="numpy")
def feedback_controls(rates, u_pilot, gains, rates_ref, u):
    """Write the controls [rad] into ``u``: the pilot's ``u_pilot`` plus the rate feedback
    ``gains @ (rates - rates_ref)`` (``gains`` (N_U, 3) [rad per rad/s], ``rates`` and ``rates_ref`` (p, q, r)
    [rad/s], the latter the trim's)."""
    dp = rates[0] - rates_ref[0]
    dq = rates[1] - rates_ref[1]
    dr = rates[2] - rates_ref[2]
    for c in range(u.shape[0]):
        u[c] = u_pilot[c] + gains[c, 0] * dp + gains[c, 1] * dq + gains[c, 2] * dr


@njit(cache=True, error_model="numpy")
def flight_kernel(x, u_sched, gains, rates_ref, en, n_hold, method, dt, model, rec, u_rec, k, xt, y, work, u,
                  rate_buf, rates, step_begin, step_end):
    """Hold for ``n_hold`` steps, then fly free, for ``u_sched.shape[0]`` steps of ``dt`` seconds in all.

    The same explicit Runge-Kutta loop as :func:`run_chunk`, with controls that change within the run:
    step ``n`` applies the pilot controls ``u_sched[n]`` (rad; held over the step) plus the rate feedback of
    :func:`feedback_controls`. The feedback samples the body rates once per step, at its start (a digital
    controller at the step rate), and feeds back their mean over the last ``rate_buf.shape[0]`` samples: with
    one revolution of samples, a moving average that is a notch at every rotor harmonic, so the rotor's
    n/rev vibration of the rates does not reach the cyclic (the buffer starts filled with the trim's rates,
    ``rates_ref``). ``rates`` is scratch (3). ``rec`` (``(n_steps + 1, n_x + n_y)``) receives the state and
    outputs at the start of every step and the final state, ``u_rec`` (``(n_steps + 1, N_U)``) the controls
    applied there. ``u`` is scratch for the controls. Only the loop's iterations ``step_begin`` to
    ``step_end - 1`` of ``0 .. n_steps`` run (the last one only records the final state), so that the caller
    can run it in chunks with the same bits as one call (:func:`rotortrim._longrun.run_in_chunks`);
    ``rate_buf`` carries the controller's samples from one chunk to the next. Returns the number of
    right-hand-side evaluations of the chunk, negated if the state became non-finite (the run then stops; the rows of ``rec`` not reached are left as
    they were).
    """
    nx = x.shape[0]
    ny = y.shape[0]
    n_steps = u_sched.shape[0]
    n_filt = rate_buf.shape[0]
    if step_begin == 0:
        for i in range(n_filt):
            for c in range(3):
                rate_buf[i, c] = rates_ref[c]
    n_rhs = 0
    for step in range(step_begin, min(step_end, n_steps + 1)):
        # the controller's sample: this step's rates into the moving average
        slot = step % n_filt
        for c in range(3):
            rate_buf[slot, c] = x[3 + c]
        for c in range(3):
            acc = 0.0
            for i in range(n_filt):
                acc += rate_buf[i, c]
            rates[c] = acc / n_filt
        up = u_sched[min(step, n_steps - 1)]
        feedback_controls(rates, up, gains, rates_ref, u)
        for c in range(u.shape[0]):
            u_rec[step, c] = u[c]
        hold = step < n_hold
        aircraft_rhs(x, u, en, hold, model, k[0], y, work)
        for j in range(nx):
            rec[step, j] = x[j]
        for j in range(ny):
            rec[step, nx + j] = y[j]
        if step == n_steps:
            break
        n_rhs += 1
        n_more, finite = rk_advance(x, u, en, hold, method, dt, model, k, xt, y, work)
        n_rhs += n_more
        if not finite:
            return -n_rhs
    return n_rhs


@njit(cache=True, parallel=True)
def batch_chunk(x, u_ctrl, en, hold, method, dt, n_steps, n_avg, step_begin, step_end, model, y_sum, n_rhs,
                scratch, work):
    """Steps ``step_begin`` to ``step_end - 1`` of ``x.shape[0]`` independent runs (rows of every per-run
    array) in parallel over the cores: :func:`run_chunk` per run, the runs cut in the same chunks; run ``i``
    steps ``dt[i]`` seconds (each run's own azimuth-locked step, :meth:`Simulator.dt_for`).

    ``n_rhs`` (zeroed before the first chunk) accumulates each run's right-hand-side evaluations, negated
    once the run became non-finite (it is then skipped); ``y_sum`` ``(n_runs, n_y + n_y)`` accumulates the
    outputs of the last ``n_avg`` steps in columns ``:n_y`` (zeroed before the first chunk; columns
    ``n_y:`` are scratch). ``scratch`` ``(n_runs, N_STAGES_MAX + 1, n_x)`` and ``work`` ``(n_runs, n_w)``.
    """
    n_runs = x.shape[0]
    ny = y_sum.shape[1] // 2
    rec = np.zeros((0, 0))
    for i in prange(n_runs):
        if n_rhs[i] < 0:
            continue
        s = scratch[i]
        n = run_chunk(
            x[i], u_ctrl[i], en[i], hold, method, dt[i], n_steps, n_avg, step_begin, step_end, model,
            y_sum[i, :ny], rec, s[:N_STAGES_MAX], s[N_STAGES_MAX], y_sum[i, ny:], work[i],
        )
        n_rhs[i] = n_rhs[i] + n if n >= 0 else -(n_rhs[i] - n)
