"""Figures a student reads: revolution means over periodic signals, one style per series, a caption each."""

from __future__ import annotations

import numpy as np
import pytest

from rotortrim import sweeps as SW
from rotortrim.analysis import sweep_plots as SP
from rotortrim.analysis.plots import draw_body_rates, revolution_mean


def test_the_revolution_mean_removes_every_harmonic_and_keeps_the_trend():
    n = 36
    k = np.arange(10 * n)
    psi = 2 * np.pi * k / n
    trend = 0.01 * k
    x = trend + 3.0 * np.cos(2 * psi + 0.3) + 0.5 * np.sin(psi) + 0.2 * np.cos(7 * psi)
    m = revolution_mean(x[:, None], n)[:, 0]
    # the centred mean of a line over n samples is the line at the window's centre, (n - 1) / 2 after its start
    start = (n - 1) // 2
    ok = np.isfinite(m)
    assert ok.sum() == x.size - n + 1 and np.isnan(m[: start]).all()
    centre = k[ok] - start + (n - 1) / 2
    np.testing.assert_allclose(m[ok], 0.01 * centre, atol=1e-12)


def _two_series():
    t = np.linspace(-1, 3, 4 * 36 * 7)
    rates = {key: (np.sin(2 * np.pi * 2 * 7 * t) * 5 + t).tolist() for key in ("p_deg_s", "q_deg_s", "r_deg_s")}
    mean = {key.replace("_deg_s", "_mean_deg_s"): t.tolist() for key in rates}
    return [{"label": "no SCAS", "t_s": t.tolist(), **rates, **mean},
            {"label": "SCAS", "t_s": t.tolist(), **rates, **mean}]


def test_body_rates_draw_the_revolution_means_over_the_bands():
    fig = draw_body_rates(_two_series(), title="t")
    ax = fig.axes[0]
    thick = [ln for ln in ax.get_lines() if ln.get_linewidth() >= 2.0]
    thin = [ln for ln in ax.get_lines() if ln.get_linewidth() < 0.7]  # (the release line is 0.8)
    assert len(thick) == 2 and len(thin) == 2 and all(ln.get_alpha() < 0.5 for ln in thin)
    assert len({(ln.get_color(), ln.get_linestyle()) for ln in thick}) == 2  # one style per series
    assert "revolution" in fig._supxlabel.get_text()  # the caption says what to see


@pytest.fixture(scope="module")
def two_altitudes():
    return SW.sweep("bell206", speed=[0.0, 20.0, 40.0], altitude=[0.0, 2000.0])


def test_power_curves_differ_in_style_by_series_and_colour_by_altitude(two_altitudes):
    fig = SP.draw_power(two_altitudes)
    lines = [ln for ln in fig.axes[0].get_lines() if ln.get_label() and not ln.get_label().startswith("_")]
    looks = {ln.get_label(): (ln.get_color(), ln.get_linestyle()) for ln in lines}
    totals = [v for k, v in looks.items() if k.startswith("total")]
    assert len(totals) == 2 and totals[0] != totals[1]  # the two altitudes' totals are not the same black line
    assert len(set(looks.values())) == len(looks)
    assert "power bucket" in fig._supxlabel.get_text()


def test_every_sweep_figure_has_a_caption_and_aviation_axes(two_altitudes, tmp_path):
    for draw in (SP.draw_figure1, SP.draw_power, SP.draw_flapping, SP.draw_contour):
        fig = draw(two_altitudes, units="aviation")
        assert fig._supxlabel.get_text().startswith("What to see")
        assert any("[kt]" in ax.get_xlabel() for ax in fig.axes)
    files = SP.plot_sweep(two_altitudes, tmp_path, units="aviation")
    assert len(files) == 4


# ------------------------------------------------------------------------ rotortrim paper's known difference
def test_the_summary_says_why_the_known_difference_fails():
    from rotortrim.analysis.paper.claims import KNOWN_DIFFERENCES, PaperResult
    from rotortrim.analysis.paper.report import summary_text

    def result(key, checks):
        return PaperResult(key=key, experiment="x", title="t", paper="p", target="t", measured="m", checks=checks)

    ok = result("fig1", {"a": True})
    fig5 = result("fig5", {"released hover without SCAS at the trim's mean state: a rate beyond 20 deg/s": False,
                           "with the paper's SCAS every rate below 1 deg/s": True})
    text = summary_text([ok, fig5])
    assert "overall: FAIL (1/2 results pass; the one that fails differs from the paper for a known reason" in text
    assert f"known difference, fig5: {KNOWN_DIFFERENCES['fig5'][1]}" in text and "docs/validation.md" in text
    other = result("fig5", {"with the paper's SCAS every rate below 1 deg/s": False})  # not the known check
    assert "known difference" not in summary_text([ok, other])
