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
from beamlab import thesis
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
    return thesis.thesis_spr_design("coupled")


# ---- chapter 6 -------------------------------------------------------------------------------

def test_table4_2_damping_plot_draws_the_bars_and_the_printed_values(p, coupled):
    sys_pd = thesis.thesis_pd_system(p)
    modes = np.arange(1, 6)
    damping = {label: [s.damping_ratio[i] for i in modes] for s, label in (
        (spr.mode_summary(beamlab.plant(p, 5, units="ad", normalisation="hub_angle"), n_flex=5), "open"),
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
    assert set(out["lines"]) == set(spr.DESIGNS) and out["figure"].canvas.key
    for d in spr.DESIGNS:
        assert [type(x) for x in out["lines"][d]] == [Line2D] * 3
        assert np.array_equal(out["lines"][d][2].get_ydata(), ratios[d][3])
    with pytest.raises(ValueError, match="ratios"):
        spr_weighting.weight_sensitivity_plot(factors[:-1], ratios)
    _close(out["lines"][spr.DESIGNS[0]][0])


# ---- chapter 8 -------------------------------------------------------------------------------

from beamlab.plotting import step_runs  # noqa: E402
from beamlab.simulate import component_near, damped_components  # noqa: E402
from beamlab.thesis import step_run  # noqa: E402

CONTROLLERS = ("pd", "pd+spr")


@pytest.fixture(scope="module")
def runs(p):
    """n true modes → controller → the ideal-observer 45° step (cached by step_run)."""
    return {n: {c: step_run(p, "ideal", quantise=False, friction=False, n_true=n, controller=c)
                for c in CONTROLLERS} for n in (3, 5)}


def test_step_response_plot_draws_each_signal_of_each_run(runs):
    out = step_runs.step_response_plot(runs[5])
    assert len(out["hub"]) == len(out["gauge0"]) == len(out["tip"]) == 2
    for line, c in zip(out["gauge0"], CONTROLLERS):
        assert np.array_equal(line.get_xdata(), runs[5][c].t_s)
        assert np.array_equal(line.get_ydata(), runs[5][c].gauge0_ad)
        assert line.get_label() == step_runs.CONTROLLER_LABELS[c]
    assert np.array_equal(out["tip"][1].get_ydata(), runs[5]["pd+spr"].tip_mm)
    assert out["hub"][0].axes.figure.get_suptitle()
    with pytest.raises(ValueError, match="controller 'lqr'"):
        step_runs.step_response_plot({"lqr": runs[5]["pd"]})
    _close(out["hub"][0])


def test_step_close_up_plot_draws_the_window_only(runs, p):
    arc_mm = 1e3 * p.length * np.pi / 4
    out = step_runs.step_close_up_plot(runs, window_s=(3.8, 5.0), arc_mm=arc_mm, fig_axis_ad=40.0)
    assert set(out["gauge0"]) == {3, 5} and len(out["axis"]) == 4
    r = runs[3]["pd"]
    sel = (r.t_s >= 3.8) & (r.t_s <= 5.0)
    assert np.array_equal(out["gauge0"][3][0].get_ydata(), r.gauge0_ad[sel])
    assert np.allclose(out["tip"][3][0].get_ydata(), 1e3 * (r.tip_mm[sel] - arc_mm))
    with pytest.raises(ValueError, match="window_s"):
        step_runs.step_close_up_plot(runs, window_s=(5.0, 3.8), arc_mm=arc_mm, fig_axis_ad=40.0)
    _close(out["axis"][0])


def test_envelope_plot_draws_one_envelope_per_flexible_mode(runs, p):
    t_env = np.linspace(1.0, 6.0, 50)
    env = {n: {c: [component_near(damped_components(r, "gauge0_ad"),
                                  p.measured_freq_hz[m - 1]).envelope(t_env)
                   for m in range(2, n + 1)] for c, r in rn.items()} for n, rn in runs.items()}
    out = step_runs.envelope_plot(runs, env, t_env_s=t_env, window_s=(3.8, 5.0))
    assert [len(out["envelopes"][n]) for n in (3, 5)] == [2 * 2, 2 * 4]
    assert np.array_equal(out["envelopes"][5][-1].get_ydata(), env[5]["pd+spr"][-1])
    assert np.array_equal(out["signal"][3][0].get_ydata(),
                          np.abs(runs[3]["pd"].gauge0_ad[runs[3]["pd"].t_s >= 1.0]))
    with pytest.raises(ValueError, match="envelopes"):
        step_runs.envelope_plot(runs, env, t_env_s=t_env[:-1], window_s=(3.8, 5.0))
    _close(out["signal"][3][0])


def test_sample_rate_plot_draws_differences_and_marks_unstable_rates(runs):
    r = runs[5]["pd"]
    t = {500.0: r.t_s, 50.0: r.t_s}
    d = {500.0: 1e-3 * r.hub_angle_deg, 50.0: 1e-2 * r.hub_angle_deg}
    out = step_runs.sample_rate_plot(t, d, {500.0: (0.01, 1.0), 50.0: (0.1, 10.0)},
                                     unstable_hz=[25.0], colours={500.0: "#1f5fa8"})
    assert len(out["difference"]) == 2 and len(out["unstable"]) == 1
    assert np.array_equal(out["difference"][1].get_ydata(), d[50.0])
    assert np.allclose(out["gauge0"][0].get_ydata(), [0.01, 0.1])
    with pytest.raises(ValueError, match="hub_difference_deg"):
        step_runs.sample_rate_plot(t, {500.0: d[500.0]}, {})
    _close(out["hub"][0])


def test_friction_plot_draws_the_runs_and_the_stick_bands(p):
    fr = {obs: {c: step_run(p, obs, quantise=False, friction=True, n_true=5, controller=c)
                for c in CONTROLLERS} for obs in ("ideal",)}
    bands = {"ideal": {"pd": 0.5, "pd+spr": 0.4}}
    out = step_runs.friction_plot(fr, bands, observer_names={"ideal": "ideal observer"},
                                  friction_nm=0.1)
    assert len(out["hub"]["ideal"]) == 2
    assert out["band"]["ideal"][1].get_ydata()[0] == pytest.approx(45.0 - 0.4)
    r = fr["ideal"]["pd"]
    assert np.array_equal(out["hub"]["ideal"][0].get_ydata(), r.hub_angle_deg[r.t_s >= 1.5])
    with pytest.raises(ValueError, match="negative"):
        step_runs.friction_plot(fr, {"ideal": {"pd": -1.0, "pd+spr": 0.4}},
                                observer_names={"ideal": "x"}, friction_nm=0.1)
    _close(out["hub"]["ideal"][0])


def test_gauge0_frequency_plot_draws_linear_and_db(p):
    from beamlab.simulate import gauge0_frequency_response
    from beamlab.thesis import step_gains
    f_hz = np.logspace(0, 2, 201)
    mag = {c: np.abs(gauge0_frequency_response(p, f_hz, n_true=5, design_modes=3,
                                               gains=step_gains(p, c)).complex).ravel()
           for c in CONTROLLERS}
    out = step_runs.gauge0_frequency_plot(f_hz, mag, mode_freq_hz={2: 7.0, 3: 20.0})
    assert len(out["linear"]) == len(out["db"]) == 2
    assert np.array_equal(out["linear"][1].get_ydata(), mag["pd+spr"])
    assert np.allclose(out["db"][0].get_ydata(), 20 * np.log10(mag["pd"]))
    with pytest.raises(ValueError, match="magnitude"):
        step_runs.gauge0_frequency_plot(f_hz, {"pd": -mag["pd"]}, mode_freq_hz={})
    _close(out["linear"][0])
