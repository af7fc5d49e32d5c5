"""The hub PD design by root locus (thesis §4.4): the locus, the pole table, the step response.

Published numbers are read from data/published through beamlab.published; expected values
are computed here independently where possible (numpy eigenvalues, control.forced_response).
"""
from __future__ import annotations

import dataclasses

import control as ct
import numpy as np
import pytest

import beamlab
from beamlab import published
from beamlab.linsys import RootLocus
from beamlab.pd import (ModePole, PDFamily, minimum_omega_r, pd_closed_loop, pd_family,
                        pd_gains, pd_root_locus, pd_row, pd_step_response, pole_table,
                        rigid_body_design, rigid_body_plant)
from beamlab.thesis import pole_table_view, table4_1_gains

N_FLEX = 5


@pytest.fixture(scope="module")
def sys(hughes):
    return beamlab.plant(hughes, N_FLEX, units="ad", normalisation="hub_angle")


@pytest.fixture(scope="module")
def rigid(sys):
    return rigid_body_plant(sys)


@pytest.fixture(scope="module")
def gains():
    return table4_1_gains()


@pytest.fixture(scope="module")
def locus(sys, rigid):
    w = np.linspace(minimum_omega_r(rigid), 2 * np.pi * 4.0, 300)
    return pd_root_locus(sys, pd_family(rigid, w), max_step=0.05)


def _same_poles(a, b, rtol=1e-9):
    """Two pole sets are equal as multisets (each matched to its nearest)."""
    a, b = np.sort_complex(np.asarray(a)), np.sort_complex(np.asarray(b))
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol)


# --- the design read back from Table 4.1 ------------------------------------------------------

def test_table4_1_gains_come_from_the_published_file():
    row = published.load("hughes1992_table4_1").rows[0]
    assert table4_1_gains() == (float(row["p"]), float(row["d"]))


def test_rigid_body_design_inverts_the_family(rigid, gains):
    """eqs 4.16–4.17 inverted: the family member at the recovered ω_r, ζ_r gives back p, d."""
    design = rigid_body_design(rigid, *gains)
    fam = pd_family(rigid, [design.omega_r_rad_s], zeta_r=design.zeta_r)
    assert fam.p[0] == pytest.approx(gains[0], rel=1e-12)
    assert fam.d[0] == pytest.approx(gains[1], rel=1e-12)
    # k_a k_m was inferred from the same gains at ζ_r = 1: only its stored rounding remains.
    assert design.zeta_r == pytest.approx(1.0, abs=1e-4)
    assert 0.5 <= design.omega_r_hz <= 4.0            # inside the thesis's design range
    with pytest.raises(ValueError, match="p = -1"):
        rigid_body_design(rigid, -1.0, 1.0)
    with pytest.raises(ValueError, match="d = nan"):
        rigid_body_design(rigid, 1.0, float("nan"))


def test_pd_gains_are_eqs_4_19_4_20_also_below_the_family(rigid):
    """p = ω_r²/a, d = (2ζ_rω_r − b)/a; pd_family is the same where d ≥ 0 and refuses d < 0."""
    w = np.array([0.5, 2.0, 7.0]) * minimum_omega_r(rigid, zeta_r=0.7)
    p, d = pd_gains(rigid, w, zeta_r=0.7)
    np.testing.assert_allclose(p, w**2 / rigid.a, rtol=1e-15)
    np.testing.assert_allclose(d, (1.4 * w - rigid.b) / rigid.a, rtol=1e-15)
    assert d[0] < 0 < d[1]
    fam = pd_family(rigid, w[1:], zeta_r=0.7)
    np.testing.assert_allclose(fam.p, p[1:], rtol=0)
    np.testing.assert_allclose(fam.d, d[1:], rtol=0)
    with pytest.raises(ValueError, match="below the smallest useful"):
        pd_family(rigid, w, zeta_r=0.7)


def test_pd_row_is_what_pd_closed_loop_feeds_back(sys, gains):
    """A_pd = A − B·pd_row (eq. 4.29), and the row is p·C_hub + d·C_rate (eq. 4.25)."""
    row = pd_row(sys, *gains)
    C = sys.C
    expected = gains[0] * C[sys.output_labels.index("hub_angle")] \
        + gains[1] * C[sys.output_labels.index("hub_rate")]
    np.testing.assert_allclose(row, expected, rtol=1e-15)
    np.testing.assert_allclose(pd_closed_loop(sys, *gains).A, sys.A - np.outer(sys.B, row),
                               rtol=1e-15)
    with pytest.raises(ValueError, match="finite"):
        pd_row(sys, float("inf"), 1.0)


# --- the root locus ----------------------------------------------------------------------------

def test_locus_is_the_one_root_locus_type_along_omega_r(locus, rigid):
    """pd_root_locus returns beamlab.linsys.RootLocus with ω_r as its named parameter, the
    family's p, d at every row and ζ_r; it is not a loop-gain locus (no .gains)."""
    assert isinstance(locus, RootLocus)
    assert (locus.parameter_name, locus.parameter_unit) == ("omega_r_rad_s", "rad/s")
    assert locus.omega_r_rad_s is locus.parameter
    np.testing.assert_allclose(locus.p, locus.omega_r_rad_s**2 / rigid.a, rtol=1e-12)
    np.testing.assert_allclose(locus.d, (2 * locus.omega_r_rad_s - rigid.b) / rigid.a,
                               rtol=1e-12)
    np.testing.assert_allclose(locus.omega_r_hz, locus.omega_r_rad_s / (2 * np.pi), rtol=1e-15)
    assert locus.zeta_r == 1.0 and locus.n_flex == N_FLEX
    assert locus.modes.shape == locus.poles.shape
    with pytest.raises(AttributeError, match="not one loop gain k"):
        locus.gains
    with pytest.raises(AttributeError, match="no 'q'"):
        locus.q


def test_locus_at_the_design_equals_eig_of_a_pd(sys, rigid, gains):
    """The locus member at Table 4.1's ω_r is eig(A_pd) of pd_closed_loop (eq. 4.29)."""
    design = rigid_body_design(rigid, *gains)
    loc = pd_root_locus(sys, pd_family(rigid, [design.omega_r_rad_s], zeta_r=design.zeta_r))
    _same_poles(loc.poles[0], np.linalg.eigvals(pd_closed_loop(sys, *gains).A))


def test_every_row_is_the_closed_loop_spectrum(sys, locus):
    """Each row, whatever its order, is the spectrum of A − B(p C_hub + d C_rate)."""
    for k in (0, 57, len(locus.omega_r_rad_s) // 2, -1):
        A = pd_closed_loop(sys, locus.p[k], locus.d[k]).A
        _same_poles(locus.poles[k], np.linalg.eigvals(A))


def test_refinement_keeps_the_family_and_smooths_the_branches(sys, rigid):
    w = np.linspace(minimum_omega_r(rigid), 2 * np.pi * 4.0, 100)
    coarse = pd_root_locus(sys, pd_family(rigid, w))
    fine = pd_root_locus(sys, pd_family(rigid, w), max_step=0.05)
    assert coarse.poles.shape == (100, 2 * (N_FLEX + 1))
    assert np.all(np.isin(w, fine.omega_r_rad_s)) and np.all(np.diff(fine.omega_r_rad_s) > 0)
    step = np.abs(np.diff(fine.poles, axis=0)) / np.maximum(np.abs(fine.poles[:-1]), 1.0)
    assert step.max() <= 0.05 + 1e-12
    assert np.abs(np.diff(coarse.poles, axis=0)).max() > np.abs(np.diff(fine.poles, axis=0)).max()
    # The family's own members are unchanged by the refinement.
    rows = np.isin(fine.omega_r_rad_s, w)
    np.testing.assert_allclose(fine.p[rows], coarse.p)
    for k in (0, 50, 99):
        _same_poles(fine.poles[rows][k], coarse.poles[k])


def test_branches_leave_from_the_open_loop_poles(sys, rigid, locus):
    """At zero gain the branches are the open-loop poles; at the family's start (d = 0, small
    p) the flexible ones are still within 0.5 % of theirs and the rigid pair sits near the
    rigid-body model's double pole −b/2 (eq. 4.23 with ζ_r = 1)."""
    ol = np.linalg.eigvals(sys.A)
    _same_poles(locus.open_loop_poles, ol)
    zero = PDFamily(omega_r_rad_s=np.array([1.0]), zeta_r=1.0, p=np.zeros(1), d=np.zeros(1))
    np.testing.assert_allclose(pd_root_locus(sys, zero).poles[0], locus.open_loop_poles,
                               atol=1e-9)
    start = locus.poles[0]
    flexible = [j for j, m in enumerate(locus.branch_mode) if m > 0]
    rel = np.abs(start[flexible] - locus.open_loop_poles[flexible]) \
        / np.abs(locus.open_loop_poles[flexible])
    assert rel.max() < 5e-3
    rigid_branches = locus.branches(0)
    assert len(rigid_branches) == 2
    np.testing.assert_allclose(start[rigid_branches].real, -rigid.b / 2, atol=0.1 * rigid.b)
    assert locus.branch_mode == (0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5)


def test_mode1_meets_the_real_axis_then_arcs_back(locus, rigid, gains):
    """§4.4.3: mode 1's pair arcs to the real axis, meets it over a range of ω_r, then a pair
    separates at a lower frequency and arcs back towards the imaginary axis."""
    n_pairs = (np.abs(locus.poles.imag) > 1e-9 * np.abs(locus.poles).max(axis=1,
                                                                          keepdims=True)).sum(1) // 2
    on_axis = n_pairs < N_FLEX
    assert on_axis.any() and not on_axis[0] and not on_axis[-1]
    k = np.nonzero(on_axis)[0]
    assert np.all(np.diff(k) == 1)                         # one contiguous range
    design_w = rigid_body_design(rigid, *gains).omega_r_rad_s
    assert locus.omega_r_rad_s[k[-1]] < design_w           # the design is past it
    # Mode 1 labels: before the range the pair is near 2.8 Hz, after it near 1 Hz.
    def mode1(row):
        z = locus.poles[row][(locus.modes[row] == 1) & (locus.poles[row].imag > 0)]
        return z[np.argmin(np.abs(z))]
    before, after, end = mode1(k[0] - 1), mode1(k[-1] + 1), mode1(-1)
    assert abs(after) < abs(before)                        # a lower frequency
    zeta = lambda s: -s.real / abs(s)                      # noqa: E731
    assert zeta(end) < zeta(mode1(k[-1] + 5)) < 1          # arcing back to the axis


def test_rigid_pole_moves_left_along_the_real_axis(locus):
    """The slowest real pole (mode 0 in Table 4.2) moves left as ω_r grows."""
    slowest = [min((s for s in row if abs(s.imag) < 1e-9), key=abs).real
               for row in locus.poles]
    assert np.all(np.diff(slowest) < 0)


def test_mode2_damping_rises_then_falls(locus, hughes):
    """Mode 2's damping ratio grows several times over the open loop, then falls."""
    zeta2 = []
    for row, labels in zip(locus.poles, locus.modes):
        s = row[(labels == 2) & (row.imag > 0)][0]
        zeta2.append(-s.real / abs(s))
    zeta2 = np.array(zeta2)
    k = int(np.argmax(zeta2))
    assert 0 < k < len(zeta2) - 1
    assert zeta2[k] > 5 * hughes.measured_damping_ratio[1]
    assert zeta2[-1] < zeta2[k]


def test_locus_bad_inputs(sys, rigid, hughes):
    w = np.linspace(1.0, 10.0, 5)
    with pytest.raises(ValueError, match="PDFamily"):
        pd_root_locus(sys, (w, w))
    with pytest.raises(ValueError, match="increase strictly"):
        pd_root_locus(sys, pd_family(rigid, w[::-1]))
    with pytest.raises(ValueError, match="max_step"):
        pd_root_locus(sys, pd_family(rigid, w), max_step=0.0)
    no_rate = beamlab.plant(hughes, 2, units="ad", normalisation="hub_angle",
                            outputs=["hub_angle", "tip"])
    with pytest.raises(ValueError, match="hub_rate"):
        pd_root_locus(no_rate, pd_family(rigid, w))
    other = pd_family(beamlab.pd.RigidBodyPlant(a=1.0, b=1.0), w)
    with pytest.raises(ValueError, match="not made from this plant"):
        pd_root_locus(sys, other, max_step=0.05)
    with pytest.raises(ValueError, match="StateSpace"):
        pd_root_locus(sys.A, pd_family(rigid, w))


def test_locus_is_immutable(locus):
    with pytest.raises(ValueError):
        locus.poles[0, 0] = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        locus.zeta_r = 2.0


# --- the pole table -----------------------------------------------------------------------------

def test_pole_table_labels_as_table_4_2(sys, gains):
    cl = pd_closed_loop(sys, *gains)
    poles = pole_table(cl, N_FLEX)
    assert [mp.mode for mp in poles] == ["0", "1", "2", "3", "4", "5", "0b"]
    assert pole_table(cl.A, N_FLEX) == poles
    ev = np.linalg.eigvals(cl.A)
    upper = np.sort_complex(ev[ev.imag > 1e-9])
    upper = upper[np.argsort(np.abs(upper))]
    for mp, s in zip(poles[1:6], upper):
        assert mp.pole == pytest.approx(s)
        assert mp.freq_hz == pytest.approx(abs(s) / (2 * np.pi))
        assert mp.damping_ratio == pytest.approx(-s.real / abs(s))
        assert mp.time_constant_s == pytest.approx(-1 / s.real)
    real = np.sort(ev[np.abs(ev.imag) <= 1e-9].real)[::-1]
    assert poles[0].pole == pytest.approx(real[0]) and poles[0].is_real
    assert poles[-1].pole == pytest.approx(real[1])
    assert all(mp.stable for mp in poles)


def test_pole_table_reproduces_table_4_2_pd_column(sys, gains):
    """Table 4.1's gains on the full plant give Table 4.2's PD column (the ledger's check)."""
    t = published.load("hughes1992_table4_2")
    poles = {mp.mode: mp for mp in pole_table(pd_closed_loop(sys, *gains), N_FLEX)}
    for i in range(1, N_FLEX + 1):
        assert poles[str(i)].freq_hz == pytest.approx(t.value("mode", i, "f_pd_hz"), rel=5e-3)
        assert poles[str(i)].damping_ratio == pytest.approx(t.value("mode", i, "zeta_pd"),
                                                            rel=0.05)
    assert poles["0"].time_constant_s == pytest.approx(t.value("mode", 0, "tau_pd_s"), abs=0.02)


def test_pole_table_open_loop_and_special_cases(sys):
    open_loop = pole_table(sys, N_FLEX)
    assert open_loop[0].mode == "0" and open_loop[0].time_constant_s == np.inf
    assert np.isnan(open_loop[0].damping_ratio) and not open_loop[0].stable
    assert open_loop[-1].mode == "0b"
    assert open_loop[-1].time_constant_s == pytest.approx(0.92)    # τ_0 of Table 3.1
    # Mode 1 on the real axis: the pairs take modes 2–5, four real poles remain.
    real_axis = np.diag([-1.0, -2.0, -3.0, -4.0])
    pairs = [np.array([[0, 1], [-w**2, -0.1 * w]]) for w in (40.0, 110.0, 220.0, 360.0)]
    A = np.block([[real_axis, np.zeros((4, 8))],
                  [np.zeros((8, 4)), _blockdiag(pairs)]])
    labels = [mp.mode for mp in pole_table(A, 5)]
    assert labels == ["0", "2", "3", "4", "5", "0b", "0c", "0d"]
    # A rigid-body pair (ζ_r < 1): the slowest pair is mode 0.
    A2 = _blockdiag([np.array([[0, 1], [-4.0, -1.0]]), pairs[0], np.diag([-30.0])])
    assert [mp.mode for mp in pole_table(A2, 1)] == ["0", "1", "0b"]
    assert not pole_table(A2, 1)[0].is_real


def _blockdiag(blocks):
    n = sum(b.shape[0] for b in blocks)
    out, i = np.zeros((n, n)), 0
    for b in blocks:
        out[i:i + b.shape[0], i:i + b.shape[0]] = b
        i += b.shape[0]
    return out


def test_pole_table_bad_inputs(sys):
    with pytest.raises(ValueError, match="6 complex pole pairs"):
        pole_table(np.kron(np.eye(6), [[0, 1], [-1, -0.1]]), 4)
    with pytest.raises(ValueError, match="square"):
        pole_table(np.zeros((2, 3)), 1)
    with pytest.raises(ValueError, match="non-finite"):
        pole_table(np.full((2, 2), np.nan), 1)
    with pytest.raises(ValueError, match="n_flex = -1"):
        pole_table(sys, -1)
    with pytest.raises(ValueError, match="n_flex = True"):
        pole_table(sys, True)
    with pytest.raises(ValueError, match="StateSpace"):
        pole_table("A", 1)


def test_mode_pole_is_frozen():
    mp = ModePole("1", 1.0, 0.5, 0.3, complex(-1, 1))
    with pytest.raises(dataclasses.FrozenInstanceError):
        mp.mode = "2"


def test_pole_table_view_sets_the_published_column_beside(sys, gains):
    poles = pole_table(pd_closed_loop(sys, *gains), N_FLEX)
    t = published.load("hughes1992_table4_2")
    text = str(pole_table_view(poles, compare="pd"))
    for col in ("f_pd_hz", "zeta_pd", "tau_pd_s"):
        assert t.text("mode", 3, col) in text
    assert "0b" in text and "thesis ζ" in text
    assert "thesis" not in str(pole_table_view(poles, compare=None)).split("\n", 1)[1]
    assert "<table" in pole_table_view(poles)._repr_html_()
    with pytest.raises(ValueError, match="compare = 'xx'"):
        pole_table_view(poles, compare="xx")


# --- the step response --------------------------------------------------------------------------

def test_step_response_matches_forced_response(sys, gains):
    """The eigenvalue evaluation agrees with control.forced_response of Σ_pd (r = p·ψ_ref)."""
    p, d = gains
    t = np.linspace(0.0, 6.0, 601)
    r = pd_step_response(sys, p, d, t, reference=100.0)
    assert r.signal_names == ("hub_angle_ad",) and r.reference == 100.0
    y = r.hub_angle_ad
    ref = ct.forced_response(pd_closed_loop(sys, p, d), t, np.full_like(t, p * 100.0))
    np.testing.assert_allclose(y, ref.outputs[0], rtol=0, atol=1e-6 * 100)
    assert y[0] == 0.0 and y[-1] == pytest.approx(100.0, rel=1e-4)    # settles at ψ_ref
    tip = pd_step_response(sys, p, d, t, reference=100.0, output="tip").tip_m
    np.testing.assert_allclose(tip, ref.outputs[sys.output_labels.index("tip")], atol=1e-9)


def test_step_response_near_a_double_pole_uses_exact_stepping(sys, rigid):
    """Where two poles meet (mode 1's break-in) the eigenvectors are nearly dependent: the
    exact zero-order-hold stepping gives the same response as forced_response."""
    from beamlab.exercises import ch05
    w = ch05._mode1_break_in()
    fam = pd_family(rigid, [w])
    p, d = float(fam.p[0]), float(fam.d[0])
    lam, V = np.linalg.eig(pd_closed_loop(sys, p, d).A)
    assert np.linalg.cond(V) > 1e8                          # the fallback is exercised
    t = np.linspace(0.0, 3.0, 301)
    y = pd_step_response(sys, p, d, t, reference=1.0).hub_angle_ad
    ref = ct.forced_response(pd_closed_loop(sys, p, d), t, np.full_like(t, p))
    np.testing.assert_allclose(y, ref.outputs[0], atol=1e-6)


def test_step_response_bad_inputs(sys, gains):
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="uniformly"):
        pd_step_response(sys, *gains, np.array([0.0, 0.1, 0.3]), reference=1.0)
    with pytest.raises(ValueError, match="starting at 0"):
        pd_step_response(sys, *gains, t + 1.0, reference=1.0)
    with pytest.raises(ValueError, match="output = 'nope'"):
        pd_step_response(sys, *gains, t, reference=1.0, output="nope")
    with pytest.raises(ValueError, match="reference"):
        pd_step_response(sys, *gains, t, reference=float("inf"))
    with pytest.raises(ValueError, match="finite"):
        pd_step_response(sys, float("nan"), 1.0, t, reference=1.0)
