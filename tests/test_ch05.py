"""Chapter 5: its self-checks, the hub PD explorer's callbacks and the ledger rows.

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value, then assert on the data of the series in its figure (rounded to 6
significant digits when sent).
"""
from __future__ import annotations

import numpy as np
import pytest

import beamlab
from beamlab import published
from beamlab.exercises import ch05
from beamlab.ledger import pd as pd_rows
from beamlab.interactive.pd import CLOSE_UP, HubPDExplorer, design_locus, pd_view_data
from beamlab.pd import pd_closed_loop, pd_family, pole_table, rigid_body_design, rigid_body_plant
from beamlab.thesis import STEP_DEG, table4_1_gains

P = beamlab.testbed("hughes1992")
N_FLEX = 5


@pytest.fixture(scope="module")
def sys():
    return beamlab.plant(P, N_FLEX, units="ad", normalisation="hub_angle")


@pytest.fixture(scope="module")
def explorer():
    return HubPDExplorer(P)


def _poles_at(sys, w):
    fam = pd_family(rigid_body_plant(sys), [w])
    return pole_table(pd_closed_loop(sys, fam.p[0], fam.d[0]), N_FLEX)


# --- self-checks --------------------------------------------------------------------------------

def test_check_minimum_omega_r():
    """ω_r1 = b/2 = 1/(2 τ_0) at ζ_r = 1; forgetting the 2 and Hz are named."""
    w1 = 1.0 / (2 * P.rigid_time_constant_s)
    assert ch05.check_minimum_omega_r(w1).ok is True
    assert "divide by 2" in ch05.check_minimum_omega_r(2 * w1).message
    assert "Hz" in ch05.check_minimum_omega_r(w1 / (2 * np.pi)).message
    assert ch05.check_minimum_omega_r(...).ok is None


def test_check_design_omega_r(sys):
    a = rigid_body_plant(sys).a
    p, _ = table4_1_gains()
    assert ch05.check_design_omega_r(np.sqrt(a * p)).ok is True
    assert "√(p/a)" in ch05.check_design_omega_r(np.sqrt(p / a)).message


def test_check_faster_design_time_constant(sys):
    """Exercise 5.3: the slowest real pole of the family's member at 1 Hz, by the eigenvalues;
    Table 4.1's design, mode 1's pair, 1/ω_r and the open-loop τ_0 are named."""
    rigid = rigid_body_plant(sys)
    w = 2 * np.pi * ch05.FASTER_DESIGN_HZ
    fam = pd_family(rigid, [w])
    ev = np.linalg.eigvals(pd_closed_loop(sys, fam.p[0], fam.d[0]).A)
    real = ev[np.abs(ev.imag) < 1e-9].real
    tau = -1.0 / real[np.argmin(np.abs(real))]
    assert ch05.check_faster_design_time_constant(tau).ok is True
    assert ch05.check_faster_design_time_constant(round(tau, 4)).ok is True    # 4 figures
    r = ch05.check_faster_design_time_constant(round(tau, 3))                  # 3 are not
    assert r.ok is False and "give more digits" in r.message
    for given in (0.38, 1.85):                # the question's numbers are never accepted
        assert "given in the question" in ch05.check_faster_design_time_constant(given).message
    assert ch05.check_faster_design_time_constant(...).ok is None
    p, d = table4_1_gains()
    design = {mp.mode: mp for mp in pole_table(pd_closed_loop(sys, p, d), N_FLEX)}
    assert "Table 4.1" in ch05.check_faster_design_time_constant(
        design["0"].time_constant_s).message
    at_1hz = {mp.mode: mp for mp in ch05.faster_design_poles()}
    assert "mode 1" in ch05.check_faster_design_time_constant(at_1hz["1"].time_constant_s).message
    assert "1/ω_r" in ch05.check_faster_design_time_constant(1 / w).message
    assert "open-loop" in ch05.check_faster_design_time_constant(P.rigid_time_constant_s).message
    with pytest.raises(ValueError, match="omega_r_hz"):
        ch05.faster_design_poles(omega_r_hz=-1.0)


def test_faster_design_is_faster_and_less_damped(sys):
    """What Exercise 5.3's solution says: past Table 4.1 the slowest real pole only gets faster
    along the family, and at 1 Hz mode 1 is far less damped than Table 4.2's."""
    rigid = rigid_body_plant(sys)
    p, d = table4_1_gains()
    w0 = rigid_body_design(rigid, p, d).omega_r_rad_s
    taus = [next(mp for mp in _poles_at(sys, w) if mp.mode == "0").time_constant_s
            for w in np.linspace(w0, 2 * np.pi * 4.0, 60)]
    assert np.all(np.diff(taus) < 0)
    design = {mp.mode: mp for mp in pole_table(pd_closed_loop(sys, p, d), N_FLEX)}
    at_1hz = {mp.mode: mp for mp in ch05.faster_design_poles()}
    assert at_1hz["1"].damping_ratio < 0.5 * design["1"].damping_ratio


def test_check_mode2_peak_damping(sys):
    """A fine scan of ζ_2 along the family finds the same peak (to the check's 1 %)."""
    rigid = rigid_body_plant(sys)
    w = np.linspace(rigid.b / 2, 2 * np.pi * 4.0, 1500)
    zeta = [next(mp for mp in _poles_at(sys, x) if mp.mode == "2").damping_ratio for x in w]
    w_peak = w[int(np.argmax(zeta))]
    assert ch05.check_mode2_peak_damping(w_peak).ok is True
    assert ch05.check_mode2_peak_damping(2 * np.pi * 0.507).ok is False


def test_check_mode1_real_axis(sys):
    """Mode 1's pair reaches the real axis between a scan's neighbouring points."""
    w = ch05._mode1_break_in()
    n_pairs = lambda x: sum(not mp.is_real for mp in _poles_at(sys, x))   # noqa: E731
    assert n_pairs(w * (1 - 1e-4)) == N_FLEX and n_pairs(w * (1 + 1e-4)) == N_FLEX - 1
    assert ch05.check_mode1_real_axis(w).ok is True
    assert ch05.check_mode1_real_axis(1.1 * w).ok is False


# --- the explorer --------------------------------------------------------------------------------

def test_view_data_at_the_design(sys):
    p, d = table4_1_gains()
    design = rigid_body_design(rigid_body_plant(sys), p, d)
    view = pd_view_data(P, design.omega_r_hz, zeta_r=design.zeta_r)
    assert view.p == pytest.approx(p, rel=1e-12) and view.d == pytest.approx(d, rel=1e-12)
    assert view.valid and view.stable and view.message == ""
    assert [mp.mode for mp in view.poles] == [mp.mode for mp in
                                              pole_table(pd_closed_loop(sys, p, d), N_FLEX)]
    assert view.hub_deg[-1] == pytest.approx(STEP_DEG, rel=1e-3)
    with pytest.raises(ValueError, match="omega_r_hz = -1"):
        pd_view_data(P, -1.0)
    with pytest.raises(ValueError, match="zeta_r = 0"):
        pd_view_data(P, 1.0, zeta_r=0.0)


def test_explorer_starts_at_table_4_1(explorer, sys):
    fig = explorer.widget
    assert fig.last_error is None and fig.status == ""
    design = explorer.design
    assert fig.values["omega_r"] == pytest.approx(design.omega_r_hz)
    assert fig.values["zeta_r"] == 1.0
    p, d = table4_1_gains()
    assert f"p = {p:.4g}, d = {d:.4g}" in fig.text
    # The marked poles (both halves of the pairs) are the closed loop's, in the close-up's
    # and the wider view's series.
    shown = np.concatenate([np.array(fig.series[f"now1_{m}"]["x"])
                            + 1j * np.array(fig.series[f"now1_{m}"]["y"])
                            for m in range(N_FLEX + 1)])
    # The slider shows the family at ζ_r = 1 exactly; Table 4.1's d differs from it only by
    # the rounding of the stored amplifier gain (inferred from the same gains).
    fam = pd_family(rigid_body_plant(sys), [2 * np.pi * design.omega_r_hz], zeta_r=1.0)
    ev = np.linalg.eigvals(pd_closed_loop(sys, fam.p[0], fam.d[0]).A)
    np.testing.assert_allclose(np.sort_complex(shown), np.sort_complex(ev), rtol=1e-5)
    ev_table = np.linalg.eigvals(pd_closed_loop(sys, p, d).A)
    np.testing.assert_allclose(np.sort_complex(shown), np.sort_complex(ev_table), rtol=1e-4)
    # The ω_r slider's grid holds the design exactly and starts where d = 0 (eq. 4.23).
    lo, hi = explorer.omega_range_hz
    assert lo >= rigid_body_plant(sys).b / (4 * np.pi) * (1 - 1e-12) and hi <= 4.0


def test_explorer_slider_moves_poles_and_step(explorer):
    fig = explorer.widget
    y0 = list(fig.series["step"]["y"])
    fig.set_value("omega_r", 1.0)
    assert fig.last_error is None
    view = pd_view_data(P, 1.0)
    np.testing.assert_allclose(fig.series["step"]["y"], view.hub_deg, rtol=1e-5, atol=1e-4)
    assert not np.allclose(fig.series["step"]["y"], y0)
    m1 = view.mode("1")
    assert f"{m1.damping_ratio:#.3g}" in fig.text
    assert "ω<sub>r</sub> = 1.000 Hz" in fig.text
    assert "rad/s" not in fig.text            # Exercise 5.2's answer is not shown in rad/s
    fig.set_value("reset", 1)
    assert fig.values["omega_r"] == pytest.approx(explorer.design.omega_r_hz)
    assert fig.values["reset"] == 0


def test_explorer_zeta_slider_redraws_the_locus(explorer, monkeypatch):
    """A new ζ_r sends a new locus; a move of ω_r does not resend it."""
    fig = explorer.widget
    before = list(fig.series["locus0_1"]["x"])
    sent = []
    monkeypatch.setattr(fig, "send", lambda msg, buffers=None: sent.append(msg))
    fig.set_value("omega_r", explorer.design.omega_r_hz * 1.1)
    assert "locus0_1" not in sent[-1]["series"]     # unchanged: not resent with the move
    fig.set_value("zeta_r", 0.5)
    assert fig.last_error is None and fig.status == ""
    assert "locus0_1" in sent[-1]["series"]
    locus, _ = design_locus(P, n_flex=N_FLEX, zeta_r=0.5)
    assert locus.zeta_r == 0.5
    assert fig.series["locus0_1"]["x"] != before
    assert "design0" in fig.base_series            # the static figure stays
    fig.set_value("zeta_r", 1.0)
    assert fig.series["locus0_1"]["x"] == before


def test_explorer_shows_an_invalid_unstable_design_plainly(explorer):
    """ζ_r = 0.1 at the design ω_r makes d < 0 (eq. 4.23) and the loop unstable: the figure
    says so in its status and draws the growing response, without an error."""
    fig = explorer.widget
    fig.set_values(omega_r=explorer.design.omega_r_hz, zeta_r=0.1)
    assert fig.last_error is None
    assert "d = " in fig.status and "< 0" in fig.status and "UNSTABLE" in fig.status
    assert "unstable" in fig.titles["2"]
    assert not explorer.view.stable and not explorer.view.valid
    fig.set_values(zeta_r=1.0)
    assert fig.status == ""


def test_locus_series_stay_inside_their_views(explorer):
    """What is sent for the close-up lies in (or just beyond) its axes."""
    x = np.array([v for v in explorer.widget.series["locus0_1"]["x"] if v is not None])
    (x0, x1), _ = CLOSE_UP
    assert x.size and x.min() >= x0 - 0.5 * (x1 - x0)


def test_pd_root_locus_plot_returns_its_artists():
    from beamlab import figures
    from beamlab.plotting.hub_pd import pd_root_locus_plot
    locus, dots = design_locus(P)
    fig, ax = figures.new_figure()
    art = pd_root_locus_plot(locus, ax, xlim=CLOSE_UP[0], ylim=CLOSE_UP[1], markers=dots)
    assert len(art["lines"]) == N_FLEX + 1 and len(art["dots"]) == N_FLEX + 1
    assert art["open_loop"] is not None
    n_dots = sum(len(line.get_xdata()) for line in art["dots"])
    assert n_dots == dots.size * 2 * (N_FLEX + 1)


# --- ledger ----------------------------------------------------------------------------------------

def test_ledger_rows_are_as_declared():
    rows = pd_rows.rows()
    ids = {r.id for r in rows}
    for i in range(1, N_FLEX + 1):
        assert {f"hughes1992.table4_2.f_pd_hz.{i}", f"hughes1992.table4_2.zeta_pd.{i}",
                f"hughes1992.table4_2.tau_pd_s.{i}"} <= ids
    assert "hughes1992.table4_2.tau_pd_s.0" in ids
    t = published.load("hughes1992_table4_2")
    for r in rows:
        assert r.as_expected, r.id
        if r.id.startswith("hughes1992.table4_2."):
            _, _, col, mode = r.id.split(".")
            assert r.published == t.value("mode", int(mode), col)


def test_text_claim_rows_follow_the_published_file(published_dir, root_dir):
    """The text's claims get rows once the published text file holds them: 1/2 and 1.85 s
    are declared mismatches, 1.1 Hz a match."""
    import shutil
    for f in (root_dir / "data" / "published").glob("*.csv"):
        shutil.copy(f, published_dir)
    with open(published_dir / "hughes1992_text.csv", "a", encoding="utf-8") as fh:
        fh.write("pd_mode1_damping_ratio,0.5,1 (test)\n"
                 "pd_mode1_freq_hz,1.1,Hz (test)\n"
                 "pd_slowest_real_time_constant_s,1.85,s (test)\n")
    rows = {r.id: r for r in pd_rows.rows()}
    assert rows["hughes1992.text.pd_mode1_damping_ratio"].expected == "mismatch"
    assert rows["hughes1992.text.pd_slowest_real_time_constant_s"].expected == "mismatch"
    assert rows["hughes1992.text.pd_mode1_freq_hz"].expected == "match"
    assert all(r.as_expected for r in rows.values())


def test_text_claims_are_tried_on_every_reading_before_not_reproducible():
    """'close to 1/2', '1.85 s' and 'a factor of three' stay not_reproducible after the
    readings the text allows (Fig. 4.4's two-mode plant, calculated frequencies, decay rates,
    step-response times); '1.1 Hz' and 'six' are predictions that hold."""
    import control as ct
    from beamlab.pd import pd_step_response
    rows = {r.id: r for r in pd_rows.rows() if r.id.startswith("hughes1992.text.pd")}
    for key in ("pd_mode1_damping_ratio", "pd_slowest_real_time_constant_s",
                "pd_mode2_damping_peak_gain"):
        r = rows[f"hughes1992.text.{key}"]
        assert r.kind == "not_reproducible" and not r.ok and "tried" in r.note, key
        assert "two-flexible-mode plant" in r.note and "calculated frequencies" in r.note
    for key in ("pd_mode1_freq_hz", "pd_mode2_damping_gain"):
        assert rows[f"hughes1992.text.{key}"].kind == "prediction"
        assert rows[f"hughes1992.text.{key}"].ok
    tau = rows["hughes1992.text.pd_slowest_real_time_constant_s"]
    assert "1/omega_r1" not in tau.note                    # no numerology with the family start
    # the nearest reading, the hub's 2 % settling time, is in the note and not 1.85 s
    sys = beamlab.plant(P, N_FLEX, units="ad", normalisation="hub_angle")
    p, d = table4_1_gains()
    t = np.arange(3001) / 500.0
    settle = ct.step_info(pd_step_response(sys, p, d, t, reference=1.0).hub_angle_ad, t,
                           final_output=1.0)[
        "SettlingTime"]
    assert f"2 % settling time {settle:.2f} s" in tau.note
    assert abs(settle - tau.published) > tau.tolerance
    # two-flexible-mode plant of Fig. 4.4: the same 0.81 for mode 1 (not 1/2)
    two = beamlab.plant(P, 2, units="ad", normalisation="hub_angle")
    z1 = {mp.mode: mp for mp in pole_table(pd_closed_loop(two, p, d), 2)}["1"].damping_ratio
    assert f"two-flexible-mode plant of Fig. 4.4 {z1:.2f}" in rows[
        "hughes1992.text.pd_mode1_damping_ratio"].note
    assert abs(z1 - 0.5) > 0.25


def test_step_panel_title_gives_rise_and_settling_as_step_info(explorer):
    """The explorer's step title: 0–90 % rise and 2 % settling as control.step_info has them."""
    import control as ct
    view = pd_view_data(P, 1.0)
    info = ct.step_info(view.hub_deg, view.t_s, final_output=STEP_DEG)
    explorer.widget.set_value("omega_r", 1.0)
    assert f"2 % settling {info['SettlingTime']:.2f} s" in explorer.widget.titles["2"]
    explorer.widget.set_value("reset", 1)


# --- the D/A command, and every control over its whole range ---------------------------------

def test_command_panel_shows_the_law_and_flags_saturation(explorer, sys):
    """u(t) is the step's law p(ψ_ref − y) − d ẏ; Table 4.1's stays inside ±2047 AD (1265 AD
    at t = 0⁺ = p ψ_ref), a faster design's is drawn clipped and named in the status."""
    from beamlab.interactive.pd import COMMAND_SHOWN_AD, DA_LIMIT_AD, largest_unsaturated_omega_r
    fig = explorer.widget
    fig.set_value("reset", 1)
    view = explorer.view
    assert not view.saturated and fig.status == ""
    assert view.command_ad[0] == pytest.approx(view.p * STEP_DEG * 512 / 45, rel=1e-9)
    assert "within ±2047 AD" in fig.titles["3"]
    w_max = largest_unsaturated_omega_r(P) / (2 * np.pi)
    assert pd_view_data(P, 0.999 * w_max).saturated is False
    assert pd_view_data(P, 1.001 * w_max).saturated is True
    fig.set_value("omega_r", 4.0)
    assert fig.last_error is None and "D/A SATURATED" in fig.status
    y = np.array(fig.series["command"]["y"], dtype=float)
    assert np.all(np.abs(y) <= COMMAND_SHOWN_AD) and y.max() == COMMAND_SHOWN_AD
    assert explorer.view.peak_command_ad > 10 * DA_LIMIT_AD
    assert "drawn clipped" in fig.titles["3"]
    fig.set_value("reset", 1)


def test_step_panel_has_a_90_percent_line_and_ticks(explorer):
    base = explorer.widget.base_series
    assert base["rise90"]["y"] == [0.9 * STEP_DEG] and "90 %" in base["rise90"]["label"]
    step_panel = explorer.widget.figure["panels"][2]
    assert len(step_panel["x"]["ticks"]) >= 10 and len(step_panel["y"]["ticks"]) >= 5
    assert "rad/s" in explorer.widget.figure["panels"][0]["title"]


def _finite_or_said(fig):
    for key, s in fig.series.items():
        for axis in ("x", "y"):
            values = np.array([np.nan if v is None else v for v in s.get(axis, [])], dtype=float)
            if values.size and not np.all(np.isfinite(values)):
                # a NaN breaks a polyline on purpose (the locus's branches); nothing else
                assert key.startswith("locus"), f"{key}.{axis} holds NaN: {fig.status!r}"


def test_every_control_over_its_whole_range(explorer):
    """ω_r and ζ_r at their ends and at 20 seeded random combinations: no error, nothing
    non-finite drawn, and an unstable, invalid or saturated design said in the status."""
    fig = explorer.widget
    lo, hi = explorer.omega_range_hz
    zs = explorer.zeta_grid
    rng = np.random.default_rng(0)
    cases = [(w, z) for w in (lo, hi) for z in (zs[0], zs[-1])]
    cases += [(float(np.exp(rng.uniform(np.log(lo), np.log(hi)))), float(rng.choice(zs)))
              for _ in range(20)]
    for w, z in cases:
        fig.set_values(omega_r=w, zeta_r=z)
        assert fig.last_error is None, (w, z, fig.last_error)
        _finite_or_said(fig)
        v = explorer.view
        if not v.stable:
            assert "UNSTABLE" in fig.status, (w, z)
        if not v.valid:
            assert "< 0" in fig.status, (w, z)
        if v.saturated:
            assert "D/A SATURATED" in fig.status, (w, z)
        if v.stable and v.valid and not v.saturated:
            assert fig.status == "", (w, z, fig.status)
    fig.set_value("reset", 1)
    assert fig.last_error is None and fig.status == ""
