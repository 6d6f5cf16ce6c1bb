"""The one sweep engine on a definition of its own: the contract (SweepDefinition's rules) is all a model
needs to get every executor, continuation, interrupts that keep the points, checkpoints and resume.

The model: at each point (speed v, altitude h) solve the cubic x^3 + x = v + h/1000 for x (closed form
by Cardano), a one-variable TrimProblem run by the generic solver, so the tests check the engine's own
logic bit for bit and the answers against the closed form.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
from dataclasses import dataclass

import numpy as np
import pytest

pytest.importorskip("xarray", reason="sweep results are xarray Datasets (pip install 'rotortrim[sweep]')")

from rotortrim import signals as S  # noqa: E402
from rotortrim import sweeps as SW  # noqa: E402
from rotortrim.solver import FunctionProblem, solve  # noqa: E402
from rotortrim.sweeps.engine import PointResult, PointRunner, SweepDefinition, run_attrs  # noqa: E402

X = S.Signal("x", "rad", "the root of x^3 + x = v + h/1000")
R = S.Signal("r", "rad", "x^3 + x - v - h/1000")


def cubic_root(c: float) -> float:
    """The real root of x^3 + x - c = 0 (Cardano: one real root, the discriminant is positive)."""
    d = math.sqrt(c * c / 4.0 + 1.0 / 27.0)
    return math.copysign(abs(c / 2.0 + d) ** (1 / 3), c / 2.0 + d) + math.copysign(abs(c / 2.0 - d) ** (1 / 3),
                                                                                  c / 2.0 - d)


@dataclass(frozen=True)
class Cubic(SweepDefinition):
    plan: SW.SweepPlan
    continuation: bool = True
    predictor: str = "secant"
    carry_jacobian: bool = True
    retry_from_zero: bool = True
    branch_check: bool = True
    threads: int | None = None
    interrupt_at: int = -1  # a flat index whose trim raises KeyboardInterrupt (Ctrl-C mid-sweep)
    keep_neighbours: bool = False  # continue after a kept point from it

    variable_signals = (X,)
    residual_signals = (R,)
    output_signals = ()

    def runner(self):
        return _CubicRunner(self)

    def attrs(self, results):
        return {"title": "cubic", "axes": ",".join(a.name for a in self.plan.axes), **run_attrs(results)}

    def resume_problems(self, ds):
        return SW.engine.axes_problems(ds, self.plan) + ([] if ds.attrs.get("title") == "cubic" else ["not a cubic"])

    def continue_after_kept(self, done, point, value):
        if self.keep_neighbours and point.converged:
            return [*done[-1:], (value, np.array(point.x), None)]
        return []


class _CubicRunner(PointRunner):
    def __init__(self, d: Cubic):
        self.d = d
        self.flat_of = {tuple(d.plan.values(i).values()): i for i in range(d.plan.size)}

    def trim(self, values, x0, state, jac):
        if self.flat_of[tuple(values.values())] == self.d.interrupt_at:
            raise KeyboardInterrupt
        c = values["speed"] + values.get("altitude", 0.0) / 1000.0
        p = FunctionProblem(lambda x: [x[0] ** 3 + x[0] - c], ["x"])
        return solve(p, x0 if x0 is not None else [0.0], epsilon=1e-12, max_iterations=50, initial_jacobian=jac)

    def point(self, flat, res, start, elapsed_s):
        return PointResult(index=flat, x=np.array(res.x), fun=np.array(res.residuals), outputs=np.zeros(0),
                           status=res.reason, message=res.message, start=start, iterations=res.nit,
                           simulations=res.nsim, rhs_evaluations=res.nrhs, residual_norm=res.residual_norm,
                           elapsed_s=elapsed_s)


def cubic(**kw) -> Cubic:
    axes = [SW.axis("speed", [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]),
            SW.axis("altitude", [0.0, 500.0, 1000.0])]
    return Cubic(plan=SW.plan(axes), **kw)


def _same(a, b) -> None:
    for k in a.data_vars:
        if k != "elapsed_s":
            x, y = a[k].values, b[k].values
            assert (x == y).all() if x.dtype == object else np.array_equal(x, y, equal_nan=True), k


@pytest.fixture(scope="module")
def serial():
    return SW.to_dataset(SW.run_sweep(cubic(), "serial"))


def test_every_point_is_the_closed_form_and_continued_along_its_chain(serial):
    v = serial["speed_m_s"].values[:, None] + serial["altitude_m"].values[None, :] / 1000.0
    want = np.vectorize(cubic_root)(v)
    np.testing.assert_allclose(serial["x_rad"].values, want, rtol=0, atol=1e-12)
    assert (serial["start"].values[0] == "zero").all() and (serial["start"].values[1:] == "continued").all()
    zero = SW.to_dataset(SW.run_sweep(cubic(continuation=False), "serial"))
    assert (zero["start"].values == "zero").all()
    np.testing.assert_allclose(zero["x_rad"].values, want, rtol=0, atol=1e-12)
    # continued (secant predictor, carried Jacobian), the sweep needs far fewer runs (measured 362 against 664)
    unchecked = SW.to_dataset(SW.run_sweep(cubic(branch_check=False), "serial"))
    assert unchecked["simulations"].values.sum() < 0.7 * zero["simulations"].values.sum()
    # the branch checks (where the correction jumps: here at speed 1 and 2, the cubic's bend; every 8th
    # point) cost a zero-guess trim each and keep the continued trims, which agree, bit for bit
    np.testing.assert_array_equal(serial["x_rad"].values, unchecked["x_rad"].values)
    extra = serial["simulations"].values - unchecked["simulations"].values
    assert set(np.unique(extra > 0)) == {False, True} and (extra <= zero["simulations"].values).all()


def test_every_executor_gives_the_serial_results_bit_for_bit(serial, monkeypatch):
    _same(SW.to_dataset(SW.run_sweep(cubic(), "processes", workers=2)), serial)
    with cf.ThreadPoolExecutor(2) as pool:  # any concurrent.futures.Executor (a Dask client's, say)
        _same(SW.to_dataset(SW.run_sweep(cubic(), pool)), serial)
    monkeypatch.setattr(SW.engine, "SEGMENT", 1)  # every point a task of its own, the carry between them
    with cf.ThreadPoolExecutor(2) as pool:
        _same(SW.to_dataset(SW.run_sweep(cubic(), pool)), serial)


def test_ctrl_c_keeps_every_finished_point_and_a_resume_finishes_bit_for_bit():
    # a model whose neighbours hand on their variables alone (as a JSBSim sweep's): a kept point is as good a
    # neighbour as a trimmed one, so the resumed sweep is the uninterrupted one bit for bit
    x_only = {"predictor": "previous", "carry_jacobian": False, "keep_neighbours": True}
    whole = SW.to_dataset(SW.run_sweep(cubic(**x_only), "serial"))
    d = cubic(interrupt_at=5 * 3 + 1, **x_only)  # speed 5, altitude 500: mid-chain
    with pytest.raises(SW.SweepInterrupted) as info:
        SW.run_sweep(d, "serial")
    part = info.value.dataset
    status = part["status"].values
    assert status[5, 1] == SW.MISSING and (status[:, 0] == "converged").all() and (status[:5, 1] == "converged").all()
    assert part.attrs["interrupted"] == "interrupted"
    assert part.attrs["points_finished"] == int((status != SW.MISSING).sum())
    again = cubic(**x_only)
    SW.check_resume(part, again)
    done = SW.run_sweep(again, "serial", skip=SW.points_from_dataset(part, again))
    _same(SW.to_dataset(done), whole)


def test_after_a_kept_point_the_definition_says_where_the_chain_continues(serial):
    kept = {i: p for i, p in SW.points_from_dataset(serial, cubic()).items() if i < 5 * 3}
    assert len(kept) == 15  # speeds 0..4, every altitude
    fresh = SW.to_dataset(SW.run_sweep(cubic(), "serial", skip=kept))  # the default: a zero start
    assert (fresh["start"].values[5] == "zero").all() and (fresh["start"].values[6:] == "continued").all()
    np.testing.assert_allclose(fresh["x_rad"].values, serial["x_rad"].values, rtol=0, atol=1e-12)


def test_checkpoints_and_progress_come_point_by_point():
    seen, calls = [], []
    SW.run_sweep(cubic(), "serial", checkpoint=seen.append, checkpoint_s=0.0,
                 progress=lambda *a: calls.append(a[:2]))
    n = cubic().plan.size
    assert calls == [(k, n) for k in range(1, n + 1)]
    assert len(seen) == n - 1 and all(ds.attrs["interrupted"] == "in progress" for ds in seen)
    assert [ds.attrs["points_finished"] for ds in seen] == list(range(1, n))


def test_a_resume_of_another_sweep_is_refused():
    other = SW.to_dataset(SW.run_sweep(Cubic(plan=SW.plan([SW.axis("speed", [0.0, 1.0])])), "serial"))
    with pytest.raises(ValueError, match=r"resume: not a result of this sweep: axes speed_m_s \(this sweep: "
                                         r"speed_m_s, altitude_m\)"):
        SW.check_resume(other, cubic())
