"""Chapter 8: the step explorer's callbacks, the self-checks, the simulation facts the
chapter states (discrete vs continuous, the decay of the residual with 3 and 5 true modes, the
friction band), its loop against chapters 5–6's, and the ledger rows of §§5.1, 5.3.

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value, then assert on the data of the series in its figure.
"""
import math

import control as ct
import numpy as np
import pytest

import beamlab
from beamlab.exercises import ch08
from beamlab.ledger import simulation as simulation_rows
from beamlab.interactive.steps import (CLOSEUP_FROM_S, OBSERVERS, StepExplorer, is_settling,
                                       steps_view_data)
from beamlab.pd import pd_closed_loop
from beamlab.responses import rise_time_s, settling_time_s, steady_state, step_metrics
from beamlab.simulate import (SimulationOptions, closed_loop_system, half_count_time_s,
                              simulate_continuous_step, simulate_step)
from beamlab.spr import spr_closed_loop
from beamlab.thesis import (FRICTION_NM, friction_dead_band_deg, step_gains, step_run,
                            step_settings, table4_1_gains, thesis_spr_design)
from beamlab.thesis import step_observer as observer_for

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
    assert f"0–90 % rise PD {v.rise_time_s['pd']:.2f} s" in w.text
    assert f"2 % settling PD {v.metrics['pd'].settling_2pct_s:.2f} s" in w.text
    taus = "/".join(f"{x:.2f}" for x in v.decay_tau_s["pd+spr"].values())
    assert f"PD+SPR {taus} s" in w.text and len(v.decay_tau_s["pd+spr"]) == 4
    assert w.status == ""


def test_closeup_toggle_switches_signal(explorer):
    """The close-up shows gauge #0 from 3.8 s (Fig. 5.3), or the tip's deviation from L·45°."""
    w = explorer.widget
    w.set_value("closeup", "gauge0")
    x = np.asarray(w.series["close_pd"]["x"], float)
    assert x[0] >= CLOSEUP_FROM_S - 1e-9 and x[0] < CLOSEUP_FROM_S + 0.01
    assert x[-1] == pytest.approx(6.0)
    w.set_value("closeup", "tip")
    r = step_run(P, "ideal", quantise=False, friction=False, n_true=int(round(w.values["n_true"])), controller="pd")
    arc_mm = 1e3 * P.length * math.radians(45.0)
    assert _y(w, "close_pd")[-1] == pytest.approx(1e3 * (r.tip_mm[-1] - arc_mm), abs=1e-2)
    assert "µm" in w.titles["4"]
    w.set_value("closeup", "gauge0")


def test_every_setting_is_prepared(explorer, monkeypatch):
    """The constructor prepared every setting (speed itself is measured in benchmarks/): no
    move simulates anything, whatever the path through the controls."""
    from beamlab import thesis
    assert set(explorer._outputs) == set(step_settings())

    def refuse(*args, **kwargs):
        raise AssertionError("a move ran a simulation")
    monkeypatch.setattr(thesis, "simulate_step", refuse)     # the step runs are made there
    monkeypatch.setattr(thesis, "simulate_steps", refuse)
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
    band = friction_dead_band_deg(P, FRICTION_NM, observer=observer_for(P, "reduced"),
                                  controller="pd")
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


def test_pd_spr_decays_faster_with_three_true_modes_only():
    """Window-independent: with the design modes only, PD + SPR halves the envelope time
    constants of modes 2 and 3; with five modes the longest-ringing ones (4, 5) decay alike."""
    v = steps_view_data(P, n_true=3)
    for m in (2, 3):
        assert v.decay_tau_s["pd+spr"][m] / v.decay_tau_s["pd"][m] == pytest.approx(0.5, abs=0.05)
    v5 = steps_view_data(P, n_true=5)
    for m in (4, 5):
        assert v5.decay_tau_s["pd+spr"][m] / v5.decay_tau_s["pd"][m] == pytest.approx(1.0, abs=0.01)
    assert max(v5.decay_tau_s["pd"], key=v5.decay_tau_s["pd"].get) == 5


def test_quantised_setting_shows_no_decay_rates_and_the_half_count_time(explorer):
    """12-bit converters: no envelope fit (not a sum of damped sinusoids), but the time after
    which the gauge #0 reading stops changing; with 3 true modes it is the same for both."""
    w = explorer.widget
    w.set_values(quantise=True, n_true=3)
    assert "envelope τ: —" in w.text
    v = explorer.view
    assert v.decay_tau_s == {"pd": {}, "pd+spr": {}}
    for c in ("pd", "pd+spr"):
        r = v.responses[c]
        late = r.t_s > v.half_count_s[c]
        assert np.all(r.gauge0_ad[late] == r.gauge0_ad[-1])       # the reading is frozen
    assert v.half_count_s["pd"] == pytest.approx(v.half_count_s["pd+spr"], abs=0.1)
    w.set_values(quantise=False, n_true=5)
    lin = steps_view_data(P, n_true=3)
    assert half_count_time_s(lin.responses["pd+spr"]) < half_count_time_s(lin.responses["pd"])


def test_chapter_8_closed_loop_poles_are_chapter_5_and_6s():
    """The ideal-observer loop of chapter 8 has exactly the poles chapter 5 (Table 4.2's PD
    column, the PD on the measured hub angle and rate) and chapter 6 (PD + SPR, the SPR row on
    the design-mode states) reproduce — mode 4's PD damping 0.0032, not its open-loop 0.0025."""
    kp, kd = table4_1_gains()

    def poles(A):
        return np.sort_complex(np.linalg.eigvals(np.asarray(A, float)))

    for n in (3, 5, 6):
        pd = closed_loop_system(P, n_true=n, design_modes=3, gains=step_gains(P, "pd"))
        ch5 = pd_closed_loop(beamlab.plant(P, n, units="ad", normalisation="hub_angle"), kp, kd)
        np.testing.assert_allclose(poles(pd.A), poles(ch5.A), rtol=1e-9, atol=1e-9)
        spr = closed_loop_system(P, n_true=n, design_modes=3, gains=step_gains(P, "pd+spr"))
        ch6 = spr_closed_loop(thesis_spr_design("coupled", P, n_flex=n))
        np.testing.assert_allclose(poles(spr.A), poles(ch6.A), rtol=1e-9, atol=1e-9)
    lam = poles(closed_loop_system(P, n_true=5, design_modes=3, gains=step_gains(P, "pd")).A)
    pole4 = lam[np.argmin(np.abs(lam - 2j * np.pi * P.measured_freq_hz[3]))]
    assert -pole4.real / abs(pole4) == pytest.approx(0.0032, abs=5e-5)


def test_discrete_follows_continuous_at_500_hz_and_departs_at_low_rates():
    """500 Hz: within 0.1° and 15 AD of the continuous loop; 50 Hz: ≥ 0.3°; 20 Hz unstable."""
    diffs = {}
    for rate in (500.0, 50.0):
        d = simulate_step(P, n_true=5, design_modes=3, gains=step_gains(P, "pd"),
                          options=SimulationOptions(sample_rate_hz=rate))
        c = simulate_continuous_step(P, n_true=5, design_modes=3, gains=step_gains(P, "pd"),
                                     sample_rate_hz=rate)
        diffs[rate] = (np.max(np.abs(d.hub_angle_deg - c.hub_angle_deg)),
                       np.max(np.abs(d.gauge0_ad - c.gauge0_ad)))
    assert diffs[500.0][0] < 0.1 and diffs[500.0][1] < 15.0
    assert diffs[50.0][0] > 0.3
    r20 = simulate_step(P, n_true=5, design_modes=3, gains=step_gains(P, "pd"), duration_s=6.0,
                        options=SimulationOptions(sample_rate_hz=20.0))
    assert not is_settling(r20)


def test_dead_band_prediction_matches_the_simulation():
    """u = G_ψ(0)Δψ within ±u_c: the band predicts where the hub sticks, for each observer."""
    for obs in ("ideal", "reduced"):
        r = step_run(P, obs, quantise=False, friction=True, n_true=5, controller="pd")
        band = friction_dead_band_deg(P, FRICTION_NM, observer=observer_for(P, obs),
                                      controller="pd")
        assert 45.0 - steady_state(r, "hub_angle_deg") == pytest.approx(band, rel=0.02)
    with pytest.raises(ValueError, match="coulomb_friction_nm"):
        friction_dead_band_deg(P, -1.0)


def test_bad_choices_raise_named_errors():
    with pytest.raises(ValueError, match="observer"):
        observer_for(P, "kalman")
    with pytest.raises(ValueError, match="n_true"):
        step_run(P, "ideal", quantise=False, friction=False, n_true=9, controller="pd")
    assert set(OBSERVERS) == {"ideal", "reduced", "place", "lqe"}


def test_checks_accept_the_solutions_and_name_slips():
    r = step_run(P, "ideal", quantise=False, friction=False, n_true=5, controller="pd")
    m = step_metrics(r, "hub_angle_deg", target=r.step_deg)
    # 8.1: the delay time (to 50 %), a sample time; a time interpolated between the samples
    # (the convention the workbook no longer uses) lies within the check's 1 % too
    delay = rise_time_s(r, "hub_angle_deg", target=45.0, level=0.5)
    assert ch08.check_delay_time(delay).ok is True
    k = int(np.argmax(r.hub_angle_deg >= 22.5))
    y0, y1 = r.hub_angle_deg[k - 1:k + 1]
    between = r.t_s[k - 1] + (22.5 - y0) / (y1 - y0) * r.dt_s
    assert r.t_s[k] == delay and 0 < delay - between < r.dt_s
    assert ch08.check_delay_time(between).ok is True
    assert ch08.check_delay_time(...).ok is None
    assert "given in the question" in ch08.check_delay_time(22.5).message
    assert "0–90 %" in ch08.check_delay_time(m.rise_0_90_s).message
    tip = rise_time_s(r, "tip_mm", target=float(r.tip_mm[-1]), level=0.5)
    assert "tip" in ch08.check_delay_time(tip).message
    # 8.2: the 1 % settling time, as control.step_info has it
    one = ct.step_info(r.hub_angle_deg, r.t_s, final_output=45.0,
                       SettlingTimeThreshold=0.01)["SettlingTime"]
    assert one == settling_time_s(r, "hub_angle_deg", target=45.0, threshold=0.01)
    assert ch08.check_settling_time(one).ok is True
    assert ch08.check_settling_time(round(one, 2)).ok is True          # the precision asked
    assert "give more digits" in ch08.check_settling_time(round(one, 1)).message
    assert "typed in" in ch08.check_settling_time(1.8).message       # the thesis's value
    assert "2 %" in ch08.check_settling_time(m.settling_2pct_s).message
    assert "5 %" in ch08.check_settling_time(m.settling_5pct_s).message
    assert "rise time" in ch08.check_settling_time(m.rise_0_90_s).message
    # 8.3: the residual's frequency
    f = ch08.residual_frequency_hz(r)
    ok = ch08.check_residual_frequency(freq_hz=f, mode=4)
    assert ok.ok is True and "Mode 4" in ok.message and "0.0032" in ok.message
    assert f == pytest.approx(P.measured_freq_hz[3], abs=0.5)
    assert ch08.check_residual_frequency(freq_hz=f, mode=...).ok is None      # a part pending
    near2 = ch08.check_residual_frequency(freq_hz=P.measured_freq_hz[1], mode=4)
    assert near2.ok is False and "mode 2" in near2.message
    wrong_mode = ch08.check_residual_frequency(freq_hz=f, mode=2)
    assert wrong_mode.ok is False and "mode 2 is damped" in wrong_mode.message
    assert "given in the question" in ch08.check_residual_frequency(freq_hz=4.0, mode=4).message
    # 8.4: when mode 4's envelope falls below half a count, solved on the envelope itself
    c4 = ch08.mode4_decay(P)
    t = np.linspace(c4.t_ref_s, 20.0, 190001)
    crossing = t[np.argmax(c4.envelope(t) < 0.5)]
    assert ch08.mode4_half_count_time_s(P) == pytest.approx(crossing, abs=1e-3)
    assert ch08.check_half_count_time(crossing).ok is True
    assert "time constant" in ch08.check_half_count_time(c4.time_constant_s).message
    assert "whole gauge" in ch08.check_half_count_time(half_count_time_s(r)).message
    assert "12-bit" in ch08.check_half_count_time(
        half_count_time_s(step_run(P, "ideal", quantise=True, friction=False, n_true=5, controller="pd"))).message
    assert ch08.check_half_count_time(1.5 * crossing).ok is False
    # 8.5: the pole-placement observer's friction error
    rp = step_run(P, "place", quantise=False, friction=True, n_true=5, controller="pd")
    assert ch08.check_friction_error(45.0 - steady_state(rp, "hub_angle_deg")).ok is True
    band = friction_dead_band_deg(P, FRICTION_NM, observer=observer_for(P, "place"),
                                  controller="pd")
    assert ch08.check_friction_error(band).ok is True                # the band's edge
    ideal_band = friction_dead_band_deg(P, FRICTION_NM, observer=None, controller="pd")
    assert "ideal observer" in ch08.check_friction_error(ideal_band).message
    rr = step_run(P, "reduced", quantise=False, friction=True, n_true=5, controller="pd")
    assert "reduced-order" in ch08.check_friction_error(
        45.0 - steady_state(rr, "hub_angle_deg")).message
    assert "sign" in ch08.check_friction_error(steady_state(rp, "hub_angle_deg") - 45.0).message


def test_halving_the_settling_band_costs_tau0_ln2():
    """Exercise 8.2's solution: the hub creeps in along the slowest real pole, so the 1 %
    settling time exceeds the 2 % one by about τ_0 ln 2 (τ_0 that pole's time constant)."""
    r = step_run(P, "ideal", quantise=False, friction=False, n_true=5, controller="pd")
    one = ct.step_info(r.hub_angle_deg, r.t_s, final_output=45.0,
                       SettlingTimeThreshold=0.01)["SettlingTime"]
    cl = pd_closed_loop(beamlab.plant(P, 5, units="ad", normalisation="hub_angle"),
                        *table4_1_gains())
    ev = np.linalg.eigvals(cl.A)
    tau0 = -1 / max(ev[np.abs(ev.imag) < 1e-9].real)
    two = step_metrics(r, "hub_angle_deg", target=45.0).settling_2pct_s
    assert one - two == pytest.approx(tau0 * math.log(2), rel=0.05)


def test_pole_placement_friction_error_lies_between_the_ideal_and_reduced_ones():
    """Exercise 8.5's solution: each observer widens the stick band by its own amount."""
    err = {o: 45.0 - steady_state(step_run(P, o, quantise=False, friction=True, n_true=5,
                                           controller="pd"), "hub_angle_deg")
           for o in ("ideal", "place", "reduced")}
    assert err["ideal"] < err["place"] < err["reduced"]


def test_quantised_friction_runs_as_section_8_6_says():
    """§8.6: with 12-bit converters and friction the ideal loop barely moves, the reduced-order
    loop keeps hunting (gauge #0 swings by several counts after 5 s, the hub stops elsewhere)."""
    for c in ("pd", "pd+spr"):
        moved = {o: steady_state(step_run(P, o, quantise=True, friction=True, n_true=5,
                                          controller=c), "hub_angle_deg")
                 - steady_state(step_run(P, o, quantise=False, friction=True, n_true=5,
                                         controller=c), "hub_angle_deg")
                 for o in ("ideal", "reduced")}
        assert abs(moved["ideal"]) < 0.01 and abs(moved["reduced"]) > 0.1
        rq = step_run(P, "reduced", quantise=True, friction=True, n_true=5, controller=c)
        assert np.max(np.abs(rq.gauge0_ad[rq.t_s >= 5.0])) >= 5


# --- the ledger rows of §§5.1, 5.3 -------------------------------------------------------------

@pytest.fixture(scope="module")
def sec5_rows():
    return {r.id: r for r in simulation_rows.rows()}


def test_rise_time_rows_hold_only_as_the_settling_time(sec5_rows):
    """'approximately 1.8 s' is the 2 % settling time of the printed design; the literal 0-90 %
    rise time is 1.2 s; the D/A never saturates (peak command < 2047 AD)."""
    runs = simulation_rows.simulated_runs(P)
    arc = 1e3 * P.length * math.radians(45.0)
    for c in ("pd", "pd+spr"):
        for sig in ("hub", "tip"):
            row = sec5_rows[f"hughes1992.sec5_1.rise_time_s.{sig}.{c.replace('+', '_')}"]
            r = runs[(c, simulation_rows.THESIS_SIM_TRUE_MODES)]
            m = (step_metrics(r, "tip_mm", target=arc) if sig == "tip" else
                 step_metrics(r, "hub_angle_deg", target=r.step_deg))
            assert row.kind == "reading" and row.ok and "read" in row.note
            assert row.computed == m.settling_2pct_s
            assert abs(m.rise_0_90_s - row.published) > 0.5          # the literal reading fails
        assert np.max(np.abs(runs[(c, 5)].command_ad)) < 2047


def test_residual_rows_are_decay_rates_and_the_true_modes_are_undetermined(sec5_rows):
    r2, r3 = (sec5_rows[f"hughes1992.sec5_1.residual_decay.{m}"] for m in (2, 3))
    assert r2.kind == "fitted" and r2.fitted_to == "hughes1992.spr_alpha0"
    assert r3.kind == "prediction" and r3.ok and r3.computed == pytest.approx(0.49, abs=0.03)
    slow = sec5_rows["hughes1992.sec5_1.residual_decay.slowest"]
    lo, hi = slow.range_computed
    assert slow.kind == "undetermined" and slow.ok
    assert slow.computed == lo < 0.6 and hi > 0.99             # 3 modes: yes; 4-5 modes: no
    fig = sec5_rows["hughes1992.sec5_1.fig5_3_gauge0_residual_ad"]
    assert fig.kind == "undetermined" and fig.ok
    # the figure's ~0.2 AD is nearer (on a log scale) to 3 true modes than to 5
    assert abs(math.log(fig.published / fig.computed)) < abs(math.log(fig.range_computed[1]
                                                                       / fig.published))
    assert not any(r.id.startswith("hughes1992.sec5_1.residual_ratio") for r in sec5_rows.values())


def test_gauge0_attenuation_mode2_is_fitted_mode3_a_prediction(sec5_rows):
    from beamlab.reproduce import INFERRED_FROM
    a2 = sec5_rows["hughes1992.sec5_3.gauge0_attenuation.2"]
    a3 = sec5_rows["hughes1992.sec5_3.gauge0_attenuation.3"]
    assert a2.kind == "fitted" and a2.fitted_to == "hughes1992.spr_alpha0"
    assert a2.id not in INFERRED_FROM["hughes1992.spr_alpha0"]       # alpha_0 was not fitted to it
    assert a3.kind == "prediction" and a3.ok
    assert all(r.as_expected for r in sec5_rows.values())


# --- the D/A command panel and every control over its whole range ---------------------------

def test_da_command_panel_shows_u_within_the_converter_range(explorer):
    """Default setting: u(t) is drawn as simulated (peak ≈ 1266 AD at t = 0), inside the
    shaded ±2047 AD band; the status line is empty and the text gives the peak command."""
    from beamlab.interactive.steps import DA_LIMITS_AD
    w = explorer.widget
    w.set_values(observer="ideal", quantise=False, friction=False, n_true=5)
    base = w.base_series
    assert base["da_range"]["kind"] == "hspan" and base["da_hi"]["y"] == [DA_LIMITS_AD[1]]
    for c in ("pd", "pd+spr"):
        u = _y(w, f"command_{c}")
        peak = np.max(np.abs(explorer.view.responses[c].command_ad))
        assert np.max(np.abs(u)) == pytest.approx(peak, rel=1e-5) and peak < DA_LIMITS_AD[1]
        assert f"{peak:.0f}" in w.text
    assert w.status == ""


def test_a_command_beyond_the_converter_is_clipped_and_flagged(explorer):
    """The LQE with five true modes diverges: the D/A command would reach far beyond ±2047
    AD. It is drawn clipped at the panel's edge (never to 10⁵ AD) and the status says so; with
    the 12-bit converters on, the D/A sits at its limit and the status says for how long."""
    from beamlab.interactive.steps import DRAW_LIMIT_AD
    w = explorer.widget
    w.set_values(observer="lqe", n_true=5, quantise=False, friction=False)
    for c in ("pd", "pd+spr"):
        assert np.max(np.abs(explorer.view.responses[c].command_ad)) > 1e4
        for name in (f"command_{c}", f"gauge_{c}"):
            y = _y(w, name)
            assert np.all(np.isfinite(y)) and np.max(np.abs(y)) <= DRAW_LIMIT_AD
    assert "beyond the D/A's" in w.status and "drawn clipped" in w.status
    w.set_values(quantise=True)
    assert "D/A saturated at its limit for" in w.status
    w.set_values(observer="ideal", quantise=False)
    assert w.status == ""


def _controls(widget):
    return {c["name"]: c for c in widget.controls}


def _choices(spec):
    kind = spec.get("kind") or spec.get("type")
    if kind == "checkbox":
        return [False, True]
    if "options" in spec:
        return [o[1] if isinstance(o, (list, tuple)) else o for o in spec["options"]]
    lo, hi, step = spec["min"], spec["max"], spec.get("step", 1)
    return list(np.arange(lo, hi + step / 2, step))


def _assert_honest(explorer, where):
    """No exception; every drawn point finite (or the status says why); an unstable loop, a
    saturated D/A or a command beyond its range is stated in the status line."""
    from beamlab.interactive.steps import DA_LIMITS_AD, DRAW_LIMIT_AD
    w = explorer.widget
    assert w.last_error is None, (where, w.last_error)
    for name, s in w.series.items():
        for key in ("x", "y"):
            if key in s and isinstance(s[key], (list, tuple, np.ndarray)):
                v = np.asarray([np.nan if a is None else a for a in s[key]], float)
                assert np.all(np.isfinite(v)) or w.status, (where, name, key)
        if name.startswith(("command_", "gauge_")):
            assert np.max(np.abs(_y(w, name))) <= DRAW_LIMIT_AD, (where, name)
    v = explorer.view
    if not v.stable:
        assert "does NOT settle" in w.status, where
    for c in ("pd", "pd+spr"):
        u = np.asarray(v.responses[c].command_ad, float)
        if v.quantise and np.any((u <= DA_LIMITS_AD[0]) | (u >= DA_LIMITS_AD[1])):
            assert "saturated" in w.status, where
        if not v.quantise and not np.max(np.abs(u)) <= DA_LIMITS_AD[1]:
            assert "beyond the D/A's" in w.status, where


def test_every_control_over_its_whole_range(explorer):
    """Each control through its minimum, its maximum (every option of a choice), then 20
    seeded random combinations of all of them."""
    w = explorer.widget
    specs = _controls(w)
    assert set(specs) == {"observer", "quantise", "friction", "n_true", "closeup"}
    for name, spec in specs.items():
        choices = _choices(spec)
        for value in (choices[0], choices[-1], *choices):
            w.set_value(name, value)
            _assert_honest(explorer, (name, value))
    rng = np.random.default_rng(0)
    for k in range(20):
        combo = {name: _choices(spec)[rng.integers(len(_choices(spec)))]
                 for name, spec in specs.items()}
        combo = {n: (bool(v) if isinstance(v, (bool, np.bool_)) else
                     float(v) if isinstance(v, np.floating) else v) for n, v in combo.items()}
        w.set_values(**combo)
        _assert_honest(explorer, combo)
    w.set_values(observer="ideal", quantise=False, friction=False, n_true=5, closeup="gauge0")
    assert w.status == ""
