"""Ledger rows of the fibre report (seed 001): Appendix A's departure-angle design and the
vibration compensator of sec. 4.1 (chapter 9).

Appendix A's numbers are checked against its own printed transfer functions (eqs 5, 7, 9) and
the readings its garbled equations allow (issue 10): eq. 9's second pair at 33 rad/s instead
of the printed 3.3 (``reading``), eq. 5 with a proof-mass actuator's pole pair fitted to the two
printed angles (``reading`` for the two it was fitted to, ``undetermined`` over the pairs that
fit for the rest). Sec. 4.1's numbers are checked against the beam + motor model of eqs 13–47
with the three gains the report does not print (``data/vt_fiber1989.toml`` [other];
:func:`beamlab.fibre_report.infer_report_gains`): two rows fixed k_p and k_v
(``fitted``); every number that depends on an unprinted gain is ``undetermined``, with its range
over the gains (the velocity gain; every stable fibre-loop gain). Verdicts are declared here,
not derived. The design (transfer functions, readings, gains, mode counts, scans) is
:mod:`beamlab.fibre_report`'s.
"""
from __future__ import annotations

import numpy as np

from ..cache import persistent
from .. import published
from ..fibre_report import (CHECK_MODES, COFS_TOLERANCE_DEG, DESIGN_MODES,
                            SLEWING_BEAM_READING, cofs_actuator_scan, cofs_departures,
                            fit_cofs_actuator, report_damping_scan, report_design,
                            report_factors, report_tf, slewing_beam_damping_scan,
                            velocity_gain_scan)
from ..params import testbed
from ..phase_compensation import (DAMPING_READINGS, compensator_phase, departure_angles,
                                  required_phase, wrap_deg)
from . import Row

__all__ = ["rows", "SEED"]

SEED = published.source("vt_fiber1989")


def _near(published_deg: float, computed_deg) -> float:
    """The computed angle, turned by whole turns to lie within 180 deg of the published one
    (so that the deviation is the angle between them)."""
    return float(published_deg + wrap_deg(np.asarray(computed_deg, float) - published_deg))


def _fmt(values, digits: int = 1) -> str:
    """The values as signed numbers, comma separated."""
    return ", ".join(f"{v:+.{digits}f}" for v in values)


def _appendix_rows() -> list[Row]:
    t = published.load("vt_fiber1989_appA_compensator_phase")
    lag = report_tf(7)
    lead = report_tf(8)
    out = []
    src = f"{SEED} App. A, Example 1 (COFS-I mast)"
    tol_note = ("abs 5 deg: 'subtract or add 140 degrees ... which would bring the departure "
                "angle ... in the vicinity of 180', a round number")
    for key, sys, eq in (("lag_compensator_phase", lag, 7), ("lead_compensator_phase", lead, 8)):
        w = t.value("quantity", key, "omega_rad_s")
        out.append(Row(
            f"vt_fiber1989.app_a.{key}", f"{src}, eq. {eq}, phase at {w:g} rad/s",
            f"arg C(j {w:g}) of eq. {eq} ({'lag' if eq == 7 else 'lead = 1/C_lag'})", "deg",
            t.value("quantity", key, "phase_deg"), float(compensator_phase(sys, w)[0]), 5.0,
            note=tol_note, kind="prediction"))
    # Eq. 6: the phase the compensator must add, from the printed phi_1 = -14 deg (arithmetic).
    dep = published.load("vt_fiber1989_appA_departure_angles")
    phi1 = next(float(r["phi_deg"]) for r in dep.rows
                if r["example"] == "cofs1_mast" and r["mode"] == "1")
    out.append(Row(
        "vt_fiber1989.app_a.required_phase_wrapped", f"{src}, eq. 6",
        "phi_d - phi_1 wrapped, from the printed phi_1 = -14 deg", "deg",
        t.value("quantity", "required_phase_wrapped", "phase_deg"),
        float(required_phase(phi1)), 0.5, kind="prediction",
        note="abs 0.5 deg: whole degrees; 194 = -166 (mod 360) is eq. 6's own arithmetic"))
    return out


def _cofs_rows() -> list[Row]:
    """Example 1 read with a proof-mass actuator's pole pair (fitted to phi_1, phi_2)."""
    t = published.load("vt_fiber1989_appA_departure_angles")
    literal = cofs_departures()
    pair = fit_cofs_actuator()
    at_fit = cofs_departures(pair.omega_rad_s, pair.damping)
    lag_fit = cofs_departures(pair.omega_rad_s, pair.damping, compensator=7)
    scan = cofs_actuator_scan(tolerance_deg=COFS_TOLERANCE_DEG)
    k5, z5, p5 = report_factors(5)
    # eq. 5 with s^1 instead of s^3 (the 'misprint of s' reading): two zeros at 0 fewer
    s1 = departure_angles((z5[2:], p5), gain_sign=1).angle_deg
    hypothesis = (
        f"Read with the proof-mass actuator's pole pair the printed eq. 5 lacks: a proof mass "
        f"puts the force m s^2/(s^2 + 2 zeta_a w_a s + w_a^2) on the mast, so with a rate output "
        f"the printed s^3 is expected and the pair is what is missing (printed, eq. 5 is "
        f"improper: degree 9 over 8; with the pair 9 over 10). The pair is not printed: fitted "
        f"to the two printed angles phi_1, phi_2, w_a = {pair.omega_rad_s:.3f} rad/s, zeta_a = "
        f"{pair.damping:.3f}; two fitted parameters reproduce two angles, which is plausibility, "
        f"not proof. Readings tried: literal eq. 5 (s^3, no pair) gives {_fmt(literal)} deg "
        f"for modes 1-4 (every mode leaving to the right); s^1 for s^3 gives {_fmt(s1)} deg")
    st = published.load("vt_fiber1989_appA_compensated_departures", ("statement",))
    checks = {f"mode {m}": np.abs(wrap_deg(scan.departure_deg[:, m - 1] - 180.0)) <= 5.0
              for m in (3, 4)}
    for r in st.rows:
        if r["phi_deg"] not in (None, ""):
            a = scan.lag_deg if int(r["compensator"]) == 7 else scan.lead_deg
            checks[f"mode {r['mode']} with C_{'lag' if int(r['compensator']) == 7 else 'lead'}"] = (
                np.abs(wrap_deg(a[:, int(r["mode"]) - 1] - float(r["phi_deg"]))) <= 5.0)
    together = int(np.max(np.sum(list(checks.values()), axis=0)))
    joint = (f" Jointly: no one pair gives more than {together} of the {len(checks)} angles "
             f"{', '.join(checks)} within 5 deg of 180, so these rows hold separately, not "
             "together.")
    out = []
    for r in (r for r in t.rows if r["example"] == "cofs1_mast"):
        mode = int(r["mode"])
        pub = float(r["phi_deg"])
        src = f"{SEED} App. A, Example 1, eq. 5, mode {mode}"
        quantity = (f"open-loop departure angle of mode {mode}'s pole, constant gain (eq. 2), "
                    "eq. 5 with a fitted actuator pair")
        rid = f"vt_fiber1989.app_a.departure_deg.cofs1_mast.{mode}"
        if mode <= 2:
            out.append(Row(rid, src, quantity, "deg", pub, _near(pub, at_fit[mode - 1]), 5.0,
                           kind="reading",
                           note="abs 5 deg (whole degrees, probably read off a plot). Matches "
                                "by construction: this angle is one of the two the pair was "
                                "fitted to. " + hypothesis))
        else:
            lo, hi = scan.span("departure", mode, near_deg=pub)
            ok = lo - 5.0 <= pub <= hi + 5.0
            out.append(Row(
                rid, src, quantity, "deg", pub, _near(pub, at_fit[mode - 1]), 5.0,
                expected="match" if ok else "mismatch", kind="undetermined",
                range_computed=(lo, hi),
                note=(f"printed 'depart satisfactorily at 180'; abs 5 deg. The range is over "
                      f"the {scan.omega_rad_s.size} actuator pairs of the grid that give phi_1, "
                      f"phi_2 within 5 deg of the printed (w_a {scan.omega_rad_s.min():.2f}-"
                      f"{scan.omega_rad_s.max():.2f} rad/s, zeta_a {scan.damping.min():.2f}-"
                      f"{scan.damping.max():.2f}): mode {mode} then departs at "
                      f"{lo - 360:+.1f} to {hi - 360:+.1f} deg, into the left half plane"
                      + (", within 5 deg of 180" if ok else
                         f", {lo - pub:.0f}-{hi - pub:.0f} deg from 180") + "." + joint
                      + " " + hypothesis)))
    for r in st.rows:
        if r["phi_deg"] is None or r["phi_deg"] == "":
            continue
        mode, comp, pub = int(r["mode"]), int(r["compensator"]), float(r["phi_deg"])
        which = {7: "lag", 8: "lead"}[comp]
        lo, hi = scan.span(which, mode, near_deg=pub)
        lit = cofs_departures(compensator=comp)[mode - 1]
        fit_val = lag_fit if comp == 7 else cofs_departures(pair.omega_rad_s, pair.damping,
                                                            compensator=comp)
        ok = lo - 5.0 <= pub <= hi + 5.0
        out.append(Row(
            f"vt_fiber1989.app_a.{which}_departure_deg.cofs1_mast.{mode}",
            f"{SEED} App. A, Example 1, eqs 5 and {comp}, mode {mode}",
            f"departure angle of mode {mode} with C_{which} (eq. {comp}), eq. 5 with a fitted "
            "actuator pair", "deg", pub, _near(pub, fit_val[mode - 1]), 5.0,
            expected="match" if ok else "mismatch", kind="undetermined", range_computed=(lo, hi),
            note=(f"printed '{r['statement']}'; abs 5 deg. Over the actuator pairs that fit "
                  f"phi_1, phi_2 to 5 deg the mode departs at {lo:.1f}-{hi:.1f} deg with "
                  f"C_{which}; C_lead sends it to "
                  f"{_fmt([scan.span('lead', mode)[0], scan.span('lead', mode)[1]])} deg, away "
                  f"from 180 ('the wrong direction', as printed). Literal eq. 5 with C_{which}: "
                  f"{lit:+.1f} deg." + joint + " " + hypothesis)))
    return out


def _slewing_rows() -> list[Row]:
    """Example 2 (eq. 9), read with (s + 1.3)^2 + 33^2 for the printed 3.3^2."""
    t = published.load("vt_fiber1989_appA_departure_angles")
    k9, z9, p9 = report_factors(9)
    kr, zr, pr = report_factors(9, reading=SLEWING_BEAM_READING)
    literal = departure_angles((z9, p9), gain_sign=1 if k9 > 0 else -1, max_damping=1.0)
    read = departure_angles((zr, pr), gain_sign=1 if kr > 0 else -1)
    c10 = report_tf(10)
    add = compensator_phase(c10, read.freq_rad_s)
    d3 = report_design(testbed("vt_fiber1989"))
    out = []
    for r in (r for r in t.rows if r["example"] == "slewing_beam"):
        mode = int(r["mode"])
        pub = float(r["phi_deg"])
        out.append(Row(
            f"vt_fiber1989.app_a.departure_deg.slewing_beam.{mode}",
            f"{SEED} App. A, Example 2, eq. 9, mode {mode}",
            f"open-loop departure angle of mode {mode}'s pole, constant gain (eq. 2), eq. 9 "
            "read with 33 rad/s", "deg", pub, _near(pub, read.angle_deg[mode - 1]), 5.0,
            kind="reading",
            note=("abs 5 deg (whole degrees). Reproduced only with eq. 9's second pair read "
                  "(s+1.3)^2 + 33^2, not the printed 3.3^2 (a decimal point too many): the modes "
                  f"then lie at {_fmt(read.freq_rad_s, 1)} rad/s (zeta {_fmt(read.damping, 3)}), "
                  f"where the workbook's own fibre model puts them "
                  f"({_fmt(d3.uncompensated[:2].imag, 1)} rad/s), and eq. 10 adds "
                  f"{add[0]:+.1f} deg to mode 1 and {add[1]:+.1f} deg to mode 2, 'phase added "
                  "... phase subtracted' as the text says. Literal eq. 9 (3.3^2) gives "
                  f"{_fmt(literal.angle_deg)} deg at its {_fmt(literal.freq_rad_s, 1)} rad/s "
                  f"pairs (zeta {_fmt(literal.damping, 2)}: the 3.3 rad/s pair has zeta 0.37, "
                  "which App. A's Remark 2 excludes from the departure-angle argument)")))
    return out


def _design_rows() -> list[Row]:
    p = testbed("vt_fiber1989")
    d3 = report_design(p)
    t = published.load("vt_fiber1989_phase_targets")
    src = f"{SEED} sec. 4.1, before eq. 50"
    w1, w2 = (float(r["omega_rad_s"]) for r in t.rows)
    ph1, ph2 = (float(r["phase_deg"]) for r in t.rows)
    gains = ("the position, velocity and fibre-loop gains are not printed: inferred once "
             "(data/vt_fiber1989.toml [other] position_gain, velocity_gain, fibre_loop_gain)")
    kvs = velocity_gain_scan(p)
    kv_range = f"k_v {kvs.kv.min():g}-{kvs.kv.max():g} V s/rad, k_p re-solved for {w1:g} rad/s"
    w2_lo, w2_hi = float(kvs.second_pole_rad_s.min()), float(kvs.second_pole_rad_s.max())
    r1 = kvs.required_deg[:, 0]
    kr, zr, pr = report_factors(9, reading=SLEWING_BEAM_READING)
    out = [
        Row("vt_fiber1989.sec4_1.first_pole_rad_s.inferred", src + ", first pole frequency",
            "Im s of the first lightly damped pole, uncompensated 3-mode system", "rad/s",
            w1, float(d3.uncompensated[0].imag), 0.05,
            note="INFERRED, not a reproduction: this frequency fixed the position gain, so it "
                 "matches by construction. " + gains,
            kind="fitted", fitted_to="vt_fiber1989.position_gain"),
        Row("vt_fiber1989.sec4_1.required_phase_deg.2.inferred", src + ", phase at 31 rad/s",
            "phase to add at the second pole for a 180-deg departure", "deg", ph2,
            float(d3.required_deg[1]), 0.5,
            note="INFERRED, not a reproduction: this phase fixed the velocity gain. " + gains,
            kind="fitted", fitted_to="vt_fiber1989.velocity_gain"),
        Row("vt_fiber1989.sec4_1.second_pole_rad_s", src + ", second pole frequency",
            "Im s of the second lightly damped pole, uncompensated 3-mode system", "rad/s",
            w2, float(d3.uncompensated[1].imag), 1.0, expected="mismatch", kind="undetermined",
            range_computed=(w2_lo, w2_hi),
            note=f"abs 1 rad/s ('about ... at 31 radians per second', whole rad/s). The "
                 f"velocity gain is not printed: over {kv_range}, the second pair lies at "
                 f"{w2_lo:.2f}-{w2_hi:.2f} rad/s, never at 31 (computed value: the recorded "
                 f"gains). The report's own App. A eq. 9, read with 33 rad/s, puts it at "
                 f"{pr[pr.imag > 0].imag.max():g} rad/s, also above 31"),
        Row("vt_fiber1989.sec4_1.required_phase_deg.1", src + ", phase at 5 rad/s",
            "phase to add at the first pole for a 180-deg departure", "deg", ph1,
            float(d3.required_deg[0]), 10.0, expected="mismatch", kind="undetermined",
            range_computed=(float(r1.min()), float(r1.max())),
            note=f"abs 10 deg ('about 60 degrees'). Over {kv_range} the model needs "
                 f"{r1.min():.1f}-{r1.max():.1f} deg: the first pole is so lightly damped that "
                 "it departs almost vertically. G(j5) adds 23 deg, 'less than 60' as the "
                 "report says"),
    ]
    return out + _damping_rows(p)


def _damping_rows(p) -> list[Row]:
    """Sec. 4.1's damping changes: every one depends on the fibre-loop gain, not printed."""
    scans = {DESIGN_MODES: report_damping_scan(p),
             CHECK_MODES: report_damping_scan(p, n_modes=CHECK_MODES)}
    k_rec = report_design(p).loop_gain
    eq9 = slewing_beam_damping_scan()
    eq9_c10 = slewing_beam_damping_scan(compensator=10)
    eq9_lit = slewing_beam_damping_scan(reading="printed")
    rows_dc = published.load("vt_fiber1989_damping_change", ("statement",)).rows
    printed = {(int(r["model_modes"]), int(r["mode"])): float(r["damping_change_percent"])
               for r in rows_dc if r["damping_change_percent"]}
    first, second = printed[(3, 1)], printed[(3, 2)]
    label = {"points": "percentage points, 100 (zeta_c - zeta_u)",
             "relative": "percent of itself, 100 (zeta_c / zeta_u - 1)"}
    out = []
    for (n, mode), value in printed.items():
        s = scans[n]
        for reading in DAMPING_READINGS:
            lo, hi = s.change_range(mode, reading)
            tol = 2.0 if abs(value) >= 1 else 0.1
            ok = lo - tol <= value <= hi + tol
            note = (f"the fibre-loop gain is not printed: the range is over every stable gain, "
                    f"0 < k < {s.stability_limit:.0f} V s/rad ({n}-mode model); computed: "
                    f"the workbook's rule (maximise mode 1's damping, k = {k_rec:.0f} V s/rad). "
                    f"Read as {label[reading]}; abs {tol:g} for a "
                    + ("whole-number percentage. " if tol == 2.0 else "printed '.5%' / '.2%'. ")
                    + ("In range: some stable gain gives it. " if ok else
                       "Out of range: no stable gain gives it. ")
                    + "Whether the two printed increases hold at one gain is the test of "
                      "vt_fiber1989.sec4_1.damping_change.2.given_first")
            rid = (f"vt_fiber1989.sec4_1.damping_change_{reading}.{n}modes.{mode}")
            out.append(Row(
                rid, f"{SEED} sec. 4.1 (Fig. 10 text), {n}-mode model, mode {mode}",
                f"change of mode {mode}'s damping ratio with G(s) of eq. 50, {n}-mode model, "
                f"{reading}", "%" if reading == "relative" else "percentage points", value,
                s.change_at_gain(abs(k_rec), mode, reading), tol,
                expected="match" if ok else "mismatch", kind="undetermined",
                range_computed=(lo, hi), note=note))
    # gain-independent: the ratio of the two increases, over the stable gains
    half = published.half_unit("16")
    ratio_pub = second / first
    ratio_tol = (second + half) / (first - half) - ratio_pub
    for plant, s, choice, choice_text in (
            ("eq9", eq9, None, "the gain at which mode 1's increase is the printed 16"),
            ("model", scans[DESIGN_MODES], abs(k_rec),
             f"the workbook's rule, k = {k_rec:.0f} V s/rad")):
        for reading in DAMPING_READINGS:
            lo, hi = s.ratio_range(reading)
            k = s.gain_for_change(1, first, reading) if choice is None else choice
            if np.isnan(k):
                k = abs(k_rec)
            c = s.change_at_gain(k, 2, reading) / s.change_at_gain(k, 1, reading)
            lo, hi = min(lo, c), max(hi, c)          # the choice is one of the gains scanned
            ok = lo - ratio_tol <= ratio_pub <= hi + ratio_tol
            band = np.abs(s.ratio(reading) - ratio_pub) <= ratio_tol
            if band.any():
                c1 = s.change(reading)[band, 0]
                share = f"{band.mean():.0%}" if band.mean() >= 0.01 else "under 1 %"
                band_text = (f"It is within the printed band at {share} of the stable "
                             f"gains, where mode 1 gains {c1.min():.1f}-{c1.max():.1f} "
                             f"({'points' if reading == 'points' else '%'}), against the "
                             f"printed {first:g}. ")
            else:
                band_text = "It is never within the printed band. "
            where = ("App. A eq. 9 read with 33 rad/s (the report's own transfer function of "
                     "this testbed) with eq. 50's G(s)" if plant == "eq9" else
                     "the workbook's 3-mode fibre model with eq. 50's G(s)")
            out.append(Row(
                f"vt_fiber1989.sec4_1.damping_increase_ratio.{plant}.{reading}",
                f"{SEED} sec. 4.1 (Fig. 10 text), modes 2 : 1",
                f"ratio of mode 2's to mode 1's damping increase ({reading}), {where}", "1",
                ratio_pub, float(c), ratio_tol,
                expected="match" if ok else "mismatch", kind="undetermined",
                range_computed=(lo, hi),
                note=(f"printed 28/16 = {ratio_pub:.3f}, abs {ratio_tol:.3f} from the rounding "
                      f"of two whole-number percentages. The ratio does not depend on the "
                      f"gain's scale, but it does vary along the locus: over every stable gain "
                      f"(0 < k < {s.stability_limit:.4g}) at which both modes gain damping it is "
                      f"{lo:.3f}-{hi:.3f}; computed: at {choice_text}. "
                      + ("In range. " if ok else "Out of range: no stable gain gives this ratio. ")
                      + band_text
                      + f"Plant: {where}")))
    # joint test: the gain the first number fixes, and the second number it then predicts
    tried = []
    for name, s in (("the workbook's 3-mode model", scans[DESIGN_MODES]),
                    ("eq. 9 read with 33 rad/s, G of eq. 50", eq9),
                    ("eq. 9 read with 33 rad/s, C of eq. 10", eq9_c10),
                    ("literal eq. 9 (3.3 rad/s), G of eq. 50", eq9_lit)):
        for reading in DAMPING_READINGS:
            k = s.gain_for_change(1, first, reading)
            if np.isnan(k):
                lo, hi = s.change_range(1, reading)
                tried.append((name, reading, np.nan, f"mode 1 never gains {first:g} "
                              f"(at most {hi:.1f})"))
            else:
                v = s.change_at_gain(k, 2, reading)
                tried.append((name, reading, v, f"{v:.1f} (k = {k:.4g})"))
    best = min((t for t in tried if not np.isnan(t[2])), key=lambda t: abs(t[2] - second))
    lit_up = eq9_lit.zeta_uncompensated
    out.append(Row(
        "vt_fiber1989.sec4_1.damping_change.2.given_first",
        f"{SEED} sec. 4.1 (Fig. 10 text), 3-mode model, modes 1 and 2",
        "mode 2's damping increase at the gain at which mode 1's is the printed 16",
        "%", second, float(best[2]), 2.0, expected="mismatch", kind="not_reproducible",
        note=("The gain is not printed, but the two increases are stated for one gain ('a "
              "particular gain setting'): the first fixes it, the second is then a prediction. "
              "abs 2. Readings tried (plant, reading of '%': mode 2's increase): "
              + "; ".join(f"{n}, {r}: {txt}" for n, r, _, txt in tried)
              + f" (the literal eq. 9's modes are its 3.3 and 4.8 rad/s pairs, zeta "
                f"{lit_up[0]:.2f} and {lit_up[1]:.3f}). Computed: the closest, {best[0]}, "
                f"{best[1]}")))
    return out


@persistent
def rows() -> list[Row]:
    """Appendix A (eqs 5–10) and sec. 4.1 (eq. 50) of the fibre report.

    Returns
    -------
    list of Row
        The ledger rows, App. A's first.
    """
    return _appendix_rows() + _cofs_rows() + _slewing_rows() + _design_rows()
