"""The PZT model of the drive-train paper (beamlab.pzt): shapes, placement, eqs 21-28."""
import control as ct
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import beamlab
from beamlab import published, pzt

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
        np.testing.assert_allclose(m.shape(x, 2)[i], pzt.eq12_shape(a, x, L, 2) / tip,
                                   atol=1e-8 * a**2)
        k = a / L
        assert abs(m.shape([0.0])[i, 0]) < 1e-12
        assert abs(m.shape([0.0], 1)[i, 0]) < 1e-10 * k
        assert abs(m.shape([L], 2)[i, 0]) < 1e-10 * k**2
        assert abs(m.shape([L], 3)[i, 0]) < 1e-10 * k**3
    # ∫ψ² = l/4 for a unit-tip clamped-free shape: the two normalisations differ by one factor.
    for i in range(1, 5):
        val, _ = quad(lambda s: m.shape([s])[i, 0] ** 2, 0, L, limit=200)
        assert val == pytest.approx(L / 4, rel=1e-8)


def test_placement_reproduces_table1():
    """Sites within 0.1 cm of the printed SI column; ratios within 0.1 % of the printed ones."""
    t = published.load("rpi_pzt1994_table1")
    for label, n in (("1-3", 3), ("1-4", 4)):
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
    np.testing.assert_allclose(readings[pzt.TABLE_B_READING].freq_hz, literal, rtol=1e-9)
    assert np.all(np.abs(literal / printed - 1) < 0.02)
    for key, r in readings.items():
        if key not in (pzt.TABLE_B_READING, "eq13_literal_t10x"):
            assert np.all(np.abs(r.freq_hz / printed - 1) > 0.05), key
    # The physical reading is the clamped-free model of the chapter (2.73 Hz).
    np.testing.assert_allclose(readings["clamped_free"].freq_hz,
                               pzt.clamped_free_modes(P, 4).freq_hz[1:], rtol=1e-9)
    assert P.other["thickness_printed_si"].value == pytest.approx(10 * P.thickness, rel=0.01)


def test_coupled_model_structure_and_frequencies():
    """Named StateSpace; J symmetric positive definite; the coupled first mode lies between the
    clamped-free value and the exact hub-inertia value of beamlab.modes (Rayleigh-Ritz bound)."""
    m = pzt.pzt_model(P, 3)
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
    expected = P.other["pzt_moment_per_volt"].value * (mm.shape([a], 1)[1:, 0]
                                                        - mm.shape([b], 1)[1:, 0])
    np.testing.assert_allclose(m.F[1:, 2], expected)
    np.testing.assert_array_equal(m.pzt_force_n_per_v, m.F[1:, 1:3])
    # A current amplifier: the hub's damping is Table A's viscous friction alone (eq. 24's
    # printed k_motor k_EMF is no damping with it).
    assert m.C[0, 0] == P.other["viscous_friction"].value


def test_bad_patch_site_is_named():
    q = P.replace(length=0.02, gauge_positions=None)
    with pytest.raises(ValueError, match="pzt_positions"):
        pzt.pzt_model(q, 2)


def test_lqr_with_and_without_pzts():
    """control.lqr designs are stable; PZTs add damping to mode 2; cheaper PZT volts add more."""
    m = pzt.pzt_model(P, 3)
    d0 = pzt.lqr_design(m, use_pzt=False)
    d1 = pzt.lqr_design(m, use_pzt=True)
    d2 = pzt.lqr_design(m, pzt_weight=0.1, use_pzt=True)
    for d in (d0, d1, d2):
        assert np.all(d.poles.real < 0)
    assert d0.K.shape == (1, 8) and d1.K.shape == (3, 8)
    assert d1.damping_ratio[2] > d0.damping_ratio[2]
    assert d2.damping_ratio[2] > d1.damping_ratio[2]
    with pytest.raises(ValueError, match="modal_weight"):
        pzt.lqr_weights(m, modal_weight=-1.0)


def test_linear_response_agrees_with_control_forced_response():
    """The convolution simulation equals python-control's on the sampled closed loop."""
    m = pzt.pzt_model(P, 3)
    d = pzt.lqr_design(m, use_pzt=True)
    t = np.arange(0.0, 2.0, 5e-3)
    dist = pzt.disturbance_signal("square", t, 0.1, 10.0)
    r = pzt.linear_response(d, dist, 5e-3)
    ref = ct.forced_response(ct.sample_system(d.closed_loop, 5e-3), U=dist)
    np.testing.assert_allclose(r.tip_m, ref.outputs[2], atol=1e-12 * np.abs(r.tip_m).max())
    # The steady step response holds the tip below the open cantilever's F l^3 / (3 EI).
    step = pzt.linear_response(d, pzt.disturbance_signal("step", t, 0.1, 1.0), 5e-3)
    assert 0 < step.tip_m[-1] < 0.1 * P.length**3 / (3 * P.flexural_rigidity)
    with pytest.raises(ValueError, match="disturbance"):
        pzt.disturbance_signal("ramp", t, 0.1, 1.0)
