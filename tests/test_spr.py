"""The synthesized SPR second loop (beamlab.spr, thesis §4.5, eqs 4.30–4.43)."""
import numpy as np
import pytest

import beamlab
from beamlab import observers as ob
from beamlab import passivity, published, spr, thesis
from beamlab.ledger import spr as spr_rows
from beamlab.pd import pd_closed_loop
from beamlab.thesis import table4_1_gains

P = beamlab.testbed("hughes1992")
SYS_PD = thesis.thesis_pd_system(P)
N_D = 2 * (thesis.DESIGN_FLEX + 1)


def _random_weights(rng, n_modes):
    return spr.SPRWeights(tuple(10.0 ** rng.uniform(-3, 2, n_modes)))


# --- weights ------------------------------------------------------------------------------

def test_table4_3_weights_read_from_the_csv():
    """Relative weights are Table 4.3's; the absolute scale is the inferred α_0."""
    t = published.load("hughes1992_table4_3")
    a0 = thesis.alpha0_inferred()
    for design in spr.DESIGNS:
        w = thesis.spr_weights(design)
        printed = [t.value("design", design, f"alpha{i}") for i in range(4)]
        np.testing.assert_allclose(w.relative, printed)
        assert w.alpha[0] == pytest.approx(a0)
        np.testing.assert_allclose(w.L, np.diag(np.repeat(w.alpha, 2)))   # l_i = I₂ (4.35)


def test_extra_modes_get_the_smallest_printed_weight():
    """Modes beyond Table 4.3 get α_0 × its smallest relative weight (1), never zero."""
    for design in spr.DESIGNS:
        w = thesis.spr_weights(design, n_flex=5)
        rel = published.load("hughes1992_table4_3")
        smallest = min(rel.value("design", design, f"alpha{i}") for i in range(4))
        np.testing.assert_allclose(w.relative[4:], [smallest, smallest])
        assert np.linalg.eigvalsh(w.L).min() > 0
    assert thesis.spr_weights("coupled", n_flex=2).n_modes == 3


def test_weights_from_relative_extend_by_the_extra_mode_rule():
    """Slider weights for modes 0–3 on a 6-mode model get α_0 × 1 for modes 4–5; the core's
    from_relative asks for α_0 (no thesis default)."""
    w = thesis.weights_from_relative([1.0, 5.0, 7.0, 9.0], n_flex=5, alpha0=2.0)
    np.testing.assert_allclose(w.alpha, [2.0, 10.0, 14.0, 18.0, 2.0, 2.0], rtol=1e-15)
    assert "1, i.e. alpha_0" in thesis.EXTRA_MODE_RULE
    assert thesis.weights_from_relative([1.0, 5.0, 7.0, 9.0]).alpha[0] == pytest.approx(
        thesis.alpha0_inferred(), rel=1e-15)
    with pytest.raises(TypeError):
        spr.SPRWeights.from_relative([1.0, 2.0])
    with pytest.raises(ValueError, match="alpha0 = -1"):
        spr.SPRWeights.from_relative([1.0, 2.0], alpha0=-1.0)


def test_alpha0_cannot_be_applied_twice():
    """from_relative(rel, alpha0=a) already contains α_0: .scaled(a) on it is a clear error
    (it used to give α_0² silently); unit weights scale as before, and with_alpha0 sets the
    scale idempotently."""
    a0 = thesis.alpha0_inferred()
    w = spr.SPRWeights.from_relative([1.0, 20.0, 60.0, 80.0], alpha0=a0)
    assert w.alpha0 == pytest.approx(a0) and w.alpha[0] == pytest.approx(a0)
    with pytest.raises(ValueError, match="already contain alpha0 = 0.3349"):
        w.scaled(a0)
    with pytest.raises(ValueError, match="with_alpha0"):
        thesis.spr_weights("coupled").scaled(a0)
    unit = thesis.spr_weights("coupled", alpha0=1.0)
    np.testing.assert_allclose(unit.scaled(a0).alpha, thesis.spr_weights("coupled").alpha,
                               rtol=1e-15)
    with pytest.raises(ValueError, match="already contain"):
        unit.scaled(a0).scaled(a0)                 # the second application is refused too
    once = w.with_alpha0(0.5)
    np.testing.assert_allclose(once.alpha, [0.5, 10.0, 30.0, 40.0], rtol=1e-15)
    assert once.with_alpha0(0.5) == once and once.with_alpha0(0.5).alpha0 == 0.5
    np.testing.assert_allclose(w.with_alpha0(a0).alpha, w.alpha, rtol=1e-15)
    # weights given absolutely carry no α_0 and scale freely; equality ignores the record
    absolute = spr.SPRWeights(w.alpha)
    assert absolute.alpha0 is None and absolute == w
    np.testing.assert_allclose(absolute.scaled(2.0).alpha, 2 * np.asarray(w.alpha))
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="factor"):
            unit.scaled(bad)
        with pytest.raises(ValueError, match="alpha0"):
            w.with_alpha0(bad)
    with pytest.raises(ValueError, match="alpha0"):
        spr.SPRWeights((1.0, 2.0), alpha0=0.0)


@pytest.mark.parametrize("spr_row", spr.DESIGNS)
def test_controller_gains_and_thesis_spr_design_are_one_construction(spr_row):
    """The controller's rows are Table 4.1's PD row and the SPR row of thesis_spr_design on
    the design-sized Σ_pd (the same weights, the same synthesis)."""
    K, C_spr = thesis.controller_gains(P, "pd+spr", spr=spr_row)
    d = thesis.thesis_spr_design(spr_row, P, n_flex=thesis.DESIGN_FLEX)
    np.testing.assert_array_equal(C_spr, d.C)
    np.testing.assert_allclose(d.weights.alpha, thesis.spr_weights(spr_row).alpha, rtol=0)
    g = beamlab.plant(P, thesis.DESIGN_FLEX, units="ad", normalisation="hub_angle")
    np.testing.assert_allclose(K, spr.feedback_gains(g, *table4_1_gains()), rtol=1e-15)
    # the five-mode design's row on the design states is the same synthesis
    np.testing.assert_allclose(thesis.thesis_spr_design(spr_row, P).C[:N_D], d.C[:N_D],
                               rtol=1e-9, atol=1e-12 * np.abs(d.C).max())
    assert thesis.controller_gains(P, "pd")[1] is None


def test_alpha0_is_the_recorded_inference():
    """infer_alpha0 recomputes the value in data/hughes1992.toml (to its 4 digits)."""
    assert thesis.infer_alpha0(P) == pytest.approx(thesis.alpha0_inferred(P), rel=2e-4)
    assert P.other["spr_alpha0"].source == "inferred"
    assert "0.133" in P.other["spr_alpha0"].inferred


@pytest.mark.parametrize("alpha, match", [
    ((1.0, 0.0, 2.0), r"alpha\[1\] = 0.0"),
    ((1.0, -3.0), r"alpha\[1\] = -3.0"),
    ((np.nan,), r"alpha\[0\] = nan"),
    ((), "at least"),
    (("a", 1), "sequence of numbers"),
])
def test_bad_weights_are_refused(alpha, match):
    with pytest.raises(ValueError, match=match):
        spr.SPRWeights(alpha)


def test_bad_l_blocks_are_refused():
    with pytest.raises(ValueError, match="symmetric"):
        spr.SPRWeights((1.0,), l=(((1.0, 0.5), (0.0, 1.0)),))
    with pytest.raises(ValueError, match="positive definite"):
        spr.SPRWeights((1.0,), l=(((1.0, 0.0), (0.0, -1.0)),))
    with pytest.raises(ValueError, match="one 2x2 block per mode"):
        spr.SPRWeights((1.0, 2.0), l=(((1.0, 0.0), (0.0, 1.0)),))
    w = spr.SPRWeights((2.0,), l=(((2.0, 0.5), (0.5, 1.0)),))
    np.testing.assert_allclose(w.L, [[4.0, 1.0], [1.0, 2.0]])


def test_table4_3_bad_design_name():
    with pytest.raises(ValueError, match="'coupled' or 'decoupled'"):
        thesis.spr_weights("both")


# --- coupled design (eqs 4.30, 4.41) --------------------------------------------------------

def test_coupled_row_solves_the_lyapunov_equation():
    """A_pdᵀP + PA_pd = −L, P = Pᵀ > 0, C_spr = BᵀP on the design model; zero beyond it."""
    d = thesis.thesis_spr_design("coupled")
    A, B = SYS_PD.A[:N_D, :N_D], SYS_PD.B[:N_D]
    res = A.T @ d.P + d.P @ A + d.L
    # Rounding scale of the products: ‖A‖‖P‖ (A's entries reach 1.3e4 (rad/s)²).
    assert np.linalg.norm(res) < 1e-12 * np.linalg.norm(A) * np.linalg.norm(d.P)
    np.testing.assert_allclose(d.P, d.P.T, rtol=0, atol=1e-12 * np.abs(d.P).max())
    assert np.linalg.eigvalsh(d.P).min() > 0
    np.testing.assert_allclose(d.C[:N_D], (B.T @ d.P).ravel(), rtol=1e-12)
    assert np.all(d.C[N_D:] == 0) and d.n_design_flex == 3 and d.n_flex == 5


def test_decoupled_row_solves_the_equivalent_lyapunov_equation():
    """P = M⁻ᵀP̂M⁻¹ solves A_pdᵀP + PA_pd = −M⁻ᵀL̂M⁻¹ and C_sprd = BᵀP (eq. 4.43)."""
    d = thesis.thesis_spr_design("decoupled")
    A, B = SYS_PD.A[:N_D, :N_D], SYS_PD.B[:N_D]
    res = A.T @ d.P + d.P @ A + d.L
    assert np.linalg.norm(res) < 1e-10 * np.linalg.norm(A) * np.linalg.norm(d.P)
    np.testing.assert_allclose(d.C[:N_D], (B.T @ d.P).ravel(), rtol=1e-8,
                               atol=1e-10 * np.abs(d.C).max())
    mf = d.modal
    # P̂ is block diagonal (4.37) and each block solves its own equation (4.38).
    for i in range(4):
        s = slice(2 * i, 2 * i + 2)
        a = mf.block(i)
        np.testing.assert_allclose(a.T @ d.P_hat[s, s] + d.P_hat[s, s] @ a,
                                   -d.weights.block(i), atol=1e-9 * d.weights.alpha[i])
    off = d.P_hat.copy()
    for i in range(4):
        off[2 * i:2 * i + 2, 2 * i:2 * i + 2] = 0
    assert np.all(off == 0)


@pytest.mark.parametrize("scaling", spr.SCALINGS)
def test_modal_form_is_block_diagonal_and_ordered_by_mode(scaling):
    """M⁻¹A_pdM is block diagonal; block 0 holds the two real rigid-mode poles, then the
    flexible pairs by frequency; own_mode scaling makes M's own blocks I₂."""
    A = SYS_PD.A
    mf = spr.modal_form(A, scaling=scaling)
    assert mf.residual < 1e-10
    np.testing.assert_allclose(mf.M @ mf.A_hat @ mf.M_inv, A, atol=1e-8 * np.abs(A).max())
    ev = [sorted(np.linalg.eigvals(mf.block(i)), key=lambda z: z.imag) for i in range(6)]
    assert all(abs(z.imag) < 1e-9 for z in ev[0])
    freqs = [abs(e[1]) for e in ev[1:]]
    assert freqs == sorted(freqs) and all(e[1].imag > 0 for e in ev[1:])
    np.testing.assert_allclose(sorted(np.concatenate(ev), key=lambda z: (z.real, z.imag)),
                               sorted(np.linalg.eigvals(A), key=lambda z: (z.real, z.imag)),
                               rtol=1e-8)
    if scaling == "own_mode":
        for i in range(6):
            np.testing.assert_allclose(mf.M[2 * i:2 * i + 2, 2 * i:2 * i + 2], np.eye(2),
                                       atol=1e-12)


def test_eig_scaling_ignores_the_eigenvector_phase():
    """With l_i = I₂ a rotation within a block leaves C_sprd unchanged, so LAPACK's choice of
    phase does not matter (only the unit-norm scaling does)."""
    w = thesis.spr_weights("decoupled")
    d = spr.decoupled_spr(SYS_PD, w)
    mf = d.modal
    B_hat = mf.M_inv @ SYS_PD.B[:N_D]
    th = 0.7
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    T = np.kron(np.eye(4), R)
    A2, B2, Minv2 = T.T @ mf.A_hat @ T, T.T @ B_hat, T.T @ mf.M_inv
    C = np.zeros(N_D)
    for i in range(4):
        s = slice(2 * i, 2 * i + 2)
        syn = passivity.synthesize_pr_output(A2[s, s], B2[s], w.block(i))
        C += (syn.C @ Minv2[s]).ravel()
    np.testing.assert_allclose(C, d.C[:N_D], rtol=1e-8, atol=1e-10 * np.abs(d.C).max())


# --- positive realness -------------------------------------------------------------------

@pytest.mark.parametrize("design", spr.DESIGNS)
def test_synthesized_output_is_pr_for_any_positive_weights(design):
    """r → C_spr x is PR on the design model for random positive weights (seeded), and the
    closed loop of the design model is stable (passivity theorem)."""
    rng = np.random.default_rng(6)
    omega = passivity.frequency_grid(spr.spr_output(thesis.thesis_spr_design(design), "design"))
    for _ in range(6):
        for n_modes in (4, 6):
            d = spr.spr_design(SYS_PD, _random_weights(rng, n_modes), design)
            res = spr.spr_pr_test(d, "design", omega_rad_s=omega)
            assert res.ok, res.reason
            assert -90.0 - 1e-6 <= res.phase_min_deg and res.phase_max_deg <= 90.0 + 1e-6
            n = d.n_design_states
            A_cl = SYS_PD.A[:n, :n] - SYS_PD.B[:n] @ d.C[None, :n]
            assert np.linalg.eigvals(A_cl).real.max() < 0


def test_thesis_output_on_the_full_plant_is_not_pr():
    """Modes 4–5, left out of the design model, push the phase beyond −90° near 35 Hz."""
    res = spr.spr_pr_test(thesis.thesis_spr_design("coupled"), "full")
    assert not res.ok and res.phase_min_deg < -90
    assert 30 < res.omega_at_min_rad_s / (2 * np.pi) < 40
    full = spr.spr_design(SYS_PD, thesis.spr_weights("coupled", n_flex=5))
    assert spr.spr_pr_test(full, "full").ok


@pytest.mark.parametrize("design", spr.DESIGNS)
def test_output_zeros_are_minimum_phase_on_the_design_model(design):
    """An SPR output is minimum phase: all zeros of r → C_spr x in the open left half plane."""
    z = spr.spr_output_zeros(thesis.thesis_spr_design(design), "design")
    assert z.size == N_D - 1 and z[0].real == max(z.real) and np.all(z.real < 0)
    zf = spr.spr_output_zeros(thesis.thesis_spr_design(design), "full")
    assert zf.size == SYS_PD.nstates - 1


# --- the closed loop (eqs 4.40, 4.42) -----------------------------------------------------

def test_closed_loop_is_the_combined_law():
    """A_cl = A − B(p·B_shiftᵀ + d·Bᵀ + C_spr) from the open-loop plant."""
    d = thesis.thesis_spr_design("coupled")
    g = beamlab.plant(P, 5, units="ad", normalisation="hub_angle")
    K = spr.feedback_gains(g, *table4_1_gains(), d)
    cl = spr.spr_closed_loop(d)
    np.testing.assert_allclose(cl.A, g.A - g.B @ K[None, :], rtol=1e-12, atol=1e-9)
    assert cl.output_labels[-1] == "spr_output" and cl.input_labels == ["reference"]
    np.testing.assert_allclose(cl.C[-1], d.C)
    np.testing.assert_allclose(spr.feedback_gains(g, *table4_1_gains()),
                               K - d.C)          # without the design: the PD row of eq. 4.25


def test_thesis_coupled_design_reproduces_table4_2():
    """The ledger's match rows hold (frequencies ±0.5 %, damping ±5 %, τ_0 ±0.02 s)."""
    s = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("coupled")))
    t = published.load("hughes1992_table4_2")
    for i in (1, 2, 3):
        assert s.freq_hz[i] == pytest.approx(t.value("mode", i, "f_spr_hz"), rel=0.005)
        assert s.damping_ratio[i] == pytest.approx(t.value("mode", i, "zeta_spr"), rel=0.05)
    assert s.time_constant_s[0] == pytest.approx(t.value("mode", 0, "tau_spr_s"), abs=0.02)


def test_ledger_rows_have_their_declared_verdicts():
    """Every row as declared; only modes 4-5 (outside the design model) are undetermined,
    with the range over the ideal-state loop and the observers of the ledger's scan."""
    rows = spr_rows.rows()
    assert all(r.as_expected for r in rows), [r.id for r in rows if not r.as_expected]
    inferred = [r for r in rows if r.id.endswith(".inferred")]
    assert len(inferred) == 1 and "INFERRED" in inferred[0].note
    assert {r.id for r in rows if r.expected == "mismatch"} == set()
    undetermined = {r.id: r for r in rows if r.kind == "undetermined"}
    assert set(undetermined) == {f"hughes1992.table4_2.{c}.{m}" for m in (4, 5)
                                 for c in ("f_spr_hz", "zeta_spr", "tau_spr_s")}
    assert {r.kind for r in rows} == {"fitted", "prediction", "undetermined"}
    for (quantity, col) in (("freq_hz", "f_spr_hz"), ("damping", "zeta_spr"), ("tau_s", "tau_spr_s")):
        for m in (4, 5):
            r = undetermined[f"hughes1992.table4_2.{col}.{m}"]
            ranges = spr_rows.observer_ranges(quantity, m)
            assert r.range_computed == pytest.approx(ranges["all"])
            assert r.computed == pytest.approx(ranges["ideal"][0])
            assert "tried" in r.note or quantity != "tau_s"


@pytest.fixture(scope="module")
def stated_reduced_loop():
    """PD + SPR closed on the stated reduced-order observer's estimate (0.5x), built here
    from the pieces: plant with modes 0-5, observer, u = r − (K_pd + C_spr) x̂."""
    s = thesis.design_setup(P, 2)
    o = thesis.thesis_observer(P, "reduced", speed=0.5)
    return ob.observer_closed_loop(s["full"], 3, o, s["K"] + s["C_spr"], s["C_spr"])


def test_the_stated_reduced_order_observer_raises_zeta4_and_zeta5(stated_reduced_loop):
    """Chapter 6 once promised that the observer lowers zeta_4, zeta_5 towards Table 4.2's
    0.0026, 0.0013; with the stated reduced-order observer it raises both, above the
    ideal-state loop's values (and the loop is stable)."""
    A = np.asarray(stated_reduced_loop.A)
    assert np.all(np.linalg.eigvals(A).real < 0)
    ideal = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("coupled")))
    poles = ob.unmodelled_mode_poles(A, (4, 5))
    t = published.load("hughes1992_table4_2")
    for m in (4, 5):
        zeta = -poles[m].real / abs(poles[m])
        assert zeta > 1.3 * ideal.damping_ratio[m] > t.value("mode", m, "zeta_spr")
        # the pole found is mode m's: within 1 % of its frequency
        assert abs(poles[m]) / (2 * np.pi) == pytest.approx(ideal.freq_hz[m], rel=0.01)
    d = thesis.evaluate_design(P, "reduced", 0.5)
    assert d.spr_mode("damping", 4) == pytest.approx(-poles[4].real / abs(poles[4]), rel=1e-9)


def test_an_lqe_that_ignores_the_sensors_leaves_modes_4_5_undamped_by_the_loop():
    """At a large sensor-noise ratio L -> 0: the law acts on a simulation of modes 0-3, so
    modes 4-5 get no feedback and keep about their open-loop damping (Table 3.1) -- which is
    how an observer can lower them below the ideal-state loop's values."""
    d = thesis.evaluate_design(P, "lqe", 1e4)
    measured = P.measured_damping_ratio
    for m in (4, 5):
        assert d.spr_mode("damping", m) == pytest.approx(measured[m - 1], rel=0.03)


# --- per-mode weights in the decoupled design ----------------------------------------------

@pytest.mark.parametrize("mode", [1, 2, 3])
def test_decoupled_weight_raises_its_modes_damping_monotonically(mode):
    """In the decoupled design α_i acts on mode i's block (eq. 4.39): over a factor of 300
    around Table 4.3's weight (up to where the mode would become overdamped), raising α_i
    raises ζ_i monotonically and moves the other modes' damping by less than 10 %."""
    base = thesis.spr_weights("decoupled")
    top = {1: 0.2, 2: 1.0, 3: 2.0}[mode]           # log10 of the largest factor
    zetas = []
    for factor in np.logspace(top - 2.5, top, 11):
        alpha = list(base.alpha)
        alpha[mode] *= factor
        d = spr.decoupled_spr(SYS_PD, spr.SPRWeights(tuple(alpha)))
        zetas.append([spr.mode_summary(spr.spr_closed_loop(d)).damping_ratio[i]
                      for i in (1, 2, 3)])
    zetas = np.array(zetas)
    own = zetas[:, mode - 1]
    assert np.all(np.diff(own) > 0) and own[-1] > 1.2 * own[0], own
    others = np.delete(zetas, mode - 1, axis=1)
    assert np.all(np.abs(others / others[0] - 1) < 0.10), others


# --- bad inputs ---------------------------------------------------------------------------

@pytest.mark.parametrize("design", spr.DESIGNS)
@pytest.mark.parametrize("p, d", [(2.472, -5.0), (-1.0, 1.287)])
def test_non_hurwitz_a_pd_is_refused(design, p, d):
    """A bad PD gain leaves Σ_pd unstable: the error names the eigenvalue and the cause."""
    g = beamlab.plant(P, 3, units="ad", normalisation="hub_angle")
    bad = pd_closed_loop(g, p, d)
    with pytest.raises(ValueError, match=r"eigenvalue .* rad/s .*not exponentially stable"):
        spr.spr_design(bad, thesis.spr_weights(design), design)


def test_design_model_larger_than_the_plant_is_refused():
    g = beamlab.plant(P, 2, units="ad", normalisation="hub_angle")
    small = pd_closed_loop(g, *table4_1_gains())
    with pytest.raises(ValueError, match="only 3 modes"):
        spr.coupled_spr(small, thesis.spr_weights("coupled"))
    with pytest.raises(ValueError, match="SPRWeights"):
        spr.coupled_spr(small, (1.0, 2.0))
    with pytest.raises(ValueError, match="'coupled' or 'decoupled'"):
        spr.spr_design(small, spr.SPRWeights((1.0, 1.0)), "both")
    with pytest.raises(ValueError, match="scaling"):
        spr.modal_form(small.A, scaling="unit")
    with pytest.raises(ValueError, match="model"):
        spr.spr_output(thesis.thesis_spr_design(), "half")


# --- the inference and its alternatives (chapter 6, §6.3 and Exercise 6.1) ------------------

def test_alpha0_from_the_time_constant_matches_tau0_and_differs_from_the_recorded_one():
    a_tau = thesis.infer_alpha0(mode=0, quantity="time_constant_s")
    d = spr.coupled_spr(thesis.thesis_pd_system(), thesis.spr_weights("coupled", alpha0=a_tau))
    tau0 = spr.mode_summary(spr.spr_closed_loop(d)).time_constant_s[0]
    assert tau0 == pytest.approx(published.load("hughes1992_table4_2").value(
        "mode", 0, "tau_spr_s"), rel=1e-8)
    assert a_tau > 1.1 * thesis.alpha0_inferred()        # mode 0 asks for a larger alpha_0


def test_alpha0_rounding_ranges_bracket_their_inference_and_order_by_information():
    width = {}
    for mode, q in ((2, "damping_ratio"), (3, "damping_ratio"), (0, "time_constant_s")):
        lo, hi = thesis.alpha0_rounding_range(mode=mode, quantity=q)
        assert lo < thesis.infer_alpha0(mode=mode, quantity=q) < hi
        width[mode] = hi / lo - 1
    assert thesis.alpha0_rounding_range() == pytest.approx(
        (thesis.infer_alpha0(target=0.1325), thesis.infer_alpha0(target=0.1335)), rel=1e-9)
    assert width[2] < width[3] < width[0]             # zeta_2 fixes alpha_0 most tightly


def test_alpha0_inference_refuses_bad_requests():
    with pytest.raises(ValueError, match="quantity"):
        thesis.infer_alpha0(quantity="frequency")
    with pytest.raises(ValueError, match="mode = 0"):
        thesis.infer_alpha0(mode=0)
    with pytest.raises(ValueError, match="target = 0.9"):
        thesis.infer_alpha0(target=0.9)
    with pytest.raises(ValueError, match="quantity"):
        thesis.alpha0_rounding_range(quantity="zeta")


def test_overdamping_factor_is_where_mode_1_leaves_the_summary():
    sys_pd = thesis.thesis_pd_system()
    w = thesis.spr_weights("decoupled")
    f = spr.overdamping_factor(sys_pd, w, 1, "decoupled")
    assert 1 < f < 10

    def missing(factor):
        a = np.array(w.alpha)
        a[1] *= factor
        d = spr.decoupled_spr(sys_pd, spr.SPRWeights(a))
        return spr.mode_summary(spr.spr_closed_loop(d)).missing

    assert missing(f * 1.001) == (1,) and missing(f / 1.001) == ()
    assert spr.overdamping_factor(sys_pd, thesis.spr_weights("coupled"), 3) is None
    with pytest.raises(ValueError, match="index"):
        spr.overdamping_factor(sys_pd, w, 4, "decoupled")
    overdamped = spr.SPRWeights(np.array(w.alpha) * [1, 3, 1, 1])    # α1 × 3 > the limit
    with pytest.raises(ValueError, match="already overdamped"):
        spr.overdamping_factor(sys_pd, overdamped, 1, "decoupled")
