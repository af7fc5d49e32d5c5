"""Positive realness, the passivity theorem and the strain-gauge model (thesis §§3.4, 3.6–3.7,
4.2–4.3) as structural facts of the testbed's model.

The thesis's own claims about positive realness are inequalities, not printed numbers (gauge
#0 at 6.5 mm is PR "for at least the first five flexible modes"; the hub rate's phase is
within ±90°), so they are tests here rather than ledger rows: a row compares a published
number with a computed one within a tolerance, and no tolerance makes "6.5 mm < x*" such a
comparison honestly. The gauge position itself is read from data/published.
"""
from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

import beamlab
from beamlab import passivity as pv
from beamlab import published, sensors

P = beamlab.testbed("hughes1992")
M9 = beamlab.modes(P, 9)


def _plant(n_flex=5, gauges=(6.5e-3,), outputs=None, **kw):
    return beamlab.plant(P, n_flex, units="ad", gauge_positions=list(gauges), outputs=outputs,
                         **kw)


def _gauge0_published_m() -> float:
    return published.load("hughes1992_text").value("quantity", "gauge0_position_m", "value")


def _x_star_independent(n_flex: int) -> float:
    """x* from scratch: each mode's first curvature zero by a grid scan and brentq."""
    x = np.linspace(1e-6, P.length * (1 - 1e-6), 20001)
    zeros = []
    for i in range(1, n_flex + 1):
        c = M9.shape(x, derivative=2)[i]
        flips = np.nonzero(np.sign(c) != np.sign(c[0]))[0]
        if flips.size:
            k = flips[0]
            zeros.append(brentq(lambda s: M9.shape([s], derivative=2)[i, 0], x[k - 1], x[k], xtol=1e-14))
    return min(zeros)


# --- the thesis's statements (Fig. 3.7, §3.7) ------------------------------------------------

def test_gauge0_is_where_the_data_file_says():
    """The parameter set's gauge #0 is the published 6.5 mm (sec. 3.6)."""
    assert P.gauge_positions[0] == pytest.approx(_gauge0_published_m(), rel=0, abs=1e-12)


@pytest.mark.parametrize("output", ["hub_rate", "gauge0_rate"])
def test_hub_rate_and_gauge0_rate_are_positive_real(output):
    """Fig. 3.7: torque → hub rate and torque → gauge #0 (6.5 mm) rate, five flexible modes with
    the measured frequencies and damping, have Re T(jω) ≥ 0 and phase within ±90°."""
    sys = _plant(gauges=(_gauge0_published_m(),))
    res = pv.pr_frequency_test(sys, input="command", output=output)
    assert res.ok, res.reason
    assert -90.0 - 1e-6 <= res.phase_min_deg and res.phase_max_deg <= 90.0 + 1e-6
    i = sys.output_labels.index(output)
    lure = pv.lure_test(sys.A, sys.B, sys.C[i:i + 1])
    assert lure.ok and lure.method == "modal certificate", lure.reason


def test_a_gauge_far_enough_out_is_not_positive_real():
    """§3.7 item 5 / Fig. 3.7: the other gauges' rates are not PR (here 0.3 m and 0.6 m)."""
    sys = _plant(gauges=(0.3, 0.6))
    for out in ("gauge0_rate", "gauge1_rate"):
        res = pv.pr_frequency_test(sys, output=out)
        assert not res.ok and res.min_real < 0
        assert res.phase_min_deg < -90 or res.phase_max_deg > 90
        i = sys.output_labels.index(out)
        assert not pv.lure_test(sys.A, sys.B, sys.C[i:i + 1]).ok


def test_x_star_for_five_modes_and_gauge0_below_it():
    """x* (5 modes) = mode 5's first curvature zero, about 81 mm; the published 6.5 mm is
    well inside it, so gauge #0 is PR (the thesis's claim, tested rather than tabled)."""
    limit = sensors.positive_real_limit(M9, 5)
    assert limit.mode == 5
    assert limit.x_m == pytest.approx(_x_star_independent(5), rel=1e-9)
    assert 0.080 < limit.x_m < 0.083
    assert _gauge0_published_m() < limit.x_m


def test_positive_realness_is_lost_at_x_star():
    """Just inside x* every c_i b_i > 0 and the gauge rate is PR; 0.1 mm beyond it mode 5's
    product is negative and it is not (the measured damping covers only a few µm)."""
    x_star = sensors.positive_real_limit(M9, 5).x_m
    inside, outside = _plant(gauges=(x_star - 1e-4,)), _plant(gauges=(x_star + 1e-4,))
    assert sensors.gauge_sign_pattern(M9, x_star - 1e-4, 5).positive
    assert sensors.gauge_sign_pattern(M9, x_star + 1e-4, 5).negative_modes == (5,)
    assert pv.pr_frequency_test(inside, output="gauge0_rate").ok
    res = pv.pr_frequency_test(outside, output="gauge0_rate")
    assert not res.ok
    # ... and it fails at mode 5's resonance.
    assert res.omega_at_min_rad_s / (2 * np.pi) == pytest.approx(P.measured_freq_hz[4], rel=2e-3)


def test_x_star_moves_towards_the_hub_with_more_modes():
    """§3.7: the more modes modelled, the sooner (nearer the hub) the first negative entry."""
    xs = [sensors.positive_real_limit(M9, n).x_m for n in range(2, 10)]
    assert all(a > b for a, b in zip(xs, xs[1:]))
    assert sensors.positive_real_limit(M9, 1).mode == 0      # mode 1: no sign change


def test_hub_condition_makes_the_hub_curvature_oppose_the_slope():
    """EI φ_i''(0) = −ω_i² I_h φ_i'(0) (eq. 3.2 as a boundary condition): every mode's curvature
    at the hub has the opposite sign to its slope, so with the bridge's negative k_s (eq. 3.60)
    a gauge at the hub reads a positive combination; the plain strain (d/2)w'' a negative one."""
    curv0 = M9.shape([0.0], derivative=2)[1:, 0]
    expected = -M9.omega_rad_s[1:] ** 2 * P.hub_inertia / P.flexural_rigidity \
        * M9.slope_at_hub()[1:]
    np.testing.assert_allclose(curv0, expected, rtol=1e-8)
    assert sensors.strain_gauge_gain(P) < 0
    assert sensors.gauge_sign_pattern(M9, 0.0, 9).positive
    strain = sensors.gauge_sign_pattern(M9, 6.5e-3, 5, gain=P.gauge_half_depth)
    assert np.all(strain.products < 0)
    si = beamlab.plant(P, 5, units="si", outputs=["gauge0_rate"])
    assert not pv.pr_frequency_test(si).ok
    assert pv.pr_frequency_test(-si).ok


def test_sign_pattern_matches_the_plant_rows():
    """c_i b_i from beamlab.sensors equals the plant's C row times B (torque units)."""
    x = 0.2
    sys = beamlab.plant(P, 9, units="si", gauge_positions=[x], outputs=["gauge0_rate"],
                        damping=0.01)
    pattern = sensors.gauge_sign_pattern(M9, x, 9, gain=P.gauge_half_depth)
    np.testing.assert_allclose(pattern.products, sys.C[0, 3::2] * sys.B[3::2, 0], rtol=1e-10)
    row = sensors.gauge_rate_row(M9, x, 9, gain=P.gauge_half_depth)
    np.testing.assert_allclose(row, sys.C[0], rtol=1e-12, atol=0)


# --- the passivity theorem (Theorem 3) -------------------------------------------------------

def test_pr_outputs_keep_an_infinite_gain_margin():
    """u = −k y with a PR y (hub rate, gauge #0 rate) is stable for every k over ten decades;
    a non-PR gauge rate (0.1 m) goes unstable at a finite k."""
    k = np.logspace(-6, 4, 41)
    sys = pv.drop_hub_angle_state(_plant(gauges=(6.5e-3, 0.1),
                                         outputs=["hub_rate", "gauge0_rate", "gauge1_rate"]))
    assert np.all(pv.feedback_abscissa(sys, k, output="hub_rate") < 0)
    assert np.all(pv.feedback_abscissa(sys, k, output="gauge0_rate") < 0)
    assert np.any(pv.feedback_abscissa(sys, k, output="gauge1_rate") > 0)


def test_positive_combination_of_pr_modes_is_pr():
    """Eq. 4.13: each modal band-pass s/(s² + 2ζωs + ω²) is PR, and so is any positive sum."""
    rng = np.random.default_rng(3)
    s = ct.tf("s")
    terms = [s / (s**2 + 2 * z * w * s + w**2) for z, w in
             zip(P.measured_damping_ratio, 2 * np.pi * np.array(P.measured_freq_hz))]
    for t in terms:
        assert pv.pr_frequency_test(t).ok
    total = sum(float(c) * t for c, t in zip(rng.uniform(0.1, 10, len(terms)), terms))
    assert pv.pr_frequency_test(total).ok
    assert not pv.pr_frequency_test(total - 20.0 * terms[3]).ok


# --- frequency grid and frequency test -------------------------------------------------------

def test_grid_resolves_every_resonance():
    """Within ±σ of each lightly damped pole (σ = ζω, the half-power half-band) the grid has
    points spaced by well under σ."""
    sys = _plant(n_flex=6)
    w = pv.frequency_grid(sys)
    assert np.all(np.diff(w) > 0) and w[0] == pytest.approx(2 * np.pi * 0.01)
    for lam in sys.poles()[sys.poles().imag > 0]:
        sigma = abs(lam.real)
        near = w[np.abs(w - abs(lam)) <= sigma]
        assert near.size >= 10
        assert np.diff(near).max() < 0.25 * sigma


def test_grid_and_test_refuse_bad_input():
    sys = _plant()
    with pytest.raises(ValueError, match="f_min_hz"):
        pv.frequency_grid(sys, f_min_hz=0)
    with pytest.raises(ValueError, match="f_max_hz"):
        pv.frequency_grid(sys, f_max_hz=0.001)
    with pytest.raises(ValueError, match="n_per_decade"):
        pv.frequency_grid(sys, n_per_decade=0)
    with pytest.raises(ValueError, match="output"):
        pv.pr_frequency_test(sys)                      # MIMO, no output chosen
    with pytest.raises(ValueError, match="no such output"):
        pv.pr_frequency_test(sys, output="gauge9_rate")
    with pytest.raises(TypeError):
        pv.frequency_grid(np.eye(2))


def test_frequency_test_on_textbook_functions():
    """1/(s+1) and s/(s²+s+1) are PR; 1/(s+1)², (1−s)/(s+1) (whose real part falls to −1 at
    high frequency) and the unstable 1/(s−1) are not."""
    s = ct.tf("s")
    assert pv.pr_frequency_test(1 / (s + 1)).ok
    assert pv.pr_frequency_test(s / (s**2 + s + 1)).ok
    assert not pv.pr_frequency_test(1 / (s + 1) ** 2).ok
    w = np.logspace(-2, 4, 601)
    res = pv.pr_frequency_test((1 - s) / (s + 1), w)      # Re = (1 − ω²)/(1 + ω²)
    assert not res.ok and res.min_real == pytest.approx((1 - 1e8) / (1 + 1e8), rel=1e-12)
    np.testing.assert_allclose(res.omega_rad_s, w)
    assert not pv.pr_frequency_test(1 / (s - 1)).ok                     # unstable


# --- synthesis (eqs 4.6–4.9) and the Lur'e test ----------------------------------------------

def _random_stable(rng, n):
    A = rng.standard_normal((n, n))
    A -= (np.linalg.eigvals(A).real.max() + rng.uniform(0.05, 1.0)) * np.eye(n)
    return A, rng.standard_normal((n, 1))


def test_synthesized_output_is_positive_real():
    """C = BᵀP with AᵀP + PA = −L, L > 0: P > 0 (eq. 4.9) and C is PR by both tests."""
    rng = np.random.default_rng(7)
    for n in (2, 4, 8):
        A, B = _random_stable(rng, n)
        G = rng.standard_normal((n, n))
        L = G @ G.T + 0.1 * np.eye(n)
        syn = pv.synthesize_pr_output(A, B, L)
        np.testing.assert_allclose(A.T @ syn.P + syn.P @ A, -L, atol=1e-9 * np.abs(L).max())
        assert np.linalg.eigvalsh(syn.P).min() > 0
        assert syn.C.shape == (1, n)
        np.testing.assert_allclose(syn.C, B.T @ syn.P)
        assert pv.pr_frequency_test(ct.ss(A, B, syn.C, 0)).ok
        assert pv.lure_test(A, B, syn.C).ok


def test_synthesis_on_the_flexible_plant():
    """On the plant without its hub angle (A Hurwitz: −1/τ_0 and damped modes) the synthesis
    gives a PR output, and the Lur'e test certifies it."""
    sys = pv.drop_hub_angle_state(_plant(outputs=["hub_rate"]))
    n = sys.nstates
    syn = pv.synthesize_pr_output(sys.A, sys.B, np.eye(n))
    assert pv.pr_frequency_test(ct.ss(sys.A, sys.B, syn.C, 0)).ok
    assert pv.lure_test(sys.A, sys.B, syn.C).ok


def test_synthesis_errors_name_the_problem():
    A = np.diag([-1.0, -2.0])
    B = np.array([[1.0], [1.0]])
    with pytest.raises(ValueError, match=r"eigenvalue 0\.5.*real part 0\.5 ≥ 0"):
        pv.synthesize_pr_output(np.diag([-1.0, 0.5]), B, np.eye(2))
    with pytest.raises(ValueError, match=r"smallest eigenvalue is -1"):
        pv.synthesize_pr_output(A, B, np.diag([1.0, -1.0]))
    with pytest.raises(ValueError, match="not symmetric"):
        pv.synthesize_pr_output(A, B, np.array([[1.0, 0.5], [0.0, 1.0]]))
    with pytest.raises(ValueError, match=r"B has shape \(3, 1\).*A has shape \(2, 2\)"):
        pv.synthesize_pr_output(A, np.ones((3, 1)), np.eye(2))
    with pytest.raises(ValueError, match=r"L has shape \(3, 3\)"):
        pv.synthesize_pr_output(A, B, np.eye(3))
    with pytest.raises(ValueError, match=r"A has shape \(2, 3\)"):
        pv.synthesize_pr_output(np.ones((2, 3)), B, np.eye(2))
    with pytest.raises(ValueError, match=r"not controllable.*rank"):
        pv.synthesize_pr_output(A, np.array([[1.0], [0.0]]), np.eye(2))
    # The beam's modes up to 10³ rad/s: PBH sees them controllable (Kalman's matrix would not).
    sys = pv.drop_hub_angle_state(_plant(n_flex=9, damping=[0.01] * 9, outputs=["hub_rate"]))
    pv.synthesize_pr_output(sys.A, sys.B, np.eye(sys.nstates))


def test_lure_agrees_with_the_frequency_test_on_random_systems():
    """On 60 random stable systems (fixed seed; half synthesized PR and perturbed) the
    time-domain and frequency tests agree wherever the answer is not borderline."""
    rng = np.random.default_rng(2024)
    agree = checked = 0
    for trial in range(60):
        n = int(rng.integers(2, 7))
        A, B = _random_stable(rng, n)
        if trial % 2:
            C = rng.standard_normal((1, n))
        else:
            C0 = pv.synthesize_pr_output(A, B, np.eye(n)).C
            C = C0 + rng.normal(0, 0.3) * np.linalg.norm(C0) * rng.standard_normal((1, n))
        sys = ct.ss(A, B, C, 0)
        freq = pv.pr_frequency_test(sys, pv.frequency_grid(sys, f_min_hz=1e-4,
                                                           n_per_decade=400))
        if abs(freq.min_real) < 1e-4 * np.abs(freq.response).max():
            continue                                  # borderline: either answer is fair
        lure = pv.lure_test(A, B, C)
        checked += 1
        agree += lure.ok == freq.ok
        if lure.ok:
            Pm = lure.P
            assert np.linalg.eigvalsh(Pm).min() > 0
            assert np.linalg.eigvalsh(A.T @ Pm + Pm @ A).max() <= 1e-8 * np.abs(Pm).max()
            assert lure.residual < 1e-3
    assert checked > 48 and agree == checked


def test_modal_certificate_satisfies_the_lure_equations():
    """P_i = (c_i/b_i) diag(ω_i², 1): PB = Cᵀ exactly and AᵀP + PA ≤ 0 (eqs 4.6–4.7 with ≤)."""
    sys = _plant(n_flex=9, damping=[0.005] * 9, outputs=["hub_rate"])
    res = pv.lure_test(sys.A, sys.B, sys.C)
    assert res.ok and res.method == "modal certificate"
    kept = list(res.states)
    assert 0 not in kept                              # q_0: unobservable in a rate
    Pk = res.P[np.ix_(kept, kept)]
    assert np.linalg.eigvalsh(Pk).min() > 0
    np.testing.assert_allclose(res.P @ sys.B, sys.C.T, rtol=1e-12, atol=0)
    lyap = sys.A.T @ res.P + res.P @ sys.A
    assert np.linalg.eigvalsh(lyap).max() <= 1e-9 * np.abs(lyap).max()


def test_lure_names_the_breaking_mode_and_handles_damping():
    """Beyond x* the modal certificate fails at mode 5; the Riccati route confirms there is no
    P. A whisker beyond x* (1 µm) the damping still covers the tiny negative c_5 b_5: PR."""
    x_star = sensors.positive_real_limit(M9, 5).x_m
    far = _plant(gauges=(0.09,), outputs=["gauge0_rate"])
    res = pv.lure_test(far.A, far.B, far.C)
    assert not res.ok and "mode 5" in res.reason
    near = _plant(gauges=(x_star + 1e-6,), outputs=["gauge0_rate"])
    res = pv.lure_test(near.A, near.B, near.C)
    assert res.ok and res.method == "riccati" and "mode 5" in res.reason
    assert pv.pr_frequency_test(near).ok
    undamped = _plant(gauges=(0.09,), outputs=["gauge0_rate"], damping=[0.01, 0.01, 0.01,
                                                                         0.01, 0.0])
    assert not pv.lure_test(undamped.A, undamped.B, undamped.C).ok


def test_lure_refuses_what_it_cannot_decide():
    with pytest.raises(ValueError, match="not Hurwitz"):
        pv.lure_test(np.array([[0.0, 1.0], [-1.0, 0.5]]), [[0.0], [1.0]], [[1.0, 0.0]])
    with pytest.raises(ValueError, match=r"C has shape \(1, 3\)"):
        pv.lure_test(-np.eye(2), [[1.0], [1.0]], [[1.0, 1.0, 1.0]])


# --- the strain-gauge model (eqs 3.47–3.60) --------------------------------------------------

def test_nonlinear_strain_and_its_series():
    """Eq. 3.47's factor is cos³θ with tan θ = w'; its series (3.53, 3.55) converges to it."""
    slope = np.linspace(-0.5, 0.5, 11)
    theta = np.arctan(slope)
    exact = sensors.nonlinear_strain(2.0, slope, 1e-3)
    np.testing.assert_allclose(exact, 2e-3 * np.cos(theta) ** 3, rtol=1e-14)
    np.testing.assert_allclose(sensors.nonlinear_strain_series(2.0, slope, 1e-3, order=0),
                               sensors.linear_strain(2.0, 1e-3) * np.ones_like(slope))
    np.testing.assert_allclose(sensors.nonlinear_strain_series(2.0, slope, 1e-3, order=2),
                               2e-3 * (1 - 1.5 * slope**2), rtol=1e-14)
    errs = [np.abs(sensors.nonlinear_strain_series(2.0, slope, 1e-3, order=k) - exact).max()
            for k in (0, 2, 4, 6, 8)]
    assert all(a > b for a, b in zip(errs, errs[1:]))
    rel = sensors.linear_strain_relative_error(slope)
    np.testing.assert_allclose(rel, sensors.linear_strain(2.0, 1e-3) / exact - 1, rtol=1e-12)
    with pytest.raises(ValueError, match="order"):
        sensors.nonlinear_strain_series(1.0, 0.1, 1e-3, order=3)
    with pytest.raises(ValueError, match="half_depth_m"):
        sensors.linear_strain(1.0, -1e-3)


def test_bridge_gain_and_voltage():
    """k_s = −V_sp K (d/2)/2 (eq. 3.60) and V = k_s w'' (3.59) agree with the data file's k_s
    (whose magnitude the ledger checks against the printed 8.775e-3 V m)."""
    k_s = sensors.strain_gauge_gain(P)
    assert k_s == pytest.approx(P.strain_gauge_gain_v_m, rel=1e-4)
    assert sensors.gauge_voltage(2.0, k_s) == pytest.approx(2.0 * k_s)


def test_curvature_and_relative_slope_of_modal_amplitudes():
    """w'' = Σ q_i φ_i'' (3.25) and w' = Σ q_i (φ_i'(x) − φ_i'(0)) (3.54): the rigid mode adds
    no curvature and no relative slope."""
    q = np.array([5.0, 0.0, 0.0])
    assert np.allclose(sensors.curvature(M9, q, [0.1, 0.5]), 0.0)
    assert np.allclose(sensors.relative_slope(M9, q, [0.1, 0.5]), 0.0, atol=1e-12)
    q = np.array([0.0, 0.01, -0.02])
    x = [0.0065, 0.4]
    expected = 0.01 * M9.shape(x, derivative=2)[1] - 0.02 * M9.shape(x, derivative=2)[2]
    np.testing.assert_allclose(sensors.curvature(M9, q, x), expected)
    with pytest.raises(ValueError, match="q has shape"):
        sensors.curvature(M9, np.ones(12), x)
