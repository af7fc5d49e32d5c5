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


# --- the one root-locus type -------------------------------------------------------------------

def _second_order_locus(gains):
    """1 + k/(s(s+2)) = 0: s = −1 ± sqrt(1 − k), the closed form of every row."""
    k = np.asarray(gains, dtype=float)
    root = np.sqrt((1 - k).astype(complex))
    return np.column_stack([-1 + root, -1 - root])


def test_root_locus_reads_its_parameter_along_and_info_by_name():
    k = np.linspace(0.0, 4.0, 9)
    poles = _second_order_locus(k)
    rl = linsys.RootLocus(k, poles, poles[0], parameter_name="k",
                          along={"k_db": 20 * np.log10(k + 1)}, info={"plant": "1/s(s+2)"})
    assert rl.gains is rl.parameter and rl.k is rl.parameter
    np.testing.assert_allclose(rl.k_db, 20 * np.log10(k + 1), rtol=1e-15)
    assert rl.plant == "1/s(s+2)" and rl.parameter_unit == ""
    np.testing.assert_allclose(rl.poles[2], [-1, -1], atol=1e-12)      # k = 1: double pole
    with pytest.raises(ValueError):
        rl.poles[0, 0] = 0.0                                            # read-only
    with pytest.raises(AttributeError, match="no 'zeta_r'"):
        rl.zeta_r
    with pytest.raises(ValueError, match="branch_mode"):
        rl.branches(0)


def test_root_locus_along_omega_r_has_no_loop_gain():
    w = np.array([1.0, 2.0])
    rl = linsys.RootLocus(w, np.ones((2, 2)), np.zeros(2), parameter_name="omega_r_rad_s",
                          parameter_unit="rad/s", branch_mode=(0, 1))
    assert rl.omega_r_rad_s is rl.parameter and rl.n_flex == 1
    assert list(rl.branches(1)) == [1]
    with pytest.raises(AttributeError):
        rl.gains


@pytest.mark.parametrize("kwargs, match", [
    ({"poles": np.ones((3, 2))}, "one row per parameter"),
    ({"open_loop_poles": np.zeros(3)}, "one pole per branch"),
    ({"parameter": [0.0, np.inf]}, "finite"),
    ({"parameter_name": "poles"}, "identifier other than"),
    ({"parameter_name": "gains"}, "identifier other than"),
    ({"along": {"k": [1.0, 2.0]}}, "used once"),
    ({"along": {"x": [1.0]}}, r"along\['x'\]"),
    ({"branch_mode": (0,)}, "branch_mode has 1"),
    ({"modes": np.zeros((2, 3))}, "modes has shape"),
])
def test_root_locus_rejects_inconsistent_parts(kwargs, match):
    args = {"parameter": [0.0, 1.0], "poles": np.ones((2, 2)), "open_loop_poles": np.zeros(2)}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        linsys.RootLocus(**args)


def test_root_locus_pickles():
    import pickle
    k = np.linspace(0.0, 2.0, 3)
    rl = linsys.RootLocus(k, _second_order_locus(k), _second_order_locus(k)[0],
                          info={"zeta_r": 1.0})
    back = pickle.loads(pickle.dumps(rl))
    np.testing.assert_array_equal(back.poles, rl.poles)
    assert back.zeta_r == 1.0 and back.gains[-1] == 2.0


def test_phase_compensation_root_locus_is_the_same_type_with_its_open_loop_poles():
    """pc.root_locus of 1/(s(s+2)) gives the closed form; the open-loop poles 0, −2 are in
    the order of the branches even when the gains start above 0; an improper loop's extra
    branch comes in from infinity."""
    import control as ct
    from beamlab import phase_compensation as pc
    k = np.linspace(0.5, 4.0, 8)
    rl = pc.root_locus(ct.tf([1.0], [1.0, 2.0, 0.0]), k)
    assert isinstance(rl, linsys.RootLocus) and rl.parameter_name == "k"
    np.testing.assert_array_equal(rl.gains, k)
    np.testing.assert_allclose(np.sort_complex(rl.poles), np.sort_complex(_second_order_locus(k)),
                               atol=1e-9)
    ol = rl.open_loop_poles
    assert np.allclose(np.sort(ol.real), [-2.0, 0.0]) and np.allclose(ol.imag, 0.0)
    assert np.all(np.abs(rl.poles[0] - ol) < np.abs(rl.poles[0] - ol[::-1]))
    improper = pc.root_locus(ct.tf([1.0, 3.0, 0.0], [1.0, 1.0]), [0.1, 0.2])
    assert np.isinf(improper.open_loop_poles).sum() == 1
    np.testing.assert_allclose(improper.open_loop_poles[np.isfinite(improper.open_loop_poles)],
                               [-1.0])
