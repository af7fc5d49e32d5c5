"""The figures of chapters 6–8 draw from real data and return the artists they say (issue 11)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import control as ct
import numpy as np
import pytest
from matplotlib.container import BarContainer
from matplotlib.lines import Line2D

import beamlab
from beamlab import passivity, published, spr
from beamlab.figures import new_figure
from beamlab.plotting import spr_weighting


def _close(artist):
    import matplotlib.pyplot as plt
    plt.close(artist.figure)


@pytest.fixture(scope="module")
def p():
    return beamlab.testbed("hughes1992")


@pytest.fixture(scope="module")
def coupled():
    return spr.thesis_spr_design("coupled")


# ---- chapter 6 -------------------------------------------------------------------------------

def test_table4_2_damping_plot_draws_the_bars_and_the_printed_values(p, coupled):
    sys_pd = spr.thesis_pd_system(p)
    modes = np.arange(1, 6)
    damping = {label: [s.damping_ratio[i] for i in modes] for s, label in (
        (spr.mode_summary(beamlab.plant(p, 5, units="ad", normalisation="hub_angle"), 5), "open"),
        (spr.mode_summary(sys_pd), "PD"), (spr.mode_summary(spr.spr_closed_loop(coupled)), "PD + SPR"))}
    t42 = published.load("hughes1992_table4_2")
    zpd = [t42.value("mode", i, "zeta_pd") for i in modes]
    zspr = [t42.value("mode", i, "zeta_spr") for i in modes]
    out = spr_weighting.table4_2_damping_plot(damping, zpd, zspr)
    assert [type(b) for b in out["bars"]] == [BarContainer] * 3
    for b, zeta in zip(out["bars"], damping.values()):
        assert np.allclose([r.get_height() for r in b], zeta)
    assert np.allclose(out["published"][0].get_ydata(), zpd)
    assert np.allclose(out["published"][1].get_ydata(), zspr)
    assert len(out["legend"].get_texts()) == 5
    ax = out["published"][0].axes
    assert ax.get_yscale() == "log" and ax.get_ylabel() and ax.get_title()
    _close(ax)


def test_table4_2_damping_plot_names_a_short_sequence():
    with pytest.raises(ValueError, match="published_pd"):
        spr_weighting.table4_2_damping_plot({"a": [0.1] * 5}, [0.1] * 4, [0.1] * 5)


def test_spr_output_phase_plot_draws_both_curves_on_both_panels(coupled):
    out_d, out_f = spr.spr_output(coupled, "design"), spr.spr_output(coupled, "full")
    w = passivity.frequency_grid(out_f, 0.1, 1000.0)
    phase = {k: np.degrees(np.unwrap(np.angle(ct.frequency_response(s, w).complex.ravel())))
             for k, s in (("design", out_d), ("full", out_f))}
    f_hz = w / (2 * np.pi)
    fig, axes = new_figure(1, 2, width_ratios=(2.2, 1))
    out = spr_weighting.spr_output_phase_plot(f_hz, phase["design"], phase["full"], axes=axes)
    assert len(out["full"]) == len(out["design"]) == len(out["band"]) == 2
    for line in out["full"]:
        assert np.array_equal(line.get_xdata(), f_hz)
        assert np.array_equal(line.get_ydata(), phase["full"])
    assert np.array_equal(out["design"][1].get_ydata(), phase["design"])
    assert axes[0].get_xscale() == "log" and axes[0].get_legend() is not None
    with pytest.raises(ValueError, match="phase_full_deg"):
        spr_weighting.spr_output_phase_plot(f_hz, phase["design"], phase["full"][:-1], axes=axes)
    _close(axes[0])


def test_weight_sensitivity_plot_draws_one_line_per_mode_and_design():
    factors = np.logspace(-1, 1, 5)
    ratios = {d: {i: factors ** (0.1 * i) for i in (1, 2, 3)} for d in spr.DESIGNS}
    out = spr_weighting.weight_sensitivity_plot(factors, ratios)
    assert set(out) == set(spr.DESIGNS)
    for d in spr.DESIGNS:
        assert [type(x) for x in out[d]] == [Line2D] * 3
        assert np.array_equal(out[d][2].get_ydata(), ratios[d][3])
    with pytest.raises(ValueError, match="ratios"):
        spr_weighting.weight_sensitivity_plot(factors[:-1], ratios)
    _close(out[spr.DESIGNS[0]][0])
