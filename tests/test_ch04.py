"""Chapter 4: the lab data (reproducible, validated on load), the ledger rows, the
self-checks, and the identification explorer's callbacks."""
import importlib.util
import math

import numpy as np
import pytest
import scipy.io

import beamlab
from beamlab import identification as ident
from beamlab import labdata, published
from beamlab.exercises import ch04
from beamlab.ledger import identification as identification_rows
from beamlab.interactive.identification import IdentificationExplorer

P = beamlab.testbed("hughes1992")
ROOT = labdata.DATA_DIR.parent


@pytest.fixture(scope="module")
def lab():
    return labdata.load_lab()


@pytest.fixture(scope="module")
def explorer(lab):
    return IdentificationExplorer(P, lab)


def _generator():
    spec = importlib.util.spec_from_file_location("make_lab_data",
                                                  ROOT / "scripts" / "make_lab_data.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_generator_reproduces_the_committed_files(tmp_path):
    """Re-running scripts/make_lab_data.py gives exactly the committed arrays (the files'
    MATLAB headers carry a date, so the arrays are compared, not the bytes)."""
    paths = _generator().make_records(tmp_path)
    assert [p.stem for p in paths] == list(labdata.RECORD_FILES)
    for p in paths:
        new = scipy.io.loadmat(p)
        old = scipy.io.loadmat(labdata.LAB_DIR / p.name)
        assert sorted(k for k in new if not k.startswith("__")) == \
            sorted(k for k in old if not k.startswith("__"))
        for key in new:
            if not key.startswith("__"):
                np.testing.assert_array_equal(new[key], old[key], err_msg=f"{p.name}: {key}")


def test_lab_files_are_small_and_as_described(lab):
    """≤ 2 MB in all; int16 12-bit readings; the multisine repeats; the dwell stops at t_off."""
    total = sum(p.stat().st_size for p in labdata.LAB_DIR.glob("*.mat"))
    assert total <= 2 * 2**20
    mat = scipy.io.loadmat(labdata.LAB_DIR / "prbn.mat")
    assert mat["gauge0"].dtype == np.int16 and mat["gauge0"].shape[0] == 1
    for rec in (lab.prbn, lab.multisine_random, lab.dwell[0]):
        assert rec.sample_rate_hz == 500.0
        assert np.all(np.abs(rec.gauge0) <= 2048) and np.all(rec.gauge0 == np.round(rec.gauge0))
    ms = lab.multisine_crest
    n = ms.meta["period_samples"]
    np.testing.assert_array_equal(ms.command[:n], ms.command[n:2 * n])
    d = lab.dwell[2]
    assert np.all(d.command[d.t_s >= d.meta["t_off_s"]] == 0)
    assert "SYNTHETIC" in lab.prbn.description


def test_true_plant_has_the_measured_modes():
    """The lab's plant: Table 3.1's measured f and ζ, plus the conditioner pair at 100 Hz."""
    sys = labdata.true_plant(P)
    poles = np.linalg.eigvals(np.asarray(sys.A))
    up = poles[poles.imag > 1e-6]
    wn = np.abs(up)
    flex = np.sort(wn)[:6] / (2 * math.pi)
    np.testing.assert_allclose(flex, P.measured_freq_hz, rtol=1e-9)
    assert sys.nstates == 16


def _write(path, **data):
    scipy.io.savemat(path, data)
    return path


@pytest.mark.parametrize("case, match", [
    ("missing_key", "no key 'gauge0'"),
    ("bad_shape", "'hub_angle' must be a 1 × n"),
    ("nan", "'command' holds non-finite"),
    ("lengths", "differ in length"),
    ("bad_fs", "'fs_hz' = -500"),
    ("no_extra", "no key 'dwell_freq_hz'"),
])
def test_bad_files_name_the_file_and_key(tmp_path, case, match):
    good = dict(fs_hz=500.0, command=np.zeros((1, 8)), hub_angle=np.zeros((1, 8)),
                gauge0=np.zeros((1, 8)), description="x", dwell_freq_hz=1.0, t_off_s=1.0,
                amplitude_ad=1.0)
    bad = dict(good)
    if case == "missing_key":
        del bad["gauge0"]
    elif case == "bad_shape":
        bad["hub_angle"] = np.zeros((2, 8))
    elif case == "nan":
        bad["command"] = np.full((1, 8), np.nan)
    elif case == "lengths":
        bad["gauge0"] = np.zeros((1, 7))
    elif case == "bad_fs":
        bad["fs_hz"] = -500.0
    elif case == "no_extra":
        del bad["dwell_freq_hz"]
    path = _write(tmp_path / "dwell_mode1.mat", **bad)
    with pytest.raises(beamlab.DataFileError, match=match) as exc:
        labdata.load_record(path)
    assert "dwell_mode1.mat" in str(exc.value)
    assert labdata.load_record(_write(tmp_path / "dwell_mode2.mat", **good)).n_samples == 8


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(beamlab.DataFileError, match="no such lab data file"):
        labdata.load_record(tmp_path / "prbn.mat")
    (tmp_path / "prbn.mat").write_bytes(b"not a mat file at all")
    with pytest.raises(beamlab.DataFileError, match="prbn.mat"):
        labdata.load_record(tmp_path / "prbn.mat")


def test_ledger_rows_as_declared():
    """Every identification row is a self-test on the synthetic lab data, and holds."""
    rows = identification_rows.rows()
    assert len(rows) == 13 and all(r.as_expected for r in rows)
    assert all("synthetic lab data" in r.source for r in rows)
    assert all(r.kind == "self_test" and r.expected == "match" and r.note for r in rows)


def test_plain_fit_is_exact_without_friction_and_biased_with_it():
    """The frictionless re-simulation of the mode-1 dwell differs from the lab record only
    by the friction (same noise seed); there the plain exponential recovers ζ_1 to 1 %, on
    the lab record it reads more than 10 % too much."""
    zeta1 = P.measured_damping_ratio[0]
    row = {r.id: r for r in identification_rows.rows()}["hughes1992.ident.zeta_plain_no_friction.1"]
    quiet = identification_rows.frictionless_mode1_plain_fit()
    assert row.computed == quiet.damping_ratio == pytest.approx(zeta1, rel=0.01)
    plain = identification_rows.lab_identification(bandpass=True, coulomb=False)
    with_friction = plain.damping_ratio[0]
    assert with_friction > 1.10 * zeta1
    assert f"{with_friction:.4f}" in row.note


def test_band_pass_no_longer_biases_the_coulomb_fit(lab):
    """On the lab's mode-1 and mode-2 dwells the band-passed viscous + Coulomb fit recovers
    ζ to 1 % once the filter has settled (bandpass_settle_time); started after the former
    3/(πB) the residue of the switch-off edge adds more than 1 % on mode 1."""
    for i in (1, 2):
        rec = lab.dwell[i - 1]
        f = float(rec.meta["dwell_freq_hz"])
        args = (rec.t_s, rec.gauge0, float(rec.meta["t_off_s"]), f)
        zeta = P.measured_damping_ratio[i - 1]
        fit = ident.decay_envelope(*args, bandpass=True, coulomb=True)
        assert fit.damping_ratio == pytest.approx(zeta, rel=0.01)
        best = identification_rows.lab_identification(bandpass=True, coulomb=True)
        assert fit.damping_ratio == best.damping_ratio[i - 1]
        if i == 1:
            early = ident.decay_envelope(*args, bandpass=True, coulomb=True,
                                         settle_s=3 / (math.pi * 0.4 * f))
            assert early.damping_ratio > 1.01 * zeta


def test_identification_struggles_where_the_chapter_says(lab):
    """Without the friction model modes 1-2 read too much damping; the hub angle without
    the band pass cannot give mode 4's damping; PRBN's Bode is worse than the multisine's
    at mode 1's peak (window and friction)."""
    plain = identification_rows.lab_identification(bandpass=True, coulomb=False)
    assert plain.damping_ratio[0] > 1.08 * P.measured_damping_ratio[0]
    d4 = lab.dwell[3]
    args = (d4.t_s, d4.signal("hub_angle"), d4.meta["t_off_s"], d4.meta["dwell_freq_hz"])
    bad = ident.decay_envelope(*args, coulomb=True).damping_ratio
    assert abs(bad / P.measured_damping_ratio[3] - 1) > 0.5


def test_checks(lab):
    # Exercise 4.1: Schroeder's phases phi_k = -pi k'(k'-1)/K on the lab's lines, built by hand
    meta = lab.multisine_random.meta
    n, lines = int(meta["period_samples"]), np.asarray(meta["lines"])
    kp = np.arange(1, len(lines) + 1)
    t = np.arange(n)
    u = sum(np.cos(2 * np.pi * k * t / n - np.pi * j * (j - 1) / len(lines))
            for k, j in zip(lines, kp))
    cf = np.abs(u).max() / np.sqrt(np.mean(u ** 2))
    assert 1.7 < cf < 1.9
    assert ch04.check_crest_factor(cf).ok is True
    assert "random-phase" in ch04.check_crest_factor(
        ident.crest_factor(lab.multisine_random.command[:4096])).message
    assert "crest-minimised" in ch04.check_crest_factor(
        ident.crest_factor(lab.multisine_crest.command[:4096])).message
    assert "RMS over peak" in ch04.check_crest_factor(1 / cf).message
    assert ch04.check_crest_factor(...).ok is None
    t31 = published.load("hughes1992_table3_1")
    zeta3, printed = t31.value("mode", 3, "zeta"), t31.value("mode", 3, "tau_s")
    tau_calc = 1 / (zeta3 * 2 * math.pi * t31.value("mode", 3, "f_calc_hz"))
    tau_meas = 1 / (zeta3 * 2 * math.pi * P.measured_freq_hz[2])
    assert ch04.check_decay_time_constant(tau_calc).ok is True
    # the model's own f_3 (19.0597... Hz) is as good as the printed 19.06
    tau_model = 1 / (zeta3 * 2 * math.pi * beamlab.modes(P, 3).freq_hz[3])
    assert ch04.check_decay_time_constant(tau_model).ok is True
    assert "measured frequency" in ch04.check_decay_time_constant(tau_meas).message
    assert "prints" in ch04.check_decay_time_constant(printed).message
    assert "Hz where" in ch04.check_decay_time_constant(2 * math.pi * tau_calc).message
    assert ch04.check_decay_time_constant(...).ok is None
    d = lab.dwell[1]
    args = (d.t_s, d.gauge0, d.meta["t_off_s"], d.meta["dwell_freq_hz"])
    plain, coul = ident.decay_fits(*args, bandpass=True)
    assert ch04.check_mode2_damping(coul.damping_ratio).ok is True
    assert "plain exponential" in ch04.check_mode2_damping(plain.damping_ratio).message
    unfiltered = ident.decay_envelope(*args, bandpass=False, coulomb=True).damping_ratio
    assert "without the band pass" in ch04.check_mode2_damping(unfiltered).message
    # the identification is within 0.2 % of the lab's truth: the check must still refuse it
    truth = P.measured_damping_ratio[1]
    assert abs(coul.damping_ratio / truth - 1) < 2e-3
    assert "Table 3.1" in ch04.check_mode2_damping(truth).message
    # Exercise 4.4: mode 5's interpolated peak against Table 3.1, in line spacings
    est = ident.lab_frf(lab.multisine_crest)
    spacing = lab.multisine_crest.sample_rate_hz / 4096
    offset = (ident.peak_frequencies(est, 6)[4] - P.measured_freq_hz[4]) / spacing
    assert -0.1 < offset < 0
    assert ch04.check_mode5_offset(offset).ok is True
    assert "in Hz" in ch04.check_mode5_offset(offset * spacing).message
    raw = (ident.peak_frequencies(est, 6, interpolate=False)[4] - P.measured_freq_hz[4]) / spacing
    assert "peak line" in ch04.check_mode5_offset(raw).message
    other = ident.peak_frequencies(ident.lab_frf(lab.multisine_random), 6)[4]
    assert "random-phase" in ch04.check_mode5_offset(
        (other - P.measured_freq_hz[4]) / spacing).message
    assert ch04.check_mode5_offset(0.0).ok is False          # Table 3.1's own value
    r = ch04.check_mode5_offset(58.0)                        # a number from the question
    assert r.ok is False and "given in the question" in r.message
    assert "give more digits" in ch04.check_mode5_offset(round(offset, 2)).message
    assert ch04.check_mode5_offset(...).ok is None


def test_explorer_signal_and_noise(explorer):
    w = explorer.widget
    assert w.last_error is None and w.status == ""
    truth = np.asarray(w.base_series["true"]["y"])
    assert len(truth) > 500
    w.set_value("signal", "prbn")
    assert w.last_error is None and "PRBN" in w.titles["0"]
    clean = explorer.bode.error_db
    w.set_value("noise", 40.0)
    assert explorer.bode.error_db > clean and w.status != ""
    assert w.kernel_ms < 50
    # the PRBN arithmetic equals a direct Welch estimate of the noisy record
    rec = explorer.lab.prbn
    noisy = rec.gauge0 + 40.0 * explorer._noise["prbn"]
    direct = ident.frf_welch(rec.command, noisy, 500.0, nperseg=4096, band_hz=(0.5, 100.0))
    np.testing.assert_allclose(explorer.bode.magnitude, direct.magnitude, rtol=1e-9)
    np.testing.assert_allclose(w.series["estimate"]["y"], direct.magnitude, rtol=1e-5)
    w.set_value("noise", 0.0)
    w.set_value("signal", "multisine_random")
    assert len(w.series["peaks"]["x"]) == 6


def test_explorer_decay_mode_and_bandpass(explorer):
    w = explorer.widget
    w.set_value("mode", 2)
    assert "mode 2" in w.titles["1"] and "ζ<sub>2</sub>" in w.text
    assert explorer.decay.coulomb.damping_ratio == pytest.approx(
        P.measured_damping_ratio[1], rel=0.05)
    w.set_value("bandpass", False)
    assert explorer.decay.bandpass is False and "band-passed" not in w.titles["1"]
    assert w.kernel_ms < 15
    w.set_value("periods", 3)
    assert "25 s" in w.titles["0"] and "dB rms" in w.text
    w.set_values(mode=1, bandpass=True, periods=8)


def test_word_questions_have_folded_hints():
    for i in range(1, 5):
        h = ch04.hint(f"Exercise 4.{i}")
        assert h.summary == f"Hint for Exercise 4.{i}" and h.body
    with pytest.raises(KeyError, match="Exercise 4.9"):
        ch04.hint("Exercise 4.9")


def test_short_record_names_the_missed_mode_and_the_noise_peak(explorer):
    """Two periods of PRBN (three Welch segments) or of the random-phase multisine (one
    period averaged): the picking misses mode 1 and picks a noise peak; the figure draws that
    pick as noise and the status says the record is too short, and why (the averaging, not
    the line spacing)."""
    w = explorer.widget
    for signal in ("prbn", "multisine_random"):
        w.set_values(signal=signal, periods=2, noise=0.0)
        found, spurious = explorer.bode.matched(P.measured_freq_hz)
        assert not found[0] and spurious.any()
        assert "mode 1 (2.83 Hz) not found" in w.status and "too short" in w.status
        assert "noise" in w.status and "line spacing" in w.status
        assert len(w.series["noise_peaks"]["x"]) == int(spurious.sum())
    w.set_values(signal="multisine_random", periods=8, noise=0.0)
    assert w.status == "" and len(w.series["noise_peaks"]["x"]) == 0


def test_decay_envelope_is_on_a_log_axis(explorer):
    w = explorer.widget
    assert w.figure["panels"][2]["y"]["scale"] == "log"
    for key in ("envelope_log", "fit_plain", "fit_coulomb"):
        assert w.series[key]["panel"] == 2
        assert min(w.series[key]["y"]) > 0


def test_every_control_over_its_whole_range(explorer):
    """Every control at its ends and at 20 seeded random combinations: no error, nothing
    non-finite drawn, and a mode the picking misses said in the status."""
    w = explorer.widget
    rng = np.random.default_rng(0)
    signals = [v for _, v in w._specs["signal"]["options"]]
    cases = [dict(signal=s, periods=k, noise=n, mode=m, bandpass=b)
             for s in signals for k in (2, 8) for n in (0.0, 40.0)
             for m, b in ((1, True), (6, False))]
    cases += [dict(signal=str(rng.choice(signals)), periods=int(rng.integers(2, 9)),
                   noise=float(rng.uniform(0, 40)), mode=int(rng.integers(1, 7)),
                   bandpass=bool(rng.integers(0, 2))) for _ in range(20)]
    for case in cases:
        w.set_values(**case)
        assert w.last_error is None, (case, w.last_error)
        for key, s in w.series.items():
            for axis in ("x", "y"):
                values = np.array([np.nan if v is None else v for v in s.get(axis, [])],
                                  dtype=float)
                assert np.all(np.isfinite(values)), (case, key, axis)
        found, _ = explorer.bode.matched(P.measured_freq_hz)
        if not found.all():
            assert "not found" in w.status, (case, w.status)
    w.set_values(signal="multisine_random", periods=8, noise=0.0, mode=1, bandpass=True)
    assert w.status == ""
