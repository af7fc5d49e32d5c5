"""Chapter 6: its self-checks and the SPR-weight explorer's callbacks.

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value, then assert on the data of the series in its figure.
"""
import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import brentq

from beamlab import published, spr, thesis
from beamlab.exercises import ch06
from beamlab.interactive.spr import (ALPHA0_RANGE, RELATIVE_RANGE, SPRExplorer, spr_context,
                                     spr_view_data)

from control_sweep import sweep_settings


@pytest.fixture(scope="module")
def explorer():
    return SPRExplorer()


# --- exercises ----------------------------------------------------------------------------

def test_check_alpha0_against_an_independent_root_find():
    """Exercise 6.1 matches mode 0's printed τ0 = 0.40 s (not the recorded ζ2 inference)."""
    sys_pd = thesis.thesis_pd_system()
    unit = thesis.spr_weights("coupled", alpha0=1.0)
    tau0 = published.load("hughes1992_table4_2").value("mode", 0, "tau_spr_s")

    def excess(log_a):
        d = spr.coupled_spr(sys_pd, unit.scaled(10 ** log_a))
        return spr.mode_summary(spr.spr_closed_loop(d)).time_constant_s[0] - tau0

    a0 = 10 ** brentq(excess, -3, 0)
    assert ch06.check_alpha0(alpha0=a0, contradicts="no").ok is True
    assert ch06.check_alpha0(alpha0=float(f"{a0:.3g}"), contradicts="No ").ok is True
    assert ch06.check_alpha0().ok is None
    slip = ch06.check_alpha0(alpha0=a0 / 20, contradicts="no")
    assert slip.ok is False and "relative" in slip.message
    assert ch06.check_alpha0(alpha0=2 * a0, contradicts="no").ok is False
    recorded = ch06.check_alpha0(alpha0=thesis.alpha0_inferred(), contradicts="no")
    assert recorded.ok is False and "0.133" in recorded.message
    short = ch06.check_alpha0(alpha0=round(a0, 2), contradicts="no")
    assert short.ok is False and "give more digits" in short.message
    copied = ch06.check_alpha0(alpha0=0.40, contradicts="no")       # τ0's 0.40 s, copied
    assert copied.ok is False and "given in the question" in copied.message
    yes = ch06.check_alpha0(alpha0=a0, contradicts="yes")
    assert yes.ok is False and "band" in yes.message
    # the two inferences differ by far more than the check's tolerance, yet both lie in the
    # band τ0's printed rounding allows: hence "no"
    assert abs(a0 / thesis.alpha0_inferred() - 1) > 0.1
    lo, hi = thesis.alpha0_rounding_range(mode=0, quantity="time_constant_s")
    assert lo <= thesis.alpha0_inferred() <= hi and lo <= a0 <= hi


def test_check_coupled_row_and_its_slips():
    sys_pd = thesis.thesis_pd_system()
    A, B = sys_pd.A[:8, :8], sys_pd.B[:8]
    L = thesis.spr_weights("coupled").L
    C = B.T @ sla.solve_continuous_lyapunov(A.T, -L)
    assert ch06.check_coupled_row(C).ok is True
    assert ch06.check_coupled_row(np.concatenate([C.ravel(), np.zeros(4)])).ok is True
    sign = ch06.check_coupled_row(-C)
    assert sign.ok is False and "sign" in sign.message
    wrong = ch06.check_coupled_row(B.T @ sla.solve_continuous_lyapunov(A, -L))
    assert wrong.ok is False and "A.T" in wrong.message
    assert ch06.check_coupled_row(C.ravel()[:5]).ok is False
    assert ch06.check_coupled_row(...).ok is None


def test_check_mode3_doubling_computes_the_closed_loop():
    assert ch06.check_mode3_doubling((20, 60, 240)).ok is True
    assert ch06.check_mode3_doubling((1, 20, 60, 240)).ok is True        # with α_0's 1
    table = ch06.check_mode3_doubling((20, 60, 80))
    assert table.ok is False and "not enough" in table.message
    moved = ch06.check_mode3_doubling((20, 40, 240))
    assert moved.ok is False and "mode 2" in moved.message
    assert "too much" in ch06.check_mode3_doubling((20, 60, 400)).message
    assert ch06.check_mode3_doubling((20, 60)).ok is False
    assert ch06.check_mode3_doubling((20, -60, 240)).ok is False
    assert ch06.check_mode3_doubling(...).ok is None


def test_check_spillover_phase():
    """Exercise 6.4 asks for the decoupled row on the full Σ_pd; §6.5 printed the coupled one."""
    d = thesis.thesis_spr_design("decoupled")
    low = spr.spr_pr_test(d, "full").phase_min_deg
    assert low < -90
    assert ch06.check_spillover_phase(phase_deg=low, mode=4).ok is True
    assert ch06.check_spillover_phase(phase_deg=round(low, 1), mode=4).ok is True
    wrong_mode = ch06.check_spillover_phase(phase_deg=low, mode=5)
    assert wrong_mode.ok is False and "mode" in wrong_mode.message
    ideal = ch06.check_spillover_phase(phase_deg=spr.spr_pr_test(d, "design").phase_min_deg,
                                       mode=4)
    assert ideal.ok is False and "design model" in ideal.message
    coupled = spr.spr_pr_test(thesis.thesis_spr_design("coupled"), "full").phase_min_deg
    assert abs(coupled - low) > 1.0                  # not the number §6.5 prints
    assert "coupled row" in ch06.check_spillover_phase(phase_deg=coupled, mode=4).message
    assert "radians" in ch06.check_spillover_phase(phase_deg=np.radians(low), mode=4).message
    assert ch06.check_spillover_phase().ok is None


def test_hints_fold_for_every_exercise():
    for i in range(1, 5):
        r = ch06.hint(f"Exercise 6.{i}")
        assert r.summary == f"Hint for Exercise 6.{i}" and r.body and "<details" in r._repr_html_()
    with pytest.raises(KeyError, match="Exercise 6.9"):
        ch06.hint("Exercise 6.9")


# --- explorer -----------------------------------------------------------------------------

def test_explorer_opens_on_the_table4_3_coupled_design(explorer):
    """The first view is the thesis design: damping markers are Table 4.2's prediction."""
    w = explorer.widget
    assert w.last_error is None and w.status == ""
    assert w.values["preset"] == "coupled" and w.values["alpha0"] == pytest.approx(
        thesis.alpha0_inferred())
    s = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("coupled")))
    np.testing.assert_allclose(w.series["zeta"]["y"], [s.damping_ratio[i] for i in range(1, 6)],
                               rtol=1e-5)
    t = published.load("hughes1992_table4_2")
    np.testing.assert_allclose(w.base_series["zeta_thesis"]["y"],
                               [t.value("mode", i, "zeta_spr") for i in range(1, 6)])
    # The gain row: bars of |C_spr| for the 8 design states, "0" for the 4 left out.
    C = thesis.thesis_spr_design("coupled").C
    heights = sorted(w.series["gains_pos"]["y2"] + w.series["gains_neg"]["y2"])
    np.testing.assert_allclose(heights, sorted(np.abs(C[:8])), rtol=1e-5)
    assert w.series["gains_zero"]["x"] == [8.0, 9.0, 10.0, 11.0]
    assert "PR on the design model" in w.titles["1"]


def test_phase_panel_shows_the_pr_band_and_the_spillover(explorer):
    w = explorer.widget
    band = w.base_series["band"]
    assert band["y"] == [-90.0] and band["y2"] == [90.0]
    design = np.array(w.series["phase_design"]["y"], dtype=float)
    full = np.array(w.series["phase_full"]["y"], dtype=float)
    assert np.all(np.abs(design) <= 90.0 + 1e-3)
    assert full.min() < -90.0
    f = np.array(w.series["phase_full"]["x"])
    assert 30 < f[np.argmin(full)] < 40


def test_slider_moves_change_the_design_and_the_preset(explorer):
    w = explorer.widget
    w.set_value("preset", "coupled")
    w.set_value("r3", 240.0)
    assert w.last_error is None and w.values["preset"] == "custom"
    weights = thesis.weights_from_relative([1, 20, 60, 240])
    s = spr.mode_summary(spr.spr_closed_loop(spr.coupled_spr(thesis.thesis_pd_system(), weights)))
    assert w.series["zeta"]["y"][2] == pytest.approx(s.damping_ratio[3], rel=1e-5)
    assert f"{s.damping_ratio[3]:.3g}" in w.text
    assert w.kernel_ms < 50          # generous here; the browser timing checks 15 ms


def test_presets_move_the_controls(explorer):
    w = explorer.widget
    w.set_value("preset", "decoupled")
    assert w.values["design"] == "decoupled"
    assert [w.values[f"r{i}"] for i in (1, 2, 3)] == [1.0, 26.0, 6.0]
    d = thesis.thesis_spr_design("decoupled")
    s = spr.mode_summary(spr.spr_closed_loop(d))
    np.testing.assert_allclose(w.series["zeta"]["y"], [s.damping_ratio[i] for i in range(1, 6)],
                               rtol=1e-5)
    w.set_value("preset", "pd")
    assert w.series["zeta"]["y"] == [] and w.series["phase_full"]["y"] == []
    assert "PD only" in w.text
    w.set_value("alpha0", 1.0)                 # moving a weight closes the loop again
    assert w.values["preset"] == "custom" and len(w.series["zeta"]["y"]) == 5
    w.set_value("preset", "coupled")
    assert w.values["design"] == "coupled" and w.values["r3"] == 80.0


def test_full_design_model_is_positive_real(explorer):
    w = explorer.widget
    w.set_values(preset="coupled")
    w.set_value("model", "full")
    assert w.values["preset"] == "coupled"     # the model toggle keeps the preset
    assert w.series["phase_design"]["y"] == []
    assert np.all(np.abs(np.array(w.series["phase_full"]["y"], dtype=float)) <= 90.0 + 1e-3)
    assert "positive real" in w.titles["1"]
    assert w.series["gains_zero"]["x"] == []   # every state weighed
    w.set_value("model", "thesis")


@pytest.mark.parametrize("name", ["alpha0", "r1", "r2", "r3"])
@pytest.mark.parametrize("end", [0, 1])
def test_every_slider_end_shows_something(explorer, name, end):
    """At each slider's ends, in both designs, the figure updates without an error."""
    w = explorer.widget
    lo, hi = ALPHA0_RANGE if name == "alpha0" else RELATIVE_RANGE
    for design in ("coupled", "decoupled"):
        w.set_value("preset", design)
        w.set_value(name, (lo, hi)[end])
        assert w.last_error is None, w.last_error
        assert len(w.series["zeta"]["y"]) == 5
        assert all(v is None or 0 < v <= 1.0 for v in w.series["zeta"]["y"])


def test_view_data_refuses_bad_input_and_the_widget_shows_it(explorer):
    ctx = spr_context()
    with pytest.raises(ValueError, match="alpha"):
        spr_view_data(ctx, "coupled", "thesis", 1.0, (20, 0.0, 80))
    with pytest.raises(ValueError, match="model"):
        spr_view_data(ctx, "coupled", "half", 1.0, (20, 60, 80))
    changes = explorer.update("coupled", "thesis", 1.0, (20, -1.0, 80))
    assert changes["status"].startswith("cannot synthesize") and "alpha[2]" in changes["status"]
    assert changes["series"]["zeta"]["y"] == []


def test_checks_explain_the_expected_mistakes():
    """α_0 divided by 20 and the design model's phase are recognised and explained."""
    e = thesis.infer_alpha0(mode=0, quantity="time_constant_s")
    assert "divided by" in ch06.check_alpha0(alpha0=e / 20, contradicts="no").message
    ideal = spr.spr_pr_test(thesis.thesis_spr_design("decoupled"), "design").phase_min_deg
    assert "design model's phase" in ch06.check_spillover_phase(phase_deg=ideal + 0.03,
                                                                mode=4).message


# --- issue 12: the D/A command, tracked mode labels, slider grids, every control ----------

def test_command_panel_is_the_continuous_step_and_saturation_is_stated(explorer):
    """u(t) of the 45° step with the Table 4.3 weights equals the simulation's continuous
    loop (beamlab.simulate, ideal states); 100 × α₀ saturates the D/A: clipped and said."""
    import beamlab
    from beamlab.interactive.spr import DA_LIMIT_AD, STEP_TIME_S
    from beamlab.simulate import simulate_continuous_step
    w = explorer.widget
    w.set_values(preset="coupled", model="thesis")
    p = beamlab.testbed("hughes1992")
    run = simulate_continuous_step(p, n_true=thesis.PLANT_FLEX, design_modes=thesis.DESIGN_FLEX,
                                   gains=thesis.step_gains(p, "pd+spr"), duration_s=3.0,
                                   sample_rate_hz=250.0)
    u = np.asarray(w.series["command"]["y"], float)
    sim = np.interp(STEP_TIME_S, run.t_s, run["command_ad"])
    assert np.max(np.abs(u - sim)) < 1e-3 * np.max(np.abs(sim)) + 1e-6
    assert np.max(np.abs(u)) < DA_LIMIT_AD and "SATURATED" not in w.status
    assert w.base_series["da_band"]["y"] == [-DA_LIMIT_AD]
    w.set_value("alpha0", 100 * thesis.alpha0_inferred())
    u = np.asarray(w.series["command"]["y"], float)
    assert "D/A SATURATED" in w.status and np.max(np.abs(u)) <= DA_LIMIT_AD
    assert np.max(np.abs(explorer.command_ad)) > DA_LIMIT_AD
    w.set_value("preset", "coupled")


def test_mode_labels_follow_the_branches_across_a_sweep():
    """Raising α₃/α₀ to 10⁴: mode 2 stays the ≈ 7 Hz, lightly damped pair (by frequency
    alone it swaps with mode 3's heavily damped branch near α₃/α₀ ≈ 6000)."""
    ctx = spr_context()
    a0 = thesis.alpha0_inferred()
    zeta2, freq2 = [], []
    for r3 in np.geomspace(80, 1e4, 25):
        m = spr_view_data(ctx, "coupled", "thesis", a0, (20, 60, r3)).modes
        zeta2.append(m.damping_ratio[2])
        freq2.append(m.freq_hz[2])
    assert np.all(np.abs(np.diff(zeta2)) < 0.03) and max(zeta2) < 0.2
    assert np.all((np.array(freq2) > 6.5) & (np.array(freq2) < 7.2))
    untracked = spr.mode_summary(spr.spr_closed_loop(spr.coupled_spr(
        thesis.thesis_pd_system(), thesis.weights_from_relative([1, 20, 60, 6170]))))
    assert untracked.damping_ratio[2] > 0.5          # what the frequency order called mode 2
    # at Table 4.3's weights the tracked and the frequency-ordered labels agree
    v = spr_view_data(ctx, "decoupled", "full", a0, thesis.spr_weights("decoupled").relative[1:])
    ref = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("decoupled",
                                                                        n_design_flex=5)))
    for i in range(1, 6):
        assert v.modes.damping_ratio[i] == pytest.approx(ref.damping_ratio[i], rel=1e-6)


def test_sliders_reach_the_published_weights_exactly(explorer):
    """α₀ = 0.3349 (the inferred) and every Table 4.3 relative weight lie on their slider's
    grid, log10(min) + k·step, as a browser range input steps."""
    specs = {c["name"]: c for c in explorer.widget.controls} \
        if hasattr(explorer.widget, "controls") else explorer.widget._specs
    wanted = {"alpha0": [thesis.alpha0_inferred()],
              **{f"r{i}": [thesis.spr_weights(d).relative[i] for d in spr.DESIGNS]
                 for i in (1, 2, 3)}}
    for name, values in wanted.items():
        spec = specs[name]
        lo, step = np.log10(spec["min"]), spec["step"]
        for v in values:
            k = (np.log10(v) - lo) / step
            assert abs(k - round(k)) < 1e-9, (name, v, k)
            assert spec["min"] <= v <= spec["max"]
        assert 0.04 <= step <= 0.06


def _finite_or_said(w):
    for name, s in w.series.items():
        for key in ("x", "y", "y2"):
            vals = [v for v in s.get(key, []) if v is not None]
            arr = np.asarray(vals, dtype=float) if vals and not isinstance(vals[0], str) \
                else np.zeros(0)
            if arr.size and not np.all(np.isfinite(arr)):
                assert w.status, f"{name}.{key} has non-finite values and no status says why"


def test_every_control_over_its_whole_range(explorer):
    """Every control at its ends and at 20 seeded random combinations: no exception, nothing
    non-finite drawn silently, a saturated command or an unstable loop stated."""
    from beamlab.interactive.spr import DA_LIMIT_AD
    w = explorer.widget
    settings = sweep_settings(w.controls)
    for change in settings:
        w.set_values(**change)
        assert w.last_error is None, (change, w.last_error)
        _finite_or_said(w)
        if explorer.view is not None and not explorer.view.stable:
            assert "unstable" in w.status.lower()
        u = getattr(explorer, "command_ad", None)
        if u is not None and np.max(np.abs(u)) > DA_LIMIT_AD:
            assert "SATURATED" in w.status
        if explorer.view is not None:
            assert all(v is None or 0 < v <= 1.0 for v in w.series["zeta"]["y"])
    w.set_values(preset="coupled", model="thesis")


def test_weight_sweep_curves_are_distinguishable():
    """The coupled design's ζ₂ and ζ₃ sweep curves nearly coincide: each mode has its own
    dash and marker as well as its colour."""
    import matplotlib
    matplotlib.use("Agg")
    from beamlab.plotting import spr_weighting
    f = np.logspace(-1, 1, 5)
    same = np.linspace(0.5, 2.0, 5)
    out = spr_weighting.weight_sensitivity_plot(f, {"coupled": {1: same, 2: same, 3: same}})
    styles = {(ln.get_linestyle(), ln.get_marker()) for ln in out["lines"]["coupled"]}
    assert len(styles) == 3


def test_a_setting_shown_again_is_the_same_figure_at_no_cost():
    """The explorer keeps the updates of settings it has shown: pressing a toggle back (or
    returning a slider) gives what a fresh explorer computes for that setting, view and
    command included, and costs next to nothing."""
    ex, fresh = SPRExplorer(), SPRExplorer()
    w = ex.widget
    w.set_value("r2", 150.0)
    first = dict(w.series), w.text, w.titles, w.status
    w.set_value("design", "decoupled")
    w.set_value("model", "full")
    w.set_value("model", "thesis")
    w.set_value("design", "coupled")                 # back to the first setting: known
    assert (dict(w.series), w.text, w.titles, w.status) == first
    assert w.kernel_ms < 2.0
    for design, model in (("decoupled", "thesis"), ("coupled", "full"), ("coupled", "thesis")):
        w.set_values(design=design, model=model)
        want = fresh.update(design, model, ex.alpha0, (float(ex.table["coupled"][0]), 150.0,
                                                       float(ex.table["coupled"][2])))
        assert {k: w.series[k] for k in want["series"]} == want["series"]
        assert (w.text, w.status) == (want["text"], want["status"])
        assert ex.view.design.design == fresh.view.design.design == design
        np.testing.assert_array_equal(ex.command_ad, fresh.command_ad)
    # the phase curves share the grid's x list: packed once in a message
    assert w.series["phase_full"]["x"] is w.series["phase_design"]["x"]
