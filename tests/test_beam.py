"""Normal modes of the beam with hub inertia (thesis §3.1, eqs 3.3–3.11).

Closed forms are computed in the tests (conftest's brentq roots, eq. 3.8 from the raw
parameters, scipy.integrate.quad) rather than taken from beamlab.
"""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.integrate import quad

from beamlab import hub_inertia_sweep, modes

CLAMPED_PRINTED = (1.8751, 4.6941, 7.8548, 10.9955)   # textbook, 4 decimals
PINNED_PRINTED = (3.9266, 7.0686, 10.2102)


def _amplitude(m, n_points=2001):
    """max |φ_i| along the beam per mode: the scale the boundary residuals are measured in."""
    x = np.linspace(0.0, m.params.length, n_points)
    return np.abs(m.shape(x)).max(axis=1)


def _k(m):
    """Wavenumber per mode, 1/L for the rigid mode (so that k^m·amplitude is a scale)."""
    k = m.wavenumber.copy()
    k[0] = 1.0 / m.params.length
    return k


# --- roots: the two textbook limits ---------------------------------------------------------

def test_textbook_roots_sanity(clamped_free_kl, pinned_free_kl):
    """The brentq roots of the closed forms agree with the printed textbook values (1e-4)."""
    np.testing.assert_allclose(clamped_free_kl[:4], CLAMPED_PRINTED, atol=1e-4)
    np.testing.assert_allclose(pinned_free_kl[:3], PINNED_PRINTED, atol=1e-4)


def test_clamped_free_limit(hughes, clamped_free_kl):
    """A huge hub inertia gives the clamped-free roots of 1 + cos kL cosh kL = 0 to 1e-6."""
    m = modes(hughes.replace(hub_inertia=1e9), 10)
    np.testing.assert_allclose(m.kl[1:], clamped_free_kl[:10], rtol=0, atol=1e-6)


def test_pinned_free_limit(hughes, pinned_free_kl):
    """Zero hub inertia gives the pinned-free roots of tan kL = tanh kL to 1e-6."""
    m = modes(hughes.replace(hub_inertia=0.0), 10)
    np.testing.assert_allclose(m.kl[1:], pinned_free_kl[:10], rtol=0, atol=1e-6)


def test_sweep_limits_are_the_textbook_roots(hughes, clamped_free_kl, pinned_free_kl):
    """hub_inertia_sweep's pinned/clamped limits are the textbook roots (in Hz via eq. 3.8)."""
    s = hub_inertia_sweep(hughes, [0.0, 0.025], n=4)
    scale = math.sqrt(hughes.flexural_rigidity / hughes.mass_per_length) / (
        2 * math.pi * hughes.length**2)
    np.testing.assert_allclose(s.pinned_hz, scale * pinned_free_kl[:4] ** 2, rtol=1e-9)
    np.testing.assert_allclose(s.clamped_hz, scale * clamped_free_kl[:4] ** 2, rtol=1e-9)
    np.testing.assert_allclose(s.freq_hz[0], s.pinned_hz, rtol=1e-12)


def test_intermediate_hub_inertia_lies_between_the_limits(hughes, clamped_free_kl,
                                                          pinned_free_kl):
    """For 0 < I_h < ∞ every root lies strictly between the clamped and pinned roots."""
    for ih in (1e-4, hughes.hub_inertia, 1.0):
        kl = modes(hughes.replace(hub_inertia=ih), 50).kl[1:]
        assert np.all(kl > clamped_free_kl + 1e-12), ih
        assert np.all(kl < pinned_free_kl - 1e-12), ih


def test_frequencies_fall_monotonically_with_hub_inertia(hughes):
    """A heavier hub pins the root less: every frequency decreases as I_h grows."""
    ih = np.concatenate([[0.0], np.geomspace(1e-4, 1e3, 40)])
    s = hub_inertia_sweep(hughes, ih, n=6)
    assert np.all(np.diff(s.freq_hz, axis=0) < 0)
    assert np.all(s.freq_hz < s.pinned_hz + 1e-12) and np.all(s.freq_hz > s.clamped_hz)


def test_sweep_agrees_with_modes(hughes):
    """The root-only sweep gives the same frequencies as modes()."""
    s = hub_inertia_sweep(hughes, [hughes.hub_inertia], n=5)
    np.testing.assert_allclose(s.freq_hz[0], modes(hughes, 5).freq_hz[1:], rtol=1e-12)


def test_frequencies_are_eq_3_8(hughes):
    """ω_i = k_i² √(EI/ρ) with EI and ρ from the raw Table A.1 values (eq. 3.8)."""
    m = modes(hughes, 9)
    p = hughes
    ei = p.youngs_modulus * p.depth * p.thickness**3 / 12
    rho = p.density * p.depth * p.thickness
    omega = (m.kl / p.length) ** 2 * math.sqrt(ei / rho)
    np.testing.assert_allclose(m.omega_rad_s, omega, rtol=1e-13)
    np.testing.assert_allclose(m.freq_hz, omega / (2 * math.pi), rtol=1e-13)


@pytest.mark.parametrize("ih", [0.0, 0.025, 1e6])
def test_fifty_modes_are_finite_and_increasing(hughes, ih):
    """50 modes: finite shapes and derivatives everywhere, strictly increasing frequencies."""
    m = modes(hughes.replace(hub_inertia=ih), 50)
    assert m.kl.shape == (51,) and m.n_flex == 50
    assert np.all(np.diff(m.freq_hz) > 0)
    x = np.linspace(0, hughes.length, 501)
    for d in range(4):
        assert np.all(np.isfinite(m.shape(x, derivative=d)))
    assert np.all(np.isfinite(m.input_gain)) and np.all(np.isfinite(m.modal_mass))


# --- orthogonality --------------------------------------------------------------------------

@pytest.mark.parametrize("ih, n, atol", [(0.025, 9, 1e-12), (0.025, 50, 1e-12), (0.0, 50, 1e-12),
                                         (1e6, 50, 1e-8)])
def test_gram_is_identity(hughes, ih, n, atol):
    """⟨φ_i, φ_j⟩ + (I_h/ρ)φ_i'(0)φ_j'(0) = δ_ij for unit modal mass (eq. 3.11).

    (At I_h = 1e6 the rigid/flexible coupling entries are ~3e-9: see the hub-condition test.)
    """
    m = modes(hughes.replace(hub_inertia=ih), n)
    np.testing.assert_allclose(m.gram(), np.eye(n + 1), rtol=0, atol=atol)
    np.testing.assert_allclose(m.modal_mass, np.ones(n + 1), rtol=1e-13)


def test_gram_does_not_depend_on_quadrature(hughes):
    """The default quadrature order is converged: 400 points give the same matrix."""
    m = modes(hughes, 20)
    np.testing.assert_allclose(m.gram(), m.gram(n_points=400), rtol=0, atol=1e-13)


@pytest.mark.parametrize("i, j", [(1, 2), (0, 3), (2, 2), (0, 0), (4, 7)])
def test_orthogonality_by_quad(hughes, i, j):
    """Independent check with scipy.integrate.quad on shape(): weighted inner product = δ_ij."""
    m = modes(hughes, 8)
    hub = hughes.hub_inertia / hughes.mass_per_length

    def integrand(x):
        phi = m.shape([x])[:, 0]
        return phi[i] * phi[j]

    integral, _ = quad(integrand, 0.0, hughes.length, epsabs=1e-13, epsrel=1e-13, limit=200)
    slope = m.slope_at_hub()
    assert integral + hub * slope[i] * slope[j] == pytest.approx(float(i == j), abs=1e-10)


def test_completeness_of_hub_slopes(hughes):
    """Σ_i φ_i'(0)² = ρ/I_h: at high frequency the hub alone responds, ψ/τ → 1/(I_h s²).

    Equivalently Σ_i b_i φ_i'(0) = 1/I_h. The tail beyond 50 modes is ~3e-6 relative.
    """
    for ih in (0.025, 1.0):
        m = modes(hughes.replace(hub_inertia=ih), 50)
        s = m.slope_at_hub()
        assert np.sum(s**2) == pytest.approx(hughes.mass_per_length / ih, rel=1e-5)
        assert np.sum(m.input_gain * s) == pytest.approx(1.0 / ih, rel=1e-5)


# --- boundary conditions and the ODE --------------------------------------------------------

@pytest.mark.parametrize("ih", [0.0, 0.025, 1.0, 1e6])
def test_free_end_and_pinned_hub_conditions(hughes, ih):
    """φ(0) = 0, φ''(L) = 0, φ'''(L) = 0, relative to the shape's scale k^m·max|φ|."""
    m = modes(hughes.replace(hub_inertia=ih), 50)
    amp, k, L = _amplitude(m), _k(m), hughes.length
    assert np.all(np.abs(m.shape([0.0], derivative=0)[:, 0]) <= 1e-12 * amp)
    assert np.all(np.abs(m.shape([L], derivative=2)[:, 0]) <= 1e-12 * k**2 * amp)
    assert np.all(np.abs(m.shape([L], derivative=3)[:, 0]) <= 1e-12 * k**3 * amp)


def test_pinned_hub_has_no_moment(hughes):
    """With I_h = 0 the hub carries no moment: φ''(0) = 0 (relative to k²·max|φ|)."""
    m = modes(hughes.replace(hub_inertia=0.0), 50)
    assert np.all(np.abs(m.shape([0.0], derivative=2)[1:, 0]) <= 1e-12 * _k(m)[1:] ** 2 * _amplitude(m)[1:])


@pytest.mark.parametrize("ih", [0.025, 1.0, 1e3, 1e6, 1e9])
def test_hub_condition(hughes, ih):
    """EI φ''(0) = −ω² I_h φ'(0) (eq. 3.2) for the first 10 modes, to 1e-6 relative.

    This ties φ'(0) — hence b_i (eq. 3.12) and the hub-angle row of C — to φ''(0). Measured
    relative to |EI φ''(0)|, the side that is O(EI k² max|φ|) for any hub inertia.
    """
    q = hughes.replace(hub_inertia=ih)
    m = modes(q, 10)
    lhs = q.flexural_rigidity * m.shape([0.0], derivative=2)[1:, 0]
    rhs = -m.omega_rad_s[1:] ** 2 * ih * m.slope_at_hub()[1:]
    np.testing.assert_allclose(rhs, lhs, rtol=1e-6, atol=0)


def test_shape_satisfies_the_beam_equation(hughes):
    """φ'''' = k⁴ φ: central differences of shape(x, 3) against k⁴ shape(x) (eq. 3.3)."""
    m = modes(hughes, 12)
    x = np.linspace(0.05, 0.95, 37) * hughes.length
    k = m.wavenumber[1:]
    amp = _amplitude(m)[1:]
    for i in range(len(k)):
        h = 1e-3 / k[i]
        d4 = (m.shape(x + h, derivative=3)[i + 1] - m.shape(x - h, derivative=3)[i + 1]) / (2 * h)
        np.testing.assert_allclose(d4, k[i] ** 4 * m.shape(x)[i + 1], rtol=0,
                                   atol=1e-6 * k[i] ** 4 * amp[i])


@pytest.mark.parametrize("order", [1, 2, 3])
def test_derivatives_match_finite_differences(hughes, order):
    """shape(x, m) equals the central difference of shape(x, m−1), rigid mode included."""
    m = modes(hughes, 12)
    x = np.linspace(0.02, 0.98, 25) * hughes.length
    k, amp = _k(m), _amplitude(m)
    for i in range(m.n_flex + 1):
        h = 1e-3 / k[i]
        fd = (m.shape(x + h, derivative=order - 1)[i] - m.shape(x - h, derivative=order - 1)[i]) / (2 * h)
        np.testing.assert_allclose(fd, m.shape(x, derivative=order)[i], rtol=0,
                                   atol=1e-6 * k[i] ** order * amp[i])


def test_mode_i_has_i_nodes(hughes):
    """Flexible mode i crosses zero i times along (0, L] (besides the hub)."""
    m = modes(hughes, 8)
    x = np.linspace(1e-4, hughes.length, 4001)
    phi = m.shape(x)
    for i in range(1, 9):
        assert np.count_nonzero(np.diff(np.signbit(phi[i]))) == i


# --- rigid mode, normalisations, signs ------------------------------------------------------

def test_rigid_mode(hughes):
    """Mode 0: kL = 0, ω = 0, φ_0 = x/√(L³/3 + I_h/ρ), φ_0'' = 0, b_0 = 1/√(ρJ)."""
    m = modes(hughes, 4)
    p = hughes
    assert m.kl[0] == 0.0 and m.freq_hz[0] == 0.0
    x = np.linspace(0, p.length, 11)
    scale = 1 / math.sqrt(p.length**3 / 3 + p.hub_inertia / p.mass_per_length)
    np.testing.assert_allclose(m.shape(x)[0], scale * x, rtol=1e-14, atol=0)
    np.testing.assert_allclose(m.shape(x, derivative=1)[0], scale, rtol=1e-14)
    assert np.all(m.shape(x, derivative=2)[0] == 0) and np.all(m.shape(x, derivative=3)[0] == 0)
    assert m.input_gain[0] == pytest.approx(1 / math.sqrt(p.mass_per_length * p.total_inertia),
                                            rel=1e-13)
    # rigid-body hub-angle response to torque: φ_0'(0)·b_0 = 1/J
    assert m.slope_at_hub()[0] * m.input_gain[0] == pytest.approx(1 / p.total_inertia, rel=1e-13)


def test_positive_hub_slope_and_input_gain(hughes):
    """Sign convention: φ_i'(0) > 0, so every b_i > 0 (Table 3.1 prints them positive)."""
    m = modes(hughes, 20)
    assert np.all(m.slope_at_hub() > 0) and np.all(m.input_gain > 0)


def test_unit_tip_magnitude_and_modal_mass(hughes):
    """unit_tip scales the same shapes to |φ_i(L)| = 1; modal_mass is then ⟨φ_i, φ_i⟩_w."""
    a = modes(hughes, 8)
    t = modes(hughes, 8, normalisation="unit_tip")
    tip_a = a.shape([hughes.length])[:, 0]
    np.testing.assert_allclose(np.abs(t.shape([hughes.length])[:, 0]), 1.0, rtol=1e-13)
    np.testing.assert_allclose(t.modal_mass, 1.0 / tip_a**2, rtol=1e-12)
    np.testing.assert_allclose(np.diag(t.gram()), t.modal_mass, rtol=1e-12)
    np.testing.assert_allclose(t.freq_hz, a.freq_hz, rtol=0)


def test_unit_tip_gives_unit_tip_displacement(hughes):
    """unit_tip: φ_i(L) = +1 for every mode, as beam.NORMALISATIONS documents."""
    t = modes(hughes, 8, normalisation="unit_tip")
    np.testing.assert_allclose(t.shape([hughes.length])[:, 0], 1.0, rtol=1e-13)


# --- bad inputs -----------------------------------------------------------------------------

@pytest.mark.parametrize("n", [0, -3, 2.5, True, "5"])
def test_bad_number_of_modes(hughes, n):
    """modes(p, n) with n not a whole number ≥ 1 raises ValueError naming n."""
    with pytest.raises(ValueError, match=rf"n = {re.escape(repr(n))}"):
        modes(hughes, n)


def test_bad_params_and_normalisation(hughes):
    """modes() needs a Testbed and a known normalisation."""
    with pytest.raises(TypeError, match="Testbed"):
        modes({"length": 1.0}, 3)
    with pytest.raises(ValueError, match="unit_mass"):
        modes(hughes, 3, normalisation="unit_mass")


def test_shape_rejects_points_off_the_beam_and_bad_derivative(hughes):
    """shape() refuses x outside [0, L] or NaN, and derivatives other than 0–3."""
    m = modes(hughes, 3)
    for x in (-1e-3, 1.2, math.nan):
        with pytest.raises(ValueError, match="outside the beam"):
            m.shape([x])
    with pytest.raises(ValueError, match="derivative"):
        m.shape([0.5], derivative=4)


def test_sweep_rejects_bad_hub_inertia(hughes):
    """hub_inertia_sweep needs finite, non-negative hub inertias."""
    for bad in ([-1.0], [math.inf], []):
        with pytest.raises(ValueError, match="hub_inertia"):
            hub_inertia_sweep(hughes, bad)
