"""Make the synthetic laboratory records of chapter 4 (``data/lab/*.mat``).

    python scripts/make_lab_data.py [OUT_DIR]

The thesis's identification records (§3.8) are not available; these are synthesised from a
higher-order "true" plant built on Table 3.1's *measured* frequencies and damping ratios,
with hub Coulomb friction, the gauge conditioner's low pass, sensor noise and 12-bit
quantisation (:class:`beamlab.labdata.LabConditions`). Identifying Table 3.1 from them tests
the methods; it does not reproduce the thesis's experiment.

Every record is open loop from rest at 500 Hz, saved as the testbed software saved its data
(§2.2): MATLAB ``.mat`` files of 1 × n vectors (``command``, ``hub_angle``, ``gauge0``, AD
units, int16 as the 12-bit converters give them), the sample rate ``fs_hz``, a
``description`` and the record's settings. Deterministic: ``numpy.random.default_rng`` with
``beamlab.labdata.LAB_SEED + j`` for record j; re-running reproduces the arrays exactly
(the files' MATLAB headers carry a creation date, so the files themselves differ).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import scipy.io

import beamlab
from beamlab import identification as ident
from beamlab import labdata

#: Samples per multisine period (the DFT length): f_s/N = 0.122 Hz between lines.
PERIOD_SAMPLES = 4096
#: Periods in a multisine record; the PRBN record has the same length.
N_PERIODS = 8
#: The multisine's band [Hz]: the six measured modes, 2.83–90.8 Hz, with margin.
BAND_HZ = (0.5, 100.0)
#: RMS of the PRBN and of both multisines [AD units of command]: the same input power.
RMS_AD = 100.0
#: Sine dwell: raised-cosine ramp-in, switch-off time, record length [s].
RAMP_S, T_OFF_S, DWELL_RECORD_S = 2.0, 15.0, 25.0
#: The gauge amplitude aimed at in a dwell [AD units], and the largest command used.
DWELL_TARGET_AD, DWELL_MAX_AD = 1500.0, 2000.0

_UNITS = ("Units: AD units (12-bit converters, 2048 per 10 V): command = D/A input, "
          "hub_angle = potentiometer A/D, gauge0 = strain gauge #0 after its conditioner; "
          "fs_hz = sample rate [Hz]. SYNTHETIC data (beamlab scripts/make_lab_data.py) from "
          "Table 3.1's measured frequencies and damping ratios, not the thesis's records.")


def _save(path: Path, rec: dict, fs: float, description: str, **extra) -> Path:
    data = {key: np.asarray(rec[key], dtype=np.int16)[None, :]
            for key in labdata.SIGNAL_KEYS}
    data.update(fs_hz=float(fs), description=f"{description} {_UNITS}")
    data.update({k: (np.asarray(v, dtype=float)[None, :] if np.ndim(v) else float(v))
                 for k, v in extra.items()})
    scipy.io.savemat(path, data, do_compression=True, oned_as="row")
    return path


def make_records(out_dir: Path | str = labdata.LAB_DIR) -> list[Path]:
    """Simulate and write every record of :data:`beamlab.labdata.RECORD_FILES`."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = beamlab.testbed("hughes1992")
    cond = labdata.LabConditions()
    fs = cond.sample_rate_hz
    seeds = {name: labdata.LAB_SEED + j for j, name in enumerate(labdata.RECORD_FILES)}
    n = PERIOD_SAMPLES * N_PERIODS
    paths = []

    u = ident.prbn(n, RMS_AD, clock_divider=1, nbits=15)
    paths.append(_save(out / "prbn.mat", labdata.simulate_record(p, u, cond, seeds["prbn"]), fs,
                       f"PRBN: maximal-length sequence (15-bit register) of +-{RMS_AD:g} AD "
                       f"units changing every sample, {n} samples.",
                       clock_divider=1, amplitude_ad=RMS_AD))

    lines = ident.multisine_lines(PERIOD_SAMPLES, fs, BAND_HZ)
    for phases, name in (("random", "multisine_random"), ("crest", "multisine_crest")):
        u = ident.multisine(PERIOD_SAMPLES, lines, phases=phases, rms=RMS_AD,
                            n_periods=N_PERIODS, seed=seeds[name])
        what = ("random phases" if phases == "random"
                else "crest-factor-minimised phases (Schroeder, then clip-and-restore)")
        paths.append(_save(out / f"{name}.mat", labdata.simulate_record(p, u, cond, seeds[name]),
                           fs, f"Multisine, {what}: equal amplitudes at DFT lines "
                           f"{lines[0]}-{lines[-1]} of a {PERIOD_SAMPLES}-sample period "
                           f"({BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz), RMS {RMS_AD:g} AD units, "
                           f"{N_PERIODS} periods.",
                           period_samples=PERIOD_SAMPLES, n_periods=N_PERIODS, lines=lines))

    # Sine dwells at the multisine line nearest each measured frequency (what the peak of
    # the multisine Bode plot shows), scaled from the true response for a gauge swing of
    # about DWELL_TARGET_AD (the experimenter's choice of amplitude).
    truth = labdata.true_plant(p, cond)
    t = np.arange(int(round(DWELL_RECORD_S * fs))) / fs
    ramp = np.where(t < RAMP_S, 0.5 - 0.5 * np.cos(np.pi * t / RAMP_S), 1.0) * (t < T_OFF_S)
    df = fs / PERIOD_SAMPLES
    for i, f_meas in enumerate(p.measured_freq_hz, start=1):
        f_dwell = round(f_meas / df) * df
        gain = abs(ident.model_frf(truth, [f_dwell], "gauge0", dt_s=1 / fs)[0])
        amp = float(min(DWELL_MAX_AD, round(DWELL_TARGET_AD / gain)))
        # sin(ω t) vanishes at t_off = 15 s only approximately; the cut is abrupt, as in §3.8.2
        u = amp * ramp * np.sin(2 * math.pi * f_dwell * t)
        name = f"dwell_mode{i}"
        paths.append(_save(out / f"{name}.mat", labdata.simulate_record(p, u, cond, seeds[name]),
                           fs, f"Sine dwell for mode {i}: {amp:g} AD units at "
                           f"{f_dwell:.4f} Hz, ramped in over {RAMP_S:g} s, switched off at "
                           f"t = {T_OFF_S:g} s, {DWELL_RECORD_S:g} s recorded.",
                           dwell_freq_hz=f_dwell, t_off_s=T_OFF_S, amplitude_ad=amp))
    return paths


if __name__ == "__main__":
    for path in make_records(sys.argv[1] if len(sys.argv) > 1 else labdata.LAB_DIR):
        print(f"{path}  {path.stat().st_size / 1024:.0f} kB")
