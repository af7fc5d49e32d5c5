"""Ledger rows of the fibre report (seed 001): Appendix A's departure-angle design and the
vibration compensator of sec. 4.1 (chapter 9).

Appendix A's numbers are checked against its own printed transfer functions (eqs 5, 7, 9),
sec. 4.1's against the beam + motor model of eqs 13–47 with the three gains the report does
not print (``data/vt_fiber1989.toml`` [other]; :func:`beamlab.phase_compensation.
infer_report_gains`). Two rows fixed those gains and are marked ``.inferred`` (they match by
construction); every other row is a prediction. Verdicts are declared here, not derived.
"""
from __future__ import annotations

from .. import published
from ..params import testbed
from ..phase_compensation import (compensator_phase, departure_angles,
                                  report_design, report_factors, report_tf, required_phase)
from ..phase_compensation import wrap_deg
from ..reproduce import Row

__all__ = ["rows", "SEED"]

SEED = "001_be06fe2759450d1f.txt"

_DEPARTURE_NOTE = (
    "does not follow from the printed transfer function: the departure angles computed from "
    "eq. 5 as printed (3.4 s^3 ...) are about +3, +2, +2, +0.5 deg for modes 1-4 (with s^1 "
    "they would be about -179 deg), and from eq. 9 with its negative gain -2.3 about +139 deg "
    "(its 3.3 rad/s pair, mode 1 in frequency order) and -57 deg (the 4.8 rad/s pair); the OCR of both equations is clean, so either the printed plants are not the "
    "ones the figures were drawn for or the angles were read off plots of another model")


def _near(published_deg: float, computed_deg: float) -> float:
    """The computed angle, turned by whole turns to lie within 180 deg of the published one
    (so that the deviation is the angle between them)."""
    return float(published_deg + wrap_deg(computed_deg - published_deg))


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
            note=tol_note))
    # Eq. 6: the phase the compensator must add, from the printed phi_1 = -14 deg (arithmetic),
    # and from the departure angle eq. 5 actually gives.
    dep = published.load("vt_fiber1989_appA_departure_angles")
    phi1 = next(float(r["phi_deg"]) for r in dep.rows
                if r["example"] == "cofs1_mast" and r["mode"] == "1")
    out.append(Row(
        "vt_fiber1989.app_a.required_phase_wrapped", f"{src}, eq. 6",
        "phi_d - phi_1 wrapped, from the printed phi_1 = -14 deg", "deg",
        t.value("quantity", "required_phase_wrapped", "phase_deg"),
        float(required_phase(phi1)), 0.5,
        note="abs 0.5 deg: whole degrees; 194 = -166 (mod 360) is eq. 6's own arithmetic"))
    k, z, p = report_factors(5)
    computed_phi1 = departure_angles((z, p), 1 if k > 0 else -1).angle_deg[0]
    out.append(Row(
        "vt_fiber1989.app_a.required_phase_from_eq5", f"{src}, eq. 6 vs eq. 5",
        "phi_d - phi_1 with phi_1 computed from eq. 5 as printed", "deg",
        t.value("quantity", "required_phase_wrapped", "phase_deg"),
        _near(-166.0, float(required_phase(computed_phi1))), 5.0, expected="mismatch",
        note="eq. 5 gives phi_1 = +3 deg, so about -177 deg (not -166) is needed; the lag "
             "network's -137 deg would then leave the pole departing at about -134 deg. "
             + _DEPARTURE_NOTE))
    return out


def _departure_rows() -> list[Row]:
    t = published.load("vt_fiber1989_appA_departure_angles")
    out = []
    computed = {}
    for example, eq in (("cofs1_mast", 5), ("slewing_beam", 9)):
        k, z, p = report_factors(eq)
        # every complex pole (eq. 9's 3.3 rad/s pair has zeta = 0.37), in frequency order
        computed[example] = departure_angles((z, p), 1 if k > 0 else -1, 1.0).angle_deg
    for r in t.rows:
        ex, mode, eq = r["example"], int(r["mode"]), int(r["equation"])
        out.append(Row(
            f"vt_fiber1989.app_a.departure_deg.{ex}.{mode}",
            f"{SEED} App. A, {'Example 1' if eq == 5 else 'Example 2'}, eq. {eq}, mode {mode}",
            f"open-loop departure angle of mode {mode}'s pole, constant gain (eq. 2)", "deg",
            float(r["phi_deg"]), _near(float(r["phi_deg"]), float(computed[ex][mode - 1])), 5.0,
            expected="mismatch",
            note=("abs 5 deg (whole degrees, probably read off a plot); " if mode == 1 and
                  eq == 5 else "") + ("the printed 180 deg means 'departs satisfactorily'; "
                                      if r["phi_deg"] == "180" else "") + _DEPARTURE_NOTE))
    return out


def _design_rows() -> list[Row]:
    p = testbed("vt_fiber1989")
    d3 = report_design(p, 3)
    d6 = report_design(p, 6)
    t = published.load("vt_fiber1989_phase_targets")
    src = f"{SEED} sec. 4.1, before eq. 50"
    w1, w2 = (float(r["omega_rad_s"]) for r in t.rows)
    ph1, ph2 = (float(r["phase_deg"]) for r in t.rows)
    gains = ("the position, velocity and fibre-loop gains are not printed: inferred once "
             "(data/vt_fiber1989.toml [other] position_gain, velocity_gain, fibre_loop_gain)")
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
            w2, float(d3.uncompensated[1].imag), 1.0, expected="mismatch",
            note="abs 1 rad/s ('about ... at 31 radians per second', whole rad/s): with the "
                 "two gains that give 5 rad/s and -45 deg the second pair lies at 33.8 rad/s; "
                 "no positive velocity gain brings it to 31 rad/s while the first stays at 5"),
        Row("vt_fiber1989.sec4_1.required_phase_deg.1", src + ", phase at 5 rad/s",
            "phase to add at the first pole for a 180-deg departure", "deg", ph1,
            float(d3.required_deg[0]), 10.0, expected="mismatch",
            note="abs 10 deg ('about 60 degrees'): the model needs about 95 deg, whatever the "
                 "velocity gain (91-96 deg over 0.1-5 V s/rad): the first pole is so lightly "
                 "damped that it departs almost vertically. G(j5) adds 23 deg, 'less than 60' "
                 "as the report says"),
    ]
    rows_dc = published.load("vt_fiber1989_damping_change", ("statement",)).rows
    why = ("read as percentage points of the damping ratio, 100 (zeta_c - zeta_u) (the "
           "report's 'increase of 16% in damping' could also mean 16 % of itself: then the "
           "computed increases are about +320 % and +160 %, further off); abs 2 points for a "
           "whole-number percentage and a fibre-loop gain fixed by a rule, not printed")
    for r in rows_dc:
        if not r["damping_change_percent"]:
            continue
        n, mode = int(r["model_modes"]), int(r["mode"])
        d = d3 if n == 3 else d6
        tol = 2.0 if abs(float(r["damping_change_percent"])) >= 1 else 0.1
        note = why if tol == 2.0 else (
            "abs 0.1 point (printed '.5%' / '.2%'); the computed loss of mode 3 is 0.7 point, "
            "of mode 5 under 0.01 point: the sign and order match for mode 3, not the size")
        if mode <= 2:
            note = ("mode 1 reaches zeta = 0.0995 at the chosen (damping-maximising) gain, "
                    "from 0.0238, i.e. +7.6 points, and mode 2 +10.6 points; no stable gain "
                    "gives +16 points. " + why)
        out.append(Row(
            f"vt_fiber1989.sec4_1.damping_change_points.{n}modes.{mode}",
            f"{SEED} sec. 4.1 (Fig. 10 text), {n}-mode model, mode {mode}",
            f"change of mode {mode}'s damping ratio with G(s) of eq. 50, {n}-mode model",
            "percentage points", float(r["damping_change_percent"]),
            float(d.point_change_percent[mode - 1]), tol, expected="mismatch", note=note))
    return out


def rows() -> list[Row]:
    """Appendix A (eqs 5–10) and sec. 4.1 (eq. 50) of the fibre report."""
    return _appendix_rows() + _departure_rows() + _design_rows()
