"""Ledger rows of the drive-train paper (seed 002): clamped-free roots, Table 1, Table B.

* The roots αl of eq. 12's frequency equation, printed in the text after eq. 12 (kept in
  ``data/rpi_pzt1994.toml`` [other] clamped_free_roots).
* Table 1's optimal sites and strain maxima from the superposed modal strain of modes 1–3 and
  1–4 (:func:`beamlab.pzt.placement`). The shapes are scaled to equal tip deflection
  (ψ_i(l) = 1, the paper's assumption (ii): equal shape maxima stand for equal participation).
  The printed "absolute strain maxima" are of an un-normalised superposition whose scale is not
  given, so the RATIOS to the clamp value are compared, not the microstrains.
* Table B against Table C: Table C's beam gives clamped-free frequencies 33 times lower than
  Table B prints (declared mismatch); Table B's frequency RATIOS are the clamped-free ones.
"""
from __future__ import annotations

import numpy as np

from .. import published
from ..params import testbed
from ..pzt import clamped_free_roots, placement, table_b_implied
from ..reproduce import Row

__all__ = ["rows", "SEED"]

SEED = "002_eccb25d21cd0a600.txt"


def _roots() -> list[Row]:
    p = testbed("rpi_pzt1994")
    printed = p.other["clamped_free_roots"].value
    computed = clamped_free_roots(len(printed))
    return [Row(f"rpi_pzt1994.eq12.root.{i}", f"{SEED} text after eq. 12, root {i}",
                f"clamped-free root alpha_{i} l of 1 + cos(al) cosh(al) = 0", "1",
                float(printed[i - 1]), float(computed[i - 1]), 5e-5,
                note="abs 5e-5: half a unit in the fourth decimal printed")
            for i in range(1, len(printed) + 1)]


def _table1() -> list[Row]:
    p = testbed("rpi_pzt1994")
    t = published.load("rpi_pzt1994_table1")
    out = []
    for label, n in (("1-3", 3), ("1-4", 4)):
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
                     "its English column rounds differently by up to 0.01 cm)"))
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
                     "superposition of unstated scale"))
    return out


def _table_b() -> list[Row]:
    p = testbed("rpi_pzt1994")
    t = published.load("rpi_pzt1994_tableB")
    f1 = t.value("mode", 1, "f_hz")
    imp = table_b_implied(p, f1)
    need = (f"Table C gives {imp.freq_hz[0]:.3f} Hz (clamped-free, bending across t = 1/8 in); "
            f"Table B is {imp.factor:.1f} times higher. Alone, it would need t = "
            f"{imp.thickness_needed_m * 1e3:.1f} mm (not 3.175), or E = "
            f"{imp.modulus_needed_pa / 1e12:.0f} TPa (not 70 GPa), or l = "
            f"{imp.length_needed_m * 100:.1f} cm (not 97.8); the strong axis gives "
            f"{imp.strong_axis_hz[0]:.1f} Hz and eq. 13's literal form {imp.eq13_printed_hz[0]:.2f} Hz")
    out = []
    for i in range(1, 5):
        out.append(Row(
            f"rpi_pzt1994.table_b.f_hz.{i}", f"{SEED} Table B, mode {i}, f_n",
            f"clamped-free frequency of mode {i} from Table C (eq. 13)", "Hz",
            t.value("mode", i, "f_hz"), float(imp.freq_hz[i - 1]), 0.01, "rel",
            expected="mismatch",
            note="DECLARED MISMATCH (recorded as contradictory in data/README.md): " + need
                 + "; rel 1 %: three printed digits"))
    for i in range(2, 5):
        fi, f1v = t.value("mode", i, "f_hz"), f1
        tol = _half_unit_3sf(fi) / fi + _half_unit_3sf(f1v) / f1v
        out.append(Row(
            f"rpi_pzt1994.table_b.ratio.{i}", f"{SEED} Table B, f_{i} / f_1",
            f"clamped-free frequency ratio f_{i}/f_1 = (alpha_{i}/alpha_1)^2", "1",
            fi / f1v, float(imp.freq_hz[i - 1] / imp.freq_hz[0]), tol, "rel",
            note="rel = the rounding of two three-significant-figure values (every Table B "
                 "entry has three: 89.6, 562, 1570, 3080), propagated: Table B keeps the "
                 "clamped-free ratios though not the scale"))
    return out


def _half_unit_3sf(value: float) -> float:
    """Half a unit in the third significant figure (Table B prints 1570 and 3080 to three)."""
    return 0.5 * 10.0 ** (np.floor(np.log10(abs(value))) - 2)


def rows() -> list[Row]:
    """Every ledger row of the drive-train paper's chapter (10)."""
    return _roots() + _table1() + _table_b()
