"""The capstone (notebook 08b): the law built from a student's choices, its report against
independent computations, the specification check, the explorer over its whole range, the
figures."""
from __future__ import annotations

import dataclasses
import math

import control as ct
import numpy as np
import pytest

import beamlab
from beamlab import capstone as cs
from beamlab.exercises.capstone import check_design, hint
from beamlab.pd import pole_table
from beamlab.simulate import (SimulationOptions, StepCase, closed_loop_system,
                              component_near, damped_components, simulate_steps)
from beamlab.thesis import step_gains, table4_1_gains

P = beamlab.testbed("hughes1992")
#: The notebook's solution (found by hand, see the notebook's "How to approach it").
SOLUTION = cs.CapstoneDesign(omega_r_hz=0.6, zeta_r=0.8, spr="coupled", alpha0=0.5,
                             relative=(20.0, 60.0, 80.0), observer="place", speed=1.5)


@pytest.fixture(scope="module")
def thesis():
    return cs.thesis_design(P)


@pytest.fixture(scope="module")
def reports(thesis):
    designs = {"thesis": thesis,
               "ideal": dataclasses.replace(thesis, observer="ideal"),
               "pd": dataclasses.replace(thesis, spr="none", observer="ideal"),
               "lqe": dataclasses.replace(thesis, observer="lqe", noise_ratio=1e-4),
               "fast": dataclasses.replace(thesis, omega_r_hz=1.6 * thesis.omega_r_hz),
               "solution": SOLUTION}
    return dict(zip(designs, cs.capstone_reports(P, list(designs.values()))))


# --- the law -----------------------------------------------------------------------------------

def test_thesis_design_rebuilds_table4_1_and_the_step_gains(thesis):
    law = cs.capstone_law(P, thesis)
    kp, kd = table4_1_gains()
    assert law.kp == pytest.approx(kp, rel=1e-12) and law.kd == pytest.approx(kd, rel=1e-12)
    # the SPR row is the thesis's (chapter 8's step_gains, Table 4.3 coupled, inferred alpha0)
    np.testing.assert_allclose(law.C_spr, step_gains(P, "pd+spr").C_spr, rtol=1e-9)
    assert thesis.relative == (20.0, 60.0, 80.0) and thesis.alpha0 == pytest.approx(0.3349)


def test_pd_gains_follow_chapter5_rule():
    d = cs.CapstoneDesign(0.7, 0.6, "none", 1.0, (1, 1, 1), "ideal")
    law = cs.capstone_law(P, d)
    rigid = beamlab.pd.rigid_body_plant(beamlab.plant(P, 3, units="ad", normalisation="hub_angle"))
    w = 2 * math.pi * 0.7
    assert law.kp == pytest.approx(w ** 2 / rigid.a, rel=1e-12)
    assert law.kd == pytest.approx((2 * 0.6 * w - rigid.b) / rigid.a, rel=1e-12)
    assert law.C_spr is None and law.observer is None


def test_bad_designs_are_refused_with_the_parameter_named():
    with pytest.raises(ValueError, match="omega_r_hz"):
        cs.CapstoneDesign(-1.0, 1.0, "coupled", 0.3, (20, 60, 80), "ideal")
    with pytest.raises(ValueError, match="spr"):
        cs.CapstoneDesign(0.5, 1.0, "lyapunov", 0.3, (20, 60, 80), "ideal")
    with pytest.raises(ValueError, match="relative"):
        cs.CapstoneDesign(0.5, 1.0, "coupled", 0.3, (20, 60), "ideal")
    with pytest.raises(ValueError, match="observer"):
        cs.CapstoneDesign(0.5, 1.0, "coupled", 0.3, (20, 60, 80), "kalman")
    with pytest.raises(ValueError, match="alpha0"):
        cs.CapstoneDesign(0.5, 1.0, "coupled", 0.0, (20, 60, 80), "ideal")
    # below eq. 4.23's omega_r = b / (2 zeta_r): d would be negative
    with pytest.raises(ValueError, match="4.23"):
        cs.capstone_law(P, cs.CapstoneDesign(0.05, 1.0, "none", 1.0, (1, 1, 1), "ideal"))


def test_canonical_ignores_unused_choices(thesis):
    a = dataclasses.replace(thesis, observer="ideal", speed=3.0, noise_ratio=1e-2)
    b = dataclasses.replace(thesis, observer="ideal")
    assert a.canonical() == b.canonical() and a != b
    assert cs.capstone_report(P, a) is cs.capstone_report(P, b)


# --- the report against independent computations -------------------------------------------

def test_rise_time_of_pd_on_the_rigid_body_matches_the_closed_form():
    """PD on a rigid-body-only beam (ideal observer, no effects, reference r = K x_ref): the
    hub follows 1 - (1 + w t) e^{-w t} for zeta_r = 1 only if the friction pole is part of
    the design, which it is (eq. 4.14); the 90 % point is w t = 3.8897..."""
    from scipy.optimize import brentq
    law = cs.capstone_law(P, cs.CapstoneDesign(0.5, 1.0, "none", 1.0, (1, 1, 1), "ideal"))
    # the step of the rigid body alone (a 1-mode true plant, hub angle of mode 0 only)
    sys = beamlab.plant(P, 1, units="ad", normalisation="hub_angle")
    rigid = beamlab.pd.rigid_body_plant(sys)
    w = 2 * math.pi * 0.5
    x90 = brentq(lambda x: 1 - (1 + x) * math.exp(-x) - 0.9, 1.0, 10.0)
    # closed loop of the rigid body: s^2 + (b + a d) s + a p, numerator a p: critically damped
    assert rigid.b + rigid.a * law.kd == pytest.approx(2 * w, rel=1e-12)
    assert rigid.a * law.kp == pytest.approx(w ** 2, rel=1e-12)
    t = np.arange(0, 6.0, 1e-3)
    y = ct.step_response(ct.tf([rigid.a * law.kp], [1, rigid.b + rigid.a * law.kd,
                                                    rigid.a * law.kp]), T=t).outputs
    t90 = t[np.argmax(y >= 0.9)]
    assert t90 == pytest.approx(x90 / w, abs=1.5e-3)
    # and the simulated step of the report (5 flexible modes, 500 Hz) is close to it: the
    # flexible modes and the sampling move it by a few per cent only
    rep = cs.capstone_reports(P, [cs.CapstoneDesign(0.5, 1.0, "none", 1.0, (1, 1, 1), "ideal")])[0]
    lin = rep.linear_response
    t90_lin = lin.t_s[np.argmax(lin.hub_angle_deg >= 0.9 * 45.0)]
    assert t90_lin == pytest.approx(x90 / w, rel=0.05)


def test_mode_labels_agree_with_the_pole_table_for_the_ideal_observer(reports):
    for key in ("ideal", "pd"):
        rep = reports[key]
        cl = closed_loop_system(P, n_true=5, design_modes=3, gains=rep.law.gains)
        rows = {r.mode: r for r in pole_table(cl, 5)}
        for m in range(1, 6):
            assert rep.mode_damping[m] == pytest.approx(rows[str(m)].damping_ratio, rel=1e-9)
    # PD alone with the thesis's gains: Table 4.2's PD column for mode 2 (0.066)
    assert reports["pd"].mode_damping[2] == pytest.approx(0.066, abs=5e-4)
    assert reports["pd"].mode2_factor == pytest.approx(1.0, rel=1e-12)
    # the thesis's SPR row doubles mode 2 (alpha0 was inferred from Table 4.2's 0.133)
    assert reports["ideal"].mode_damping[2] == pytest.approx(0.133, abs=5e-4)


def test_envelope_time_constants_match_the_sampled_step(reports):
    """The report's tau_2 (continuous poles) against the matrix pencil on the sampled linear
    step: equal to the sampling's few per cent."""
    for key in ("ideal", "solution"):
        rep = reports[key]
        comps = damped_components(rep.linear_response, "gauge0_ad")
        c2 = component_near(comps, rep.mode_freq_hz[2])
        assert c2 is not None
        assert c2.time_constant_s == pytest.approx(rep.mode_tau_s[2], rel=0.05)


def test_sampled_loop_matrix_reproduces_the_simulation(reports):
    """The sampled loop's state matrix steps the same linear response as simulate_steps."""
    rep = reports["solution"]
    M = cs.sampled_loop_matrix(P, rep.law)
    radius = max(abs(np.linalg.eigvals(M)))
    assert radius == pytest.approx(rep.sampled_radius, rel=1e-12) and radius < 1
    # the LQE example: the continuous loop is stable, the sampled one is not
    lqe = reports["lqe"]
    assert lqe.stable_continuous and not lqe.stable_sampled
    r = simulate_steps(P, [StepCase(5, 3, lqe.law.gains, lqe.law.observer, SimulationOptions())],
                       duration_s=6.0)[0]
    assert np.max(np.abs(r.command_ad[-500:])) > np.max(np.abs(r.command_ad[:500]))


def test_margins_bracket_the_destabilising_gain(reports):
    rep = reports["thesis"]
    L = cs.loop_transfer(P, rep.law)
    gm = rep.gain_margin
    assert 1.0 < gm < 2.0

    def max_real(k):
        return float(np.max(np.linalg.eigvals(np.asarray(ct.feedback(k * L, 1).A)).real))

    assert max_real(1.0) == pytest.approx(rep.continuous_max_real, abs=1e-6)
    assert max_real(0.99 * gm) < 0 < max_real(1.01 * gm)
    # the ideal observer: state feedback through the hub's B, no -180 deg crossing
    assert math.isinf(reports["ideal"].gain_margin)
    assert reports["ideal"].stability_margin == pytest.approx(1.0, abs=0.05)


def test_peak_command_and_saturation(reports):
    th, fast = reports["thesis"], reports["fast"]
    # the first command of the step is r = K_x[0] * step / c_hub: about p x 512 AD
    assert th.peak_command_ad == pytest.approx(np.max(np.abs(th.linear_response.command_ad)))
    assert not th.saturated and th.peak_command_ad < 2047
    assert fast.saturated and fast.peak_command_ad > 2047
    assert fast.saturated_s > 0


# --- the check ---------------------------------------------------------------------------------

def test_check_accepts_the_solution():
    res = check_design(SOLUTION, cs.SPEC)
    assert res.ok is True, res.message
    assert "0-90 % rise" in res.message and " s " in res.message and "AD" in res.message


def test_check_pending_and_wrong_types():
    assert check_design(...).ok is None
    assert check_design(None).ok is None
    res = check_design({"omega_r_hz": 0.6})
    assert res.ok is False and "CapstoneDesign" in res.message and res.hint


def test_check_rejects_the_thesis_design(thesis):
    res = check_design(thesis)
    assert res.ok is False and "thesis's own design" in res.message


def test_check_rejects_a_saturating_design(thesis):
    res = check_design(dataclasses.replace(thesis, omega_r_hz=1.6 * thesis.omega_r_hz))
    assert res.ok is False
    assert "command" in res.message.split(".")[0] and "FAIL command" in res.message
    assert "limit 2047 AD" in res.message and res.hint


def test_check_rejects_an_unstable_design(thesis):
    res = check_design(dataclasses.replace(thesis, observer="lqe", noise_ratio=1e-4))
    assert res.ok is False and "FAIL stability" in res.message
    assert "sampled loop at 500 Hz unstable" in res.message


def test_check_reads_the_stated_specification():
    strict = cs.Specification(rise_90_max_s=0.5)
    res = check_design(SOLUTION, strict)
    assert res.ok is False and "FAIL rise" in res.message and "limit 0.5 s" in res.message


def test_check_reports_a_law_that_cannot_be_built():
    res = check_design(cs.CapstoneDesign(0.05, 1.0, "none", 1.0, (1, 1, 1), "ideal"))
    assert res.ok is False and "cannot be built" in res.message


# --- the linear preview ------------------------------------------------------------------------

def test_preview_is_the_reports_linear_run(reports):
    """The preview's step (matrix powers) is the report's run without the hardware effects
    (the 3001-sample loop of simulate_steps), and its modes and stability are the report's."""
    for name, rep in reports.items():
        pv = cs.capstone_preview(P, rep.design)
        lin = rep.linear_response
        for sig in ("hub_angle_deg", "gauge0_ad", "tip_mm", "command_ad"):
            a, b = np.asarray(pv.response[sig]), np.asarray(lin[sig])
            assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b)), (name, sig)
        assert pv.kp == rep.kp and pv.kd == rep.kd
        assert pv.sampled_radius == pytest.approx(rep.sampled_radius, abs=1e-12), name
        assert pv.continuous_max_real == pytest.approx(rep.continuous_max_real, abs=1e-9), name
        for m in range(1, 6):
            for a, b in ((pv.mode_damping[m], rep.mode_damping[m]),
                         (pv.pd_mode_damping[m], rep.pd_mode_damping[m])):
                assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, abs=1e-12)
        assert pv.mode2_factor == pytest.approx(rep.mode2_factor, rel=1e-9, nan_ok=True)
        peak = float(np.max(np.abs(lin.command_ad)))
        assert pv.peak_command_ad == pytest.approx(peak, rel=1e-9)
        assert pv.stable == (rep.stable_continuous and rep.stable_sampled)
        items = {i.name: i for i in cs.assess_preview(pv)}
        assert items["mode 2"].ok == {i.name: i for i in cs.assess(rep)}["mode 2"].ok
    assert not cs.capstone_preview(P, reports["lqe"].design).stable_sampled
    assert cs.capstone_preview(P, reports["fast"].design).saturated


def test_cached_parts_give_the_same_law(thesis):
    """The law built from the cached parts is the law built afresh."""
    law = cs.capstone_law(P, thesis)
    model = beamlab.plant(P, 3, units="ad", normalisation="hub_angle")
    w = beamlab.thesis.weights_from_relative([1.0, *thesis.relative], n_flex=3,
                                             alpha0=thesis.alpha0)
    row = beamlab.spr.spr_design(beamlab.pd.pd_closed_loop(model, law.kp, law.kd), w,
                                 "coupled").C
    np.testing.assert_array_equal(law.C_spr, row)
    obs = beamlab.thesis.thesis_observer(P, "reduced", speed=thesis.speed,
                                         place_maxiter=beamlab.thesis.FAST_PLACE_MAXITER)
    np.testing.assert_array_equal(np.asarray(law.observer.sys.A), np.asarray(obs.sys.A))
    assert cs.cached_report(P, thesis) is None or cs.cached_report(P, thesis).design == \
        thesis.canonical()


def test_tustin_and_blocked_step_against_control_and_a_loop():
    from beamlab.linsys import discrete_step_response, tustin
    from beamlab.simulate import controller_matrices, controller_state_space
    law = cs.capstone_law(P, SOLUTION)
    comp = controller_state_space(law.observer, law.K, law.C_spr)
    A, B, C, D, sensors = controller_matrices(law.observer, law.K, law.C_spr)
    assert sensors == list(comp.input_labels[1:])
    for a, b in zip((A, B, C, D), (comp.A, comp.B, comp.C, comp.D)):
        np.testing.assert_array_equal(a, np.asarray(b))
    ref = ct.c2d(comp, 1 / 500.0, method="tustin")
    for a, b in zip(tustin(A, B, C, D, 1 / 500.0), (ref.A, ref.B, ref.C, ref.D)):
        np.testing.assert_allclose(a, np.asarray(b), rtol=1e-12, atol=1e-12 * np.abs(b).max())
    with pytest.raises(ValueError, match="dt_s"):
        tustin(A, B, C, D, 0.0)
    rng = np.random.default_rng(0)
    Phi = np.asarray(ref.A)
    g, H = rng.normal(size=Phi.shape[0]), rng.normal(size=(2, Phi.shape[0]))
    for n in (1, 2, 7, 50, 1001):
        x, want = np.zeros(Phi.shape[0]), []
        for _ in range(n):
            want.append(H @ x)
            x = Phi @ x + g
        got = discrete_step_response(Phi, g, H, n)
        assert got.shape == (n, 2)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-10 * max(1.0, np.abs(want).max()))
    # a defective (Jordan) matrix, where an eigendecomposition fails: still exact
    J = np.array([[0.99, 1.0], [0.0, 0.99]])
    k = np.arange(5)
    y = discrete_step_response(J, [0.0, 1.0], [[1.0, 0.0]], 5)[:, 0]
    want = [sum(j * 0.99 ** (j - 1) for j in range(1, kk)) for kk in k]
    np.testing.assert_allclose(y, want, rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="n_steps"):
        discrete_step_response(J, [0.0, 1.0], [[1.0, 0.0]], 0)


# --- the explorer ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def explorer():
    from beamlab.interactive.capstone import CapstoneExplorer
    return CapstoneExplorer(P)


def _finite_series(widget):
    for key, s in widget.series.items():
        for k in ("x", "y"):
            v = np.asarray([np.nan if a is None else a for a in s.get(k, [])], float)
            # NaN only as a break in a line, never the whole of a drawn curve (unless the
            # status line says why)
            assert v.size == 0 or np.isfinite(v).any() or \
                (key == "zeta" and "no flexible mode can be told apart" in widget.status), key


def test_explorer_starts_at_the_thesis_design(explorer):
    w = explorer.widget
    assert w.last_error is None and "meets the specification: yes" in w.text
    assert w.text.startswith("<b>Run with the hardware effects")     # already judged
    assert w.status == ""


def _check_view(explorer, where):
    w = explorer.widget
    assert w.last_error is None, (where, w.last_error)
    assert "cannot show" not in w.status
    v = explorer.view
    rep = v.report if v.report is not None else v.preview
    if rep is None:
        assert w.status.startswith("cannot build this design"), where
        return
    _finite_series(w)
    if v.hardware:
        assert "meets the specification: " in w.text and "hardware effects" in w.titles["0"]
    else:
        assert "Linear preview" in w.text and "linear preview" in w.titles["0"]
        assert "press “run with the hardware effects”" in w.text
    if not rep.stable:
        assert "UNSTABLE" in w.status, where
    if rep.saturated:
        assert "D/A SATURATED" in w.status, where
    for key in ("cmd", "demand"):
        y = np.asarray([np.nan if a is None else a for a in w.series[key]["y"]], float)
        assert np.all(np.abs(y[np.isfinite(y)]) <= 1.5 * 2048 + 1e-6)


def test_explorer_every_control_through_its_range(explorer):
    w = explorer.widget
    for name, spec in w._specs.items():
        if spec["kind"] in ("slider", "logslider"):
            values = (spec["min"], spec["max"])
        elif spec["kind"] == "dropdown":
            values = [v for _, v in spec["options"]]
        else:
            values = (w.values[name] + 1,)
        for v in values:
            w.set_value(name, v)
            _check_view(explorer, (name, v))
        w.set_value("reset", w.values["reset"] + 1)
    assert "meets the specification: yes" in w.text


def test_explorer_random_settings(explorer):
    """A seeded random sample of settings of every control at once: previews, and now and
    then the hardware run."""
    w = explorer.widget
    rng = np.random.default_rng(0)
    for k in range(20):
        changes = {}
        for name, spec in w._specs.items():
            if spec["kind"] == "slider":
                changes[name] = rng.uniform(spec["min"], spec["max"])
            elif spec["kind"] == "logslider":
                lo, hi = math.log10(spec["min"]), math.log10(spec["max"])
                changes[name] = 10 ** rng.uniform(lo, hi)
            elif spec["kind"] == "dropdown":
                opts = [v for _, v in spec["options"]]
                changes[name] = opts[rng.integers(len(opts))]
        if changes["observer"] == "place":          # keep the placements few (0.1-0.3 s each)
            changes["speed"] = float(rng.choice([1.0, 1.5]))
        w.set_values(**changes)
        _check_view(explorer, changes)
        if k % 7 == 3:
            w.set_value("hardware", w.values["hardware"] + 1)
            _check_view(explorer, ("hardware", changes))
    w.set_value("reset", w.values["reset"] + 1)


def test_explorer_states_saturation_and_instability(explorer):
    w = explorer.widget
    w.set_value("omega_r", w._specs["omega_r"]["max"])
    assert "D/A SATURATED" in w.status and "clipped in the drawing" in w.status
    assert "linear preview" in w.status and "already fails: command" in w.text
    w.set_value("reset", w.values["reset"] + 1)
    w.set_value("observer", "lqe")
    assert "UNSTABLE: sampled loop at 500 Hz unstable" in w.status
    assert "Linear preview" in w.text and "meets the specification" not in w.text
    w.set_value("hardware", w.values["hardware"] + 1)        # judged: the hardware run
    assert "UNSTABLE" in w.status and "meets the specification: no (" in w.text
    assert explorer.view.hardware and w.titles["0"].endswith("run with the hardware effects")
    w.set_value("observer", "reduced")                       # the thesis again: known
    assert explorer.view.hardware and w.status == ""
    w.set_value("reset", w.values["reset"] + 1)
    assert w.status == ""


def test_explorer_disables_what_the_choice_does_not_use(explorer):
    w = explorer.widget
    base = dict(w.values)
    expect = {"ideal": (True, True), "reduced": (False, True), "place": (False, True),
              "lqe": (True, False)}
    for obs, (speed_off, noise_off) in expect.items():
        out = explorer.update({**base, "observer": obs, "speed": 1.5})
        assert out["disabled"]["speed"] is speed_off and out["disabled"]["noise_ratio"] is noise_off
        assert ("observer speed" in out["text"].split("disabled")[-1]) is speed_off
        assert ("LQE noise ratio" in out["text"].split("disabled")[-1]) is noise_off
    out = explorer.update({**base, "spr": "none"})
    assert all(out["disabled"][k] for k in ("alpha0", "rel1", "rel2", "rel3"))
    assert "α₀" in out["text"].split("disabled")[-1]
    out = explorer.update(base)
    assert not any(out["disabled"][k] for k in ("alpha0", "rel1", "rel2", "rel3"))
    # an unused control moved: the same law, so the same view
    w.set_value("noise_ratio", w._specs["noise_ratio"]["min"])
    assert explorer.view.hardware and "meets the specification: yes" in w.text
    w.set_value("reset", w.values["reset"] + 1)


def test_explorer_preview_is_fast(explorer):
    """A move is a preview: a few milliseconds of the kernel (generous bound for a loaded
    test machine; the benchmark measures the real figures)."""
    w = explorer.widget
    times = []
    for v in np.linspace(0.4, 0.7, 9):
        w.set_value("omega_r", float(v))
        assert not explorer.view.hardware
        times.append(w.kernel_ms)
    w.set_value("reset", w.values["reset"] + 1)
    assert np.median(times) < 150.0, times


def test_hint_of_the_why_question():
    assert "stability tests" in hint("Exercise 8b.2").body
    with pytest.raises(KeyError):
        hint("Exercise 8b.9")


# --- the figures --------------------------------------------------------------------------------

def test_plots_draw(reports):
    import matplotlib
    matplotlib.use("Agg")
    from beamlab.plotting.capstone import capstone_damping_plot, capstone_plot
    out = capstone_plot(reports["lqe"], reference=reports["thesis"])
    assert len(out["hub"]) == 2 and len(out["command"]) == 2
    assert out["demand"] and out["notes"]              # the asked-for command leaves the range
    ymax = max(np.nanmax(np.abs(line.get_ydata())) for line in out["demand"])
    assert ymax <= 1.5 * 2047 + 1e-6
    assert "D/A command" in out["command"][0].axes.get_title()
    out = capstone_plot(reports["solution"])
    assert not out["demand"]
    out = capstone_damping_plot(reports["solution"], reference=reports["thesis"])
    assert len(out["design"][0].get_ydata()) == 5
    assert out["design"][0].axes.get_yscale() == "log"


def test_a_judged_design_is_the_default_loops_run(reports):
    """capstone_reports runs a few designs in simulate_steps' fused loop: the hardware and
    the linear run are the default loop's to 1e-12 of each signal's range, the converters'
    integers exactly."""
    from beamlab.simulate import SimulationOptions, simulate_step
    for name in ("thesis", "ideal", "solution"):
        rep = reports[name]
        law = rep.law
        for run, options in ((rep.response, cs.hardware_options()),
                             (rep.linear_response, SimulationOptions())):
            ref = simulate_step(P, n_true=cs.N_TRUE, design_modes=3, gains=law.gains,
                                observer=law.observer, options=options, step_deg=45.0,
                                duration_s=cs.DURATION_S)
            for sig in ("hub_angle_deg", "gauge0_ad", "tip_mm", "command_ad"):
                np.testing.assert_allclose(run[sig], ref[sig], rtol=1e-12,
                                           atol=1e-12 * np.abs(ref[sig]).max(),
                                           err_msg=f"{name}: {sig}")
            if options.quantise:
                np.testing.assert_array_equal(run.command_ad, ref.command_ad)


def test_explorer_curves_of_one_time_axis_share_it(explorer):
    """The gauge, command and demand curves hold one formatted time axis (sent once a
    message), the same numbers live.line gives."""
    from beamlab import live
    from beamlab.interactive.capstone import DEMAND_SPAN_AD
    w = explorer.widget
    w.set_value("hardware", w.values["hardware"] + 1)
    s = w.series
    assert s["gauge"]["x"] is s["cmd"]["x"]
    r = explorer.view.report.response
    cmd = np.clip(r.command_ad[::3], -DEMAND_SPAN_AD, DEMAND_SPAN_AD)
    assert s["cmd"] == live.line(r.t_s[::3], cmd, panel=2, color=s["cmd"]["color"], width=1.2,
                                 label=s["cmd"]["label"])
    w.set_value("reset", w.values["reset"] + 1)


def test_hardware_button_says_at_once_that_the_run_has_started(explorer, monkeypatch):
    """A design not judged yet: the button's first message is the status 'running the
    hardware loop …' (no series, answering no request), the report follows; a design already
    judged shows its report at once, without the banner."""
    from beamlab.interactive.capstone import RUNNING_STATUS
    w = explorer.widget
    sent = []
    monkeypatch.setattr(w, "send", lambda msg, buffers=None: sent.append(msg))
    w.set_value("omega_r", 0.55)
    sent.clear()
    w.set_value("hardware", w.values["hardware"] + 1)
    assert [m["status"] for m in sent[:1]] == [RUNNING_STATUS] and sent[0]["series"] == {}
    assert len(sent) == 2 and RUNNING_STATUS not in sent[1]["status"]
    assert explorer.view.hardware and sent[1]["seq"] > sent[0]["seq"]
    w.set_value("omega_r", 0.56)
    w.set_value("omega_r", 0.55)                     # judged before: shown at once
    sent.clear()
    w.set_value("hardware", w.values["hardware"] + 1)
    assert len(sent) == 1 and RUNNING_STATUS not in sent[0]["status"]
    w.set_value("reset", w.values["reset"] + 1)
