"""Ledger rows of the observers (thesis §5.2, Figs 5.4–5.6 and 5.8): the text's ranking of the
three observers' distortion and its non-minimum-phase decoupled output.

The thesis prints neither observer poles nor noise intensities ("designed through trial and
error"), so the rows use the stated choices of chapter 7
(:data:`beamlab.interactive.observers.STATED_DESIGNS`: pole placement at 1.5×, LQE at noise
ratio 1e-4, reduced order at 0.5× the design modes' frequencies) on the k_1 = 3 design model
with k_2 = 2 unmodelled modes. The claims are read from ``data/published/hughes1992_text.csv``
(``observer_distortion_rank_*``, ``*_spr_rhp_zeros``).
"""
from __future__ import annotations

import numpy as np

from .. import published
from ..interactive.observers import (FREQ_HZ, K1, STATED_DESIGNS, design_setup, make_observer,
                                     observer_view_data)
from ..observers import synthesized_output_tf
from ..params import testbed
from ..reproduce import THESIS, Row

__all__ = ["rows", "K2", "distortion_by_kind", "rhp_zero_count"]

#: Unmodelled modes in the true plant for these rows (modes 4–5 of Table 3.1).
K2 = 2


def distortion_by_kind(params=None) -> dict:
    """Maximum relative distortion in 0.5–20 Hz of each stated design, by kind."""
    p = params or testbed("hughes1992")
    return {kind: observer_view_data(p, kind, speed, rho, k2=K2).distortion
            for _label, kind, speed, rho in STATED_DESIGNS}


def rhp_zero_count(spr: str, params=None) -> int:
    """Right-half-plane zeros of r → ŷ_spr with the stated reduced-order observer (0.5×) and
    k_2 = 2 (Fig. 5.8: "both simulations are with the reduced order Luenberger observer")."""
    p = params or testbed("hughes1992")
    _label, kind, speed, rho = next(d for d in STATED_DESIGNS if d[1] == "reduced")
    s = design_setup(p, K2, spr)
    o = make_observer(p, kind, speed, rho, spr)
    r = synthesized_output_tf(s["full"], K1, o, s["K"], s["C_spr"], 2 * np.pi * FREQ_HZ[:2])
    z = np.asarray(r.closed_loop.zeros())
    return int(np.sum(z.real > 1e-6 * np.maximum(1.0, np.abs(z))))


def rows() -> list[Row]:
    t = published.load("hughes1992_text")
    src = f"{THESIS} sec. 5.2"
    dist = distortion_by_kind()
    order = sorted(dist, key=dist.get)
    names = {"reduced": "reduced-order Luenberger", "place": "pole-placement", "lqe": "LQE"}
    out = []
    for kind in ("reduced", "place", "lqe"):
        out.append(Row(
            f"hughes1992.sec5_2.distortion_rank.{kind}", src + ", on Figs 5.4-5.6",
            f"rank of the {names[kind]} observer's distortion of the synthesized output "
            "(1 = least), 0.5-20 Hz, k2 = 2", "1",
            t.value("quantity", f"observer_distortion_rank_{kind}", "value"),
            float(order.index(kind) + 1), 0.5, "abs",
            note=("for the stated observers of chapter 7 (place 1.5x, LQE 1e-4, reduced "
                  f"0.5x): distortions {', '.join(f'{k} {100 * dist[k]:.0f} %' for k in order)}; "
                  "the thesis prints no observer design, and over all stable designs scanned "
                  "in chapter 7 pole placement distorts least")))
    for spr, expected in (("coupled", "match"), ("decoupled", "mismatch")):
        out.append(Row(
            f"hughes1992.sec5_2.rhp_zeros.{spr}", src + ", on Fig. 5.8",
            f"right-half-plane zeros of r -> synthesized output, {spr} SPR row, reduced-order "
            "observer 0.5x, k2 = 2", "1",
            t.value("quantity", f"{spr}_spr_rhp_zeros", "value"), float(rhp_zero_count(spr)),
            0.5, "abs", expected=expected,
            note=("" if expected == "match" else
                  "the text's non-minimum-phase zero does not appear with our stated observer: "
                  "the ideal decoupled output is SPR, hence minimum phase, and with the stable "
                  "observers of chapter 7 no right-half-plane zero appears (one does only with "
                  "an unstable reduced-order loop, 1.5x); it must come from the thesis's "
                  "unprinted observer design")))
    return out
