"""Tests of beamlab.observers (thesis §4.6, eqs 4.44–4.76)."""
import control as ct
import numpy as np
import pytest
from scipy.linalg import expm

import beamlab
from beamlab.observers import pole_pairs
from beamlab import observers as ob
from beamlab import plant, split_modes
from beamlab.pd import pd_closed_loop, table4_1_gains
from beamlab.spr import coupled_spr, feedback_gains, table4_3_weights

K1, K2 = 3, 2
SENSORS = ("hub_angle", "gauge0")      # the thesis's sensors, AD units


def _pairs(omega_rad_s, zeta):
    return pole_pairs(omega_rad_s, zeta)


def _sensor_model(sys):
    idx = [list(sys.output_labels).index(s) for s in SENSORS]
    return ct.ss(sys.A, sys.B, np.asarray(sys.C)[idx], np.zeros((len(idx), 1)),
                 states=sys.state_labels, inputs=sys.input_labels, outputs=list(SENSORS))


@pytest.fixture(scope="module")
def setup():
    p = beamlab.testbed("hughes1992")
    full = plant(p, K1 + K2, units="ad", normalisation="hub_angle")
    modelled = split_modes(full, K1).modelled
    design = _sensor_model(modelled)
    kp, kd = table4_1_gains()
    K = feedback_gains(modelled, kp, kd)
    c_spr = coupled_spr(pd_closed_loop(modelled, kp, kd), table4_3_weights("coupled", K1)).C
    flex = 2 * np.pi * np.asarray(p.measured_freq_hz[:K1])
    return dict(p=p, full=full, modelled=modelled, design=design, K=K, C_spr=c_spr,
                poles_full=_pairs(np.r_[2 * np.pi * 2.0, 1.5 * flex], 0.7),
                poles_ro=_pairs(1.5 * flex, 0.7))


@pytest.fixture(scope="module")
def observers(setup):
    d = setup["design"]
    return {"place": ob.place_observer(d, setup["poles_full"]),
            "lqe": ob.lqe_observer(d, 1.0, 1e-4),
            "reduced": ob.reduced_order_observer(d, setup["poles_ro"])}


def _same_poles(got, want, rtol=1e-7):
    got, want = np.sort_complex(np.asarray(got)), np.sort_complex(np.asarray(want, complex))
    assert got.shape == want.shape
    assert np.all(np.abs(got - want) <= rtol * np.abs(want))


def test_place_poles_are_where_asked(setup, observers):
    o = observers["place"]
    d = setup["design"]
    _same_poles(np.linalg.eigvals(d.A - o.L @ d.C), setup["poles_full"])
    _same_poles(o.poles, setup["poles_full"])
    _same_poles(np.linalg.eigvals(o.sys.A), setup["poles_full"])
    assert list(o.sys.input_labels) == ["command", *SENSORS]
    assert o.sys.output_labels[0] == "q0_hat"


def test_lqe_is_stable_and_matches_control_lqe(setup, observers):
    o = observers["lqe"]
    d = setup["design"]
    L, _, _ = ct.lqe(d.A, d.B, d.C, np.eye(1), 1e-4 * np.eye(2))
    assert np.allclose(o.L, L)
    _same_poles(np.linalg.eigvals(d.A - o.L @ d.C), o.poles)
    assert np.all(o.poles.real < 0)


def test_reduced_order_poles_and_sylvester(setup, observers):
    o = observers["reduced"]
    d = setup["design"]
    A, B, C = (np.asarray(m) for m in (d.A, d.B, d.C))
    _same_poles(np.linalg.eigvals(o.A_ro), setup["poles_ro"])
    scale = np.linalg.norm(o.G @ C)
    assert np.linalg.norm(o.T @ A - o.A_ro @ o.T - o.G @ C) <= 1e-9 * scale   # eq. 4.69
    assert np.allclose(o.E, o.T @ B)                                          # eq. 4.70
    assert np.allclose(o.M @ np.vstack([C, o.T]), np.eye(A.shape[0]), atol=1e-8)


def test_reduced_order_reconstructs_state(setup, observers):
    """Simulate the design model driven by a sinusoid with the observer: x̂ − x → 0."""
    o = observers["reduced"]
    d = setup["design"]
    A, B, C = (np.asarray(m) for m in (d.A, d.B, d.C))
    n, nz = A.shape[0], o.A_ro.shape[0]
    # Augment with a 3 Hz oscillator as the input u so that the system is autonomous.
    w = 2 * np.pi * 3.0
    osc = np.array([[0.0, w], [-w, 0.0]])
    big = np.zeros((n + nz + 2, n + nz + 2))
    big[:n, :n] = A
    big[:n, n + nz:] = B @ np.array([[1.0, 0.0]])
    big[n:n + nz, :n] = o.G @ C
    big[n:n + nz, n:n + nz] = o.A_ro
    big[n:n + nz, n + nz:] = o.E @ np.array([[1.0, 0.0]])
    big[n + nz:, n + nz:] = osc
    rng = np.random.default_rng(0)
    s0 = np.concatenate([rng.normal(size=n), np.zeros(nz), [100.0, 0.0]])
    for t in (0.5, 2.0):
        s = expm(big * t) @ s0
        x, z = s[:n], s[n:n + nz]
        x_hat = o.M @ np.concatenate([C @ x, z])                               # eq. 4.68
        # error dynamics: z − Tx = exp(A_ro t)(z0 − T x0)
        eps = expm(o.A_ro * t) @ (s0[n:n + nz] - o.T @ s0[:n])
        assert np.allclose(x_hat - x, o.M[:, 2:] @ eps, atol=1e-8 * np.linalg.norm(x))
    # after 2 s (slowest observer pole ≈ −18.7 rad/s) the error is negligible
    assert np.linalg.norm(x_hat - x) < 1e-9 * np.linalg.norm(x)


@pytest.mark.parametrize("kind", ["place", "lqe", "reduced"])
def test_no_unmodelled_modes_gives_ideal(setup, observers, kind):
    p0 = plant(setup["p"], K1, units="ad", normalisation="hub_angle")
    w = 2 * np.pi * np.logspace(-1, 3, 200)
    r = ob.synthesized_output_tf(p0, K1, observers[kind], setup["K"], setup["C_spr"], w)
    assert np.max(np.abs(r.actual / r.ideal - 1)) < 1e-8
    ideal = ct.frequency_response(
        ct.ss(p0.A - p0.B @ setup["K"][None, :], p0.B, setup["C_spr"][None, :], 0), w).complex
    assert np.allclose(r.ideal, np.ravel(ideal))                               # eq. 4.53


def test_unmodelled_modes_distort_and_merit(setup, observers):
    w = 2 * np.pi * np.logspace(-1, 3, 400)
    res = {k: ob.synthesized_output_tf(setup["full"], K1, o, setup["K"], setup["C_spr"], w)
           for k, o in observers.items()}
    for k, r in res.items():
        assert r.closed_loop.nstates == setup["full"].nstates + observers[k].sys.nstates
        assert np.allclose(np.sort_complex(r.closed_loop_poles),
                           np.sort_complex(np.linalg.eigvals(r.closed_loop.A)))
        assert r.figure_of_merit == pytest.approx(np.min(r.actual.real))
        assert r.figure_of_merit_normalised == pytest.approx(
            r.figure_of_merit / np.max(np.abs(r.ideal)))
    dist = {k: ob.max_relative_distortion(r, 0.5, 20.0) for k, r in res.items()}
    assert all(v > 1e-3 for v in dist.values())      # the k2 modes do show in 0.5–20 Hz


def test_bad_poles(setup):
    d = setup["design"]
    good = setup["poles_full"]
    with pytest.raises(ValueError, match="exactly 8"):
        ob.place_observer(d, good[:-2])
    with pytest.raises(ValueError, match=r"pole 1 rad/s is not in the open left"):
        ob.place_observer(d, good[:-1] + [1.0])
    with pytest.raises(ValueError, match="no matching conjugate"):
        ob.place_observer(d, good[:-1] + [complex(-5, 3)])
    with pytest.raises(ValueError, match="repeated 3 times.*rank"):
        ob.place_observer(d, good[:-6] + [-5.0, -5.0, -5.0, -6.0, -7.0, -8.0])
    with pytest.raises(ValueError, match="exactly 6"):
        ob.reduced_order_observer(d, good)
    with pytest.raises(ValueError, match="not in the open left"):
        ob.reduced_order_observer(d, setup["poles_ro"][:-1] + [0.0])
    with pytest.raises(ValueError, match="repeated 3 times"):
        ob.reduced_order_observer(d, setup["poles_ro"][:-4] + [-7.0] * 3 + [-8.0])
    # a pole repeated rank(C) = 2 times is allowed and lands
    o = ob.reduced_order_observer(d, setup["poles_ro"][:-2] + [-7.0, -7.0])
    _same_poles(o.poles, setup["poles_ro"][:-2] + [-7.0, -7.0])
    o = ob.place_observer(d, good[:-2] + [-9.0, -9.0])
    _same_poles(o.poles, good[:-2] + [-9.0, -9.0], rtol=1e-5)


def test_bad_noise(setup):
    d = setup["design"]
    with pytest.raises(ValueError, match="process_noise"):
        ob.lqe_observer(d, 0.0, 1e-4)
    with pytest.raises(ValueError, match=r"sensor_noise\[1\].*gauge0"):
        ob.lqe_observer(d, 1.0, [1e-4, -1.0])
    with pytest.raises(ValueError, match="2 sensor outputs"):
        ob.lqe_observer(d, 1.0, [1e-4, 1e-4, 1e-4])


def test_bad_interconnection_inputs(setup, observers):
    w = [1.0, 10.0]
    with pytest.raises(ValueError, match="k1 = 2"):
        ob.synthesized_output_tf(setup["full"], 2, observers["place"], setup["K"],
                                 setup["C_spr"], w)
    with pytest.raises(ValueError, match="K_pd has 3"):
        ob.synthesized_output_tf(setup["full"], K1, observers["place"], [1, 2, 3],
                                 setup["C_spr"], w)


def test_separation_principle_without_unmodelled_modes(setup, observers):
    """k2 = 0: closed-loop poles = eig(A_1pd) ∪ observer poles."""
    p0 = plant(setup["p"], K1, units="ad", normalisation="hub_angle")
    a1pd = np.linalg.eigvals(p0.A - p0.B @ setup["K"][None, :])
    for o in observers.values():
        r = ob.synthesized_output_tf(p0, K1, o, setup["K"], setup["C_spr"], [1.0])
        _same_poles(r.closed_loop_poles, np.concatenate([a1pd, o.poles]), rtol=1e-6)
        assert r.stable


def test_spillover_can_destabilise(setup):
    """With the k2 = 2 unmodelled modes the reduced-order observer at 1.5× the design modes'
    frequencies destabilises the PD loop (observer spillover); at 0.5× it does not."""
    flex = 2 * np.pi * np.asarray(setup["p"].measured_freq_hz[:K1])
    w = [1.0, 10.0]
    fast = ob.reduced_order_observer(setup["design"], _pairs(1.5 * flex, 0.7))
    slow = ob.reduced_order_observer(setup["design"], _pairs(0.5 * flex, 0.7))
    args = (setup["K"], setup["C_spr"], w)
    assert not ob.synthesized_output_tf(setup["full"], K1, fast, *args).stable
    assert ob.synthesized_output_tf(setup["full"], K1, slow, *args).stable
