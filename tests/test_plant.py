"""The modal state-space plant (thesis §§3.1.3, 3.3–3.6) and the gain-chain inference."""
from __future__ import annotations

import math

import numpy as np
import pytest

import beamlab
from beamlab import modes, published, split_modes
from beamlab.plant import gain_chain, infer_amp_motor_gain, plant, state_names

FREQS = np.array([0.3, 2.0, 17.0, 60.0, 240.0, 900.0])   # rad/s, for frequency responses


def _response(sys, w):
    """The (outputs × inputs) frequency response at s = jw."""
    return np.asarray(sys(1j * w, squeeze=False))


def _row(sys, name):
    return sys.C[sys.output_labels.index(name)]


def _flexible_eigs(sys):
    """The complex eigenvalues of A with positive imaginary part, sorted by |λ|."""
    lam = np.linalg.eigvals(sys.A)
    lam = lam[lam.imag > 0]
    return lam[np.argsort(np.abs(lam))]


# --- structure ------------------------------------------------------------------------------

def test_named_signals(hughes):
    """States q0, q0_dot, …; input torque (si) or command (ad); the six thesis outputs."""
    sys = plant(hughes, 5)
    assert sys.state_labels == ["q0", "q0_dot", "q1", "q1_dot", "q2", "q2_dot", "q3", "q3_dot",
                                "q4", "q4_dot", "q5", "q5_dot"]
    assert sys.state_labels == state_names(5)
    assert sys.input_labels == ["torque"]
    assert sys.output_labels == ["hub_angle", "hub_rate", "gauge0", "gauge0_rate", "tip",
                                 "tip_rate"]
    assert plant(hughes, 5, units="ad").input_labels == ["command"]
    assert sys.A.shape == (12, 12) and sys.B.shape == (12, 1) and sys.C.shape == (6, 12)
    assert np.all(sys.D == 0)


def test_outputs_subset_in_given_order(hughes):
    """outputs= selects and orders the rows."""
    full = plant(hughes, 3)
    sub = plant(hughes, 3, outputs=["tip", "hub_angle"])
    assert sub.output_labels == ["tip", "hub_angle"]
    np.testing.assert_array_equal(sub.C, np.array([_row(full, "tip"), _row(full, "hub_angle")]))


def test_measured_frequencies_and_damping(hughes):
    """Modes 1–5 have the measured f_i and ζ_i of Table 3.1: λ = −ζω ± jω√(1−ζ²)."""
    sys = plant(hughes, 5)
    lam = _flexible_eigs(sys)
    np.testing.assert_allclose(np.abs(lam), 2 * np.pi * np.array(hughes.measured_freq_hz[:5]),
                               rtol=1e-10)
    np.testing.assert_allclose(-lam.real / np.abs(lam), hughes.measured_damping_ratio[:5],
                               rtol=1e-8)


def test_rigid_body_poles(hughes):
    """The rigid mode has poles 0 and −1/τ_0 = −1/0.92 s⁻¹ (hub friction, Table 3.1)."""
    lam = np.linalg.eigvals(plant(hughes, 3).A)
    real = np.sort(lam[np.abs(lam.imag) < 1e-12].real)
    np.testing.assert_allclose(real, [-1 / hughes.rigid_time_constant_s, 0.0], atol=1e-12)
    lam = np.linalg.eigvals(plant(hughes, 3, rigid_time_constant_s=math.inf).A)
    assert np.count_nonzero(np.abs(lam) < 1e-12) == 2     # frictionless: double integrator


def test_calculated_frequencies_use_eq_3_8(hughes):
    """frequencies='calculated': ω_i = (k_iL/L)²√(EI/ρ), from the raw parameters."""
    sys = plant(hughes, 5, frequencies="calculated")
    m = modes(hughes, 5)
    p = hughes
    omega = (m.kl[1:] / p.length) ** 2 * math.sqrt(
        p.youngs_modulus * p.depth * p.thickness**3 / 12 / (p.density * p.depth * p.thickness))
    lam = _flexible_eigs(sys)
    np.testing.assert_allclose(np.abs(lam), omega, rtol=1e-10)
    np.testing.assert_allclose(-lam.real / np.abs(lam), hughes.measured_damping_ratio[:5],
                               rtol=1e-8)


def test_beyond_the_measured_modes_calculated_frequencies_are_used(hughes):
    """n_flex = 8 with damping given: modes 1–6 measured, 7–8 from eq. 3.8."""
    sys = plant(hughes, 8, damping=0.01)
    lam = _flexible_eigs(sys)
    expect = np.concatenate([2 * np.pi * np.array(hughes.measured_freq_hz),
                             modes(hughes, 8).omega_rad_s[7:9]])
    np.testing.assert_allclose(np.abs(lam), expect, rtol=1e-10)
    np.testing.assert_allclose(-lam.real / np.abs(lam), 0.01, rtol=1e-8)


def test_input_gains_are_the_calculated_b(hughes):
    """B = [0, b_0, 0, b_1, …]ᵀ with b_i from the calculated shapes (eq. 3.14)."""
    sys = plant(hughes, 6)
    np.testing.assert_allclose(sys.B[1::2, 0], modes(hughes, 6).input_gain, rtol=1e-14)
    assert np.all(sys.B[0::2] == 0)


def test_sensor_rows_are_the_mode_shapes(hughes):
    """si rows: hub angle Σφ_i'(0)q_i, strain (d/2)Σφ_i''(x_g)q_i (rigid: 0), tip Σφ_i(L)q_i."""
    sys = plant(hughes, 5)
    m = modes(hughes, 5)
    np.testing.assert_allclose(_row(sys, "hub_angle")[0::2], m.slope_at_hub(), rtol=1e-14)
    gauge = hughes.gauge_half_depth * m.shape(list(hughes.gauge_positions), derivative=2)[:, 0]
    np.testing.assert_allclose(_row(sys, "gauge0")[0::2], gauge, rtol=1e-14)
    assert _row(sys, "gauge0")[0] == 0
    np.testing.assert_allclose(_row(sys, "tip")[0::2], m.shape([hughes.length])[:, 0],
                               rtol=1e-14)


@pytest.mark.parametrize("units", ["si", "ad"])
@pytest.mark.parametrize("normalisation", ["modal", "hub_angle"])
def test_rate_rows_are_angle_rows_shifted(hughes, units, normalisation):
    """Each velocity sensor is its position row shifted one place right (eq. 3.74)."""
    sys = plant(hughes, 5, units=units, normalisation=normalisation)
    for pos, rate in (("hub_angle", "hub_rate"), ("gauge0", "gauge0_rate"), ("tip", "tip_rate")):
        np.testing.assert_array_equal(_row(sys, rate)[1::2], _row(sys, pos)[0::2])
        assert np.all(_row(sys, rate)[0::2] == 0) and np.all(_row(sys, pos)[1::2] == 0)


def test_rigid_hub_angle_response_is_one_over_total_inertia(hughes):
    """ψ/τ of the rigid mode is 1/(J s(s + 1/τ_0)): C_hub[0]·B[1] = 1/(I_h + ρL³/3)."""
    sys = plant(hughes, 4)
    assert _row(sys, "hub_angle")[0] * sys.B[1, 0] == pytest.approx(1 / hughes.total_inertia,
                                                                     rel=1e-13)


# --- hub-angle row and B (eq. 3.23) ---------------------------------------------------------

@pytest.mark.parametrize("units", ["ad", "si"])
def test_hub_angle_row_equals_b_shifted(hughes, units):
    """normalisation='hub_angle': C_hub[0::2] == B[1::2] (eq. 3.23, used by the PD law)."""
    sys = plant(hughes, 5, units=units, normalisation="hub_angle")
    np.testing.assert_allclose(_row(sys, "hub_angle")[0::2], sys.B[1::2, 0], rtol=1e-12)
    assert np.all(sys.B[0::2] == 0)


def test_modal_hub_row_is_proportional_to_b(hughes):
    """normalisation='modal': C_hub[0::2] = κ·B[1::2] with one κ > 0 (κ = ρ k_p k_ad/(k_da k_a k_m))."""
    sys = plant(hughes, 5, units="ad")
    ratio = _row(sys, "hub_angle")[0::2] / sys.B[1::2, 0]
    assert np.all(ratio > 0)
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)
    chain = gain_chain(hughes)
    kappa = hughes.mass_per_length * chain.angle_to_ad / chain.command_to_torque
    assert ratio[0] == pytest.approx(kappa, rel=1e-12)
    si = plant(hughes, 5)
    np.testing.assert_allclose(_row(si, "hub_angle")[0::2] / si.B[1::2, 0],
                               hughes.mass_per_length, rtol=1e-12)


def test_normalisations_have_the_same_input_output_behaviour(hughes):
    """'hub_angle' only rescales the states: every transfer function is unchanged."""
    a = plant(hughes, 5, units="ad")
    b = plant(hughes, 5, units="ad", normalisation="hub_angle")
    for w in FREQS:
        np.testing.assert_allclose(_response(b, w), _response(a, w), rtol=1e-11)


def test_ad_units_apply_the_gain_chain(hughes):
    """units='ad': B × k_da k_a k_m; hub row × k_p k_ad; gauge rows × k_s k_ssc k_ad/(d/2)."""
    si, ad = plant(hughes, 4), plant(hughes, 4, units="ad")
    p = hughes
    np.testing.assert_allclose(ad.B, si.B * p.da_gain_v * p.amp_motor_gain_nm_per_v, rtol=1e-14)
    np.testing.assert_allclose(_row(ad, "hub_angle"),
                               _row(si, "hub_angle") * p.pot_gain_v_per_rad * p.ad_gain_per_v,
                               rtol=1e-14)
    gauge = p.strain_gauge_gain_v_m * p.conditioner_gain * p.ad_gain_per_v / p.gauge_half_depth
    np.testing.assert_allclose(_row(ad, "gauge0"), _row(si, "gauge0") * gauge, rtol=1e-13)
    np.testing.assert_array_equal(_row(ad, "tip"), _row(si, "tip"))


# --- split_modes (eq. 4.44) -----------------------------------------------------------------

@pytest.mark.parametrize("k", [1, 3, 5])
def test_split_modes_recombines(hughes, k):
    """modelled + unmodelled (in parallel) has the full plant's frequency response."""
    sys = plant(hughes, 6, units="ad", normalisation="hub_angle")
    split = split_modes(sys, k)
    assert split.modelled.nstates == 2 * (k + 1)
    assert split.unmodelled.nstates == 2 * (6 - k)
    assert split.modelled.state_labels == sys.state_labels[:2 * (k + 1)]
    for w in FREQS:
        np.testing.assert_allclose(_response(split.modelled, w) + _response(split.unmodelled, w),
                                   _response(sys, w), rtol=1e-11)


def test_split_modes_rejects_bad_split(hughes):
    """The split needs 1 ≤ n_modelled < n_flex."""
    sys = plant(hughes, 4)
    for bad in (0, 4, 7, 2.0, True):
        with pytest.raises(ValueError, match="n_modelled"):
            split_modes(sys, bad)


# --- bad inputs -----------------------------------------------------------------------------

def test_more_modes_than_measured_damping(hughes):
    """n_flex beyond the six measured damping ratios needs damping= (clear ValueError)."""
    with pytest.raises(ValueError, match=r"damping ratios for 6 flexible modes.*n_flex = 7"):
        plant(hughes, 7)


def test_bad_damping(hughes):
    """A damping list of the wrong length or a ratio outside [0, 1) is rejected."""
    with pytest.raises(ValueError, match="damping"):
        plant(hughes, 3, damping=[0.01, 0.02])
    for bad in (1.0, -0.1, math.nan):
        with pytest.raises(ValueError, match="damping"):
            plant(hughes, 3, damping=bad)


def test_unknown_outputs(hughes):
    """An unknown output name raises ValueError naming it and the available ones."""
    with pytest.raises(ValueError, match=r"tip_accel.*available: hub_angle"):
        plant(hughes, 3, outputs=["hub_angle", "tip_accel"])
    with pytest.raises(ValueError, match="gauge1"):
        plant(hughes, 3, outputs=["gauge1"])        # only one gauge position is known


@pytest.mark.parametrize("x", [-0.01, 1.2, math.nan])
def test_gauge_off_the_beam(hughes, x):
    """A gauge position outside [0, L] is rejected, naming the gauge."""
    with pytest.raises(ValueError, match=r"gauge_positions\[1\]"):
        plant(hughes, 3, gauge_positions=[0.0065, x])


@pytest.mark.parametrize("kwargs, word", [
    ({"n_flex": 0}, "n_flex"), ({"n_flex": 2.5}, "n_flex"),
    ({"n_flex": 3, "frequencies": "measured_hz"}, "frequencies"),
    ({"n_flex": 3, "units": "SI"}, "units"),
    ({"n_flex": 3, "normalisation": "tip"}, "normalisation"),
    ({"n_flex": 3, "rigid_time_constant_s": 0.0}, "rigid_time_constant_s"),
    ({"n_flex": 3, "rigid_time_constant_s": -1.0}, "rigid_time_constant_s"),
])
def test_bad_plant_arguments(hughes, kwargs, word):
    """Invalid arguments raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=word):
        plant(hughes, **kwargs)


def test_ad_units_need_the_gain_chain():
    """A testbed without the thesis's gain chain cannot give units='ad' (names what it lacks)."""
    vt = beamlab.testbed("vt_fiber1989")
    with pytest.raises(ValueError, match=r"vt_fiber1989.*da_gain_v"):
        plant(vt, 2, damping=0.01, units="ad")
    sys = plant(vt, 2, damping=0.01)                 # si works, without gauges
    assert sys.output_labels == ["hub_angle", "hub_rate", "tip", "tip_rate"]


# --- inference of k_a k_m from Table 4.1 ----------------------------------------------------

def _table_4_1():
    t = published.load("hughes1992_table4_1")
    return float(t.rows[0]["p"]), float(t.rows[0]["d"])


def test_inferred_amp_motor_gain_matches_data_file(hughes):
    """infer_amp_motor_gain(Table 4.1's p, d) equals amp_motor_gain in hughes1992.toml."""
    p, d = _table_4_1()
    assert hughes.source("amp_motor_gain_nm_per_v") == "inferred"
    assert infer_amp_motor_gain(hughes, p, d) == pytest.approx(hughes.amp_motor_gain_nm_per_v,
                                                               rel=1e-3)


def test_inferred_gain_gives_a_critically_damped_rigid_loop(hughes):
    """With the stored k_a k_m, Table 4.1's PD on the rigid plant a/(s(s+b)) has ζ_r = 1 and
    ω_r in the 0.5–4 Hz design band (eqs 4.14–4.20), a read from the plant's own B and C."""
    p, d = _table_4_1()
    sys = plant(hughes, 1, units="ad")
    a = _row(sys, "hub_angle")[0] * sys.B[1, 0]
    b = 1 / hughes.rigid_time_constant_s
    omega_r = math.sqrt(a * p)                    # s² + (b + a d)s + a p
    zeta_r = (b + a * d) / (2 * omega_r)
    assert zeta_r == pytest.approx(1.0, abs=2e-3)
    assert 0.5 <= omega_r / (2 * math.pi) <= 4.0


def test_inference_rejects_impossible_gains(hughes):
    """PD gains that admit no (or no in-band) critically damped design raise ValueError."""
    with pytest.raises(ValueError, match="no rigid-body design"):
        infer_amp_motor_gain(hughes, 1.0, 10.0)
    with pytest.raises(ValueError, match="not exactly one"):
        infer_amp_motor_gain(hughes, 2.472, 1.287, band_hz=(10.0, 20.0))
