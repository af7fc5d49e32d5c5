"""beamlab.responses.TimeResponse: the one time-response type (issue 11)."""
import copy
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
