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

__all__ = ["Row", "KINDS", "INFERRED_FROM", "ledger", "kind_counts", "main"]

THESIS = "000_53b84f25f8cb6385.txt"

#: The kinds of ledger row, in the order the counts are printed.
KINDS = ("prediction", "fitted", "self_test", "reading", "undetermined", "not_reproducible")

#: Every parameter inferred from a published number (``data/README.md``, "Every inferred
#: value"), as ``"<testbed>.<field>"``, with the ids of the ledger rows holding the numbers it
#: was inferred from. Those rows are ``fitted`` (a test checks it), as is any row that
#: depends on the parameter in the same way; a rule without a published number (e.g.
#: ``vt_fiber1989.fibre_loop_gain``, maximise mode 1's damping) fits no row and is not listed.
INFERRED_FROM: dict[str, tuple[str, ...]] = {
    "hughes1992.amp_motor_gain_nm_per_v": (),
    "hughes1992.spr_alpha0": ("hughes1992.table4_2.zeta_spr.2.inferred",),
    # solved together from both numbers; each row names the gain it chiefly fixes
    "vt_fiber1989.position_gain": ("vt_fiber1989.sec4_1.first_pole_rad_s.inferred",
                                   "vt_fiber1989.sec4_1.required_phase_deg.2.inferred"),
    "vt_fiber1989.velocity_gain": ("vt_fiber1989.sec4_1.first_pole_rad_s.inferred",
                                   "vt_fiber1989.sec4_1.required_phase_deg.2.inferred"),
}


@dataclass(frozen=True)
class Row:
    """One ledger row. ``tolerance`` is absolute (in ``unit``) or relative per ``tolerance_kind``.

    ``tolerance_kind="below"`` is for a claim the text makes without a number ("less residual
    oscillation than PD"): ``published`` is then the bound the claim implies (a ratio of 1) and
    the row holds when ``computed ≤ published − tolerance``, the tolerance being the margin
    that makes the difference clear rather than noise.

    ``kind`` is one of :data:`KINDS`. An ``undetermined`` row carries ``range_computed``,
    ``(low, high)`` over the unprinted choices scanned (``computed``, the stated choice, lies
    in it); it holds when the published value lies in the range widened by the tolerance. A
    ``fitted`` row names in ``fitted_to`` the parameter of :data:`INFERRED_FROM` it was fitted
    by.

    Raises
    ------
    ValueError
        For an unknown ``kind``, ``tolerance_kind`` or ``expected``, an ``undetermined`` row
        without a range (or whose computed value lies outside it), a ``fitted`` row without
        ``fitted_to``, or a ``not_reproducible`` row declared ``"match"``.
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
    kind: str = "prediction"         # one of KINDS
    range_computed: tuple[float, float] | None = None   # undetermined rows: over the choices
    fitted_to: str = ""              # fitted rows: a key of INFERRED_FROM

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"{self.id}: kind = {self.kind!r}; must be one of {KINDS}")
        if self.tolerance_kind not in ("abs", "rel", "below"):
            raise ValueError(f"{self.id}: tolerance_kind = {self.tolerance_kind!r}")
        if self.expected not in ("match", "mismatch"):
            raise ValueError(f"{self.id}: expected = {self.expected!r}")
        if self.kind == "undetermined":
            if self.range_computed is None:
                raise ValueError(f"{self.id}: an undetermined row needs range_computed")
            lo, hi = (float(v) for v in self.range_computed)
            if not lo <= hi:
                raise ValueError(f"{self.id}: range_computed = {self.range_computed!r}")
            object.__setattr__(self, "range_computed", (lo, hi))
            if not lo - 1e-12 * max(1.0, abs(lo)) <= self.computed <= hi + 1e-12 * max(1.0, abs(hi)):
                raise ValueError(f"{self.id}: computed = {self.computed!r} {self.unit} lies "
                                 f"outside range_computed = {self.range_computed!r}")
        elif self.range_computed is not None:
            raise ValueError(f"{self.id}: range_computed is for undetermined rows only")
        if self.kind == "fitted" and not self.fitted_to:
            raise ValueError(f"{self.id}: a fitted row must name fitted_to")
        if self.kind != "fitted" and self.fitted_to:
            raise ValueError(f"{self.id}: fitted_to = {self.fitted_to!r} on a {self.kind} row")
        if self.kind == "not_reproducible" and self.expected != "mismatch":
            raise ValueError(f"{self.id}: a not_reproducible row is expected to mismatch")

    @property
    def deviation(self) -> float:
        return self.computed - self.published

    @property
    def relative_deviation(self) -> float:
        return self.deviation / self.published if self.published else math.inf

    @property
    def ok(self) -> bool:
        """Whether the published value follows: within tolerance of ``computed``, or, for an
        ``undetermined`` row, within the range over the choices (widened by the tolerance)."""
        if self.kind == "undetermined":
            lo, hi = self.range_computed
            if self.tolerance_kind == "below":
                return bool(lo <= self.published - self.tolerance)
            tol = self.tolerance * (abs(self.published) if self.tolerance_kind == "rel" else 1)
            return bool(lo - tol <= self.published <= hi + tol)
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

    @property
    def verdict(self) -> str:
        """``ok`` / ``MISMATCH``, or for an undetermined row ``in range`` / ``OUT OF RANGE``,
        with ``(unexpected!)`` where the verdict is not the declared one."""
        if self.kind == "undetermined":
            text = "in range" if self.ok else "OUT OF RANGE"
        else:
            text = "ok" if self.ok else "MISMATCH"
        return text + ("" if self.as_expected else " (unexpected!)")

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(deviation=self.deviation, ok=self.ok)
        if d["range_computed"] is not None:
            d["range_computed"] = list(d["range_computed"])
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
    head = ("id", "kind", "source", "published", "computed", "deviation", "tolerance",
            "verdict")
    table = [head]
    for r in rows:
        table.append((r.id, r.kind, r.source, f"{r.published:.6g}", f"{r.computed:.6g}",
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
