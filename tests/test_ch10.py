"""Chapter 10: its self-checks and the two explorers' callbacks (set a control, read the
series' data)."""
import numpy as np
import pytest

import beamlab
from beamlab import drivetrain as dt
from beamlab import pzt, pzt_paper
from beamlab.exercises import ch10
from beamlab.interactive.pzt import LqrExplorer, SlewExplorer, lqr_view_data
from beamlab.pzt_paper import DISTURBANCE_N

P = beamlab.testbed("rpi_pzt1994")


def _first_interior_max_cm(curve, x):
    i = np.nonzero((curve[1:-1] > curve[:-2]) & (curve[1:-1] >= curve[2:]))[0][0] + 1
    return 100 * x[i]


def test_check_five_mode_site():
    """Exercise 10.1 asks for Table 1's rule with five modes (the chapter prints Table 1's three-
    and four-mode sites above it): the signed superposition's first interior maximum is right
    to 0.05 cm; the unsigned sum, Table 1's own x_2 and metres are each named."""
    x = np.linspace(0, P.length, 20001)
    site = _first_interior_max_cm(np.abs(pzt.superposed_strain(P, 5, x)), x)
    assert ch10.check_five_mode_site(site).ok is True
    assert ch10.check_five_mode_site(site + 0.04).ok is True
    assert ch10.check_five_mode_site(site + 0.08).ok is False
    assert ch10.check_five_mode_site(...).ok is None
    # not Table 1's number: the answer is not printed above the exercise
    for n in (3, 4):
        x2 = 100 * pzt.placement(P, n).x_m[1]
        assert abs(x2 - site) > 1.0
        assert f"modes 1–{n}" in ch10.check_five_mode_site(x2).message
    unsigned = _first_interior_max_cm(
        np.abs(pzt.clamped_free_modes(P, 5).shape(x, derivative=2)[1:]).sum(axis=0), x)
    assert abs(unsigned - site) > 1.0
    assert "|ψ_i''|" in ch10.check_five_mode_site(unsigned).message
    assert "metres" in ch10.check_five_mode_site(site / 100).message
    wrong = ch10.check_five_mode_site(50.0)
    assert wrong.ok is False and "too large" in wrong.message


def test_check_table_b_slip():
    """The thickness with which eq. 13's last form, read literally, gives Table B's 89.6 Hz:
    right within 0.2 % (and close to Table C's printed 32 mm); keeping 1/l², keeping
    1/sqrt(12), the correct formula and Hz taken as rad/s are each named."""
    f1 = beamlab.published.load("rpi_pzt1994_tableB").value("mode", 1, "f_hz")
    t = 2 * np.pi * f1 / (1.8751**2 * np.sqrt(P.youngs_modulus / P.density))
    assert ch10.check_table_b_slip(t).ok is True
    assert ch10.check_table_b_slip(...).ok is None
    assert abs(t / P.other["thickness_printed_si"].value - 1) < 0.02
    assert "1/l²" in ch10.check_table_b_slip(t * P.length**2).message
    assert "sqrt(I/A)" in ch10.check_table_b_slip(t * np.sqrt(12)).message
    assert "correct formula" in ch10.check_table_b_slip(t * np.sqrt(12) * P.length**2).message
    assert "2 pi" in ch10.check_table_b_slip(t / (2 * np.pi)).message
    assert ch10.check_table_b_slip(P.other["thickness_printed_si"].value).ok is False


def test_check_breakaway_gear_ratio_and_torsional_frequency():
    o = P.other
    t_max = 10.0 * P.amp_motor_gain_nm_per_v
    n = (o["static_friction"].value + o["added_friction"].value) / t_max
    assert ch10.check_breakaway_gear_ratio(n).ok is True
    assert n == pytest.approx(pzt_paper.breakaway_gear_ratio(P))
    assert "static friction" in ch10.check_breakaway_gear_ratio(
        o["added_friction"].value / t_max).message
    assert "dynamic" in ch10.check_breakaway_gear_ratio(
        (o["dynamic_friction"].value + o["added_friction"].value) / t_max).message
    assert "inverse" in ch10.check_breakaway_gear_ratio(1 / n).message
    i_tot = P.hub_inertia + P.mass_per_length * ((0.05715 + P.length) ** 3 - 0.05715**3) / 3
    f = np.sqrt(1 / o["compliance"].value / i_tot) / (2 * np.pi)
    assert ch10.check_torsional_frequency(f).ok is True
    assert "rad/s" in ch10.check_torsional_frequency(2 * np.pi * f).message
    # The locked-motor torsional mode of the simulation model lies near this rigid estimate.
    lin = dt.linear_matrices(P, dt.DriveTrainOptions(n_modes=pzt_paper.SIM_MODES,
                                                     compliance_rad_per_nm=o["compliance"].value,
                                                     motor_locked=True))
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(lin.M, lin.K0 + lin.k * lin.Ks)).real)
    f_sim = np.sqrt(w2[w2 > 1e-6]) / (2 * np.pi)
    assert np.min(np.abs(f_sim - f)) / f < 0.1


def test_lqr_explorer_moves():
    """Each control changes the plotted data; the PZT curve is the with-PZT design's response."""
    e = LqrExplorer(P)
    w = e.widget
    before = list(w.series["with"]["y"])
    w.set_value("pzt_weight", 0.05)
    assert w.series["with"]["y"] != before
    view = lqr_view_data(P, modal_weight=1.0, pzt_weight=0.05, disturbance="step", freq_hz=10.0)
    np.testing.assert_allclose(w.series["with"]["y"], 1e3 * view.with_pzt.tip_m[::2], rtol=1e-5,
                               atol=1e-9)
    without = list(w.series["without"]["y"])
    w.set_value("modal_weight", 10.0)
    assert w.series["without"]["y"] != without
    w.set_value("disturbance", "square")
    y = np.array(w.series["with"]["y"], dtype=float)
    assert np.any(y < 0) and np.any(y > 0)
    w.set_value("freq_hz", 2.5)
    assert "2.5 Hz" in w.titles["0"]
    peak = max(abs(v) for key in ("v1", "v2") for v in w.series[key]["y"])
    assert (w.status.startswith("PZTs saturated") == (peak > e.v_lim)), w.status
    assert f"{DISTURBANCE_N:g} N" in w.titles["0"]
    # Cheaper PZT volts damp mode 2 more (the damping ratios are in the text).
    assert "→" in w.text
    # The PZT panel draws the with-PZT response's commands, pair by pair.
    view = lqr_view_data(P, modal_weight=10.0, pzt_weight=0.05, disturbance="square",
                         freq_hz=2.5)
    np.testing.assert_allclose(w.series["v2"]["y"], view.with_pzt.pzt_v[1, ::2], rtol=1e-5,
                               atol=1e-9)
    with pytest.raises(ValueError, match="pzt_weight"):
        lqr_view_data(P, modal_weight=1.0, pzt_weight=1e4, disturbance="step", freq_hz=1.0)


def test_slew_explorer_cases():
    """The drop-down switches between the precomputed cases; under the added friction the
    direct-drive hub never moves (the error stays 90°, and the panel says why); the PZT loop
    lowers the residual strain in every case where the beam moves."""
    s = SlewExplorer(P)
    w = s.widget
    finals = {}
    for case in pzt_paper.CASES:
        w.set_value("case", case)
        # the PD law asks for more than 10 V at the start of every slew: the status says so
        assert w.status.startswith("motor saturated") and s.views[case].motor_limit_s > 0
        err_with = np.array(w.series["tip_with"]["y"], dtype=float)   # 90° − end-tip angle
        finals[case] = err_with[-1]
        v = s.views[case]
        note = w.series["note"]
        if case == "stiction":
            assert not v.hub_moved and "never moves" in note["text"][0]
            assert "whole" in w.status and v.motor_limit_s == pytest.approx(
                pzt_paper.SLEW_DURATION_S, abs=0.01)
            assert v.summary[True]["residual_rms_ue"] == v.summary[False]["residual_rms_ue"] == 0
        else:
            assert v.hub_moved and note["text"] == []
            assert v.summary[True]["residual_rms_ue"] < v.summary[False]["residual_rms_ue"]
    assert finals["stiction"] == pytest.approx(90.0) and finals["none"] > 0
    assert "2.271" in s.labels["stiction"]
    assert s.update("gears")["status"].startswith("unknown")


def test_checks_accept_the_precision_their_questions_state():
    """10.1 to 1 decimal place, 10.2–10.4 to 3 significant figures: the rounded answers pass,
    too few digits is "close", numbers from the question are refused; 10.4 names the rotor
    on the spring."""
    e = ch10.check_five_mode_site.expected()
    assert e.decimals == 1 and ch10.check_five_mode_site(round(e.value, 1)).ok is True
    for check in (ch10.check_table_b_slip, ch10.check_breakaway_gear_ratio,
                  ch10.check_torsional_frequency):
        e = check.expected()
        assert e.sig_figs == 3 and check(float(f"{e.value:.3g}")).ok is True, check.exercise
        short = check(float(f"{e.value:.2g}"))
        assert short.ok is False, check.exercise
    assert "given in the question" in ch10.check_table_b_slip(
        P.other["thickness_printed_si"].value).message
    assert "given in the question" in ch10.check_torsional_frequency(0.14).message
    rotor = ch10.check_torsional_frequency(pzt_paper.rotor_spring_hz(P))
    assert rotor.ok is False and "rotor" in rotor.message


def test_hints_of_the_compare_parts():
    for label in ("Exercise 10.2", "Exercise 10.4"):
        h = ch10.hint(label)
        assert h.summary == f"Hint for {label}" and h.body
    with pytest.raises(KeyError, match="Exercise 10.4"):
        ch10.hint("Exercise 10.1")


def _finite_series(w, values):
    for name, series in w.series.items():
        for key in ("x", "y"):
            if key in series:
                assert np.all(np.isfinite(np.asarray(series[key], dtype=float))), (values, name)


def test_lqr_explorer_frequency_is_disabled_under_a_step():
    """A step disturbance has no frequency: the callback disables the slider (and says so in
    the text until the widget shows disabled controls); every other shape enables it."""
    e = LqrExplorer(P)
    r = e.update(1.0, 1.0, "step", 10.0)
    assert r["disabled"] == {"freq_hz": True} and "a step has no frequency" in r["text"]
    for kind in ("sine", "square", "step+sine"):
        r = e.update(1.0, 1.0, kind, 10.0)
        assert r["disabled"] == {"freq_hz": False} and "no frequency" not in r["text"]


def test_lqr_legend_names_the_limit_and_the_curves_differ_in_dash():
    e = LqrExplorer(P)
    w = e.widget
    band = w.base_series["limit"]
    assert "150 V" in band["label"] and band["y"] == [-e.v_lim] and band["y2"] == [e.v_lim]
    assert w.series["without"]["dash"] and not w.series["with"].get("dash")


def test_lqr_explorer_every_control_over_its_whole_range():
    """Every control at its minimum and maximum and in a seeded random sample of combinations:
    no error, nothing non-finite drawn, and the status says when the PZTs saturate."""
    e = LqrExplorer(P)
    w = e.widget
    spec = {c["name"]: c for c in w.controls}
    kinds = [v for _, v in spec["disturbance"]["options"]]
    lo_w, hi_w = spec["modal_weight"]["min"], spec["modal_weight"]["max"]
    settings = [dict(modal_weight=a, pzt_weight=b, disturbance=d, freq_hz=f)
                for a, b in ((lo_w, lo_w), (hi_w, hi_w), (lo_w, hi_w))
                for d, f in (("sine", spec["freq_hz"]["min"]), ("square", spec["freq_hz"]["max"]),
                             ("step", spec["freq_hz"]["max"]))]
    rng = np.random.default_rng(0)
    for _ in range(20):
        settings.append(dict(modal_weight=float(np.exp(rng.uniform(np.log(lo_w), np.log(hi_w)))),
                             pzt_weight=float(np.exp(rng.uniform(np.log(lo_w), np.log(hi_w)))),
                             disturbance=str(rng.choice(kinds)),
                             freq_hz=float(rng.uniform(spec["freq_hz"]["min"],
                                                       spec["freq_hz"]["max"]))))
    for values in settings:
        w.set_values(**values)
        assert w.last_error is None, (values, w.last_error)
        _finite_series(w, values)
        view = e.view
        if view.with_pzt is None:
            assert w.status, values
        else:
            peak = float(np.abs(view.with_pzt.pzt_v).max())
            assert w.status.startswith("PZTs saturated") == (peak > e.v_lim), (values, w.status)


def test_slew_explorer_every_case_draws_finite_series():
    """The drive-train chooser over all its options (it has no other control)."""
    s = SlewExplorer(P)
    w = s.widget
    for _, case in w.controls[0]["options"]:
        w.set_value("case", case)
        assert w.last_error is None
        _finite_series(w, case)
        assert w.status.startswith("motor saturated")
        assert w.series["tip_without"]["dash"] and not w.series["tip_with"].get("dash")
