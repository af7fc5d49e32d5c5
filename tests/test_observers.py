"""Tests of beamlab.observers (thesis §4.6, eqs 4.44–4.76)."""
import warnings

import control as ct
import numpy as np
import pytest
from scipy.linalg import expm

import beamlab
from beamlab import thesis
from beamlab.observers import pole_pairs
from beamlab import observers as ob
from beamlab import plant, split_modes
from beamlab.pd import pd_closed_loop
from beamlab.spr import coupled_spr, feedback_gains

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
    kp, kd = thesis.table4_1_gains()
    K = feedback_gains(modelled, kp, kd)
    c_spr = coupled_spr(pd_closed_loop(modelled, kp, kd),
                        thesis.spr_weights("coupled", n_flex=K1)).C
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


# --- the thesis's observer problem and the scan over its unprinted choices (issue 10) ------

def test_explorer_placement_agrees_with_the_accurate_one():
    """The explorer's 3-sweep YT placement and the accurate 30-sweep one place the same poles;
    over the ledger's grid they give the same stability and zero counts, zeta_4 to 1e-3 and
    the distortion to 1e-4 wherever it is below 100 % (to 5 % where it is 400-1000 %, at
    0.38-0.48x), so the slider's setting changes no verdict of chapter 7 or the ledger."""
    p = beamlab.testbed("hughes1992")
    for x in thesis.SCAN_SPEEDS:
        fast = thesis.evaluate_design(p, "place", x, place_maxiter=thesis.FAST_PLACE_MAXITER)
        accurate = thesis.evaluate_design(p, "place", x)
        assert fast.stable == accurate.stable and fast.spr_loop_stable == accurate.spr_loop_stable
        rel = 1e-4 if accurate.distortion < 1.0 else 5e-2
        assert fast.distortion == pytest.approx(accurate.distortion, rel=rel)
        assert fast.spr_mode("damping", 4) == pytest.approx(accurate.spr_mode("damping", 4),
                                                            rel=1e-3)
        assert fast.rhp_zeros_coupled == accurate.rhp_zeros_coupled
        assert fast.rhp_zeros_decoupled == accurate.rhp_zeros_decoupled


def _design(kind, x, dist, fom=-0.1, stable=True):
    return thesis.ObserverDesign(kind, x, stable, dist, fom, 0, 0, True, ((4, 35.4),),
                             ((4, 0.003),))


def test_rank_range_and_order_fraction_arithmetic():
    """Ranks over independent choices: reduced {1, 5}, place {2, 3}, lqe {4}: reduced can be
    1st or 3rd, place 1st-2nd, lqe 2nd-3rd; the thesis's order (reduced < place < lqe) holds
    for the triples with reduced = 1: 2 of 4."""
    designs = (_design("reduced", 0.3, 1.0), _design("reduced", 0.5, 5.0),
               _design("place", 1.0, 2.0), _design("place", 2.0, 3.0),
               _design("lqe", 1.0, 4.0), _design("lqe", 2.0, 0.5, stable=False))
    scan = thesis.ObserverScan(designs, (), 2, (0.3, 0.5, 1.0, 2.0), (1.0, 2.0))
    assert scan.rank_range("reduced") == (1, 3)
    assert scan.rank_range("place") == (1, 2)
    assert scan.rank_range("lqe") == (2, 3)
    assert scan.order_fraction() == pytest.approx(0.5)
    assert scan.best("place").setting == 1.0
    assert scan.settings_text("reduced", designs) == "0.3-0.5x"
    assert scan.settings_text("place", designs[3:4]) == "2x"
    with pytest.raises(ValueError, match="kind"):
        scan.of_kind("kalman")


def _rhp_zeros_from_the_numerator(sys):
    """Independent count: roots of the transfer function's numerator (control.ss2tf)."""
    num = np.trim_zeros(np.ravel(ct.ss2tf(sys).num[0][0]), "f")
    z = np.roots(num / num[0])
    return int(np.sum(z.real > 1e-6 * np.maximum(1.0, np.abs(z))))


@pytest.mark.parametrize("kind,speed,spr", [("reduced", 0.3, "coupled"),
                                            ("place", 3.0, "decoupled"),
                                            ("reduced", 0.5, "decoupled")])
def test_stable_loops_can_have_right_half_plane_zeros(kind, speed, spr):
    """A right-half-plane zero of r -> ŷ_spr does not need an unstable loop: a slow reduced-
    order observer gives the coupled row two, a fast pole placement the decoupled row two,
    in stable loops; the stated reduced-order 0.5x gives the decoupled row none."""
    p = beamlab.testbed("hughes1992")
    s = thesis.design_setup(p, 2, spr=spr)
    o = thesis.thesis_observer(p, kind, speed=speed)
    loop = ob.observer_closed_loop(s["full"], 3, o, s["K"], s["C_spr"])
    assert np.all(np.linalg.eigvals(np.asarray(loop.A)).real < 0)
    n = ob.rhp_zero_count(loop)
    assert n == _rhp_zeros_from_the_numerator(loop)
    assert n == (0 if (kind, speed) == ("reduced", 0.5) else 2)
    assert thesis.evaluate_design(p, kind, speed).rhp_zeros(spr) == n


def test_sec5_2_rows_are_undetermined_over_the_scan():
    """The five rows of §5.2 are undetermined; their ranges are the scan's, computed, and the
    decoupled row's printed zero lies outside every stable reduced-order design's count."""
    from beamlab.ledger import observers as observer_rows
    p = beamlab.testbed("hughes1992")
    scan = thesis.ledger_scan(p)
    rows = {r.id: r for r in observer_rows.rows()}
    ranks = observer_rows.stated_ranks(p)
    for kind in ob.OBSERVER_KINDS:
        r = rows[f"hughes1992.sec5_2.distortion_rank.{kind}"]
        assert r.kind == "undetermined" and r.as_expected
        assert r.range_computed == tuple(float(v) for v in scan.rank_range(kind))
        assert r.computed == ranks[kind]
        assert "over all stable designs pole placement" not in r.note
    for spr in ("coupled", "decoupled"):
        r = rows[f"hughes1992.sec5_2.rhp_zeros.{spr}"]
        assert r.kind == "undetermined" and r.as_expected
        assert r.range_computed == tuple(float(v) for v in scan.rhp_zero_range(spr, ("reduced",)))
        assert "only with an unstable" not in r.note
    assert rows["hughes1992.sec5_2.rhp_zeros.decoupled"].range_computed == (0.0, 0.0)
    assert not rows["hughes1992.sec5_2.rhp_zeros.decoupled"].ok
    assert rows["hughes1992.sec5_2.rhp_zeros.coupled"].ok
    # the stated designs' distortions, ranked as the thesis ranks them
    d = thesis.stated_designs(p)
    assert d["reduced"].distortion < d["place"].distortion < d["lqe"].distortion
    # by the figure of merit of eq. 4.66 the stated LQE beats the stated pole placement
    assert observer_rows.stated_ranks(p, by="figure_of_merit") == {"reduced": 1, "lqe": 2,
                                                                   "place": 3}
    with pytest.raises(ValueError, match="by"):
        observer_rows.stated_ranks(p, by="merit")


def test_scan_refuses_a_bad_grid():
    p = beamlab.testbed("hughes1992")
    with pytest.raises(ValueError, match="speeds"):
        thesis.observer_scan(p, speeds=[])
    with pytest.raises(ValueError, match="noise_ratios"):
        thesis.observer_scan(p, noise_ratios=[1.0, -1.0])
    with pytest.raises(ValueError, match="speed"):
        thesis.thesis_observer(p, "place", speed=0.0)
    with pytest.raises(ValueError, match="noise_ratio"):
        thesis.thesis_observer(p, "lqe", noise_ratio=-1.0)
    with pytest.raises(ValueError, match="place_maxiter"):
        thesis.thesis_observer(p, "place", place_maxiter=0)
    with pytest.raises(ValueError, match="kind"):
        thesis.thesis_observer(p, "kalman")


# --- no hidden state: the accurate placement by default, nothing cached handed out mutable ----

def test_the_accurate_placement_is_the_default_everywhere():
    """thesis_observer, observer_view_data and evaluate_design place with the core's default
    (scipy's 30 YT sweeps, as control.place); the explorer's 3 sweeps only when asked for."""
    p = beamlab.testbed("hughes1992")
    s = thesis.design_setup(p, 0)
    poles = pole_pairs(np.r_[2.0 * 2 * np.pi * thesis.RIGID_REFERENCE_HZ,
                             2.0 * s["flex_rad_s"]], thesis.OBSERVER_ZETA)
    accurate = ob.place_observer(s["design"], poles)
    fast = ob.place_observer(s["design"], poles, maxiter=thesis.FAST_PLACE_MAXITER)
    assert ob.PLACE_MAXITER == 30
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Convergence was not reached")
        L_ct = np.asarray(ct.place(np.asarray(s["design"].A).T, np.asarray(s["design"].C).T,
                                   poles)).T
    assert np.array_equal(accurate.L, L_ct)                 # the same computation as control's
    assert not np.array_equal(accurate.L, fast.L)           # same poles, another L
    _same_poles(fast.poles, poles, rtol=1e-6)
    assert np.array_equal(thesis.thesis_observer(p, "place", speed=2.0).L, accurate.L)
    view = thesis.observer_view_data(p, "place", speed=2.0)
    asked = thesis.observer_view_data(p, "place", speed=2.0, place_maxiter=ob.PLACE_MAXITER)
    quick = thesis.observer_view_data(p, "place", speed=2.0,
                                      place_maxiter=thesis.FAST_PLACE_MAXITER)
    assert view.distortion == asked.distortion != quick.distortion
    assert quick.distortion == pytest.approx(view.distortion, rel=1e-4)
    with pytest.raises(ValueError, match="maxiter"):
        ob.place_observer(s["design"], poles, maxiter=0)


def test_options_are_keyword_only():
    p = beamlab.testbed("hughes1992")
    with pytest.raises(TypeError):
        thesis.observer_view_data(p, "place", 1.5)
    with pytest.raises(TypeError):
        thesis.thesis_observer(p, "reduced", 0.5)
    with pytest.raises(TypeError):
        thesis.design_setup(p, 2, "coupled")


def test_design_setup_hands_out_no_mutable_cached_state():
    """Changing what one call handed out changes nothing for the next call."""
    p = beamlab.testbed("hughes1992")
    s = thesis.design_setup(p, 2)
    A0 = np.array(s["full"].A)
    for name in ("K", "C_spr", "flex_rad_s"):
        with pytest.raises(ValueError, match="read-only"):
            s[name][0] = 0.0
    with pytest.raises(TypeError):
        s["full"] = None
    s["full"].A[0, 1] = 123.0           # a copy: the caller may do what it likes with it
    s["design"].C[0, 0] = 0.0
    again = thesis.design_setup(p, 2)
    assert again["full"] is not s["full"] and again["design"] is not s["design"]
    assert np.array_equal(again["full"].A, A0) and again["design"].C[0, 0] != 0.0
    o = thesis.thesis_observer(p, "place", speed=1.5)
    o.sys.A[0, 0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        o.L[0, 0] = 0.0
    assert thesis.thesis_observer(p, "place", speed=1.5).sys.A[0, 0] != 0.0
    assert not thesis.FREQ_HZ.flags.writeable and not thesis.SCAN_SPEEDS.flags.writeable
    with pytest.raises(ValueError, match="spr"):
        thesis.design_setup(p, 2, spr="diagonal")


def test_ideal_output_system_is_eq_4_53():
    """C_spr (sI − A_1 + B_1 K)⁻¹ B_1 at one frequency, by a direct solve."""
    p = beamlab.testbed("hughes1992")
    s = thesis.design_setup(p, 0)
    d = s["design"]
    A, B = np.asarray(d.A), np.asarray(d.B)
    sys = ob.ideal_output_system(A, B, s["K"], s["C_spr"])
    w = 2 * np.pi * 3.0
    direct = s["C_spr"] @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A + B @ s["K"][None, :],
                                          B[:, 0])
    assert complex(np.ravel(ct.frequency_response(sys, [w]).complex)[0]) == pytest.approx(
        direct, rel=1e-10)
    with pytest.raises(ValueError, match="K_pd has 3"):
        ob.ideal_output_system(A, B, [1.0, 2.0, 3.0], s["C_spr"])


def test_scan_series_and_where_the_thesis_order_holds():
    """The arrays of ScanSeries are the designs' numbers at their grid points (NaN where none
    was built); order_holds is the comparison it names, point by point."""
    p = beamlab.testbed("hughes1992")
    scan = thesis.ledger_scan(p)
    stated = thesis.stated_designs(p)
    for kind in ob.OBSERVER_KINDS:
        sr = scan.series(kind)
        grid = scan.noise_ratios if kind == "lqe" else scan.speeds
        assert np.array_equal(sr.setting, grid) and not sr.distortion.flags.writeable
        by_setting = {d.setting: d for d in scan.designs if d.kind == kind}
        for i, x in enumerate(grid):
            d = by_setting.get(x)
            assert sr.built[i] == (d is not None)
            if d is None:
                assert np.isnan(sr.distortion[i]) and not sr.stable[i]
                continue
            assert sr.distortion[i] == d.distortion and sr.stable[i] == d.stable
            assert sr.rhp_zeros_decoupled[i] == d.rhp_zeros_decoupled
            z4 = sr.spr_damping[4][i]
            assert (z4 == d.spr_mode("damping", 4)) if d.spr_loop_stable else np.isnan(z4)
        assert np.array_equal(sr.fig5_8_pattern, (sr.rhp_zeros_decoupled > 0)
                              & (sr.rhp_zeros_coupled == 0))
    place, reduced, lqe = (scan.series(k) for k in ("place", "reduced", "lqe"))
    holds = scan.order_holds("place", stated)
    assert np.array_equal(holds, scan.order_holds("reduced", stated))
    assert np.array_equal(holds, place.stable & reduced.stable
                          & (reduced.distortion < place.distortion))
    assert holds.any() and not holds.all()
    worst = max(stated["place"].distortion, stated["reduced"].distortion)
    assert np.array_equal(scan.order_holds("lqe", stated),
                          lqe.stable & (lqe.distortion > worst))
    with pytest.raises(ValueError, match="kind"):
        scan.series("kalman")
