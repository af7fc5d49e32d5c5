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


def test_a_list_shared_by_series_is_packed_once():
    """Series holding one x list (templates through with_y) reference one place in the
    buffer; equal lists that are not the same object are packed each, and both unpack to
    what was given."""
    t = live.line(np.linspace(0, 1, 50), np.zeros(50))
    shared = {"a": live.with_y(t, np.arange(50.0)), "b": live.with_y(t, -np.arange(50.0)),
              "c": live.line(np.linspace(0, 1, 50), np.ones(50))}
    assert shared["a"]["x"] is shared["b"]["x"] and shared["c"]["x"] == shared["a"]["x"]
    sent, buffers = packed_series(shared)
    assert len(buffers[0]) == 4 * 50 * 5            # x once for a and b, once for c; 3 y
    assert sent["a"]["x"] == sent["b"]["x"] != sent["c"]["x"]
    back = unpacked_series(sent, buffers)
    for key in shared:
        np.testing.assert_allclose(back[key]["x"], shared[key]["x"], rtol=1e-7)
        np.testing.assert_allclose(back[key]["y"], shared[key]["y"], rtol=1e-7)
    sent["a"]["x"]["f32"][0] = -1                   # each reference is its own list
    assert sent["b"]["x"]["f32"][0] != -1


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


# --- typed values, disabled controls -------------------------------------------------------

def _figure(monkeypatch=None, on_change=None, controls=None):
    controls = controls or [live.logslider("ratio", "ratio", 0.1, 10.0, 1.0, unit="kg m²"),
                            live.slider("gain", "gain", 0.0, 2.0, 1.0, step=0.5),
                            live.toggle("mode", "mode", [("A", "a"), ("B", "b")], "a"),
                            live.dropdown("menu", "menu", [("one", 1), ("two", 2)], 1),
                            live.checkbox("box", "box"), live.button("go", "go")]
    fig = LiveFigure([live.panel()], controls, on_change or (lambda values: {}))
    sent = []
    if monkeypatch is not None:
        monkeypatch.setattr(fig, "send", lambda msg, buffers=None: sent.append(msg))
    return fig, sent


@pytest.mark.parametrize("typed, expected", [
    (0.3349, 0.3349), ("0.3349", 0.3349), (" 60 ", 10.0), ("1.5", 1.5), (2, 2.0),
    (1e-9, 0.1), ("-3", 0.1), (80.0, 10.0)])
def test_typed_slider_values_are_kept_exactly_or_clamped_to_the_range(typed, expected):
    """A typed published value reaches the callback exactly (no snapping to the slider's
    step or to a log position); outside the range it is clamped."""
    seen = []
    fig, _ = _figure(on_change=lambda values: seen.append(values["ratio"]) or {})
    fig.set_value("ratio", typed)
    assert fig.values["ratio"] == expected and seen[-1] == expected
    assert isinstance(fig.values["ratio"], float)


def test_a_linear_slider_keeps_a_typed_value_between_its_steps():
    fig, _ = _figure()
    fig.set_value("gain", "0.3349")
    assert fig.values["gain"] == 0.3349
    fig.set_values(gain=7, ratio="60")
    assert fig.values["gain"] == 2.0 and fig.values["ratio"] == 10.0


@pytest.mark.parametrize("bad", ["abc", "", "1,5", None, True, [1.0]])
def test_a_slider_refuses_what_is_not_a_number_naming_control_value_and_range(bad):
    fig, _ = _figure()
    with pytest.raises(ValueError) as err:
        fig.set_value("ratio", bad)
    message = str(err.value)
    assert "ratio" in message and repr(bad) in message and "not a number" in message
    assert "0.1 to 10 kg m²" in message
    assert fig.values["ratio"] == 1.0 and fig.seq == 0          # nothing was applied


@pytest.mark.parametrize("bad", [float("nan"), "inf", float("-inf")])
def test_a_slider_refuses_non_finite_values(bad):
    fig, _ = _figure()
    with pytest.raises(ValueError, match="ratio = .*not a finite number"):
        fig.set_value("ratio", bad)


def test_other_controls_coerce_as_before():
    fig, _ = _figure()
    fig.set_values(mode="b", menu=2, box=1, go=3)
    assert fig.values == {"ratio": 1.0, "gain": 1.0, "mode": "b", "menu": 2, "box": True, "go": 3}
    with pytest.raises(ValueError, match="mode = 'c': not one of"):
        fig.set_value("mode", "c")
    with pytest.raises(ValueError, match="no control named 'nope'"):
        fig.set_value("nope", 1)


def test_every_control_takes_a_keyword_only_disabled_option():
    specs = [live.slider("a", "a", 0, 1, 0.5, disabled=True),
             live.logslider("b", "b", 1, 10, 2, disabled=True),
             live.toggle("c", "c", [("x", 1)], 1, disabled=True),
             live.dropdown("d", "d", [("x", 1)], 1, disabled=True),
             live.checkbox("e", "e", disabled=True), live.button("f", "f", disabled=True)]
    assert all(s["disabled"] is True for s in specs)
    assert live.slider("a", "a", 0, 1, 0.5)["disabled"] is False
    assert live.logslider("b", "b", 1, 10, 2, digits=4)["digits"] == 4
    fig = LiveFigure([live.panel()], specs, lambda values: {})
    assert fig.disabled == {k: True for k in "abcdef"}


def test_set_disabled_sends_the_state_in_an_update_without_recomputing(monkeypatch):
    calls = []
    fig, sent = _figure(monkeypatch, on_change=lambda values: calls.append(1) or {})
    assert fig.disabled == {"ratio": False, "gain": False, "mode": False, "menu": False,
                            "box": False, "go": False}
    n_calls, seq = len(calls), fig.seq
    fig.set_disabled("ratio", True)
    assert fig.disabled["ratio"] is True and len(calls) == n_calls
    msg = sent[-1]
    assert msg["type"] == "update" and msg["disabled"]["ratio"] is True and msg["series"] == {}
    assert msg["seq"] == seq + 1 and msg["ack"] is None
    fig.set_disabled("ratio", True)              # no change: nothing sent
    assert len(sent) == 1
    fig.set_disabled("ratio", False)
    assert sent[-1]["disabled"]["ratio"] is False
    with pytest.raises(ValueError, match="no control named 'nope'"):
        fig.set_disabled("nope")


def test_a_callback_disables_controls_in_the_same_update(monkeypatch):
    """The mode toggle greys out the slider that does nothing in mode b, in the one update
    message that answers the toggle; names not returned keep their state."""
    def on_change(values):
        return {"series": {"s": live.line([0, 1], [0, values["gain"]])},
                "disabled": {"gain": values["mode"] == "b"}}
    fig, sent = _figure(monkeypatch, on_change=on_change)
    fig.set_disabled("box", True)
    fig.set_value("mode", "b", ack=7)
    msg = sent[-1]
    assert msg["ack"] == 7 and msg["disabled"]["gain"] is True and msg["disabled"]["box"] is True
    fig.set_value("mode", "a")
    assert sent[-1]["disabled"]["gain"] is False and fig.disabled["box"] is True
    # a disabled control still takes a value set from code (a test driving every control)
    fig.set_value("mode", "b")
    fig.set_value("gain", 0.5)
    assert fig.values["gain"] == 0.5 and fig.last_error is None


def test_a_callback_disabling_an_unknown_control_is_reported_in_the_status():
    fig, _ = _figure(on_change=lambda values: {"disabled": {"nope": True}})
    assert fig.status.startswith("cannot show this setting") and "nope" in fig.status
    assert "nope" not in fig.disabled


def test_the_figure_title_names_the_png_and_defaults_to_empty():
    fig = LiveFigure([live.panel(title="p")], [], lambda values: {}, title="Mode shapes")
    assert fig.figure["title"] == "Mode shapes"
    assert LiveFigure([live.panel()], [], lambda values: {}).figure["title"] == ""


def test_show_status_is_sent_at_once_and_replaced_by_the_update(monkeypatch):
    """A long callback's banner: show_status sends the current state with the status,
    answering no request (no series), before the callback's own update, which follows with a
    later seq and its own status."""
    sent = []

    def on_change(values):
        if values["k"] > 1:
            fig.show_status("running …")
            assert sent[-1][0]["status"] == "running …"        # sent before the work ends
        return {"series": {"a": live.line([0, 1], [0, values["k"]])}, "status": ""}

    fig = LiveFigure([live.panel()], [live.slider("k", "k", 0.0, 2.0, 1.0)], on_change)
    monkeypatch.setattr(fig, "send", lambda msg, buffers=None: sent.append((msg, buffers)))
    fig._handle_message(fig, {"type": "control", "name": "k", "value": 1.5, "seq": 7}, [])
    (note, note_buffers), (update, _) = sent
    assert note["status"] == "running …" and note["series"] == {} and note_buffers == []
    assert note["ack"] is None and note["full"] is False
    assert update["ack"] == 7 and update["status"] == "" and set(update["series"]) == {"a"}
    assert update["seq"] > note["seq"] and fig.status == ""
    fig.set_value("k", 0.5)                          # no banner: one message
    assert len(sent) == 3 and sent[-1][0]["seq"] == update["seq"] + 1


def test_recent_settings_keep_the_most_recent_and_forget_the_least_recent():
    from beamlab.live import RecentSettings
    kept = RecentSettings(max_size=2)
    kept.put("a", 1)
    kept.put("b", 2)
    assert kept.get("a") == 1              # "a" is now the most recent
    kept.put("c", 3)                       # "b" goes
    assert kept.get("b") is None and kept.get("a") == 1 and kept.get("c") == 3
    assert len(kept) == 2
    with pytest.raises(ValueError, match="max_size"):
        RecentSettings(max_size=0)
