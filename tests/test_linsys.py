"""beamlab.linsys: the shared linear-systems numerics against closed forms."""
import numpy as np
import pytest
import scipy.linalg as sla

from beamlab import linsys


def _oscillator(omega=3.0, zeta=0.1):
    return np.array([[0.0, 1.0], [-omega**2, -2 * zeta * omega]])


def test_zoh_of_a_double_integrator_is_the_closed_form():
    """ẍ = u held over T: Φ = [[1, T], [0, 1]], Γ = [T²/2, T]."""
    T = 0.01
    Phi, Gam = linsys.zoh([[0.0, 1.0], [0.0, 0.0]], [0.0, 1.0], T)
    np.testing.assert_allclose(Phi, [[1.0, T], [0.0, 1.0]], rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(Gam[:, 0], [T**2 / 2, T], rtol=1e-12)


def test_zoh_of_a_first_order_lag_is_the_closed_form():
    """ẋ = −a x + b u: Φ = e^{−aT}, Γ = b(1 − e^{−aT})/a."""
    a, b, T = 7.0, 2.0, 0.05
    Phi, Gam = linsys.zoh([[-a]], [[b]], T)
    assert Phi[0, 0] == pytest.approx(np.exp(-a * T), rel=1e-13)
    assert Gam[0, 0] == pytest.approx(b * (1 - np.exp(-a * T)) / a, rel=1e-12)


def test_zoh_is_control_c2d_and_the_augmented_expm():
    """control.c2d(method="zoh") gives the augmented-expm matrices the four former copies
    computed, to 1e-12 (so python-control does the job)."""
    rng = np.random.default_rng(11)
    A, B, T = rng.normal(size=(8, 8)), rng.normal(size=(8, 3)), 2e-3
    M = np.zeros((11, 11))
    M[:8, :8], M[:8, 8:] = A * T, B * T
    E = sla.expm(M)
    Phi, Gam = linsys.zoh(A, B, T)
    np.testing.assert_allclose(Phi, E[:8, :8], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(Gam, E[:8, 8:], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("dt", [0.0, -1e-3, np.nan, np.inf])
def test_zoh_rejects_a_bad_step(dt):
    with pytest.raises(ValueError, match=r"dt_s = .* s: must be positive"):
        linsys.zoh([[0.0]], [1.0], dt)


def test_zoh_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match="B has shape"):
        linsys.zoh(np.eye(3), np.ones(2), 0.1)
    with pytest.raises(ValueError, match="square"):
        linsys.zoh(np.ones((2, 3)), np.ones(2), 0.1)


def test_modal_frequency_response_of_an_oscillator():
    """1/(ω_n² − ω² + 2jζω_nω) for ẍ + 2ζω_n ẋ + ω_n² x = u."""
    wn, z = 3.0, 0.1
    w = np.linspace(0.1, 10, 50)
    H = linsys.modal_frequency_response(_oscillator(wn, z), [0.0, 1.0], [1.0, 0.0], w)
    np.testing.assert_allclose(H, 1 / (wn**2 - w**2 + 2j * z * wn * w), rtol=1e-10)


def test_modal_frequency_response_falls_back_on_a_defective_matrix():
    """A critically damped pair (a Jordan block): 1/(jω + 1)² by the fallback."""
    A = np.array([[0.0, 1.0], [-1.0, -2.0]])
    w = np.linspace(0.0, 5, 11)
    H = linsys.modal_frequency_response(A, [0.0, 1.0], [1.0, 0.0], w)
    np.testing.assert_allclose(H, 1 / (1j * w + 1) ** 2, rtol=1e-12)


@pytest.mark.parametrize("A", [_oscillator(3.0, 0.1), np.array([[0.0, 1.0], [-1.0, -2.0]])],
                         ids=["modal", "defective"])
def test_modal_step_response_of_a_second_order_system(A):
    """Step of ẍ + 2ζω_n ẋ + ω_n² x = u: the closed forms (underdamped, and critically
    damped 1 − (1 + t)e^{−t}, where V is singular and the ZOH fallback is taken)."""
    t = np.linspace(0.0, 4.0, 401)
    y = linsys.modal_step_response(A, [0.0, 1.0], [1.0, 0.0], t)
    wn2, two_zw = -A[1, 0], -A[1, 1]
    if np.isclose(two_zw**2, 4 * wn2):
        exact = 1 - (1 + t) * np.exp(-t)
    else:
        wn = np.sqrt(wn2)
        z = two_zw / (2 * wn)
        wd = wn * np.sqrt(1 - z**2)
        exact = (1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z * wn / wd * np.sin(wd * t))) / wn2
    np.testing.assert_allclose(y, exact, rtol=1e-9, atol=1e-12)


def test_modal_step_response_of_an_integrator_is_a_ramp():
    """ẋ = 2 (λ = 0): y = 2t."""
    t = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(linsys.modal_step_response([[0.0]], [2.0], [1.0], t), 2 * t,
                               rtol=1e-12)


def test_modal_step_response_rejects_a_non_uniform_grid():
    with pytest.raises(ValueError, match="uniformly spaced"):
        linsys.modal_step_response([[-1.0]], [1.0], [1.0], [0.0, 0.1, 0.3])
    with pytest.raises(ValueError, match="starting at 0 s"):
        linsys.modal_step_response([[-1.0]], [1.0], [1.0], [0.1, 0.2])


@pytest.mark.parametrize("Phi", [np.array([[0.9, 0.1], [-0.1, 0.9]]),
                                 np.array([[0.5, 1.0], [0.0, 0.5]])], ids=["modal", "defective"])
def test_discrete_forced_response_is_the_recursion(Phi):
    """y_{k+1} = C x_{k+1}, x_{k+1} = Φ x_k + Γ u_k, from rest (both paths)."""
    gam, C = np.array([0.3, -1.0]), np.array([[1.0, 0.0], [0.5, 2.0]])
    u = np.random.default_rng(3).normal(size=60)
    x, expected = np.zeros(2), np.zeros((60, 2))
    for k in range(59):
        x = Phi @ x + gam * u[k]
        expected[k + 1] = C @ x
    np.testing.assert_allclose(linsys.discrete_forced_response(Phi, gam, C, u), expected,
                               rtol=1e-9, atol=1e-12)


def test_discrete_forced_response_of_a_geometric_decay():
    """x_{k+1} = a x_k + u_k under a unit step: y_k = (1 − a^k)/(1 − a)."""
    a = 0.8
    y = linsys.discrete_forced_response([[a]], [1.0], [[1.0]], np.ones(20))[:, 0]
    k = np.arange(20)
    np.testing.assert_allclose(y, (1 - a**k) / (1 - a), rtol=1e-10, atol=1e-13)


def test_is_complex_uses_the_largest_eigenvalue_as_scale():
    ev = np.array([1000.0 + 5e-7j, -1.0 + 2e-6j, -3.0 + 4.0j, -3.0 - 4.0j, 0.0])
    # tolerance 1e-9 * 1000 = 1e-6: 5e-7j is rounding, 2e-6j is not
    assert linsys.pole_tolerance(ev) == pytest.approx(1e-6, rel=1e-12)
    assert linsys.is_complex(ev).tolist() == [False, True, True, True, False]
    assert linsys.pole_tolerance(np.array([0.1j])) == pytest.approx(1e-9, rel=1e-12)
    assert linsys.pole_tolerance(np.array([])) == pytest.approx(1e-9, rel=1e-12)
    with pytest.raises(ValueError, match="rtol"):
        linsys.is_complex(ev, rtol=0.0)


def test_track_branches_follows_two_crossing_lines():
    """Two branches s = ±k + j(1 − k) swapped in the input order stay continuous."""
    k = np.linspace(0, 1, 11)
    a, b = k + 1j * (1 - k), -k - 1j * (1 - k)
    rows = np.where((np.arange(11) % 2 == 0)[:, None], np.c_[a, b], np.c_[b, a])
    tracked = linsys.track_branches(rows, np.array([a[0], b[0]]))
    np.testing.assert_array_equal(tracked, np.c_[a, b])
    with pytest.raises(ValueError, match="need"):
        linsys.track_branches(rows, np.zeros(3))
