"""The LiveFigure message format: rounding of the series and their binary packing."""
import math

import numpy as np
import pytest

from beamlab import live
from beamlab.live import LiveFigure, packed_series


def unpacked_series(series, buffers):
    """The inverse of packed_series, as live.js reads it: references back to lists."""
    data = np.frombuffer(buffers[0], dtype=np.float32) if buffers else np.empty(0, np.float32)
    out = {}
    for key, s in series.items():
        s = dict(s)
        for name in ("x", "y", "x2", "y2"):
            ref = s.get(name)
            if isinstance(ref, dict) and "f32" in ref:
                start, n = ref["f32"]
                s[name] = data[start:start + n].astype(float).tolist()
        out[key] = s
    return out


def _formatted(values, digits=6):
    """The per-number definition the vectorised rounding must reproduce."""
    return [float(f"{v:.{digits}g}") if math.isfinite(v) else None
            for v in np.asarray(values, dtype=float).ravel().tolist()]


@pytest.mark.parametrize("n", [5000, 47, 3])      # rounded at once, and per number
@pytest.mark.parametrize("scale", [1e-30, 1e-12, 1e-3, 1.0, 7.5e3, 1e9, 1e25])
def test_series_rounding_equals_six_significant_digits(scale, n):
    rng = np.random.default_rng(7)
    v = rng.normal(size=n) * scale * np.exp(3 * rng.normal(size=n))
    v[::97], v[1::101], v[2::103] = np.nan, 0.0, np.inf
    assert live.line(v, v)["y"] == _formatted(v)


def test_series_rounding_keeps_round_numbers_and_breaks():
    s = live.line([0.0, 0.1, 10.0, 123456789.0, float("nan")], [1, 2, 3, 4, 5])
    assert s["x"] == [0.0, 0.1, 10.0, 123457000.0, None]


def test_packing_round_trips_to_float32_precision():
    rng = np.random.default_rng(3)
    y = rng.normal(size=300)
    y[10] = np.nan
    series = {"a": live.line(np.arange(300.0), y, color="#123456", label="a"),
              "b": live.band([0, 1], [0, 0], [1, 2]),
              "t": live.text([0.5], [0.5], ["hello"]),
              "empty": live.line([], [])}
    sent, buffers = packed_series(series)
    assert len(buffers) == 1 and len(buffers[0]) == 4 * (300 + 300 + 2 + 2 + 2 + 1 + 1)
    assert sent["a"]["x"] == {"f32": [0, 300]} and sent["a"]["color"] == "#123456"
    assert sent["t"]["text"] == ["hello"] and sent["empty"]["x"] == []
    back = unpacked_series(sent, buffers)
    got, want = np.array(back["a"]["y"]), np.array(series["a"]["y"], dtype=float)
    assert np.isnan(got[10]) and series["a"]["y"][10] is None
    np.testing.assert_allclose(got[~np.isnan(want)], want[~np.isnan(want)], rtol=1e-7)
    assert back["b"]["y2"] == [1.0, 2.0] and back["t"]["x"] == [0.5]


def test_packing_without_numbers_sends_no_buffer():
    sent, buffers = packed_series({"t": live.text([], [], [])})
    assert buffers == [] and sent == {"t": live.text([], [], [])}


def test_update_message_carries_only_changed_series_in_one_buffer(monkeypatch):
    """A control move sends the changed series as references into one float32 buffer."""
    def on_change(values):
        return {"series": {"moving": live.line([0, 1, 2], [0, values["k"], 0]),
                           "still": live.line([0, 1], [5, 5])}}
    fig = LiveFigure([live.panel()], [live.slider("k", "k", 0.0, 2.0, 1.0)], on_change)
    sent = []
    monkeypatch.setattr(fig, "send", lambda msg, buffers=None: sent.append((msg, buffers)))
    fig.set_value("k", 1.5)
    msg, buffers = sent[-1]
    assert set(msg["series"]) == {"moving"} and msg["ack"] is None
    assert unpacked_series(msg["series"], buffers)["moving"]["y"] == [0.0, 1.5, 0.0]
    assert fig.series["moving"]["y"] == [0.0, 1.5, 0.0]      # the kernel keeps plain lists
