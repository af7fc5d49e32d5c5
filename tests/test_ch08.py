"""Chapter 8: the step explorer's callbacks, the self-checks, and the simulation facts the
chapter states (discrete vs continuous, the residual with 3 true modes, the friction band).

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value, then assert on the data of the series in its figure.
"""
import math

import numpy as np
import pytest

import beamlab
from beamlab.exercises import ch08
from beamlab.interactive.steps import (FRICTION_NM, OBSERVERS, StepExplorer,
                                       friction_dead_band_deg, is_settling, observer_for,
                                       step_run, steps_view_data)
from beamlab.simulate import (SimulationOptions, simulate_continuous_step, simulate_step)

P = beamlab.testbed("hughes1992")


@pytest.fixture(scope="module")
def explorer():
    return StepExplorer(P)


def _y(widget, name):
    return np.asarray([np.nan if v is None else v for v in widget.series[name]["y"]], float)


def test_default_view_shows_both_controllers(explorer):
    """Ideal observer, 5 true modes: the hub curves reach 45°, the text carries the numbers."""
    w = explorer.widget
    v = steps_view_data(P)
    for c in ("pd", "pd+spr"):
        hub = _y(w, f"hub_{c}")
        assert hub[-1] == pytest.approx(45.0, abs=1e-3)
        assert np.nanmax(np.abs(_y(w, f"gauge_{c}"))) > 500      # the ~1000 AD transient
    assert f"90 % rise PD {v.rise_time_s['pd']:.2f} s" in w.text
    assert w.status == ""


def test_closeup_toggle_switches_signal(explorer):
    """The close-up shows gauge #0 from 4 s, or the tip's deviation from L·45° in µm."""
    w = explorer.widget
    w.set_value("closeup", "gauge0")
    x = np.asarray(w.series["close_pd"]["x"], float)
    assert x[0] >= 4.0 - 1e-9 and x[-1] == pytest.approx(6.0)
    w.set_value("closeup", "tip")
    r = step_run(P, "ideal", False, False, int(round(w.values["n_true"])), "pd")
    arc_mm = 1e3 * P.length * math.radians(45.0)
    assert _y(w, "close_pd")[-1] == pytest.approx(1e3 * (r.tip_mm[-1] - arc_mm), abs=1e-2)
    assert "µm" in w.titles["3"]
    w.set_value("closeup", "gauge0")


def test_every_setting_is_prepared(explorer, monkeypatch):
    """The constructor prepared every setting (speed itself is measured in benchmarks/): no
    move simulates anything, whatever the path through the controls."""
    from beamlab.interactive import steps
    assert set(explorer._outputs) == set(steps.settings())

    def refuse(*args, **kwargs):
        raise AssertionError("a move ran a simulation")
    monkeypatch.setattr(steps, "simulate_step", refuse)
    monkeypatch.setattr(steps, "simulate_steps", refuse)
    w = explorer.widget
    for name, value in (("observer", "lqe"), ("quantise", True), ("friction", True),
                        ("n_true", 3), ("observer", "place"), ("n_true", 6),
                        ("closeup", "tip"), ("quantise", False), ("observer", "ideal"),
                        ("friction", False), ("n_true", 5), ("closeup", "gauge0")):
        w.set_value(name, value)
    assert w.status == ""


def test_friction_toggle_leaves_the_stick_band_error(explorer):
    """Friction on, reduced-order observer: the hub stops short of 45° at the band's edge."""
    w = explorer.widget
    w.set_values(observer="reduced", friction=True, quantise=False, n_true=5)
    band = friction_dead_band_deg(P, FRICTION_NM, observer_for(P, "reduced"), "pd")
    final = _y(w, "hub_pd")[-1]
    assert 45.0 - final == pytest.approx(band, rel=0.02)
    assert f"final hub PD {final:.2f}°" in w.text
    w.set_values(observer="ideal", friction=False)


def test_unsettled_loop_is_a_status_not_a_traceback(explorer):
    """The LQE at 500 Hz with 5 true modes does not settle: said in the banner."""
    w = explorer.widget
    w.set_values(observer="lqe", n_true=5)
    assert "does NOT settle" in w.status
    assert "—" in w.text
    w.set_values(observer="ideal")
    assert w.status == ""


def test_pd_spr_reduces_gauge_residual_with_three_true_modes():
    """With only the design modes the doubled damping of modes 2-3 shows: ratio ≪ 1."""
    v = steps_view_data(P, n_true=3)
    assert v.residual_ratio < 0.01
    v5 = steps_view_data(P, n_true=5)
    assert v5.residual_ratio == pytest.approx(1.0, abs=0.1)     # mode 4 rings on in both


def test_discrete_follows_continuous_at_500_hz_and_departs_at_low_rates():
    """500 Hz: within 0.1° and 15 AD of the continuous loop; 50 Hz: ≥ 0.3°; 20 Hz unstable."""
    diffs = {}
    for rate in (500.0, 50.0):
        d = simulate_step(P, n_true=5, design_modes=3,
                          options=SimulationOptions(sample_rate_hz=rate))
        c = simulate_continuous_step(P, n_true=5, design_modes=3, sample_rate_hz=rate)
        diffs[rate] = (np.max(np.abs(d.hub_angle_deg - c.hub_angle_deg)),
                       np.max(np.abs(d.gauge0_ad - c.gauge0_ad)))
    assert diffs[500.0][0] < 0.1 and diffs[500.0][1] < 15.0
    assert diffs[50.0][0] > 0.3
    r20 = simulate_step(P, n_true=5, design_modes=3, duration_s=6.0,
                        options=SimulationOptions(sample_rate_hz=20.0))
    assert not is_settling(r20)


def test_dead_band_prediction_matches_the_simulation():
    """u = G_ψ(0)Δψ within ±u_c: the band predicts where the hub sticks, for each observer."""
    for obs in ("ideal", "reduced"):
        r = step_run(P, obs, False, True, 5, "pd")
        band = friction_dead_band_deg(P, FRICTION_NM, observer_for(P, obs), "pd")
        assert 45.0 - r.steady_state() == pytest.approx(band, rel=0.02)
    with pytest.raises(ValueError, match="coulomb_friction_nm"):
        friction_dead_band_deg(P, -1.0)


def test_bad_choices_raise_named_errors():
    with pytest.raises(ValueError, match="observer"):
        observer_for(P, "kalman")
    with pytest.raises(ValueError, match="n_true"):
        step_run(P, "ideal", False, False, 9, "pd")
    assert set(OBSERVERS) == {"ideal", "reduced", "place", "lqe"}


def test_checks_accept_the_solutions_and_name_slips():
    r = step_run(P, "ideal", False, False, 5, "pd")
    assert ch08.check_rise_time(r.rise_time_s()).ok is True
    assert "thesis" in ch08.check_rise_time(1.8).message
    assert ch08.check_rise_time(...).ok is None
    assert ch08.check_residual_amplitude(
        r.residual_amplitude(4.0, "gauge0", 3.0)).ok is True
    assert ch08.check_residual_amplitude(2 * r.residual_amplitude(4.0, "gauge0", 3.0)).ok is False
    f = ch08.residual_frequency_hz(r)
    ok = ch08.check_residual_frequency(f)
    assert ok.ok is True and "mode 4" in ok.message
    assert f == pytest.approx(P.measured_freq_hz[3], abs=0.5)
    assert "mode 2" in ch08.check_residual_frequency(P.measured_freq_hz[1]).message
    rr = step_run(P, "reduced", False, True, 5, "pd")
    assert ch08.check_friction_error(45.0 - rr.steady_state()).ok is True
    ideal_band = friction_dead_band_deg(P, FRICTION_NM, None, "pd")
    assert "ideal observer" in ch08.check_friction_error(ideal_band).message
