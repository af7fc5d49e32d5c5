"""The PZT model of the drive-train paper (beamlab.pzt): shapes, placement, eqs 21-28; and
the paper's design on it (beamlab.pzt_paper)."""
import control as ct
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import beamlab
from beamlab import published, pzt, pzt_paper
from beamlab.responses import TimeResponse

P = beamlab.testbed("rpi_pzt1994")


def test_roots_solve_the_frequency_equation():
    """Each root satisfies 1 + cos(z) cosh(z) = 0 and equals brentq's in its bracket."""
    roots = pzt.clamped_free_roots(6)
    for i, z in enumerate(roots):
        ref = brentq(lambda s: 1 + np.cos(s) * np.cosh(s), (i + 0.3) * np.pi, (i + 0.7) * np.pi)
        assert z == pytest.approx(ref, rel=1e-12)
    with pytest.raises(ValueError, match="n = 0"):
        pzt.clamped_free_roots(0)


def test_shapes_match_eq12_and_satisfy_the_boundary_conditions():
    """Unit-tip shapes = eq. 12 / eq. 12 at the tip; psi(0) = psi'(0) = psi''(l) = psi'''(l) = 0."""
    m = pzt.clamped_free_modes(P, 4)
    L = P.length
    x = np.linspace(0.0, L, 41)
    for i, a in enumerate(pzt.clamped_free_roots(4), start=1):
        tip = pzt.eq12_shape(a, L, L)
        np.testing.assert_allclose(m.shape(x)[i], pzt.eq12_shape(a, x, L) / tip, atol=1e-9)
        np.testing.assert_allclose(m.shape(x, derivative=2)[i], pzt.eq12_shape(a, x, L, derivative=2) / tip,
                                   atol=1e-8 * a**2)
        k = a / L
        assert abs(m.shape([0.0])[i, 0]) < 1e-12
        assert abs(m.shape([0.0], derivative=1)[i, 0]) < 1e-10 * k
        assert abs(m.shape([L], derivative=2)[i, 0]) < 1e-10 * k**2
        assert abs(m.shape([L], derivative=3)[i, 0]) < 1e-10 * k**3
    # ∫ψ² = l/4 for a unit-tip clamped-free shape: the two normalisations differ by one factor.
    for i in range(1, 5):
        val, _ = quad(lambda s: m.shape([s])[i, 0] ** 2, 0, L, limit=200)
        assert val == pytest.approx(L / 4, rel=1e-8)


def test_placement_reproduces_table1():
    """Sites within 0.1 cm of the printed SI column; ratios within 0.1 % of the printed ones."""
    t = published.load("rpi_pzt1994_table1")
    assert pzt_paper.PLACEMENT_MODES == (3, 4)
    for n in pzt_paper.PLACEMENT_MODES:
        label = f"1-{n}"
        res = pzt.placement(P, n)
        rows = [r for r in t.rows if r["entry"].startswith(label + "/")]
        x_cm = np.array([float(r["x_cm"]) for r in rows])
        strain = np.array([float(r["strain_max_microstrain"]) for r in rows])
        np.testing.assert_allclose(res.x_m * 100, x_cm, atol=0.1)
        np.testing.assert_allclose(res.ratio, strain / strain[0], rtol=1e-3)


def test_table_b_implied():
    """Table C gives 2.73 Hz; scaling t (or E, or l) as returned restores Table B's 89.6 Hz."""
    f1 = published.load("rpi_pzt1994_tableB").value("mode", 1, "f_hz")
    imp = pzt.table_b_implied(P, f1)
    assert imp.freq_hz[0] == pytest.approx(2.7309, abs=1e-3)
    for change in ({"thickness": imp.thickness_needed_m},
                   {"youngs_modulus": imp.modulus_needed_pa},
                   {"length": imp.length_needed_m, "gauge_positions": None}):
        q = P.replace(**change)
        assert pzt.table_b_implied(q, f1).freq_hz[0] == pytest.approx(f1, rel=1e-9)


def test_table_b_is_eq13_read_literally_with_32_mm():
    """Only eq. 13's last form read literally - dimensionless roots, no 1/l^2, no 1/sqrt(12) -
    with Table C's printed 32 mm comes within 2 % of all four Table B values; every other
    reading the source allows misses by more than 5 %."""
    tb = published.load("rpi_pzt1994_tableB")
    printed = np.array([tb.value("mode", i, "f_hz") for i in range(1, 5)])
    readings = {r.key: r for r in pzt.table_b_readings(P)}
    # The chosen reading, formed here from scratch: roots by brentq, Table C's SI column.
    roots = [brentq(lambda s: 1 + np.cos(s) * np.cosh(s), (i + 0.3) * np.pi, (i + 0.7) * np.pi)
             for i in range(4)]
    literal = np.array(roots) ** 2 * 0.032 * np.sqrt(70e9 / 2.7e3) / (2 * np.pi)
    np.testing.assert_allclose(readings[pzt_paper.TABLE_B_READING].freq_hz, literal, rtol=1e-9)
    assert np.all(np.abs(literal / printed - 1) < 0.02)
    for key, r in readings.items():
        if key not in (pzt_paper.TABLE_B_READING, "eq13_literal_t10x"):
            assert np.all(np.abs(r.freq_hz / printed - 1) > 0.05), key
    # The physical reading is the clamped-free model of the chapter (2.73 Hz).
    np.testing.assert_allclose(readings["clamped_free"].freq_hz,
                               pzt.clamped_free_modes(P, 4).freq_hz[1:], rtol=1e-9)
    assert P.other["thickness_printed_si"].value == pytest.approx(10 * P.thickness, rel=0.01)


def test_coupled_model_structure_and_frequencies():
    """Named StateSpace; J symmetric positive definite; the coupled first mode lies between the
    clamped-free value and the exact hub-inertia value of beamlab.modes (Rayleigh-Ritz bound)."""
    m = pzt_paper.model(P)
    assert m.n_modes == pzt_paper.N_MODES == P.other["controlled_modes"].value
    assert isinstance(m.sys, ct.StateSpace)
    assert m.sys.input_labels == ["motor", "pzt1", "pzt2", "tip_force"]
    assert m.sys.output_labels[:4] == ["hub_angle", "hub_rate", "tip_deflection", "tip_angle"]
    assert m.sys.state_labels[0] == "theta" and m.sys.state_labels[4] == "theta_dot"
    np.testing.assert_allclose(m.J, m.J.T)
    assert np.all(np.linalg.eigvalsh(m.J) > 0)
    i_beam = P.mass_per_length * ((0.05715 + P.length) ** 3 - 0.05715**3) / 3
    assert i_beam == pytest.approx(P.other["beam_inertia_about_spindle"].value, rel=0.01)
    f = m.frequencies_hz()
    exact = beamlab.modes(P, 3).freq_hz
    clamped = pzt.clamped_free_modes(P, 3).freq_hz
    assert f[0] == pytest.approx(0.0, abs=1e-6)
    # Ritz frequencies are upper bounds of the exact ones; the hub raises mode 1 above clamped.
    assert clamped[1] < exact[1] <= f[1] * (1 + 1e-9)
    assert f[1] == pytest.approx(exact[1], rel=0.01)
    # PZT columns: slope differences over the patches (eq. 26); pair 1 spans the clamp to 2 in.
    assert m.pzt_ends[0] == pytest.approx((0.0, 0.0508), abs=1e-6)
    mm = pzt.clamped_free_modes(P, 3)
    a, b = m.pzt_ends[1]
    expected = P.other["pzt_moment_per_volt"].value * (mm.shape([a], derivative=1)[1:, 0]
                                                        - mm.shape([b], derivative=1)[1:, 0])
    np.testing.assert_allclose(m.F[1:, 2], expected)
    np.testing.assert_array_equal(m.pzt_force_n_per_v, m.F[1:, 1:3])
    # A current amplifier: the hub's damping is Table A's viscous friction alone (eq. 24's
    # printed k_motor k_EMF is no damping with it).
    assert m.C[0, 0] == P.other["viscous_friction"].value
    # Without PZT sites the core model has the motor and the tip force only, and the same
    # hub-beam matrices.
    bare = pzt.pzt_model(P, 3)
    assert bare.sys.input_labels == ["motor", "tip_force"] and bare.pzt_ends == ()
    np.testing.assert_array_equal(bare.J, m.J)
    np.testing.assert_array_equal(bare.F[:, [0, -1]], m.F[:, [0, -1]])


def test_bad_patch_site_is_named():
    q = P.replace(length=0.02, gauge_positions=None)
    with pytest.raises(ValueError, match="pzt_positions"):
        pzt_paper.model(q, 2)


def test_lqr_with_and_without_pzts():
    """control.lqr designs are stable; PZTs add damping to mode 2; cheaper PZT volts add more."""
    m = pzt_paper.model(P)
    d0 = pzt_paper.lqr_design(P, use_pzt=False)
    d1 = pzt_paper.lqr_design(P, use_pzt=True)
    d2 = pzt_paper.lqr_design(P, pzt_weight=0.1, use_pzt=True)
    for d in (d0, d1, d2):
        assert np.all(d.poles.real < 0)
    assert d0.K.shape == (1, 8) and d1.K.shape == (3, 8)
    assert not d0.use_pzt and d1.use_pzt and d1.inputs == ["motor", "pzt1", "pzt2"]
    assert d1.damping_ratio[2] > d0.damping_ratio[2]
    assert d2.damping_ratio[2] > d1.damping_ratio[2]
    assert pzt_paper.lqr_design(P, use_pzt=True) is d1                  # cached
    with pytest.raises(ValueError, match="modal_weight"):
        pzt_paper.lqr_weights(m, modal_weight=-1.0)
    # Bryson's rule (eq. 28) with the data file's scales: 1 deg, 1 mm, 10 V, the PZT limit.
    Q, R = pzt_paper.lqr_weights(m, modal_weight=2.0, pzt_weight=3.0)
    np.testing.assert_allclose(np.diag(Q), [1 / np.radians(1.0) ** 2] + [2 / 1e-6] * 3 + [0] * 4,
                               rtol=1e-12)
    np.testing.assert_allclose(np.diag(R), [1 / 100.0] + [3 / 150.0**2] * 2, rtol=1e-12)
    with pytest.raises(ValueError, match="R has shape"):
        pzt.lqr_design(m, Q, np.eye(2))
    with pytest.raises(ValueError, match="pzt_v_max = 0"):
        pzt.lqr_weights(m, hub_angle_scale_rad=1.0, modal_scale_m=1.0, motor_v_max=1.0,
                        pzt_v_max=0)


def test_linear_response_agrees_with_control_forced_response():
    """The convolution simulation equals python-control's on the sampled closed loop."""
    d = pzt_paper.lqr_design(P, use_pzt=True)
    t = np.arange(0.0, 2.0, 5e-3)
    dist = pzt.disturbance_signal("square", t, amplitude_n=0.1, freq_hz=10.0)
    r = pzt.linear_response(d, dist, dt_s=5e-3)
    assert isinstance(r, TimeResponse) and r.dt_s == pytest.approx(5e-3)
    ref = ct.forced_response(ct.sample_system(d.closed_loop, 5e-3), U=dist)
    np.testing.assert_allclose(r.tip_m, ref.outputs[2], atol=1e-12 * np.abs(r.tip_m).max())
    # The signals are the state's: the tip is the sum of the modal tips, the commands −K x.
    np.testing.assert_allclose(r.states, ref.states.T, atol=1e-12 * np.abs(ref.states).max())
    np.testing.assert_allclose(r.tip_m, r.states[:, 1:4].sum(axis=1), atol=1e-15)
    volts = -(d.K @ r.states.T)
    np.testing.assert_allclose(r.motor_v, volts[0], atol=1e-9 * np.abs(volts).max())
    np.testing.assert_allclose(r.pzt_v, volts[1:], atol=1e-9 * np.abs(volts).max())
    assert r.use_pzt is True
    # The steady step response holds the tip below the open cantilever's F l^3 / (3 EI).
    step = pzt.linear_response(d, pzt.disturbance_signal("step", t, amplitude_n=0.1,
                                                         freq_hz=1.0), dt_s=5e-3)
    assert 0 < step.tip_m[-1] < 0.1 * P.length**3 / (3 * P.flexural_rigidity)
    motor_only = pzt.linear_response(pzt_paper.lqr_design(P, use_pzt=False), dist, dt_s=5e-3)
    assert "pzt_v" not in motor_only.signals
    with pytest.raises(ValueError, match="disturbance"):
        pzt.disturbance_signal("ramp", t, amplitude_n=0.1, freq_hz=1.0)
    with pytest.raises(ValueError, match="dt_s"):
        pzt.linear_response(d, dist, dt_s=0.0)


def test_paper_disturbance_response_is_the_linear_response_of_its_design():
    """pzt_paper.disturbance_response: DISTURBANCE_N at the data file's 10 Hz, 4 s at 5 ms."""
    r = pzt_paper.disturbance_response(P, disturbance="square")
    assert pzt_paper.disturbance_freq_hz(P) == 10.0
    t = np.arange(0.0, 4.0 + 2.5e-3, 5e-3)
    d = pzt.disturbance_signal("square", t, amplitude_n=pzt_paper.DISTURBANCE_N, freq_hz=10.0)
    ref = pzt.linear_response(pzt_paper.lqr_design(P), d, dt_s=5e-3)
    np.testing.assert_array_equal(r.t_s, ref.t_s)
    np.testing.assert_array_equal(r.tip_m, ref.tip_m)


def test_paper_choices_read_the_data_file():
    """The PD gains per degree in SI, Table 2's PZT sites, the cases' values."""
    kp, kd = pzt_paper.pd_gains(P)
    assert kp == pytest.approx(0.145 * 180 / np.pi, rel=1e-12)
    assert kd == pytest.approx(0.570 * 180 / np.pi, rel=1e-12)
    assert pzt_paper.pzt_sites_m(P) == pytest.approx((0.0254, 0.326898))
    assert pzt_paper.case_values(P, "none") == {}
    assert pzt_paper.case_values(P, "backlash") == {"backlash_rad": 4.0e-3}
    assert pzt_paper.case_values(P, "compliance") == {"compliance_rad_per_nm": 1.4e-4}
    assert pzt_paper.case_values(P, "stiction") == {"stiction": True,
                                                    "added_friction_nm": 2.271}
    o = pzt_paper.case_options(P, "backlash", use_pzt=True)
    assert (o.n_modes, o.gear_ratio, o.duration_s, o.dt_s) == (4, 1.0, 20.0, 2e-3)
    assert o.slew_rad == pytest.approx(np.pi / 2) and o.pd_gains == (kp, kd)
    np.testing.assert_array_equal(np.array(o.pzt_gain), pzt_paper.lqr_design(P).K[1:])
    assert o.pzt_v_max == 150.0 and o.backlash_rad == 4.0e-3
    assert pzt_paper.case_options(P, "none", use_pzt=False).pzt_gain == ()
    with pytest.raises(ValueError, match="case = 'gears'"):
        pzt_paper.case_values(P, "gears")
