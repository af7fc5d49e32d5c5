"""Ledger rows of the drive-train paper (seed 002): clamped-free roots, Table 1, Table B, and
the experiments' claims that depend on the unprinted gear ratio.

* The roots αl of eq. 12's frequency equation, printed in the text after eq. 12 (kept in
  ``data/rpi_pzt1994.toml`` [other] clamped_free_roots): predictions.
* Table 1's optimal sites and strain maxima from the superposed modal strain of modes 1–3 and
  1–4 (:func:`beamlab.pzt.placement`): predictions. The shapes are scaled to equal tip
  deflection (ψ_i(l) = 1, the paper's assumption (ii): equal shape maxima stand for equal
  participation). The printed "absolute strain maxima" are of an un-normalised superposition
  whose scale is not given, so the RATIOS to the clamp value are compared, not the
  microstrains.
* Table B against Table C (:func:`beamlab.pzt.table_b_readings`): no physical reading of Table
  C gives Table B (the beam's clamped-free fundamental is 2.73 Hz, Table B prints 89.6 Hz);
  eq. 13's last form evaluated literally, with the dimensionless roots, without 1/l² and
  1/√12, and with Table C's own "~32 mm", does: ``reading`` rows. Table B's frequency
  RATIOS are the clamped-free ones: predictions.
* Figs 13–14 (the slew under the added 2.271 N m friction) and Figs 17–18 (compliance) over
  the unprinted gear ratio (:func:`beamlab.pzt_paper.gear_scan`): ``undetermined`` rows.

Every choice (the modes superposed, the Table B reading, the cases, the scan) is
:mod:`beamlab.pzt_paper`'s.
"""
from __future__ import annotations

import numpy as np

from ..cache import persistent
from .. import published
from ..params import testbed
from ..pzt import clamped_free_roots, placement, table_b_readings
from ..pzt_paper import (GEAR_RATIO, PLACEMENT_MODES, TABLE_B_READING, breakaway_gear_ratio,
                         gear_scan, rotor_spring_hz)
from . import Row

__all__ = ["rows", "SEED", "TABLE_C_PRINTED_SI"]

SEED = published.source("rpi_pzt1994")

#: Table C's SI column as printed, for the inputs of the Table B reading: the data file's
#: key, the printed string and the factor to SI ("~32 mm", "70 GPa", "2.7 Mg/m³"). Their
#: half units bound what the reading can claim (:func:`_reading_tolerance`).
TABLE_C_PRINTED_SI = {"thickness_printed_si": ("32", 1e-3), "youngs_modulus": ("70", 1e9),
                      "density": ("2.7", 1e3)}


def _roots() -> list[Row]:
    p = testbed("rpi_pzt1994")
    printed = p.other["clamped_free_roots"].value
    computed = clamped_free_roots(len(printed))
    return [Row(f"rpi_pzt1994.eq12.root.{i}", f"{SEED} text after eq. 12, root {i}",
                f"clamped-free root alpha_{i} l of 1 + cos(al) cosh(al) = 0", "1",
                float(printed[i - 1]), float(computed[i - 1]), 5e-5,
                note="abs 5e-5: half a unit in the fourth decimal printed", kind="prediction")
            for i in range(1, len(printed) + 1)]


def _table1() -> list[Row]:
    p = testbed("rpi_pzt1994")
    t = published.load("rpi_pzt1994_table1")
    out = []
    for n in PLACEMENT_MODES:
        label = f"1-{n}"
        res = placement(p, n)
        printed = [r for r in t.rows if r["entry"].split("/")[0] == label]
        if len(printed) != len(res.x_m):
            raise RuntimeError(f"Table 1 modes {label}: {len(printed)} printed sites but the "
                               f"superposition has {len(res.x_m)} maxima")
        strain0 = float(printed[0]["strain_max_microstrain"])
        for j, row in enumerate(printed):
            site = row["entry"].split("/")[1]
            out.append(Row(
                f"rpi_pzt1994.table1.site_cm.modes_{label.replace('-', '_')}.{site}",
                f"{SEED} Table 1, modes {label}, {site}, distance from the clamped end (SI)",
                f"site of the |strain| maximum {site} of the superposed modes {label} "
                "(unit-tip shapes)", "cm", float(row["x_cm"]), float(res.x_m[j] * 100), 0.1,
                note="abs 0.1 cm: the chapter's site tolerance (the SI column has 0.01 cm; "
                     "its English column rounds differently by up to 0.01 cm)",
                kind="prediction"))
            if j == 0:
                continue
            out.append(Row(
                f"rpi_pzt1994.table1.strain_ratio.modes_{label.replace('-', '_')}.{site}",
                f"{SEED} Table 1, modes {label}, {site} / x_1, absolute strain maxima",
                f"|strain| at {site} over |strain| at the clamp, superposed modes {label}",
                "1", float(row["strain_max_microstrain"]) / strain0, float(res.ratio[j]),
                1e-3, "rel",
                note="rel 0.1 %: the printed maxima have four digits (rounding alone gives "
                     "0.05-0.07 % on a ratio) and come from the authors' own evaluation; "
                     "ratios, because the printed microstrains are of an un-normalised "
                     "superposition of unstated scale", kind="prediction"))
    return out


def _reading_tolerance(p, printed_f: str) -> float:
    """Relative tolerance of the Table B reading: the half units of its printed inputs,
    propagated (f ∝ t √(E/ρ): t's whole, E's and ρ's halves), plus Table B's own half unit."""
    rel = 0.0
    for key, (text, scale) in TABLE_C_PRINTED_SI.items():
        value = (p.other[key].value if key in p.other else getattr(p, key))
        if not np.isclose(float(text) * scale, value, rtol=1e-12):
            raise RuntimeError(f"Table C printed {key} {text!r} × {scale:g} is not the data "
                               f"file's {value!r}")
        power = 1.0 if key == "thickness_printed_si" else 0.5
        rel += power * published.half_unit(text) / float(text)
    return rel + _half_unit_3sf(float(printed_f)) / float(printed_f)


def _half_unit_3sf(value: float) -> float:
    """Half a unit in the third significant figure (Table B prints 1570 and 3080 to three:
    3150π/2π = 1575 is printed 1570)."""
    return 0.5 * 10.0 ** (np.floor(np.log10(abs(value))) - 2)


def _table_b() -> list[Row]:
    p = testbed("rpi_pzt1994")
    t = published.load("rpi_pzt1994_tableB")
    readings = {r.key: r for r in table_b_readings(p)}
    chosen = readings[TABLE_B_READING]
    out = []
    for i in range(1, 5):
        printed_text = t.text("mode", i, "f_hz")
        fb = float(printed_text)
        tried = "; ".join(f"{r.key} ({r.description}) {r.freq_hz[i - 1]:.4g} Hz "
                          f"({100 * (r.freq_hz[i - 1] / fb - 1):+.1f} %)"
                          for r in readings.values() if r.key != TABLE_B_READING)
        tol = _reading_tolerance(p, printed_text)
        slips = p.length**2 * np.sqrt(12) * p.other["thickness_printed_si"].value / p.thickness
        out.append(Row(
            f"rpi_pzt1994.table_b.f_hz.{i}", f"{SEED} Table B, mode {i}, f_n",
            f"mode {i} frequency from eq. 13's last form read literally with Table C's "
            "printed 32 mm", "Hz", fb, float(chosen.freq_hz[i - 1]), tol, "rel",
            kind="reading",
            note=("READING: Table B is eq. 13's last form omega = alpha^2 t sqrt(E/rho) read "
                  "literally, with the printed dimensionless roots alpha l as alpha (no 1/l^2), "
                  "without the 1/sqrt(12) of sqrt(I/A) = t/sqrt(12), and with Table C's SI "
                  "'~32 mm' for t (the beam is 1/8 in = 3.175 mm: Table C's 0.16 kg m^2 needs "
                  "it) - three slips, together x (l/1 m)^2 sqrt(12) (32 mm / 1/8 in) = "
                  f"{slips:.1f}. The literal physics, Table C's beam "
                  f"clamped-free across t, gives {readings['clamped_free'].freq_hz[i - 1]:.4g} Hz. "
                  f"Readings tried: {tried}. rel {100 * tol:.2f} %: the half units of the "
                  "printed inputs propagated (t '32 mm' 1.56 %, sqrt of E '70 GPa' and rho "
                  "'2.7 Mg/m^3' 0.36 % and 0.93 %) plus Table B's own")))
    for i in range(2, 5):
        fi, f1v = t.value("mode", i, "f_hz"), t.value("mode", 1, "f_hz")
        tol = _half_unit_3sf(fi) / fi + _half_unit_3sf(f1v) / f1v
        cf = readings["clamped_free"].freq_hz
        out.append(Row(
            f"rpi_pzt1994.table_b.ratio.{i}", f"{SEED} Table B, f_{i} / f_1",
            f"clamped-free frequency ratio f_{i}/f_1 = (alpha_{i}/alpha_1)^2", "1",
            fi / f1v, float(cf[i - 1] / cf[0]), tol, "rel", kind="prediction",
            note="rel = the rounding of two three-significant-figure values (every Table B "
                 "entry has three: 89.6, 562, 1570, 3080), propagated: every reading keeps "
                 "the clamped-free ratios"))
    return out


def _gear_ratio_rows() -> list[Row]:
    """Figs 13–14 and 17–18 over the unprinted gear ratio: undetermined rows."""
    p = testbed("rpi_pzt1994")
    text = published.load("rpi_pzt1994_text")
    scan = gear_scan(p)
    N = scan.gear_ratio
    i1 = int(np.flatnonzero(N == GEAR_RATIO)[0])     # the chapter's choice: direct drive
    ratios = ", ".join(f"{v:g}" for v in N)
    out = []
    frac = scan.friction_fraction
    need = breakaway_gear_ratio(p)
    t_max = p.amp_motor_gain_nm_per_v * p.other["command_voltage_max"].value
    t_fric = p.other["static_friction"].value + p.other["added_friction"].value
    out.append(Row(
        "rpi_pzt1994.figs13_14.friction_slew_fraction",
        f"{SEED} sec. Experimental results, Figs 13-14 (added friction 2.271 N m)",
        f"fraction of the 90 deg slew the end tip completes in {scan.duration_s:g} s under "
        "Table A's friction plus the added 2.271 N m, PD per degree, no PZTs", "1",
        text.value("quantity", "friction_slew_completed_fraction", "value"),
        float(frac[i1]), 0.1, kind="undetermined",
        range_computed=(float(frac.min()), float(frac.max())),
        note=(f"UNDETERMINED by the unprinted gear ratio N (scanned: {ratios}, from direct "
              "drive to the inertia-matched ratio sqrt(I_tot/I_motor)). Direct drive, the "
              f"chapter's choice, gives {frac[i1]:.2f}: the saturated motor's {t_max:.3f} N m "
              f"never breaks the hub free of {t_fric:.3f} N m; it takes N > {need:.2f}, and N = "
              f"{N[1]:g} completes {frac[1]:.2f}, N = {N[-1]:g} {frac[-1]:.3f}. abs 0.1: a "
              "slew stopped within 9 deg is a 'steady-state error', as the figures show")))
    ratio_c = scan.residual_none / scan.residual_compliance
    out.append(Row(
        "rpi_pzt1994.figs17_18.compliance_degrades",
        f"{SEED} sec. Experimental results, Figs 17-18 (compliance 0.14 mrad/N m)",
        "residual strain (rms, second half of the slew) without added non-linearity over "
        "that with the compliance, no PZTs; the paper's 'very prominent' degradation is a "
        "ratio well below 1", "1", 1.0, float(ratio_c[i1]), 0.5, "below",
        kind="undetermined", range_computed=(float(ratio_c.min()), float(ratio_c.max())),
        note=(f"UNDETERMINED by the unprinted gear ratio N (scanned: {ratios}). Direct drive "
              f"gives {ratio_c[i1]:.3f} (the rotor-on-spring mode at "
              f"{rotor_spring_hz(p):.0f} Hz is far from "
              "everything: compliance changes nothing); from N = "
              f"{N[np.argmax(ratio_c < 0.5)]:g} the PD loop on the hub angle limit-cycles "
              "through the spring (the undamped rotor: a current amplifier adds no back-EMF "
              f"damping), down to {ratio_c.min():.2g}. Bound 1 - 0.5: compliance at least "
              "doubles the residual vibration. The rotor's own damping, also unprinted, "
              "moves the onset to larger N (chapter 10 shows it)")))
    worse = scan.residual_compliance / scan.residual_compliance_pzt
    cycling = ratio_c < 0.5
    change = float(np.max(np.abs(worse[cycling] - 1.0))) if cycling.any() else 0.0
    out.append(Row(
        "rpi_pzt1994.figs17_18.pzt_worse_under_compliance",
        f"{SEED} sec. Experimental results, Figs 17-18 (compliance 0.14 mrad/N m)",
        "residual strain under compliance with the hub loop alone over that with the PZT "
        "loop added; the paper: with PZTs 'worse (and significantly so)', a ratio well "
        "below 1", "1", 1.0, float(worse[i1]), 0.2, "below", expected="mismatch",
        kind="undetermined", range_computed=(float(worse.min()), float(worse.max())),
        note=(f"UNDETERMINED by the unprinted gear ratio N (scanned: {ratios}) and OUT OF "
              f"RANGE: the ratio runs from {worse.min():.3f} to {worse.max():.2f} (direct "
              f"drive {worse[i1]:.2f}: the PZTs damp the residual vibration); where the "
              f"compliant loop limit-cycles the PZTs change it by at most {100 * change:.1f} %, "
              "and nowhere "
              "make it significantly worse. Bound 1 - 0.2: 'significantly' worse taken as "
              "25 % more residual strain. Not scanned: the LQR weights Q, R and the angle "
              "the PD loop reads (both unprinted)")))
    return out


@persistent
def rows() -> list[Row]:
    """Every ledger row of the drive-train paper's chapter (10).

    Returns
    -------
    list of Row
        The roots, Table 1, Table B and the gear-ratio rows, in that order.
    """
    return _roots() + _table1() + _table_b() + _gear_ratio_rows()
