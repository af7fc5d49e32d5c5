"""Ledger rows of the identification (thesis §3.8): Table 3.1's measured f_i and ζ_i.

**What these rows test.** The thesis's identification records are not available; the records
of ``data/lab`` are synthesised (``scripts/make_lab_data.py``) from a plant built on Table
3.1's measured values, with hub friction, the gauge conditioner, noise and 12-bit
quantisation. So a match says that the methods of §3.8 — Bode peak picking (§3.8.1) and the
decay envelope of eq. 3.75 (§3.8.2), with the §3.8.4 improvements — recover the values the
data were made from; it is not a reproduction of the thesis's experiment.

Frequencies: peak picking on the random-phase multisine record (the signal of Fig. 5.11),
command → gauge #0. Damping ratios: the decay envelope of each sine dwell's gauge #0 after
switch-off, band-passed, with the viscous + Coulomb envelope. One more row shows the plain
exponential fit of eq. 3.75 reading the hub friction as damping on mode 1.
"""
from __future__ import annotations

from functools import lru_cache

from .. import identification as ident
from .. import labdata, published
from ..reproduce import THESIS, Row

__all__ = ["rows", "lab_identification"]

_SOURCE = (f"{THESIS} Table 3.1 (measured), via the synthetic lab data of data/lab")
_HONEST = ("the lab data are synthesised from these measured values (data/lab/README.md): "
           "recovering them tests the method, it does not reproduce the thesis's experiment")


@lru_cache(maxsize=None)
def lab_identification(bandpass: bool = True, coulomb: bool = True) -> ident.Identification:
    """The §3.8 procedure on ``data/lab`` (multisine peaks, dwell decays, gauge #0)."""
    lab = labdata.load_lab()
    return ident.identify_modes(lab.multisine_random, lab.dwell, sensor="gauge0",
                                bandpass=bandpass, coulomb=coulomb)


def rows() -> list[Row]:
    t = published.load("hughes1992_table3_1")
    best = lab_identification(True, True)
    plain = lab_identification(True, False)
    half_line = best.resolution_hz / 2
    out = []
    for m in best.modes:
        i = m.mode
        out.append(Row(
            f"hughes1992.ident.f_meas_hz.{i}", _SOURCE + f", mode {i}, f_i",
            f"frequency of mode {i} from the multisine Bode peak (sec. 3.8.1), gauge #0", "Hz",
            t.value("mode", i, "f_meas_hz"), m.freq_hz, half_line,
            note=(f"±{half_line:.3f} Hz, half the line spacing f_s/N = "
                  f"{best.resolution_hz:.4f} Hz of the 4096-sample period: a peak line is "
                  "that close without interpolation (the parabolic interpolation does "
                  "better); " + _HONEST) if i == 1 else ""))
    for m in best.modes:
        i = m.mode
        out.append(Row(
            f"hughes1992.ident.zeta.{i}", _SOURCE + f", mode {i}, zeta_i",
            f"damping ratio of mode {i} from the decay envelope (eq. 3.75), band-passed, "
            "viscous + Coulomb envelope", "1",
            t.value("mode", i, "zeta"), m.damping_ratio, 0.05, "rel",
            note=("±5 %: the residual bias of the hub friction (the smoothed Coulomb law is "
                  "not exactly a constant-rate envelope loss), 12-bit quantisation and "
                  "0.5 AD-unit noise in the tail of the decay, largest on modes 1-2 whose "
                  "motion turns the hub most; " + _HONEST) if i == 1 else ""))
    m1 = plain.modes[0]
    out.append(Row(
        "hughes1992.ident.zeta_plain.1", _SOURCE + ", mode 1, zeta_1",
        "damping ratio of mode 1 from the plain exponential envelope of eq. 3.75 "
        "(band-passed, friction not modelled)", "1",
        t.value("mode", 1, "zeta"), m1.damping_ratio, 0.05, "rel", expected="mismatch",
        note="hub Coulomb friction takes a fixed energy per cycle; an exponential fit reads "
             "it as extra viscous damping, 10-15 % here, on the mode that turns the hub "
             "most (sec. 3.8.4 item 2); " + _HONEST))
    return out
