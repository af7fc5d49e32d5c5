"""Ledger rows of the identification (thesis §3.8): Table 3.1's measured f_i and ζ_i.

**What these rows test.** The thesis's identification records are not available; the records
of ``data/lab`` are synthesised (``scripts/make_lab_data.py``) from a plant built on Table
3.1's measured values, with hub friction, the gauge conditioner, noise and 12-bit
quantisation. So a match says that the methods of §3.8 — Bode peak picking (§3.8.1) and the
decay envelope of eq. 3.75 (§3.8.2), with the §3.8.4 improvements — recover the values the
data were made from; it is not a reproduction of the thesis's experiment. Every row here is
therefore a ``self_test``, whatever published number it compares with.

Frequencies: peak picking on the random-phase multisine record (the signal of Fig. 5.11),
command → gauge #0. Damping ratios: the decay envelope of each sine dwell's gauge #0 after
switch-off, band-passed, with the viscous + Coulomb envelope. One more row shows that the
plain exponential fit of eq. 3.75 is exact on the mode-1 dwell re-simulated without the hub
friction (its note gives what it reads on the lab record, with the friction).
"""
from __future__ import annotations

from functools import lru_cache

from ..cache import persistent
from .. import identification as ident
from .. import labdata, published
from ..params import testbed
from . import Row


THESIS = published.source("hughes1992")
__all__ = ["rows", "lab_identification", "frictionless_mode1_plain_fit"]

_SOURCE = (f"{THESIS} Table 3.1 (measured), via the synthetic lab data of data/lab")
_HONEST = ("the lab data are synthesised from these measured values (data/lab/README.md): "
           "recovering them tests the method, it does not reproduce the thesis's experiment")


@lru_cache(maxsize=None)
def lab_identification(*, bandpass: bool = True, coulomb: bool = True) -> ident.Identification:
    """The §3.8 procedure on ``data/lab`` (multisine peaks, dwell decays, gauge #0)."""
    lab = labdata.load_lab()
    return ident.identify_modes(lab.multisine_random, lab.dwell, sensor="gauge0",
                                bandpass=bandpass, coulomb=coulomb)


@lru_cache(maxsize=1)
def frictionless_mode1_plain_fit() -> ident.DecayFit:
    """The plain exponential fit (eq. 3.75, band-passed) of gauge #0 in the mode-1 dwell,
    re-simulated without the hub friction: the same command, plant, conditioner, noise seed
    and quantisation as ``data/lab/dwell_mode1.mat`` (``labdata.LabConditions`` with
    ``coulomb_friction_nm=0``)."""
    rec = labdata.load_lab().dwell[0]
    seed = labdata.LAB_SEED + labdata.RECORD_FILES.index("dwell_mode1")
    quiet = labdata.simulate_record(testbed("hughes1992"), rec.signal("command"),
                                    labdata.LabConditions(coulomb_friction_nm=0.0), seed=seed)
    return ident.decay_envelope(rec.t_s, quiet["gauge0"], float(rec.meta["t_off_s"]),
                                float(rec.meta["dwell_freq_hz"]), bandpass=True)


@persistent
def rows() -> list[Row]:
    """Table 3.1's measured f_i and ζ_i recovered from ``data/lab`` (§3.8), all self-tests.

    Returns
    -------
    list of Row
        One frequency row [Hz] and one damping-ratio row per mode, and the frictionless
        mode-1 plain-fit row.
    """
    t = published.load("hughes1992_table3_1")
    best = lab_identification(bandpass=True, coulomb=True)
    plain = lab_identification(bandpass=True, coulomb=False)
    half_line = best.resolution_hz / 2
    out = []
    for m in best.modes:
        i = m.mode
        out.append(Row(
            f"hughes1992.ident.f_meas_hz.{i}", _SOURCE + f", mode {i}, f_i",
            f"frequency of mode {i} from the multisine Bode peak (sec. 3.8.1), gauge #0", "Hz",
            t.value("mode", i, "f_meas_hz"), m.freq_hz, half_line, kind="self_test",
            note=(f"±{half_line:.3f} Hz, half the line spacing f_s/N = "
                  f"{best.resolution_hz:.4f} Hz of the 4096-sample period: a peak line is "
                  "that close without interpolation (the parabolic interpolation does "
                  "better); " + _HONEST) if i == 1 else "self-test on data/lab, see mode 1"))
    for m in best.modes:
        i = m.mode
        out.append(Row(
            f"hughes1992.ident.zeta.{i}", _SOURCE + f", mode {i}, zeta_i",
            f"damping ratio of mode {i} from the decay envelope (eq. 3.75), band-passed, "
            "viscous + Coulomb envelope", "1",
            t.value("mode", i, "zeta"), m.damping_ratio, 0.05, "rel", kind="self_test",
            note=("±5 %: what the smoothed Coulomb law leaves (it is not exactly a "
                  "constant-rate envelope loss), 12-bit quantisation and 0.5 AD-unit noise "
                  "in the tail of the decay, largest on modes 1-2 whose motion turns the hub "
                  "most; the fit starts when the band pass's switch-off transient has fallen "
                  "to 1 % (identification.bandpass_settle_time), since the viscous + Coulomb "
                  "envelope reads an earlier residue as friction; " + _HONEST)
            if i == 1 else "self-test on data/lab, see mode 1"))
    quiet = frictionless_mode1_plain_fit()
    zeta1 = t.value("mode", 1, "zeta")
    with_friction = plain.modes[0].damping_ratio
    out.append(Row(
        "hughes1992.ident.zeta_plain_no_friction.1", _SOURCE + ", mode 1, zeta_1",
        "damping ratio of mode 1 from the plain exponential envelope of eq. 3.75 "
        "(band-passed), on the mode-1 dwell re-simulated without hub friction", "1",
        zeta1, quiet.damping_ratio, 0.05, "rel", kind="self_test",
        note=(f"same command, noise seed and quantisation as data/lab/dwell_mode1.mat, "
              f"friction 0: the plain fit is exact ({quiet.damping_ratio / zeta1 - 1:+.1%}). "
              f"On the lab record itself, with the hub's Coulomb friction, it reads "
              f"{with_friction:.4f} ({with_friction / zeta1 - 1:+.0%}): friction removes a "
              "fixed amplitude per cycle, which an exponential can only read as extra viscous "
              "damping (sec. 3.8.4 item 2); hence the viscous + Coulomb envelope of the "
              "zeta rows; " + _HONEST)))
    return out
