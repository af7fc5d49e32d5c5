"""Ledger rows of the observers (thesis §5.2, Figs 5.4–5.6 and 5.8): the text's ranking of the
three observers' distortion and the right-half-plane zeros of the two SPR rows.

The thesis prints neither observer poles nor noise intensities ("each observer was designed
through trial and error", §5.2), so every row here is ``undetermined``: ``computed`` is the
value for the stated choices of chapter 7 (:func:`beamlab.thesis.stated_designs`: pole
placement at 1.5×, LQE at noise ratio 1e-4, reduced order at 0.5× the design modes'
frequencies, accurate pole placement), and ``range_computed`` the range over the ledger's scan
(:func:`beamlab.thesis.ledger_scan`: speeds 0.3–9.5× in steps of 0.1 decade, LQE noise ratios
1e-8–1e2 in steps of 0.5 decade; ζ_o = 0.7, the reduced-order G and the LQE's process noise
fixed), on the k_1 = 3 design model with k_2 = 2 unmodelled modes. The claims
are read from ``data/published/hughes1992_text.csv`` (``observer_distortion_rank_*``,
``*_spr_rhp_zeros``).
"""
from __future__ import annotations

from ..cache import persistent
from .. import published
from ..observers import OBSERVER_KINDS
from ..params import testbed
from ..thesis import ledger_scan, stated_designs
from . import Row


THESIS = published.source("hughes1992")
__all__ = ["rows", "stated_ranks"]

_NAMES = {"reduced": "reduced-order Luenberger", "place": "pole-placement", "lqe": "LQE"}
_SHORT = {"reduced": "reduced", "place": "place", "lqe": "LQE"}


def stated_ranks(params=None, *, by: str = "distortion") -> dict:
    """Rank (1 = best) of each stated design (:func:`beamlab.thesis.stated_designs`), the
    ``computed`` value of the §5.2 ranking rows.

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).
    by : {"distortion", "figure_of_merit"}, keyword-only
        Least distortion in 0.5–20 Hz first, or the largest figure of merit of eq. 4.66 first.

    Returns
    -------
    dict of str to int
        Rank by kind.

    Raises
    ------
    ValueError
        For an unknown yardstick.
    """
    if by not in ("distortion", "figure_of_merit"):
        raise ValueError(f"by = {by!r}: choose 'distortion' or 'figure_of_merit'")
    d = stated_designs(params or testbed("hughes1992"))
    sign = -1.0 if by == "figure_of_merit" else 1.0
    order = sorted(d, key=lambda k: sign * getattr(d[k], by))
    return {k: order.index(k) + 1 for k in d}


def _setting(d) -> str:
    return f"noise ratio {d.setting:.3g}" if d.kind == "lqe" else f"{d.setting:.3g}x"


def _rank_rows(t, src) -> list[Row]:
    p = testbed("hughes1992")
    scan = ledger_scan(p)
    d = stated_designs(p)
    rank, rank_fom = stated_ranks(p), stated_ranks(p, by="figure_of_merit")
    at_stated = ", ".join(f"{_SHORT[k]} {100 * d[k].distortion:.1f} %" for k in
                          sorted(d, key=lambda k: d[k].distortion))
    best = {k: scan.best(k) for k in OBSERVER_KINDS}
    best_txt = ", ".join(f"{_SHORT[k]} {100 * b.distortion:.1f} % at {_setting(b)}"
                         for k, b in sorted(best.items(), key=lambda kv: kv[1].distortion))
    fom_txt = ", ".join(f"{_SHORT[k]} {d[k].figure_of_merit:+.2f}" for k in
                        sorted(d, key=lambda k: -d[k].figure_of_merit))
    share = scan.order_fraction()
    share_fom = scan.order_fraction(by="figure_of_merit")
    n_stable = {k: len(scan.of_kind(k)) for k in OBSERVER_KINDS}
    out = []
    for kind in ("reduced", "place", "lqe"):
        lo, hi = scan.rank_range(kind)
        flo, fhi = scan.rank_range(kind, "figure_of_merit")
        out.append(Row(
            f"hughes1992.sec5_2.distortion_rank.{kind}", src + ", on Figs 5.4-5.6",
            f"rank of the {_NAMES[kind]} observer's distortion of the synthesized output "
            "(1 = least), 0.5-20 Hz, k2 = 2", "1",
            t.value("quantity", f"observer_distortion_rank_{kind}", "value"),
            float(rank[kind]), 0.5, "abs", kind="undetermined",
            range_computed=(float(lo), float(hi)),
            note=(f"undetermined: the thesis prints no observer design. The stated designs "
                  f"(place 1.5x, LQE 1e-4, reduced 0.5x) distort {at_stated}, the thesis's "
                  f"order; over the scan ({n_stable['place']} stable place, "
                  f"{n_stable['lqe']} LQE, {n_stable['reduced']} reduced designs) this "
                  f"observer's rank runs {lo}-{hi}, and {100 * share:.0f} % of the triples "
                  f"of stable designs give the thesis's order. Least distortion per kind: "
                  f"{best_txt}; the LQE distorts least of all when it barely listens to the "
                  f"sensors, so no kind is best over all designs. By the thesis's own figure "
                  f"of merit (eq. 4.66, inf Re T / max|T_ideal|, larger is better) the stated "
                  f"designs rank {fom_txt} (this one {rank_fom[kind]}; over the scan "
                  f"{flo}-{fhi}; {100 * share_fom:.0f} % of the triples in the thesis's "
                  "order)")))
    return out


def _rhp_rows(t, src) -> list[Row]:
    p = testbed("hughes1992")
    scan = ledger_scan(p)
    stated = stated_designs(p)["reduced"]
    everyone = {spr: scan.rhp_zero_range(spr) for spr in ("coupled", "decoupled")}
    out = []
    # The thesis's pattern of Fig. 5.8 (decoupled row non-minimum phase, coupled not), and
    # where each row has RHP zeros in a stable loop.
    pattern = [d for d in scan.designs if d.kind == "reduced"
               and d.rhp_zeros_decoupled > 0 and d.rhp_zeros_coupled == 0]
    pattern_txt = ((scan.settings_text("reduced", pattern)
                    + (" (all with an unstable loop)" if not any(d.stable for d in pattern)
                       else "")) if pattern else "no speed")
    for spr in ("coupled", "decoupled"):
        lo, hi = scan.rhp_zero_range(spr, ("reduced",))
        published_n = t.value("quantity", f"{spr}_spr_rhp_zeros", "value")
        ok = lo - 0.5 <= published_n <= hi + 0.5
        with_txt = "; ".join(
            f"{_SHORT[k]} {scan.settings_text(k, ds)}" for k in OBSERVER_KINDS
            if (ds := [d for d in scan.of_kind(k) if d.rhp_zeros(spr) > 0])) or "none"
        out.append(Row(
            f"hughes1992.sec5_2.rhp_zeros.{spr}", src + ", on Fig. 5.8",
            f"right-half-plane zeros of r -> synthesized output, {spr} SPR row, reduced-order "
            "observer, k2 = 2 (range over its stable designs)", "1",
            published_n, float(stated.rhp_zeros(spr)), 0.5, "abs",
            expected="match" if ok else "mismatch", kind="undetermined",
            range_computed=(float(lo), float(hi)),
            note=(f"undetermined: Fig. 5.8 is 'with the reduced order Luenberger observer', "
                  f"whose poles the thesis does not print; computed for the stated 0.5x, "
                  f"range over the stable reduced-order designs scanned. Stable loops with "
                  f"right-half-plane zeros in this row: {with_txt} (all kinds: "
                  f"{everyone[spr][0]}-{everyone[spr][1]} zeros), so such zeros do not need an "
                  f"unstable loop. The thesis's pattern (decoupled non-minimum phase, coupled "
                  f"not) appears with the reduced-order observer at {pattern_txt}"
                  + ("" if ok else "; no stable reduced-order design on the grid gives it, "
                     "so the printed zero is out of the range of our observer family "
                     "(its G and zeta_o = 0.7 fixed)"))))
    return out


@persistent
def rows() -> list[Row]:
    """The §5.2 rows: the distortion rank of each observer and the right-half-plane zeros of
    both SPR rows (Fig. 5.8), all ``undetermined``.

    Returns
    -------
    list of Row
    """
    t = published.load("hughes1992_text")
    src = f"{THESIS} sec. 5.2"
    return _rank_rows(t, src) + _rhp_rows(t, src)
