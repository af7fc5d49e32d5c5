"""Chapter 3: its self-checks and the gauge explorer's callbacks.

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value, then assert on the data of the series in its figure.
"""
import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

import beamlab
from beamlab import passivity as pv
from beamlab import sensors
from beamlab.exercises import ch03
from beamlab.interactive.sensors import (MAX_MODES, GaugeExplorer, explorer_damping,
                                         gauge_model, gauge_view_data)

from control_sweep import drive_every_control

P = beamlab.testbed("hughes1992")


# --- the exercise checks ---------------------------------------------------------------------

def test_check_one_percent_slope():
    """(1 + w'²)^{3/2} = 1.01 solved by hand, in radians and degrees; the small-slope estimate
    gets its own message in degrees (to 4 figures it differs)."""
    exact = np.sqrt(1.01 ** (2 / 3) - 1)
    check = ch03.check_one_percent_slope
    assert check(slope_rad=exact, slope_deg=np.degrees(exact)).ok is True
    assert check(slope_rad=0.0816, slope_deg=4.674).ok is True       # the precision asked
    estimate = np.sqrt(0.01 / 1.5)
    res = check(slope_rad=estimate, slope_deg=np.degrees(estimate))
    assert res.ok is False and "small-slope" in res.message
    res = check(slope_rad=np.degrees(exact), slope_deg=np.degrees(exact))
    assert res.ok is False and "degrees where radians" in res.message
    res = check(slope_rad=exact, slope_deg=4.67)
    assert res.ok is False and "give more digits" in res.message
    assert check(slope_rad=exact).ok is None
    assert check().ok is None


def test_hints_of_the_chapter():
    r = ch03.hint("Exercise 3.2")
    assert "Exercise 3.2" in r.summary and r.body == ch03.HINTS["Exercise 3.2"]
    with pytest.raises(KeyError, match="Exercise 3.9"):
        ch03.hint("Exercise 3.9")


def test_check_limit_three_modes():
    """Mode 3's first curvature zero (the nearest of modes 1–3), found independently."""
    m = beamlab.modes(P, 3)
    x = np.linspace(1e-4, 0.5, 5001)
    c = m.shape(x, derivative=2)[3]
    k = np.nonzero(np.sign(c) != np.sign(c[0]))[0][0]
    x3 = brentq(lambda s: m.shape([s], derivative=2)[3, 0], x[k - 1], x[k])
    assert ch03.check_limit_three_modes(x3 * 1e3).ok is True
    assert "metres" in ch03.check_limit_three_modes(x3).message
    c2 = m.shape(x, derivative=2)[2]
    k2 = np.nonzero(np.sign(c2) != np.sign(c2[0]))[0][0]
    x2 = brentq(lambda s: m.shape([s], derivative=2)[2, 0], x[k2 - 1], x[k2])
    wrong = ch03.check_limit_three_modes(x2 * 1e3)
    assert wrong.ok is False and "mode 2" in wrong.message


def test_check_gauge0_mode_count():
    """The first mode whose curvature changes sign before 6.5 mm, by a direct scan."""
    m = beamlab.modes(P, 70)
    x = np.linspace(0.0, P.gauge_positions[0], 400)
    curv = m.shape(x, derivative=2)[1:]
    first = 1 + int(np.argmax(np.any(np.sign(curv) != np.sign(curv[:, :1]), axis=1)))
    assert ch03.check_gauge0_mode_count(first).ok is True
    off = ch03.check_gauge0_mode_count(first - 1)
    assert off.ok is False and "largest" in off.message
    assert ch03.check_gauge0_mode_count(2.5).ok is False
    assert ch03.check_gauge0_mode_count(...).ok is None


def test_check_critical_gain():
    """The loop u = −k·(gauge rate at 0.1 m) has its first unstable gain where the check says:
    stable a little below, unstable a little above."""
    sys = pv.drop_hub_angle_state(beamlab.plant(P, 5, units="ad", gauge_positions=[0.1],
                                                outputs=["gauge0_rate"]))
    k_c, first_order = ch03._critical_gain()
    below, above = pv.feedback_abscissa(sys, [0.99 * k_c, 1.01 * k_c])
    assert below < 0 < above
    assert np.all(pv.feedback_abscissa(sys, np.logspace(-6, np.log10(0.99 * k_c), 50)) < 0)
    assert ch03.check_critical_gain(k_c).ok is True
    assert ch03.check_critical_gain(2 * k_c).ok is False
    assert ch03.check_critical_gain(float(f"{k_c:.4g}")).ok is True      # 4 figures asked
    res = ch03.check_critical_gain(first_order)
    assert res.ok is False and "first-order estimate" in res.message
    res = ch03.check_critical_gain(0.1)
    assert res.ok is False and "given in the question" in res.message


# --- the explorer ----------------------------------------------------------------------------

@pytest.mark.parametrize("n_flex", [1, 5, 9])
def test_view_response_is_the_plants(n_flex):
    """The explorer's precomputed modal sum equals python-control's frequency response of the
    plant with that gauge (and the same damping), and its verdict the frequency test's."""
    for x in (6.5e-3, 0.09, 0.3):
        view = gauge_view_data(P, x, n_flex)
        sys = beamlab.plant(P, n_flex, units="ad", damping=explorer_damping(P, n_flex),
                            gauge_positions=[x], outputs=["gauge0_rate"])
        w = view.model.omega_rad_s
        ref = ct.frequency_response(sys, w, squeeze=True).complex
        np.testing.assert_allclose(view.response, ref, rtol=1e-10, atol=1e-12 * abs(ref).max())
        assert view.ok == pv.pr_frequency_test(sys, w).ok
    hub = beamlab.plant(P, n_flex, units="ad", damping=explorer_damping(P, n_flex),
                        outputs=["hub_rate"])
    ref = ct.frequency_response(hub, view.model.display_omega_rad_s, squeeze=True).complex
    np.testing.assert_allclose(view.model.hub_response, ref, rtol=1e-10)


def test_damping_beyond_the_measured_modes():
    """Modes 7–9 take the smallest measured damping; 1–6 the measured ones."""
    zeta = explorer_damping(P, 9)
    np.testing.assert_array_equal(zeta[:6], P.measured_damping_ratio)
    assert np.all(zeta[6:] == min(P.measured_damping_ratio))
    model = gauge_model(P, 9)
    np.testing.assert_allclose(model.mode_freq_hz[:6], P.measured_freq_hz)
    np.testing.assert_allclose(model.mode_freq_hz[6:], beamlab.modes(P, 9).freq_hz[7:])


def test_explorer_moving_the_gauge_past_x_star():
    """At 6.5 mm: PR, all bars positive, green. Past x* (5 modes): mode 5's bar is negative,
    the status says mode 5 breaks it and the phase leaves ±90°."""
    e = GaugeExplorer(P)
    fig = e.widget
    assert fig.last_error is None
    assert "positive real" in fig.text and "not positive real" not in fig.text
    assert np.all(np.array(fig.series["bars"]["y2"]) > 0)
    x_star_mm = sensors.positive_real_limit(beamlab.modes(P, 5), 5).x_m * 1e3
    fig.set_value("x_mm", round(x_star_mm + 5.0, 1))
    assert fig.last_error is None
    bars = np.array(fig.series["bars"]["y2"])
    assert bars[4] < 0 and np.all(bars[:4] > 0)
    assert fig.series["bars"]["colors"][4] != fig.series["bars"]["colors"][0]
    assert "not positive real" in fig.text and "mode 5" in fig.text
    assert min(fig.series["gauge_phase"]["y"]) < -90
    assert "mode 5" in fig.titles["0"]
    # The magnitude is |T| of the plant at this gauge (to the 6 digits sent).
    view = e.view
    np.testing.assert_allclose(fig.series["gauge"]["y"], np.abs(view.display_response),
                               rtol=1e-5)
    sys = beamlab.plant(P, 5, units="ad", gauge_positions=[view.x_m], outputs=["gauge0_rate"])
    ref = ct.frequency_response(sys, view.model.display_omega_rad_s, squeeze=True).complex
    np.testing.assert_allclose(view.display_response, ref, rtol=1e-10)
    # The drawn phase reaches the fine grid's extreme within a few degrees.
    assert min(fig.series["gauge_phase"]["y"]) == pytest.approx(view.phase_deg.min(), abs=5.0)
    assert fig.series["gauge_x"]["x"] == [pytest.approx(x_star_mm + 5.0, abs=0.06)]


def test_explorer_number_of_modes(monkeypatch):
    """More modes: x* moves to the hub (dashed marker), the text names the assumption for
    modes beyond the measured six; one mode: PR wherever the gauge is (but not at the tip)."""
    e = GaugeExplorer(P)
    fig = e.widget
    fig.set_value("n_flex", 9)
    assert fig.last_error is None
    x9 = sensors.positive_real_limit(beamlab.modes(P, 9), 9).x_m * 1e3
    assert fig.series["xstar"]["x"] == [pytest.approx(x9, rel=1e-5)]
    assert "calculated frequencies" in fig.text and "smallest measured damping" in fig.text
    assert len(fig.series["bars"]["x"]) == 9
    assert fig.series["curv9"]["y"] and "band" in fig.base_series
    fig.set_values(n_flex=1, x_mm=800.0)
    assert "positive real" in fig.text and "not" not in fig.text.split("—")[0]
    assert fig.series["curv2"]["y"] == [] and fig.series["xstar"]["x"] == []
    assert "no sign change" in fig.text
    sent = []
    monkeypatch.setattr(fig, "send", lambda msg, buffers=None: sent.append(msg))
    fig.set_value("x_mm", 700.0)
    assert "gauge" in sent[-1]["series"]
    assert not {"curv1", "hub", "xstar"} & set(sent[-1]["series"])   # per-n data: not resent
    fig.set_value("n_flex", 3.6)                 # the slider's float is rounded to a count
    assert len(fig.series["bars"]["x"]) == 4


def test_explorer_at_the_tip_and_bad_values():
    """At the free tip every curvature vanishes: said plainly, not a false verdict; a value
    beyond the slider is clamped; the kernel work per gauge move stays small."""
    e = GaugeExplorer(P)
    fig = e.widget
    fig.set_value("x_mm", 1e6)
    assert fig.values["x_mm"] == pytest.approx(P.length * 1e3)
    assert fig.last_error is None and "tip" in fig.text
    with pytest.raises(ValueError, match="n_flex"):
        gauge_view_data(P, 0.1, MAX_MODES + 1)
    with pytest.raises(ValueError, match="x_m"):
        gauge_view_data(P, -0.1, 5)
    times = []
    for x in np.linspace(1.0, 600.0, 25):
        fig.set_value("x_mm", float(x))
        times.append(fig.kernel_ms)
    assert np.median(times) < 15.0


# --- every control over its whole range -------------------------------------------------------


def test_every_control_over_its_whole_range():
    """The gauge explorer: every control at its ends and at random, alone and together; at the
    free tip (the position slider's maximum) the status says why there is no curve."""
    e = GaugeExplorer(P, n_flex=5)
    drive_every_control(e.widget)
    e.widget.set_value("x_mm", P.length * 1e3)
    assert "reads nothing" in e.widget.status


def test_curvature_panel_has_a_colour_key():
    e = GaugeExplorer(P, n_flex=5)
    s = e.widget.series
    for i in range(1, 10):
        key = s[f"key{i}"]
        assert key["text"] == ([str(i)] if i <= 5 else [])
        if i <= 5:
            assert key["color"] == s[f"curv{i}"]["color"]
    assert "x* ≈ 81.3 mm" in s["xstar_text"]["text"][0]        # 3 figures; Ex 3.2 asks 4
