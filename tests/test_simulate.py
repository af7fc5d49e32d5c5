"""Tests of beamlab.simulate: the sampled loop of thesis §5.1 (Tustin, 500 Hz) with the
A/D–D/A (eqs 3.63–3.66), hub friction and the conditioner filter (eq. 3.61)."""
import math

import control as ct
import numpy as np
import pytest

import beamlab
from beamlab.observers import pole_pairs
from beamlab import observers as ob
from beamlab import plant
from beamlab import simulate as sm
from beamlab import linsys
from beamlab.plant import gain_chain
from beamlab.responses import TimeResponse, residual_amplitude, rise_time_s, steady_state
from beamlab.thesis import controller_gains, step_gains, table4_1_gains

K1, N_TRUE = 3, 5          # the thesis's design model and a true plant with two more modes


def _pairs(omega_rad_s, zeta):
    return pole_pairs(omega_rad_s, zeta)


@pytest.fixture(scope="module")
def setup():
    p = beamlab.testbed("hughes1992")
    design = plant(p, K1, units="ad", normalisation="hub_angle", outputs=["hub_angle", "gauge0"])
    flex = 2 * np.pi * np.asarray(p.measured_freq_hz[:K1])
    obs = ob.place_observer(design, _pairs(np.r_[2 * np.pi * 2.0, 1.5 * flex], 0.7))
    return dict(p=p, obs=obs, gains={c: step_gains(p, c) for c in ("pd", "pd+spr")})


def _step(setup, observer="obs", controller="pd", **kw):
    return sm.simulate_step(setup["p"], n_true=N_TRUE, design_modes=K1,
                            gains=setup["gains"][controller],
                            observer=setup["obs"] if observer == "obs" else observer, **kw)


def _cont(setup, observer="obs", controller="pd", **kw):
    return sm.simulate_continuous_step(setup["p"], n_true=N_TRUE, design_modes=K1,
                                       gains=setup["gains"][controller],
                                       observer=setup["obs"] if observer == "obs" else observer,
                                       **kw)


@pytest.mark.parametrize("controller", ["pd", "pd+spr"])
def test_tustin_at_500_hz_matches_continuous(setup, controller):
    """Nonlinearities off, 500 Hz: the sampled hub step is within 1 % of the step of the
    continuous closed loop at every sample; at 20 Hz it is visibly off (> 3 %)."""
    d = _step(setup, controller=controller)
    c = _cont(setup, controller=controller)
    assert np.max(np.abs(d.hub_angle_deg - c.hub_angle_deg)) < 0.01 * 45
    d20 = _step(setup, controller=controller, options=sm.SimulationOptions(sample_rate_hz=20))
    c20 = _cont(setup, controller=controller, sample_rate_hz=20)
    assert np.max(np.abs(d20.hub_angle_deg - c20.hub_angle_deg)) > 0.03 * 45


def test_ideal_observer_loop_and_20_hz_instability(setup):
    """The ideal observer of §5.1 sampled at 500 Hz is within 1 % of its continuous loop; at
    20 Hz the sampled full-state law destabilises the fast modes (the response blows up)."""
    d, c = _step(setup, observer=None), _cont(setup, observer=None)
    assert np.max(np.abs(d.hub_angle_deg - c.hub_angle_deg)) < 0.01 * 45
    d20 = _step(setup, observer=None, options=sm.SimulationOptions(sample_rate_hz=20))
    assert np.max(np.abs(d20.hub_angle_deg)) > 10 * 45


def test_modal_reference_settles_at_the_step(setup):
    for controller in ("pd", "pd+spr"):
        r = _step(setup, controller=controller, duration_s=10.0)
        assert isinstance(r, TimeResponse) and r.step_deg == 45.0 and r.n_true == N_TRUE
        assert abs(steady_state(r, "hub_angle_deg") - 45.0) < 1e-3
        assert 0.5 < rise_time_s(r, "hub_angle_deg", target=r.step_deg) < 3.0


def test_hub_reference_feeds_kp_times_the_step(setup):
    """reference='hub': r = k_p ψ_ref, the PD convention; for PD alone it is the modal r
    (K x_ref = k_p ψ_ref when K is the PD row), with the SPR row it is not."""
    for controller, same in (("pd", True), ("pd+spr", False)):
        modal = _step(setup, observer=None, controller=controller, duration_s=0.5)
        hub = _step(setup, observer=None, controller=controller, duration_s=0.5,
                    reference="hub")
        kp = setup["gains"][controller].kp
        step_ad = math.radians(45.0) * gain_chain(setup["p"]).angle_to_ad
        assert hub.command_ad[0] == pytest.approx(kp * step_ad, rel=1e-12)
        assert bool(hub.command_ad[0] == pytest.approx(modal.command_ad[0], rel=1e-9)) is same


def test_loop_gains_come_from_the_caller(setup):
    """The core builds no design: the gains are a LoopGains, checked; the thesis's are
    Table 4.1's PD gains and controller_gains' SPR row."""
    g = setup["gains"]["pd+spr"]
    assert (g.kp, g.kd) == table4_1_gains()
    np.testing.assert_array_equal(g.C_spr, controller_gains(setup["p"], "pd+spr")[1])
    assert setup["gains"]["pd"].C_spr is None and g.label == "pd_spr"
    with pytest.raises(ValueError):
        g.C_spr[0] = 1.0
    with pytest.raises(ValueError, match="kd = nan"):
        sm.LoopGains(kp=1.0, kd=float("nan"))
    with pytest.raises(ValueError, match="gains = tuple"):
        sm.simulate_step(setup["p"], n_true=3, design_modes=3, gains=table4_1_gains())
    assert not hasattr(sm, "design_gains") and not hasattr(sm, "StepResponse")


def test_discretisation_is_tustin(setup):
    K, _ = controller_gains(setup["p"], "pd")
    cont = sm.controller_state_space(setup["obs"], K)
    disc = sm.discretise_controller(setup["obs"], K, fs=500.0)
    T = 1 / 500.0
    assert disc.dt == pytest.approx(T)
    s = np.linalg.eigvals(np.asarray(cont.A))
    want = np.sort_complex((1 + s * T / 2) / (1 - s * T / 2))
    got = np.sort_complex(np.linalg.eigvals(np.asarray(disc.A)))
    assert np.allclose(got, want, rtol=1e-8, atol=1e-10)
    assert list(disc.input_labels) == ["reference", "hub_angle", "gauge0"]


def test_quantisation_changes_steady_state_by_at_most_one_count(setup):
    off = _step(setup)
    on = _step(setup, options=sm.SimulationOptions(quantise=True))
    count_deg = 180 / math.pi / gain_chain(setup["p"]).angle_to_ad      # one AD count [deg]
    assert abs(steady_state(on, "hub_angle_deg")
               - steady_state(off, "hub_angle_deg")) <= 1.0 * count_deg
    assert np.all(on.command_ad == np.round(on.command_ad))
    assert np.all(np.abs(on.command_ad) <= sm.AD_FULL_SCALE)


def test_friction_leaves_error_on_the_approach_side(setup):
    """Below the static level the hub sticks short of the step (it approaches from below);
    with the ideal observer the error is about the PD stall error τ_c/(k_cmd·p)."""
    tau_c = 0.02                                            # N·m
    opts = sm.SimulationOptions(coulomb_friction_nm=tau_c)
    kp, _ = table4_1_gains()
    chain = gain_chain(setup["p"])
    stall_deg = math.degrees(tau_c / chain.command_to_torque / kp / chain.angle_to_ad)
    ideal = _step(setup, observer=None, options=opts)
    err = 45.0 - ideal.hub_angle_deg[-1]
    # 1 %: at the stick instant the flexible modes' share of K·x also sits in the command
    assert 0 < err <= stall_deg * 1.01
    # stuck: only the flexible modes, ringing on, still move the hub reading (< 0.01°)
    assert np.ptp(ideal.hub_angle_deg[ideal.t_s > 5.0]) < 0.01
    est = _step(setup, options=opts)
    assert 45.0 - est.hub_angle_deg[-1] > 0


def test_zero_reference_stays_at_zero(setup):
    opts = sm.SimulationOptions(quantise=True, coulomb_friction_nm=0.05,
                                conditioner_filter=True)
    r = _step(setup, step_deg=0.0, options=opts, duration_s=1.0)
    for y in (r.hub_angle_deg, r.gauge0_ad, r.tip_mm, r.command_ad):
        assert np.all(y == 0)


def test_conditioner_filter_and_noise(setup):
    base = _step(setup)
    filt = _step(setup, options=sm.SimulationOptions(conditioner_filter=True))
    # a 100 Hz low pass barely moves a ~1 Hz hub step
    assert np.max(np.abs(filt.hub_angle_deg - base.hub_angle_deg)) < 0.5
    n1 = _step(setup, options=sm.SimulationOptions(sensor_noise=1.0, seed=3))
    n2 = _step(setup, options=sm.SimulationOptions(sensor_noise=1.0, seed=3))
    assert np.array_equal(n1.command_ad, n2.command_ad)                # seeded
    assert not np.array_equal(n1.command_ad, base.command_ad)


def test_exact_discretisation_conserves_energy(setup):
    """Controller off, no friction, no damping: ½Σ(q̇ᵢ² + ωᵢ²qᵢ²) is conserved by Φ = e^{AT}."""
    sys = plant(setup["p"], N_TRUE, damping=0.0, rigid_time_constant_s=math.inf)
    A = np.asarray(sys.A)
    Phi, Gam = linsys.zoh(A, sys.B, 1 / 500.0)
    stiff = -np.diag(A[1::2, 0::2])                   # ω_i² (0 for the rigid mode)
    x = np.random.default_rng(1).normal(size=A.shape[0])

    def energy(x):
        return 0.5 * np.sum(x[1::2] ** 2 + stiff * x[0::2] ** 2)

    e0 = energy(x)
    for _ in range(3000):
        x = Phi @ x
    assert abs(energy(x) - e0) < 1e-9 * e0


def test_bad_input_names_parameter(setup):
    with pytest.raises(ValueError, match="sample_rate_hz"):
        sm.SimulationOptions(sample_rate_hz=0)
    with pytest.raises(ValueError, match="coulomb_friction_nm"):
        sm.SimulationOptions(coulomb_friction_nm=-1)
    with pytest.raises(ValueError, match="design_modes"):
        sm.simulate_step(setup["p"], n_true=2, design_modes=3, gains=setup["gains"]["pd"])
    with pytest.raises(ValueError, match="reference"):
        _step(setup, reference="ramp")
    with pytest.raises(ValueError, match="observer"):
        sm.discretise_controller("nope", np.zeros(8), fs=500.0)


# --- closed loop, deflected shape, frequency response, sweeps (chapter 8) ----------------

def test_closed_loop_system_is_named_and_matches_the_step(setup):
    """closed_loop_system has named input/outputs and its step is simulate_continuous_step's."""
    p = setup["p"]
    cl = sm.closed_loop_system(p, n_true=N_TRUE, design_modes=K1, gains=setup["gains"]["pd"],
                               observer=setup["obs"])
    assert cl.input_labels == ["reference"]
    assert cl.output_labels == ["hub_angle", "hub_rate", "gauge0", "tip", "command"]
    assert cl.state_labels[0] == "q0" and cl.state_labels[-1].startswith("w")
    assert np.max(np.linalg.eigvals(np.asarray(cl.A)).real) < 0
    # The DC gain reference -> hub angle [AD per AD], times the modal reference r, is the step.
    c = _cont(setup)
    r = c.command_ad[0]                 # at t = 0 (observer at rest) the command is r itself
    dc = float(np.real(cl[0, 0].dcgain()))
    assert math.degrees(dc * r / gain_chain(p).angle_to_ad) == pytest.approx(45.0, rel=1e-6)


def test_deflected_shape_is_the_tip_minus_the_rigid_line(setup):
    """deflected_shape(x = L) = tip − L·θ, is zero at the hub, and needs states."""
    p = setup["p"]
    r = _step(setup, observer=None)
    d = sm.deflected_shape(p, r, [0.0, p.length])
    assert np.max(np.abs(d[:, 0])) < 1e-9
    expected = r.tip_mm - 1e3 * p.length * np.radians(r.hub_angle_deg)
    np.testing.assert_allclose(d[:, 1], expected, rtol=1e-9, atol=1e-9)
    # The beam lags the hub at the start (tip behind the rigid line) and is straight at rest.
    assert d[100, 1] < -10 and abs(d[-1, 1]) < 1.0
    bare = TimeResponse(r.t_s, dict(r.signals), info=dict(r.info))
    with pytest.raises(ValueError, match="no modal states"):
        sm.deflected_shape(p, bare, [0.5])
    with pytest.raises(ValueError, match="stations_m\\[0\\] = 2.0 m lies outside"):
        sm.deflected_shape(p, r, [2.0])


def test_gauge0_bode_attenuation_is_the_damping_ratio_gain(setup):
    """At an isolated mode the closed-loop peak gain is ∝ 1/ζ (§5.3): the PD / PD+SPR peak
    ratio at modes 2 and 3 equals the PD+SPR / PD damping ratio to within 15 %."""
    from beamlab.ledger.simulation import bode_attenuation
    att = bode_attenuation(setup["p"])
    p = setup["p"]
    model = plant(p, N_TRUE, units="ad", normalisation="hub_angle")
    cl_pd = sm.closed_loop_system(p, n_true=N_TRUE, design_modes=K1,
                                  gains=setup["gains"]["pd"])
    cl_spr = sm.closed_loop_system(p, n_true=N_TRUE, design_modes=K1,
                                   gains=setup["gains"]["pd+spr"])

    def zeta_near(cl, f_hz):
        ev = np.linalg.eigvals(np.asarray(cl.A))
        ev = ev[ev.imag > 0]
        e = ev[np.argmin(np.abs(np.abs(ev) / (2 * np.pi) - f_hz))]
        return -e.real / abs(e)
    for k, f in enumerate((6.8, 17.8)):
        ratio = zeta_near(cl_spr, f) / zeta_near(cl_pd, f)
        assert att[k] == pytest.approx(ratio, rel=0.15)
    assert model.nstates == 2 * (N_TRUE + 1)


def test_mode_peaks_and_bad_frequencies(setup):
    f = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(sm.mode_peaks(f, [1, 5, 2, 7], [(1.5, 3.5), (3.5, 9)]), [5, 7])
    with pytest.raises(ValueError, match="holds no frequency"):
        sm.mode_peaks(f, [1, 2, 3, 4], [(10, 20)])
    with pytest.raises(ValueError, match="freq_hz"):
        sm.gauge0_frequency_response(setup["p"], [0.0, 1.0], n_true=N_TRUE, design_modes=K1,
                                     gains=setup["gains"]["pd"])


def test_residual_highpass_removes_the_settling(setup):
    """Without the high pass the tip's 'residual' from 4 s is the rigid creep; with it, the
    oscillation only; a high pass above Nyquist is refused."""
    r = _cont(setup, observer=None)
    raw = residual_amplitude(r, "tip_mm", t_from_s=4.0)
    hp = residual_amplitude(r, "tip_mm", t_from_s=4.0, highpass_hz=3.0)
    assert hp < raw
    with pytest.raises(ValueError, match="highpass_hz = 400"):
        residual_amplitude(r, "tip_mm", t_from_s=4.0, highpass_hz=400.0)


def test_sample_rate_sweep_reports_progress(setup):
    seen = []
    out = sm.sample_rate_sweep(setup["p"], [500, 100], n_true=N_TRUE, design_modes=K1,
                               gains=setup["gains"]["pd"], duration_s=1.0,
                               progress=lambda done, total: seen.append((done, total)))
    assert [len(r.t_s) for r in out] == [501, 101]
    assert seen == [(1, 2), (2, 2)]
    with pytest.raises(ValueError, match="sample_rate_hz"):
        sm.sample_rate_sweep(setup["p"], [500, -1], n_true=N_TRUE, design_modes=K1,
                             gains=setup["gains"]["pd"])


def test_progress_bar_outside_a_kernel(capsys):
    from beamlab.progress import progress_bar
    report = progress_bar(3, "seeds")
    report(1)
    report(3)
    assert "3 / 3 seeds done" in capsys.readouterr().err
    with pytest.raises(ValueError, match="total = 0"):
        progress_bar(0)


def test_simulate_steps_equals_simulate_step(setup):
    """A case gives the same numbers (to round-off) batched with others of other sizes as run
    alone (simulate_step), for a mix of observers, converters, friction, noise, filter and
    plant sizes; bad batches are refused."""
    p, obs, G = setup["p"], setup["obs"], setup["gains"]
    reduced = ob.reduced_order_observer(
        plant(p, K1, units="ad", normalisation="hub_angle", outputs=["hub_angle", "gauge0"]),
        _pairs(0.5 * 2 * np.pi * np.asarray(p.measured_freq_hz[:K1]), 0.7))
    cases = [sm.StepCase(n_true=3, design_modes=K1, gains=G["pd"]),
             sm.StepCase(n_true=6, design_modes=K1, gains=G["pd+spr"]),
             sm.StepCase(n_true=5, design_modes=K1, gains=G["pd"], observer=obs,
                         options=sm.SimulationOptions(quantise=True)),
             sm.StepCase(n_true=4, design_modes=K1, gains=G["pd+spr"], observer=reduced,
                         options=sm.SimulationOptions(coulomb_friction_nm=0.005, quantise=True)),
             sm.StepCase(n_true=5, design_modes=K1, gains=G["pd"], observer=reduced,
                         options=sm.SimulationOptions(sensor_noise=1.5, seed=7,
                                                      conditioner_filter=True)),
             sm.StepCase(n_true=5, design_modes=K1, gains=G["pd"],
                         options=sm.SimulationOptions(coulomb_friction_nm=0.01))]
    batch = sm.simulate_steps(p, cases, duration_s=3.0)
    for c, b in zip(cases, batch):
        one = sm.simulate_step(p, n_true=c.n_true, design_modes=c.design_modes, gains=c.gains,
                               observer=c.observer, options=c.options, duration_s=3.0)
        assert b.states is None and one.states.shape == (1501, 2 * (c.n_true + 1))
        for name in ("hub_angle_deg", "gauge0_ad", "tip_mm", "command_ad"):
            np.testing.assert_allclose(b[name], one[name], rtol=1e-9, atol=1e-9,
                                       err_msg=f"{c}: {name}")
    with pytest.raises(ValueError, match="sample_rate_hz"):
        sm.simulate_steps(p, [sm.StepCase(n_true=3, design_modes=K1, gains=G["pd"]),
                              sm.StepCase(n_true=3, design_modes=K1, gains=G["pd"],
                                          options=sm.SimulationOptions(sample_rate_hz=100))])
    with pytest.raises(ValueError, match="StepCase"):
        sm.simulate_steps(p, [])


def test_linear_sampled_loop_is_python_controls_discrete_response(setup):
    """Ideal observer, no nonlinearity: the hand-stepped loop is the discrete closed loop
    x_{k+1} = (Φ − ΓK_x) x_k + Γ r of control.forced_response (to round-off)."""
    p = setup["p"]
    r = _step(setup, observer=None, controller="pd+spr", duration_s=2.0)
    true = plant(p, N_TRUE, units="ad", normalisation="hub_angle",
                 outputs=["hub_angle", "hub_rate", "gauge0", "tip"])
    Phi, Gam = linsys.zoh(np.asarray(true.A), np.asarray(true.B), 1 / 500.0)
    Kx = sm.ideal_law_row(p, n_true=N_TRUE, design_modes=K1, gains=setup["gains"]["pd+spr"])
    ref = r.command_ad[0]            # u_0 = r − K_x·0: the plant starts at rest
    cl = ct.ss(Phi - Gam @ Kx[None, :], Gam, np.asarray(true.C), 0, 1 / 500.0)
    y = ct.forced_response(cl, T=r.t_s, U=np.full(r.t_s.size, ref)).outputs
    to_deg = 180 / math.pi / gain_chain(p).angle_to_ad
    np.testing.assert_allclose(r.hub_angle_deg, y[0] * to_deg, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(r.gauge0_ad, y[2], rtol=1e-9, atol=1e-7)


# --- the ideal-observer law, step metrics and decay rates (issue 10) -------------------------

def test_ideal_law_row_feeds_the_pd_back_from_every_true_mode(setup):
    """PD on the true plant's hub angle and rate (all modes), SPR on the design modes only."""
    p = setup["p"]
    kp, kd = table4_1_gains()
    true = plant(p, N_TRUE, units="ad", normalisation="hub_angle")
    C = np.asarray(true.C)
    pd_row = kp * C[true.output_labels.index("hub_angle")] + kd * C[
        true.output_labels.index("hub_rate")]
    np.testing.assert_allclose(sm.ideal_law_row(p, n_true=N_TRUE, design_modes=K1,
                                                gains=setup["gains"]["pd"]), pd_row, rtol=1e-12)
    spr = sm.ideal_law_row(p, n_true=N_TRUE, design_modes=K1,
                           gains=setup["gains"]["pd+spr"]) - pd_row
    _, c_spr = controller_gains(p, "pd+spr")
    np.testing.assert_allclose(spr[:2 * (K1 + 1)], c_spr[:2 * (K1 + 1)], rtol=1e-9)
    assert np.all(spr[2 * (K1 + 1):] == 0)
    with pytest.raises(ValueError, match="C_spr has 5 entries"):
        sm.ideal_law_row(p, n_true=N_TRUE, design_modes=K1,
                         gains=sm.LoopGains(kp=kp, kd=kd, C_spr=np.zeros(5)))


def _first_order(tau_s=0.5, duration_s=6.0, fs=500.0):
    t = np.arange(int(duration_s * fs) + 1) / fs
    return TimeResponse(t, {"hub_angle_deg": 45.0 * (1 - np.exp(-t / tau_s))},
                        info={"step_deg": 45.0})


def test_step_metrics_follow_step_info_conventions():
    """A first-order step 1 − e^{−t/τ}: 0–90 % rise τ ln 10, 10–90 % τ ln 9, 2 % settling
    τ ln 50, 5 % τ ln 20, no overshoot, 45° never reached; each to one sample (2 ms)."""
    from beamlab.responses import step_metrics
    tau = 0.5
    m = step_metrics(_first_order(tau), "hub_angle_deg", target=45.0)
    assert m.rise_0_90_s == pytest.approx(tau * math.log(10), abs=2e-3)
    assert m.rise_10_90_s == pytest.approx(tau * math.log(9), abs=2e-3)
    assert m.settling_2pct_s == pytest.approx(tau * math.log(50), abs=2e-3)
    assert m.settling_5pct_s == pytest.approx(tau * math.log(20), abs=2e-3)
    assert m.overshoot_pct == 0 and math.isnan(m.time_to_target_s) and m.target == 45.0
    with pytest.raises(ValueError, match="target = 0"):
        step_metrics(_first_order(), "hub_angle_deg", target=0.0)
    with pytest.raises(ValueError, match="signal = 'elbow'"):
        step_metrics(_first_order(), "elbow", target=45.0)


def test_damped_components_are_window_independent_and_the_sampled_loops_poles(setup):
    """The matrix pencil gives the same decay rates from 1, 2 or 3 s on (unlike a residual
    amplitude), and they are the eigenvalues of the sampled loop Φ − ΓK."""
    p = setup["p"]
    r = _step(setup, observer=None, controller="pd")
    starts = (1.0, 2.0, 3.0)
    fits = [sm.damped_components(r, "gauge0_ad", t_from_s=t0) for t0 in starts]
    true = plant(p, N_TRUE, units="ad", normalisation="hub_angle")
    Phi, Gam = linsys.zoh(np.asarray(true.A), np.asarray(true.B), 1 / 500.0)
    Kx = sm.ideal_law_row(p, n_true=N_TRUE, design_modes=K1, gains=setup["gains"]["pd"])
    lam = np.log(np.linalg.eigvals(Phi - Gam @ Kx[None, :]).astype(complex)) * 500.0
    amplitudes = []
    for f in np.asarray(p.measured_freq_hz[1:N_TRUE]):
        comps = [sm.component_near(c, float(f)) for c in fits]
        taus = [c.time_constant_s for c in comps]
        assert max(taus) / min(taus) - 1 < 1e-6, f
        exact = lam[np.argmin(np.abs(lam - comps[0].decay_rate_1_s * -1
                                     - 2j * np.pi * comps[0].damped_freq_hz))]
        assert taus[0] == pytest.approx(-1 / exact.real, rel=1e-6)
        amplitudes.append([c.amplitude for c in comps])
    # ... whereas the amplitudes left in the window shrink with its start
    assert all(a[0] > a[1] > a[2] for a in amplitudes)
    with pytest.raises(ValueError, match="t_from_s = 7"):
        sm.damped_components(r, t_from_s=7.0)
    with pytest.raises(ValueError, match="every"):
        sm.damped_components(r, every=0)
    with pytest.raises(ValueError, match="freq_hz"):
        sm.component_near(fits[0], -1.0)


# --- the loop's two implementations against a plain transcription of the rules ------------

def _transcribed_step(p, case, duration_s, step_deg=45.0):
    """The sampled loop of simulate_step's Notes, written out plainly, one numpy call per
    rule (no conditioner, no noise): the reference the fast loops must reproduce. Returns
    hub [AD], gauge #0 as read [AD], tip [m], command [AD] and the states as read."""
    o = case.options
    fs = o.sample_rate_hz
    dt = 1.0 / fs
    n_steps = int(round(duration_s * fs)) + 1
    true = plant(p, case.n_true, units="ad", normalisation="hub_angle",
                 outputs=["hub_angle", "hub_rate", "gauge0", "tip"])
    A, B, C = (np.asarray(m, float) for m in (true.A, true.B, true.C))
    Phi, Gam = linsys.zoh(A, B, dt)
    chain = gain_chain(p)
    Kx = sm.ideal_law_row(p, n_true=case.n_true, design_modes=case.design_modes, gains=case.gains)
    r = Kx[0] * math.radians(step_deg) * chain.angle_to_ad / C[0, 0]
    if case.observer is not None:
        model = plant(p, case.design_modes, units="ad", normalisation="hub_angle")
        K = beamlab.spr.feedback_gains(model, case.gains.kp, case.gains.kd)
        ctrl = sm.discretise_controller(case.observer, K, case.gains.C_spr, fs=fs)
        Ad, Bd, Cd, Dd = (np.asarray(m, float) for m in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
        sensors = list(ctrl.input_labels[1:])
        w = np.zeros(Ad.shape[0])
    u_c = o.coulomb_friction_nm / chain.command_to_torque
    dw = abs(B[1, 0]) * u_c * dt
    x = np.zeros(A.shape[0])
    hub, gauge, tip, cmd = (np.empty(n_steps) for _ in range(4))
    states = np.empty((n_steps, x.size))
    for k in range(n_steps):
        states[k] = x
        y = C @ x
        meas = {"hub_angle": y[0], "gauge0": y[2]}
        if o.quantise:
            meas = {s: np.clip(np.round(v), -2048, 2047) for s, v in meas.items()}
        hub[k], gauge[k], tip[k] = y[0], meas["gauge0"], y[3]
        if case.observer is None:
            u = r - Kx @ x
        else:
            yin = np.array([r] + [meas[s] for s in sensors])
            u = (Cd @ w + Dd @ yin)[0]
            w = Ad @ w + Bd @ yin
        if o.quantise:
            u = np.clip(np.round(u), -2048, 2047)
        cmd[k] = u
        u_eff = u
        if u_c > 0:
            rate = x[1]
            if abs(rate) <= dw and abs(u) <= u_c:           # sticks
                u_eff, x[1] = 0.0, 0.0
                _transcribed_step.stuck += 1
            else:
                u_eff = u - u_c * (np.sign(rate) if rate != 0 else np.sign(u))
        x = Phi @ x + Gam[:, 0] * u_eff
    return hub, gauge, tip, cmd, states


_transcribed_step.stuck = 0


def test_loops_are_the_transcribed_rules(setup):
    """The three ways through simulate_steps' loop (a case alone, bit for bit the batched
    loop's operations; cases side by side; fused=True, plant and compensator in one state
    vector) give the numbers of a plain transcription of the rules to 1e-12 of each signal's
    range — ideal and estimated states, with and without the converters and the friction,
    through the hub sticking — and the converters' integers exactly."""
    p, obs, G = setup["p"], setup["obs"], setup["gains"]
    T = 5.0                                  # long enough for the hub to stick (≈ 3.6 s)
    hw = sm.SimulationOptions(quantise=True, coulomb_friction_nm=0.005)
    cases = [sm.StepCase(n_true=N_TRUE, design_modes=K1, gains=G["pd+spr"], observer=obs,
                         options=hw),
             sm.StepCase(n_true=N_TRUE, design_modes=K1, gains=G["pd+spr"], observer=obs),
             sm.StepCase(n_true=4, design_modes=K1, gains=G["pd"], options=hw),
             sm.StepCase(n_true=6, design_modes=K1, gains=G["pd+spr"]),
             sm.StepCase(n_true=N_TRUE, design_modes=K1, gains=G["pd"], observer=obs,
                         options=sm.SimulationOptions(coulomb_friction_nm=0.02)),
             sm.StepCase(n_true=N_TRUE, design_modes=K1, gains=G["pd"],
                         options=sm.SimulationOptions(quantise=True))]
    filtered = sm.StepCase(n_true=N_TRUE, design_modes=K1, gains=G["pd"], observer=obs,
                           options=sm.SimulationOptions(sensor_noise=1.5, seed=3, quantise=True,
                                                        conditioner_filter=True))
    to_deg = 180 / math.pi / gain_chain(p).angle_to_ad
    batch = sm.simulate_steps(p, cases + [filtered], duration_s=T)
    fused = sm.simulate_steps(p, cases + [filtered], duration_s=T, fused=True)
    alone = sm.simulate_step(p, n_true=N_TRUE, design_modes=K1, gains=G["pd"], observer=obs,
                             options=filtered.options, duration_s=T)
    for name in ("hub_angle_deg", "gauge0_ad", "tip_mm", "command_ad"):    # noise, filter
        for run in (batch[-1], fused[-1]):
            np.testing.assert_allclose(run[name], alone[name], rtol=1e-12,
                                       atol=1e-12 * np.abs(alone[name]).max(), err_msg=name)
    _transcribed_step.stuck = 0
    for c, b, f in zip(cases, batch, fused):
        one = sm.simulate_step(p, n_true=c.n_true, design_modes=c.design_modes, gains=c.gains,
                               observer=c.observer, options=c.options, duration_s=T)
        *signals, want_states = _transcribed_step(p, c, T)
        want = dict(zip(("hub_angle_deg", "gauge0_ad", "tip_mm", "command_ad"), signals))
        want["hub_angle_deg"] = want["hub_angle_deg"] * to_deg
        want["tip_mm"] = want["tip_mm"] * 1e3
        for name, ref in want.items():
            for run in (one, b, f):
                np.testing.assert_allclose(run[name], ref, rtol=1e-12,
                                           atol=1e-12 * np.abs(ref).max(), err_msg=f"{c}: {name}")
            if c.options.quantise:
                np.testing.assert_array_equal(f.command_ad, want["command_ad"])
                np.testing.assert_array_equal(one.command_ad, want["command_ad"])
        # the states as read at each sample (before the stick rule sets the rate to zero)
        np.testing.assert_allclose(one.states, want_states, rtol=1e-12,
                                   atol=1e-12 * np.abs(want_states).max(), err_msg=f"{c}")
        fused_states = sm.simulate_steps(p, [c], duration_s=T, fused=True, keep_states=True)[0]
        np.testing.assert_allclose(fused_states.states, want_states, rtol=1e-12,
                                   atol=1e-12 * np.abs(want_states).max(), err_msg=f"{c}")
    assert _transcribed_step.stuck > 0          # the stick rule was exercised
