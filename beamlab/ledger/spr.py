"""Ledger rows of the SPR second loop (thesis §4.5): Table 4.2's PD + SPR column.

The design is the coupled one of eq. 4.30 with Table 4.3's relative weights on the thesis's
four-mode design model (modes 0–3, §4.1), around the PD loop of Table 4.1 on the plant with
five flexible modes (:func:`beamlab.thesis.thesis_spr_design`). Its one unprinted number, the
weight scale α_0, was inferred from mode 2's damping ratio (``data/hughes1992.toml`` [other]
spr_alpha0): that row is ``fitted``. Modes 1–3 are predictions of the ideal-state loop.

Modes 4–5 lie outside the design model: the SPR row is zero on their states, and the loop
reaches them only through the observer that estimates modes 0–3 (the law acts on the
estimate, eq. 4.46), which the thesis does not print. Their rows are ``undetermined``:
``computed`` is the ideal-state loop's value, ``range_computed`` the range over it and over
every observer of the ledger's scan (:func:`beamlab.thesis.ledger_scan`) whose PD + SPR
loop, closed on the estimate with k_2 = 2 unmodelled modes, is stable.
"""
from __future__ import annotations

import numpy as np

from ..cache import persistent
from .. import published
from ..observers import OBSERVER_KINDS
from ..params import testbed
from . import Row
from ..spr import mode_summary, spr_closed_loop
from ..thesis import evaluate_design, ledger_scan, thesis_pd_system, thesis_spr_design


THESIS = published.source("hughes1992")
__all__ = ["rows", "UNMODELLED", "observer_ranges", "joint_matches"]

_SRC = f"{THESIS} Table 4.2, PD + SPR column"

#: The modes of Table 4.2 outside the four-mode design model.
UNMODELLED = (4, 5)

#: quantity of :meth:`beamlab.thesis.ObserverDesign.spr_mode` → Table 4.2's column, the
#: rows' relative tolerance, unit and name.
_QUANTITIES = {"freq_hz": ("f_spr_hz", 0.005, "Hz", "f", "natural frequency"),
               "damping": ("zeta_spr", 0.05, "1", "zeta", "damping ratio"),
               "tau_s": ("tau_spr_s", 0.05, "s", "tau", "decay time constant 1/(zeta omega)")}


def _ideal_summary():
    return mode_summary(spr_closed_loop(thesis_spr_design("coupled")))


def _ideal(quantity: str, mode: int) -> float:
    s = _ideal_summary()
    return {"freq_hz": s.freq_hz, "damping": s.damping_ratio,
            "tau_s": s.time_constant_s}[quantity][mode]


def observer_ranges(quantity: str, mode: int, params=None) -> dict:
    """(min, max) of ``quantity`` ("freq_hz", "damping" or "tau_s") of the unmodelled
    ``mode`` under PD + SPR closed on each observer's estimate, by kind, over the ledger's
    scan (designs whose PD + SPR loop is stable); ``"ideal"``, the ideal-state loop's value
    (twice); and ``"all"``, the range over all of them.

    Parameters
    ----------
    quantity : {"freq_hz", "damping", "tau_s"}
        Natural frequency [Hz], damping ratio, or decay time constant 1/(ζω) [s].
    mode : int
        The unmodelled mode (4 or 5).
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).

    Returns
    -------
    dict
        ``{kind: (min, max), "ideal": (v, v), "all": (min, max)}``.

    Raises
    ------
    ValueError
        For an unknown quantity (or a mode the scan does not have).
    """
    if quantity not in _QUANTITIES:
        raise ValueError(f"quantity = {quantity!r}: choose one of {tuple(_QUANTITIES)}")
    scan = ledger_scan(params or testbed("hughes1992"))
    out = {k: scan.spr_mode_range(quantity, mode, (k,)) for k in OBSERVER_KINDS}
    ideal = _ideal(quantity, mode)
    out["ideal"] = (ideal, ideal)
    out["all"] = (min(v[0] for v in out.values()), max(v[1] for v in out.values()))
    return out


def joint_matches(params=None, scan=None) -> list:
    """The designs of ``scan`` (default the ledger's; PD + SPR loop stable) that give Table
    4.2's f, ζ and τ of both modes 4 and 5 within the rows' tolerances at once.

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).
    scan : beamlab.thesis.ObserverScan, optional
        The designs to look through (default :func:`beamlab.thesis.ledger_scan`'s).

    Returns
    -------
    list of beamlab.thesis.ObserverDesign
    """
    t = published.load("hughes1992_table4_2")
    scan = ledger_scan(params or testbed("hughes1992")) if scan is None else scan
    return [d for k in OBSERVER_KINDS for d in scan.of_kind(k, loop="spr")
            if all(abs(d.spr_mode(q, m) / t.value("mode", m, col) - 1) <= tol
                   for q, (col, tol, *_rest) in _QUANTITIES.items() for m in UNMODELLED)]


def _unmodelled_rows(t) -> list[Row]:
    p = testbed("hughes1992")
    scan = ledger_scan(p)
    pd_s = mode_summary(thesis_pd_system(p))
    stated = evaluate_design(p, "reduced", 0.5)      # chapter 7's stated reduced-order design
    hits = joint_matches(p)
    joint = (("these scanned designs give all six numbers (f, zeta, tau of modes 4 and 5) "
              "within tolerance at once: "
              + ", ".join(f"{d.kind} {d.setting:.3g}" for d in hits)) if hits else
             "no single scanned design gives all six numbers (f, zeta, tau of modes 4 and 5) "
             "within tolerance at once")
    out = []
    for quantity, (col, tol, unit, short, name) in _QUANTITIES.items():
        for m in UNMODELLED:
            r = observer_ranges(quantity, m, p)
            fmt = ".2g" if quantity == "damping" else ".4g"
            by_kind = "; ".join(f"{k} {r[k][0]:{fmt}}-{r[k][1]:{fmt}}" for k in OBSERVER_KINDS)
            by_kind += "" if unit == "1" else f" {unit}"
            printed = t.value("mode", m, col)
            extra = ""
            if quantity == "damping":
                lower = "; ".join(
                    f"{k} {scan.settings_text(k, ds)}" for k in OBSERVER_KINDS
                    if (ds := [d for d in scan.of_kind(k, loop="spr")
                               if d.spr_mode("damping", m) < r["ideal"][0]]))
                extra = (f" Whether an observer lowers or raises zeta_{m} depends on its "
                         f"design: PD alone gives {pd_s.damping_ratio[m]:.3g}, the ideal-state "
                         f"PD + SPR loop {r['ideal'][0]:.3g}, with chapter 7's stated "
                         f"reduced-order observer (0.5x) {stated.spr_mode('damping', m):.3g} "
                         f"({'raised' if stated.spr_mode('damping', m) > r['ideal'][0] else 'lowered'}); lower than the ideal loop only with {lower or 'none'}.")
            elif quantity == "tau_s":
                z, f = t.value("mode", m, "zeta_spr"), t.value("mode", m, "f_spr_hz")
                extra = (" Reading tried: an OCR slip in the zeta column; but the printed tau "
                         f"{printed:g} s equals 1/(zeta omega) of the printed zeta and f to "
                         f"{100 * abs(1 / (z * 2 * np.pi * f) / printed - 1):.1f} %, so both "
                         "columns are as printed.")
            out.append(Row(
                f"hughes1992.table4_2.{col}.{m}", _SRC + f", mode {m}, {short}",
                f"PD + SPR {name} of mode {m} (outside the design model), over the observers",
                unit, printed, r["ideal"][0], tol, "rel", kind="undetermined",
                range_computed=r["all"],
                note=(f"undetermined: mode {m} is outside the four-mode design model, so the "
                      "PD + SPR law reaches it only through the observer estimating modes "
                      "0-3 (eq. 4.46); Table 4.2's controllers are designed 'using a four mode "
                      "plant model ... and an observer', which the thesis does not print. "
                      "computed: the ideal-state loop; range over it and the observers scanned "
                      f"(PD + SPR loop stable, k2 = 2): {by_kind}.{extra} Across the "
                      f"rows, {joint}.")))
    return out


@persistent
def rows() -> list[Row]:
    """Table 4.2's PD + SPR column recomputed from the coupled design (eqs 4.30, 4.40–4.41).

    Returns
    -------
    list of Row
        The ``hughes1992.table4_2.*_spr*`` rows (mode 2's damping ratio ``fitted``, the
        unmodelled modes 4–5 ``undetermined`` over the observer scan).
    """
    t = published.load("hughes1992_table4_2")
    s = _ideal_summary()
    out = [Row(
        "hughes1992.table4_2.zeta_spr.2.inferred", _SRC + ", mode 2, zeta",
        "PD + SPR damping ratio of mode 2 (coupled design, eq. 4.30)", "1",
        t.value("mode", 2, "zeta_spr"), s.damping_ratio[2], 0.05, "rel",
        note="INFERRED, not a reproduction: this number fixed the weight scale alpha_0 "
             "(data/hughes1992.toml [other] spr_alpha0, beamlab.thesis.infer_alpha0), so it "
             "matches by construction and cannot fail",
        kind="fitted", fitted_to="hughes1992.spr_alpha0")]

    f_tol = ("rel 0.5 %: the printed frequencies have three digits (17.7 is +-0.3 %); the "
             "plant's open-loop frequencies are the measured ones of Table 3.1")
    z_tol = ("rel 5 %: the damping ratios are printed to two or three digits (0.029 is "
             "+-1.7 %) and depend on the identified open-loop damping and the inferred "
             "actuator gain")
    unmodelled = {r.id: r for r in _unmodelled_rows(t)}
    for i in range(1, 6):
        rid = f"hughes1992.table4_2.f_spr_hz.{i}"
        out.append(unmodelled[rid] if i in UNMODELLED else Row(
            rid, _SRC + f", mode {i}, f", f"PD + SPR natural frequency of mode {i}", "Hz",
            t.value("mode", i, "f_spr_hz"), s.freq_hz[i], 0.005, "rel", note=f_tol,
            kind="prediction"))
    for i in (1, 3, 4, 5):
        rid = f"hughes1992.table4_2.zeta_spr.{i}"
        out.append(unmodelled[rid] if i in UNMODELLED else Row(
            rid, _SRC + f", mode {i}, zeta", f"PD + SPR damping ratio of mode {i}", "1",
            t.value("mode", i, "zeta_spr"), s.damping_ratio[i], 0.05, "rel", note=z_tol,
            kind="prediction"))
    out.append(Row(
        "hughes1992.table4_2.tau_spr_s.0", _SRC + ", mode 0, tau",
        "PD + SPR time constant of the slowest real pole (rigid-body mode)", "s",
        t.value("mode", 0, "tau_spr_s"), s.time_constant_s[0], 0.02,
        note="abs 0.02 s: printed to two digits (0.40 +- 0.005 s) from a garbled OCR block; "
             "the SPR loop moves it only from 0.38 s (PD)", kind="prediction"))
    # Mode 2's time constant is left out: tau = 1/(zeta omega) and its zeta is the inferred one.
    for i in (1, 3, 4, 5):
        rid = f"hughes1992.table4_2.tau_spr_s.{i}"
        out.append(unmodelled[rid] if i in UNMODELLED else Row(
            rid, _SRC + f", mode {i}, tau",
            f"PD + SPR decay time constant 1/(zeta omega) of mode {i}", "s",
            t.value("mode", i, "tau_spr_s"), s.time_constant_s[i], 0.05, "rel",
            note="rel 5 %, as the damping ratio it follows from (the tau column is read "
                 "from a garbled OCR block)", kind="prediction"))
    return out
