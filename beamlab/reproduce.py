"""The reproduction ledger: every published number the workbook reproduces, or refutes.

``python -m beamlab.reproduce`` prints one row per number: its stable id, kind, source (seed
file, table/equation), the published value, the value computed from the parameters, the
deviation, the tolerance and the verdict, then the notes and the count of rows of each kind;
``--json`` prints the same as a JSON list of objects.

A row's ``expected`` says whether the number is expected to follow from the parameters
(``"match"``) or is known not to (``"mismatch"``, with the reason in ``note``): a printed
number that does not follow from the printed equations keeps its row, with what they do give.
Tests check every verdict against its expectation.

A row's ``kind`` says what its verdict is worth (see :data:`KINDS` and ``data/README.md``):

``prediction``
    computed from the parameters, nothing fitted to it;
``fitted``
    matches by construction: a parameter was inferred from this number (or the row depends on
    such a parameter in the same way); ``fitted_to`` names the parameter;
``self_test``
    a round trip on data the workbook made itself (the synthetic lab records);
``reading``
    reproduced only under a stated re-reading of a garbled equation or table (the note says
    which, and what the literal reading gives);
``undetermined``
    depends on a choice the document never prints (an observer, a loop gain, a gain rule):
    ``computed`` is the value for the workbook's stated choice, ``range_computed`` the range
    over the choices scanned; the row holds when the published value lies in that range;
``not_reproducible``
    no reading the source allows gives the printed number (the note lists those tried).

The text form ends with the number of rows of each kind.

Later chapters add their rows as modules of :mod:`beamlab.ledger` (see
:func:`_ledger_providers`); :class:`Row`, :data:`KINDS` and :data:`INFERRED_FROM` are defined
there and re-exported here.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Callable, Iterable

import numpy as np

from . import published
from .beam import modes
from .ledger import INFERRED_FROM, KINDS, Row
from .params import testbed

THESIS = published.source("hughes1992")

__all__ = ["Row", "KINDS", "INFERRED_FROM", "ledger", "kind_counts", "main",
           "tau_from_zeta", "table_a2_readings",
           "table_a2_depth_intervals"]

# --- rows ---------------------------------------------------------------------------------

def _table3_1() -> list[Row]:
    p = testbed("hughes1992")
    t = published.load("hughes1992_table3_1")
    m = modes(p, 9)
    src = f"{THESIS} Table 3.1"
    rows = []
    for i in range(1, 10):
        rows.append(Row(
            f"hughes1992.table3_1.f_calc_hz.{i}", src + f", mode {i}, f_i calculated",
            f"calculated frequency of flexible mode {i} (eqs 3.7-3.8)", "Hz",
            t.value("mode", i, "f_calc_hz"), float(m.freq_hz[i]), 0.01, kind="prediction"))
    for i in range(0, 10):
        rows.append(Row(
            f"hughes1992.table3_1.b.{i}", src + f", mode {i}, b_i",
            f"modal torque input gain b_{i} = phi_i'(0)/(a_i rho), a_i = 1 (eqs 3.11-3.14)",
            "1/(kg m)", t.value("mode", i, "b"), float(m.input_gain[i]), 0.005, "rel",
            kind="prediction"))
    for i in range(1, 7):
        rows.append(_tau_row(t, i, src))
    return rows


def tau_from_zeta(table, mode: int, frequency: str) -> tuple[float, float]:
    r"""Eq. 3.75, :math:`\tau_i = 1/(\zeta_i\omega_i)`, on Table 3.1's printed numbers.

    §3.8.2: once τ_i is measured by curve fitting the decay envelope, "ζ_i may be calculated
    since ω_i is known" — without saying which ω_i, the *calculated* (Table 3.1's legend: ω_i,
    f_i = ω_i/2π) or the *measured* (ω̂_i, the dwell frequency). This gives τ_i from the
    printed ζ_i with either, and the printed numbers' rounding carried through.

    Parameters
    ----------
    table : beamlab.published.PublishedTable
        ``published.load("hughes1992_table3_1")``.
    mode : int
        Flexible mode i, 1-6 (the modes with a printed ζ_i).
    frequency : {"measured", "calculated"}
        Which printed frequency is ω_i/2π: ``f_meas_hz`` or ``f_calc_hz``.

    Returns
    -------
    tau_s, tolerance_s : float
        τ_i [s], and the half unit of the printed τ_i plus τ_i times the relative half units
        of the printed ζ_i and f_i [s] (the deviation the rounding allows).

    Raises
    ------
    ValueError
        For ``frequency`` other than ``"measured"`` or ``"calculated"``.
    """
    columns = {"measured": "f_meas_hz", "calculated": "f_calc_hz"}
    if frequency not in columns:
        raise ValueError(f"frequency = {frequency!r}: must be 'measured' or 'calculated'")
    tau_txt, zeta_txt = table.text("mode", mode, "tau_s"), table.text("mode", mode, "zeta")
    f_txt = table.text("mode", mode, columns[frequency])
    zeta, f = float(zeta_txt), float(f_txt)
    tau = 1.0 / (zeta * 2 * np.pi * f)
    tol = published.half_unit(tau_txt) + tau * (published.half_unit(zeta_txt) / zeta
                                                + published.half_unit(f_txt) / f)
    return float(tau), float(tol)


def _tau_row(t, i: int, src: str) -> Row:
    """Eq. 3.75 on Table 3.1, mode i: a prediction where the measured frequency gives the
    printed τ_i, a reading where only the calculated one does, else not reproducible."""
    printed = t.value("mode", i, "tau_s")
    tau_m, tol_m = tau_from_zeta(t, i, "measured")
    tau_c, tol_c = tau_from_zeta(t, i, "calculated")
    ok_m, ok_c = abs(tau_m - printed) <= tol_m, abs(tau_c - printed) <= tol_c
    f_m, f_c = t.text("mode", i, "f_meas_hz"), t.text("mode", i, "f_calc_hz")
    both = (f"with the measured f = {f_m} Hz (the dwell frequency) tau = {tau_m:.4f} s "
            f"({'within' if ok_m else 'outside'} the rounding, ±{tol_m:.4f} s); with the "
            f"calculated f = {f_c} Hz tau = {tau_c:.4f} s ({'within' if ok_c else 'outside'}"
            f" ±{tol_c:.4f} s)")
    quantity = f"decay time constant of mode {i} from the printed zeta_i (eq. 3.75)"
    where = src + f", mode {i}, tau_i vs zeta_i (eq. 3.75)"
    rid = f"hughes1992.table3_1.tau_s.{i}"
    if ok_m:
        return Row(rid, where, quantity + " and the measured f_i", "s", printed, tau_m, tol_m,
                   kind="prediction", note=both)
    if ok_c:
        return Row(rid, where, quantity + " and the calculated f_i", "s", printed, tau_c,
                   tol_c, kind="reading",
                   note=("read with the calculated omega_i of Table 3.1 in eq. 3.75 (sec. "
                         "3.8.2: zeta_i 'may be calculated since omega_i is known'; the table's "
                         "legend names the calculated frequency omega_i, the measured one "
                         "omega-hat_i): the literal, physical reading with the measured "
                         "frequency misses the printed tau; " + both))
    return Row(rid, where, quantity + " and the measured f_i", "s", printed, tau_m, tol_m,
               expected="mismatch", kind="not_reproducible",
               note="tried both frequencies of Table 3.1 in eq. 3.75: " + both)


def _table1_1() -> list[Row]:
    t = published.load("hughes1992_table1_1")
    rows = []
    for r in t.rows:
        printed = r["sqrt_e_over_rho"]
        computed = math.sqrt(float(r["youngs_modulus"]) / float(r["density"]))
        rows.append(Row(
            f"hughes1992.table1_1.sqrt_e_over_rho.{r['material']}",
            f"{THESIS} Table 1.1, {r['material']}", f"sqrt(E/density) of {r['material']}",
            "m/s", float(printed), computed, published.half_unit(printed), kind="prediction"))
    return rows


def _text_numbers() -> list[Row]:
    p = testbed("hughes1992")
    t = published.load("hughes1992_text")
    counts = 2 ** p.ad_bits
    res_deg = 360.0 / counts                      # ±180° onto the 2^12 A/D counts
    res_tip_mm = p.length * np.deg2rad(res_deg) * 1e3
    k_s = (p.other["bridge_supply"].value * p.other["gauge_factor"].value
           * p.gauge_half_depth / 2)
    rows = []
    for key, computed, unit, quantity, where in (
        ("hub_angle_resolution_deg", res_deg, "deg", "hub angle resolution, one A/D count",
         "sec. 1.4.1"),
        ("tip_resolution_mm", res_tip_mm, "mm", "tip displacement of one A/D count at rest",
         "sec. 1.4.1"),
        ("strain_gauge_gain_v_m", k_s, "V m", "|k_s| = V_sp K (d/2) / 2", "eq. 3.60"),
    ):
        printed = t.text("quantity", key, "value")
        # 10 * 2.08 * 8.438e-4 / 2 = 8.7755e-3 is printed 8.775e-3: truncated, so a whole
        # unit of the last digit is allowed there; elsewhere half a unit (rounding).
        truncated = key == "strain_gauge_gain_v_m"
        tol = published.half_unit(printed) * (2 if truncated else 1)
        rows.append(Row(f"hughes1992.text.{key}", f"{THESIS} {where}", quantity, unit,
                        float(printed), float(computed), tol, kind="prediction",
                        note="printed truncated to four figures" if truncated else ""))
    return rows


def table_a2_readings() -> dict[str, dict[str, float]]:
    r"""Table A.2's four products under every reading of Table A.1 tried (thesis App. A).

    Table A.2 prints the area w·h, the mass per length density·A, the area moment A·w²/12
    and the mass w·h·l·density of the beam of Table A.1 (w = 1.5875e-3 m bending, h =
    1.03e-1 m, l = 1.098 m, density 2.713e3 kg/m³). The readings tried: the literal products;
    Table A.2's own chain of formulas on its printed area (ρ = density·A, I = A w²/12); w cut
    to 1.587 mm or rounded to 1.588 mm; h = 0.1029 m; the area the printed ρ implies
    (ρ/density); and, for the mass, one metre of beam (density·w·h·1 m) and the printed ρ
    times l. ``"needs h"`` and ``"needs w"`` are the unrounded depth and thickness the printed
    value would need (the others as printed); each such value reproduces its row by
    construction and is therefore only evidence of what the printed number requires.

    Returns
    -------
    dict
        ``{quantity: {reading: value}}`` for ``area`` [m²], ``mass_per_length`` [kg/m],
        ``area_moment`` [m⁴] and ``mass`` [kg].
    """
    p = testbed("hughes1992")
    t = published.load("hughes1992_table_a2")
    printed = {k: t.value("quantity", k, "value")
               for k in ("area", "mass_per_length", "area_moment", "mass")}
    w, h, length, dens = p.thickness, p.depth, p.length, p.density

    def products(w_m, h_m):
        a = w_m * h_m
        return {"area": a, "mass_per_length": dens * a, "area_moment": h_m * w_m**3 / 12,
                "mass": dens * a * length}

    literal = products(w, h)
    out = {k: {"literal (Table A.1 as printed)": v} for k, v in literal.items()}
    for label, ww, hh in (("w cut to 1.587e-3 m", 1.587e-3, h),
                          ("w rounded to 1.588e-3 m", 1.588e-3, h),
                          ("h = 0.1029 m", w, 0.1029)):
        for k, v in products(ww, hh).items():
            out[k][label] = v
    a_printed = printed["area"]
    out["mass_per_length"]["density x printed area"] = dens * a_printed
    out["area_moment"]["printed area x w^2/12 (Table A.2's formula)"] = a_printed * w**2 / 12
    a_rho = printed["mass_per_length"] / dens
    out["area"]["printed rho / density"] = a_rho
    out["area_moment"]["(printed rho / density) x w^2/12"] = a_rho * w**2 / 12
    out["mass"]["density w h x 1 m (one metre of beam)"] = dens * w * h * 1.0
    out["mass"]["printed rho x l"] = printed["mass_per_length"] * length
    # The depth (thickness) each printed value needs, the other dimensions as printed.
    out["area"]["needs h"] = printed["area"] / w
    out["mass_per_length"]["needs h"] = printed["mass_per_length"] / (dens * w)
    out["area_moment"]["needs h"] = printed["area_moment"] * 12 / w**3
    out["area"]["needs w"] = printed["area"] / h
    out["mass_per_length"]["needs w"] = printed["mass_per_length"] / (dens * h)
    out["area_moment"]["needs w"] = (printed["area_moment"] * 12 / h) ** (1 / 3)
    return out


def table_a2_depth_intervals() -> dict[str, tuple[float, float]]:
    """The depths h [m] that give each printed Table A.2 value within its rounding (w, l and
    the density as Table A.1 prints them): ``{quantity: (low, high)}`` for ``area``,
    ``mass_per_length`` and ``area_moment``; each is linear in h.

    Returns
    -------
    dict of str to (float, float)
        For each quantity, the lowest and highest depth h [m] consistent with its printed
        value.
    """
    p = testbed("hughes1992")
    t = published.load("hughes1992_table_a2")
    per_h = {"area": p.thickness, "mass_per_length": p.density * p.thickness,
             "area_moment": p.thickness**3 / 12}
    out = {}
    for key, k in per_h.items():
        text = t.text("quantity", key, "value")
        v, half = float(text), published.half_unit(text)
        out[key] = ((v - half) / k, (v + half) / k)
    return out


def _table_a2() -> list[Row]:
    p = testbed("hughes1992")
    t = published.load("hughes1992_table_a2")
    readings = table_a2_readings()
    entries = (
        ("area", "m^2", "cross-sectional area w h"),
        ("mass_per_length", "kg/m", "mass per unit length density w h"),
        ("area_moment", "m^4", "area moment h w^3 / 12"),
        ("mass", "kg", "beam mass w h l density"),
    )
    depth = table_a2_depth_intervals()
    lo, hi = max(v[0] for v in depth.values()), min(v[1] for v in depth.values())
    common = ("a common h exists" if lo <= hi else "the intervals are disjoint, so no single "
              "unrounded depth gives all three")
    rounds = all(abs(v - p.depth) <= 0.5e-3 for ab in depth.values() for v in ab)
    span = ("The depth each printed value needs (w, density as printed)"
            + (", all rounding to Table A.1's 1.03e-1 m" if rounds else "") + ": " + ", ".join(
                f"{k} {a:.6f}-{b:.6f} m" for k, (a, b) in depth.items()) + f"; {common}")
    # What the frequencies see: EI/rho, printed against literal (eq. 3.8).
    ei_rho_printed = t.value("quantity", "area_moment", "value") / t.value(
        "quantity", "mass_per_length", "value")
    ei_rho_literal = p.area_moment / p.mass_per_length
    freq_change = math.sqrt(ei_rho_printed / ei_rho_literal) - 1
    rows = []
    for key, unit, quantity in entries:
        text = t.text("quantity", key, "value")
        printed, tol = float(text), published.half_unit(text)
        tried = {r: v for r, v in readings[key].items() if not r.startswith("needs")}
        listing = "; ".join(f"{r}: {v:.5g}{' (within)' if abs(v - printed) <= tol else ''}"
                            for r, v in tried.items())
        literal = tried["literal (Table A.1 as printed)"]
        rid, where = f"hughes1992.table_a2.{key}", f"{THESIS} Table A.2, {key}"
        if key == "mass":
            one_metre = tried["density w h x 1 m (one metre of beam)"]
            rows.append(Row(
                rid, where, "beam mass, read as the mass of one metre of beam density w h (1 m)",
                unit, printed, one_metre, tol, kind="reading",
                note=(f"read as the mass of one metre, density w h x 1 m = {one_metre:.5g} "
                      f"kg; the literal w h l density (the printed formula) gives "
                      f"{literal:.5g} kg, {literal / printed - 1:+.1%}. Readings tried: "
                      + listing)))
            continue
        rows.append(Row(
            rid, where, quantity, unit, printed, literal, tol, expected="mismatch",
            kind="not_reproducible",
            note=(f"the literal product lies {literal / printed - 1:+.3%} from the printed "
                  "value. Tried: " + listing
                  + f" (w needed with h as printed: {readings[key]['needs w']:.6g} m). {span}. "
                  f"The frequencies go with sqrt(EI/rho): the printed I and rho change them by "
                  f"{freq_change:+.4%} against the literal products, with which Table 3.1 is "
                  "reproduced")))
    return rows


#: Row providers of this module, in ledger order.
_PROVIDERS: list[Callable[[], Iterable[Row]]] = [_table3_1, _table1_1, _text_numbers, _table_a2]


def _ledger_providers() -> list[Callable[[], Iterable[Row]]]:
    """``rows()`` of every module in :mod:`beamlab.ledger`, in file-name order.

    A chapter adds its ledger rows by adding a module there with a ``rows()`` function
    returning :class:`Row` objects, so chapters never edit each other's rows.
    """
    import importlib
    import pkgutil

    from . import ledger as ledger_package

    names = sorted(m.name for m in pkgutil.iter_modules(ledger_package.__path__))
    return [importlib.import_module(f"{ledger_package.__name__}.{n}").rows for n in names]


def ledger() -> list[Row]:
    """Every ledger row, computed now from the parameter files.

    Returns
    -------
    list of Row
        The rows of every topic (:mod:`beamlab.ledger`), in the ledger's order.
    """
    return [row for provider in _PROVIDERS + _ledger_providers() for row in provider()]


def _format(rows: list[Row]) -> str:
    head = ("id", "kind", "source", "published", "computed", "deviation", "tolerance",
            "verdict")
    table = [head]
    for r in rows:
        table.append((r.id, r.kind, published.cite(r.source, short=True), f"{r.published:.6g}", f"{r.computed:.6g}",
                      f"{r.deviation:+.3g}", r.tolerance_text() + _range_text(r), r.verdict))
    widths = [max(len(row[j]) for row in table) for j in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    notes = [(r.id, r.note) for r in rows if r.note]
    if notes:
        lines.append("")
        lines.append("Notes:")
        lines += [f"  {rid}: {note}" for rid, note in notes]
    lines.append("")
    lines.append(f"{len(rows)} rows ({sum(not r.as_expected for r in rows)} unexpected), "
                 "by kind:")
    for kind, n in kind_counts(rows).items():
        lines.append(f"  {kind:<17} {n:>3}")
    return "\n".join(lines)


def _range_text(r: Row) -> str:
    if r.range_computed is None:
        return ""
    lo, hi = r.range_computed
    return f"; range {lo:.3g}..{hi:.3g}"


def kind_counts(rows: Iterable[Row] | None = None) -> dict[str, int]:
    """Number of ledger rows of each kind, in the order of :data:`KINDS` (zeros included).

    Parameters
    ----------
    rows : iterable of Row, optional
        The rows to count; the whole :func:`ledger` by default.

    Returns
    -------
    dict
        ``{kind: count}`` for every kind of :data:`KINDS`.
    """
    rows = ledger() if rows is None else list(rows)
    return {k: sum(r.kind == k for r in rows) for k in KINDS}


def main(argv: list[str] | None = None) -> int:
    """``python -m beamlab.reproduce [--json] [--only PREFIX]``: print the ledger.

    Parameters
    ----------
    argv : list of str, optional
        The command-line arguments; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status, 0.
    """
    parser = argparse.ArgumentParser(prog="python -m beamlab.reproduce", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", action="store_true", help="print the ledger as JSON")
    parser.add_argument("--only", default="", help="only rows whose id starts with this")
    args = parser.parse_args(argv)
    rows = [r for r in ledger() if r.id.startswith(args.only)]
    if args.json:
        json.dump([r.to_dict() for r in rows], sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(_format(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
