"""beamlab.responses.TimeResponse: the one time-response type (issue 11)."""
import copy
import math
import pickle

import numpy as np
import pytest

from beamlab.responses import TimeResponse


def _r(**kw):
    t = np.linspace(0.0, 1.0, 11)
    return TimeResponse(t, {"hub_angle_deg": 45 * t, "tip_m": np.vstack([t, 2 * t])},
                        states=np.zeros((11, 3)), info={"step_deg": 45.0, **kw})


def test_signals_and_info_read_as_attributes_and_by_name():
    r = _r()
    np.testing.assert_allclose(r.hub_angle_deg, r["hub_angle_deg"], rtol=0)
    assert r.hub_angle_deg[-1] == pytest.approx(45.0, rel=1e-15)
    assert r.tip_m.shape == (2, 11) and r.step_deg == 45.0
    assert r.signal_names == ("hub_angle_deg", "tip_m")
    assert r.dt_s == pytest.approx(0.1, rel=1e-12)
    assert "hub_angle_deg" in dir(r) and "step_deg" in dir(r)


def test_arrays_and_mappings_are_read_only():
    r = _r()
    with pytest.raises(ValueError):
        r.hub_angle_deg[0] = 1.0
    with pytest.raises(ValueError):
        r.t_s[0] = 1.0
    with pytest.raises(TypeError):
        r.signals["x"] = r.t_s
    with pytest.raises(AttributeError):
        r.t_s = r.t_s


def test_unknown_names_are_named_with_the_choices():
    r = _r()
    with pytest.raises(AttributeError, match="hub_angle_deg, tip_m"):
        r.hub_angle_rad
    with pytest.raises(ValueError, match="signal = 'gauge0_ad': choose one of hub_angle_deg"):
        r["gauge0_ad"]


@pytest.mark.parametrize("t, signals, info, match", [
    ([0.0], {}, {}, "strictly increasing"),
    ([0.0, 0.0, 1.0], {}, {}, "strictly increasing"),
    ([0.0, 1.0], {"y": [1.0, 2.0, 3.0]}, {}, "last axis must be time, 2 samples"),
    ([0.0, 1.0], {"bad name": [1.0, 2.0]}, {}, "must be an identifier"),
    ([0.0, 1.0], {"y": [1.0, 2.0]}, {"y": 1}, "both as a signal and in info"),
])
def test_bad_input_is_refused(t, signals, info, match):
    with pytest.raises(ValueError, match=match):
        TimeResponse(t, signals, info=info)


def test_window_keeps_the_samples_inside():
    w = _r().window(0.25, 0.65)
    np.testing.assert_allclose(w.t_s, [0.3, 0.4, 0.5, 0.6], rtol=1e-12)
    np.testing.assert_allclose(w.hub_angle_deg, 45 * w.t_s, rtol=1e-12)
    assert w.tip_m.shape == (2, 4) and w.states.shape == (4, 3) and w.step_deg == 45.0
    with pytest.raises(ValueError, match="fewer than two samples"):
        _r().window(0.95)


def test_copies_and_pickles():
    r = _r()
    for other in (copy.deepcopy(r), pickle.loads(pickle.dumps(r))):
        np.testing.assert_array_equal(other.tip_m, r.tip_m)
        assert other.step_deg == 45.0


# --- what is read off a step (issue 11: one rise-time convention) ---------------------------

from beamlab.responses import (residual_amplitude, rise_time_s, settling_time_s,  # noqa: E402
                               steady_state, step_metrics)

FS, TAU = 500.0, 0.5


def _first_order(tau_s=TAU, duration_s=6.0):
    t = np.arange(int(duration_s * FS) + 1) / FS
    return TimeResponse(t, {"hub_angle_deg": 45.0 * (1 - np.exp(-t / tau_s)),
                            "batch_deg": np.vstack([t, t])}, info={"step_deg": 45.0})


@pytest.mark.parametrize("level", [0.1, 0.5, 0.9])
def test_rise_time_is_the_first_sample_at_the_level(level):
    """1 − e^{−t/τ} ≥ level first at the sample k = ⌈f_s τ ln(1/(1 − level))⌉: a sample time,
    no interpolation (the one convention), equal to step_info's."""
    r = _first_order()
    k = math.ceil(FS * TAU * math.log(1 / (1 - level)))
    assert rise_time_s(r, "hub_angle_deg", target=45.0, level=level) == pytest.approx(
        k / FS, rel=1e-12)
    m = step_metrics(r, "hub_angle_deg", target=45.0)
    assert m.rise_0_90_s == rise_time_s(r, "hub_angle_deg", target=45.0)


def test_settling_time_is_the_sample_after_the_last_outside():
    """|y/45 − 1| = e^{−t/τ} ≥ 0.02 up to t = τ ln 50: settled at the next sample."""
    r = _first_order()
    k = math.floor(FS * TAU * math.log(50)) + 1
    assert settling_time_s(r, "hub_angle_deg", target=45.0) == pytest.approx(k / FS, rel=1e-12)
    k5 = math.floor(FS * TAU * math.log(20)) + 1
    assert settling_time_s(r, "hub_angle_deg", target=45.0, threshold=0.05) == pytest.approx(
        k5 / FS, rel=1e-12)
    # a record that ends outside the band has no settling time; one that never rises, no rise
    short = r.window(0.0, 1.0)
    assert math.isnan(settling_time_s(short, "hub_angle_deg", target=45.0))
    assert math.isnan(rise_time_s(short, "hub_angle_deg", target=45.0, level=1.0))


@pytest.mark.parametrize("call, match", [
    (lambda r: rise_time_s(r, "hub_angle_deg", target=45.0, level=1.5), "level = 1.5"),
    (lambda r: rise_time_s(r, "hub_angle_deg", target=0.0), "target = 0.0"),
    (lambda r: settling_time_s(r, "hub_angle_deg", target=45.0, threshold=0.0), "threshold"),
    (lambda r: step_metrics(r, "batch_deg", target=1.0), "a batch"),
    (lambda r: step_metrics(r, "tip_mm", target=1.0), "signal = 'tip_mm'"),
    (lambda r: steady_state(r, "hub_angle_deg", last_s=0.0), "last_s = 0.0 s"),
    (lambda r: residual_amplitude(r, "hub_angle_deg", t_from_s=7.0), "t_from_s = 7.0 s"),
    (lambda r: step_metrics("r", "hub_angle_deg", target=1.0), "pass a TimeResponse"),
])
def test_step_readings_refuse_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call(_first_order())


def test_a_signal_that_is_not_finite_is_refused():
    t = np.arange(5) / FS
    r = TimeResponse(t, {"hub_angle_deg": [0.0, 1.0, np.inf, 3.0, 4.0]})
    with pytest.raises(ValueError, match="not finite"):
        rise_time_s(r, "hub_angle_deg", target=4.0)


def test_residual_amplitude_and_steady_state_against_closed_forms():
    """A 12.5 Hz sine of amplitude 2 on an offset: half its peak-to-peak is 2 (its peaks fall on
    samples at 500 Hz), with or without the offset removed by the high pass; the mean of a
    ramp a·t over its last 0.5 s is a(T − 0.25)."""
    t = np.arange(3001) / FS
    r = TimeResponse(t, {"gauge0_ad": 5.0 + 2.0 * np.sin(2 * np.pi * 12.5 * t),
                         "hub_angle_deg": 3.0 * t})
    assert residual_amplitude(r, "gauge0_ad", t_from_s=4.0) == pytest.approx(2.0, rel=1e-12)
    assert residual_amplitude(r, "gauge0_ad", t_from_s=2.0, t_to_s=4.0,
                              highpass_hz=3.0) == pytest.approx(2.0, rel=1e-3)
    assert steady_state(r, "hub_angle_deg") == pytest.approx(3.0 * (6.0 - 0.25), rel=1e-12)
    with pytest.raises(ValueError, match="highpass_hz = 400"):
        residual_amplitude(r, "gauge0_ad", t_from_s=4.0, highpass_hz=400.0)
