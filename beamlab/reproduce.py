"""The reproduction ledger: every published number the workbook reproduces, or refutes.

``python -m beamlab.reproduce`` prints one row per number: its stable id, source (seed file,
table/equation), the published value, the value computed from the parameters, the deviation,
the tolerance and the verdict; ``--json`` prints the same as a JSON list of objects.

A row's ``expected`` says whether the number is expected to follow from the parameters
(``"match"``) or is known not to (``"mismatch"``, with the reason in ``note``): a printed
number that does not follow from the printed equations keeps its row, with what they do give.
Tests check every verdict against its expectation.

Later chapters add their rows as modules of :mod:`beamlab.fidelity` (see
:func:`_fidelity_providers`).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass
from typing import Callable, Iterable

import numpy as np

from . import published
from .beam import modes
from .params import testbed

__all__ = ["Row", "ledger", "main"]

THESIS = "000_53b84f25f8cb6385.txt"


@dataclass(frozen=True)
class Row:
    """One ledger row. ``tolerance`` is absolute (in ``unit``) or relative per ``tolerance_kind``.

    ``tolerance_kind="below"`` is for a claim the text makes without a number ("less residual
    oscillation than PD"): ``published`` is then the bound the claim implies (a ratio of 1) and
    the row holds when ``computed ≤ published − tolerance``, the tolerance being the margin
    that makes the difference clear rather than noise.
    """

    id: str
    source: str
    quantity: str
    unit: str
    published: float
    computed: float
    tolerance: float
    tolerance_kind: str = "abs"      # "abs", "rel" or "below"
    expected: str = "match"          # "match" or "mismatch"
    note: str = ""

    @property
    def deviation(self) -> float:
        return self.computed - self.published

    @property
    def relative_deviation(self) -> float:
        return self.deviation / self.published if self.published else math.inf

    @property
    def ok(self) -> bool:
        if self.tolerance_kind == "below":
            return bool(self.computed <= self.published - self.tolerance)
        dev = abs(self.deviation) if self.tolerance_kind == "abs" else abs(self.relative_deviation)
        return bool(dev <= self.tolerance)

    @property
    def as_expected(self) -> bool:
        return self.ok == (self.expected == "match")

    def tolerance_text(self) -> str:
        if self.tolerance_kind == "rel":
            return f"±{self.tolerance:.2%}"
        if self.tolerance_kind == "below":
            return f"≤ {self.published - self.tolerance:.3g} {self.unit}".rstrip()
        return f"±{self.tolerance:.3g} {self.unit}".rstrip()

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(deviation=self.deviation, ok=self.ok)
        return d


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
            t.value("mode", i, "f_calc_hz"), float(m.freq_hz[i]), 0.01))
    for i in range(0, 10):
        rows.append(Row(
            f"hughes1992.table3_1.b.{i}", src + f", mode {i}, b_i",
            f"modal torque input gain b_{i} = phi_i'(0)/(a_i rho), a_i = 1 (eqs 3.11-3.14)",
            "1/(kg m)", t.value("mode", i, "b"), float(m.input_gain[i]), 0.005, "rel"))
    # Eq. 3.75: the measured decay time constants and damping ratios should agree,
    # tau_i = 1/(zeta_i omega_i). The tolerance is the printed numbers' rounding, propagated.
    # Found when this ledger was first run: modes 3-5 disagree beyond rounding (by 6-7 %).
    disagree = {3, 4, 5}
    for i in range(1, 7):
        tau_txt, zeta_txt = t.text("mode", i, "tau_s"), t.text("mode", i, "zeta")
        f_txt = t.text("mode", i, "f_meas_hz")
        tau, zeta, f = float(tau_txt), float(zeta_txt), float(f_txt)
        computed = 1.0 / (zeta * 2 * np.pi * f)
        tol = published.half_unit(tau_txt) + computed * (
            published.half_unit(zeta_txt) / zeta + published.half_unit(f_txt) / f)
        bad = i in disagree
        rows.append(Row(
            f"hughes1992.table3_1.tau_s.{i}", src + f", mode {i}, tau_i vs zeta_i (eq. 3.75)",
            f"decay time constant of mode {i} from the printed zeta_i and measured f_i", "s",
            tau, computed, tol, expected="mismatch" if bad else "match",
            note=("the printed tau_i and zeta_i do not satisfy tau = 1/(zeta omega) (eq. 3.75) "
                  "within their rounding; the thesis does not say how each was obtained")
            if bad else ""))
    return rows


def _table1_1() -> list[Row]:
    t = published.load("hughes1992_table1_1")
    rows = []
    for r in t.rows:
        printed = r["sqrt_e_over_rho"]
        computed = math.sqrt(float(r["youngs_modulus"]) / float(r["density"]))
        rows.append(Row(
            f"hughes1992.table1_1.sqrt_e_over_rho.{r['material']}",
            f"{THESIS} Table 1.1, {r['material']}", f"sqrt(E/density) of {r['material']}",
            "m/s", float(printed), computed, published.half_unit(printed)))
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
                        float(printed), float(computed), tol,
                        note="printed truncated to four figures" if truncated else ""))
    return rows


def _table_a2() -> list[Row]:
    p = testbed("hughes1992")
    t = published.load("hughes1992_table_a2")
    ratio_note = ("printed rho and I are both about 0.07 % below the products of Table A.1's "
                  "dimensions, by nearly the same factor; the frequencies depend on EI/rho, "
                  "which agrees to 0.01 %, and Table 3.1 is reproduced with the products")
    entries = (
        ("area", p.area, "m^2", "cross-sectional area w h", "mismatch",
         "the printed 1.6345e-4 is 0.04 % below w h = 1.635125e-4 m^2 from Table A.1"),
        ("mass_per_length", p.mass_per_length, "kg/m", "mass per unit length density w h",
         "mismatch", ratio_note),
        ("area_moment", p.area_moment, "m^4", "area moment h w^3 / 12", "mismatch", ratio_note),
        ("mass", p.mass_per_length * p.length, "kg", "beam mass w h l density", "mismatch",
         "the printed 0.4436 equals density w h (the mass of one metre), not w h l density"),
    )
    rows = []
    for key, computed, unit, quantity, expected, note in entries:
        printed = t.text("quantity", key, "value")
        rows.append(Row(f"hughes1992.table_a2.{key}", f"{THESIS} Table A.2, {key}", quantity,
                        unit, float(printed), float(computed), published.half_unit(printed),
                        expected=expected, note=note))
    return rows


#: Row providers of this module, in ledger order.
_PROVIDERS: list[Callable[[], Iterable[Row]]] = [_table3_1, _table1_1, _text_numbers, _table_a2]


def _fidelity_providers() -> list[Callable[[], Iterable[Row]]]:
    """``rows()`` of every module in :mod:`beamlab.fidelity`, in file-name order.

    A chapter adds its ledger rows by adding a module there with a ``rows()`` function
    returning :class:`Row` objects, so chapters never edit each other's rows.
    """
    import importlib
    import pkgutil

    from . import fidelity

    names = sorted(m.name for m in pkgutil.iter_modules(fidelity.__path__))
    return [importlib.import_module(f"{fidelity.__name__}.{n}").rows for n in names]


def ledger() -> list[Row]:
    """Every ledger row, computed now from the parameter files."""
    return [row for provider in _PROVIDERS + _fidelity_providers() for row in provider()]


def _format(rows: list[Row]) -> str:
    head = ("id", "source", "published", "computed", "deviation", "tolerance", "verdict")
    table = [head]
    for r in rows:
        verdict = ("ok" if r.ok else "MISMATCH") + ("" if r.as_expected else " (unexpected!)")
        table.append((r.id, r.source, f"{r.published:.6g}", f"{r.computed:.6g}", f"{r.deviation:+.3g}",
                      r.tolerance_text(), verdict))
    widths = [max(len(row[j]) for row in table) for j in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    n_ok = sum(r.ok for r in rows)
    lines.append("")
    lines.append(f"{len(rows)} rows: {n_ok} reproduced, {len(rows) - n_ok} not "
                 f"({sum(not r.as_expected for r in rows)} unexpected)")
    notes = [(r.id, r.note) for r in rows if r.note]
    if notes:
        lines.append("")
        lines.append("Notes:")
        lines += [f"  {rid}: {note}" for rid, note in notes]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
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
