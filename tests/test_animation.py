"""beamlab.animation: the slew animation's data and its self-contained HTML."""
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

import beamlab
from beamlab import simulate as sm
from beamlab.thesis import step_gains
from beamlab.animation import (DASHES, decode, slew_animation_data, slew_animation_html,
                               slew_frames)


@pytest.fixture(scope="module")
def runs():
    p = beamlab.testbed("hughes1992")
    r1 = sm.simulate_step(p, n_true=3, design_modes=3, gains=step_gains(p, "pd"), duration_s=3.0)
    r2 = sm.simulate_step(p, n_true=3, design_modes=3, gains=step_gains(p, "pd+spr"),
                          duration_s=3.0)
    return p, {"PD": r1, "PD + SPR": r2}


def test_frames_follow_the_response(runs):
    p, rs = runs
    f = slew_frames(p, rs["PD"], frame_interval_s=0.1)
    assert len(f.t_s) == 31 and f.t_s[-1] == pytest.approx(3.0)
    np.testing.assert_allclose(f.hub_angle_deg, rs["PD"].hub_angle_deg[::50])
    # Plan view: the hub end is at the origin and the beam length is kept (small bending).
    X, Y = f.plan_view(1.0)
    assert np.allclose(X[:, 0], 0) and np.allclose(Y[:, 0], 0)
    tip_angle = np.degrees(np.arctan2(Y[-1, -1], X[-1, -1]))
    assert tip_angle == pytest.approx(rs["PD"].hub_angle_deg[-1], abs=0.5)


def test_whole_record_at_4_ms_and_the_shapes_decode_exactly(runs):
    """By default the whole record is drawn at 4 ms frames (7 a cycle of mode 4), and the
    stored coefficients × shapes give back the deflection from the hub's line to float32."""
    p, rs = runs
    d = slew_animation_data(p, rs)
    assert d["n_frames"] == 751 and d["dt_s"] == pytest.approx(0.004)
    assert [s["label"] for s in d["series"]] == ["PD", "PD + SPR"]
    f = slew_frames(p, rs["PD + SPR"], frame_interval_s=0.004)
    back = decode(d, "PD + SPR")
    np.testing.assert_allclose(back["bending_mm"], f.bending_mm, atol=1e-6 * d["peak_mm"])
    np.testing.assert_allclose(back["hub_deg"], f.hub_angle_deg, rtol=1e-6, atol=1e-5)
    np.testing.assert_allclose(back["t_s"], f.t_s, atol=1e-12)
    # the residual, far below the slew's bending, survives the encoding
    late = back["t_s"] > 2.5
    rel = np.max(np.abs(back["bending_mm"][late] - f.bending_mm[late])) / \
        np.max(np.abs(f.bending_mm[late]))
    assert rel < 0.02
    assert d["series"][0]["rank"] <= 3                  # three flexible modes
    with pytest.raises(ValueError, match="label"):
        decode(d, "LQR")


def test_data_and_html_are_deterministic_and_hold_no_readable_numbers(runs):
    """The payload's arrays are base64 float32: nothing in the output can be read as a result
    (the exercises below the animation stay fair), and re-running gives the same output."""
    p, rs = runs
    h1, h2 = slew_animation_html(p, rs).data, slew_animation_html(p, rs).data
    assert h1 == h2                                  # same id, same payload: stable for nbval
    assert "beamlabSlew(" in h1 and "<canvas" not in h1   # the canvas is made by the script
    payload = json.loads(re.search(r'beamlabSlew\("[^"]+", (\{.*\})\);', h1).group(1))
    assert payload["step_deg"] == 45.0
    assert not re.search(r"\d\.\d{3}", json.dumps(payload["series"]))
    assert len(h1) < 300_000


def test_magnification_and_dashes(runs):
    """×1 means to scale (the script then says so); PD and PD + SPR get different dashes."""
    p, rs = runs
    d = slew_animation_data(p, rs)
    assert d["magnify"] >= 1
    assert d["series"][0]["dash"] != d["series"][1]["dash"]
    assert [s["dash"] for s in d["series"]] == [list(map(float, x)) for x in DASHES[:2]]
    d2 = slew_animation_data(p, rs, magnify=20.0, dashes=[[], [3, 3]])
    assert d2["magnify"] == 20.0 and d2["series"][1]["dash"] == [3.0, 3.0]
    js = (beamlab.__path__[0] + "/animation.js")
    text = open(js, encoding="utf-8").read()
    assert 'mag === 1 ? "seen from above, to scale"' in text
    assert "deflection magnified ×" in text and "vertical ×" in text


def test_bad_input(runs):
    p, rs = runs
    with pytest.raises(ValueError, match="responses"):
        slew_animation_data(p, {})
    with pytest.raises(ValueError, match="magnify"):
        slew_animation_data(p, rs, magnify=-1.0)
    with pytest.raises(ValueError, match="frame_interval_s"):
        slew_animation_data(p, rs, frame_interval_s=0.0)
    with pytest.raises(ValueError, match="dashes: 1 given for 2 responses"):
        slew_animation_data(p, rs, dashes=[[]])


def test_colours_follow_the_caller(runs):
    p, rs = runs
    d = slew_animation_data(p, rs, colours=["#d98c1f", "#1f5fa8"])
    assert [s["colour"] for s in d["series"]] == ["#d98c1f", "#1f5fa8"]
    with pytest.raises(ValueError, match="colours: 1 given for 2 responses"):
        slew_animation_data(p, rs, colours=["#000000"])


NODE = shutil.which("node")


@pytest.mark.skipif(NODE is None, reason="needs node to run the animation's script")
def test_script_draws_every_frame_with_round_ticks(runs, tmp_path):
    """The script, run in node with a minimal DOM and a recording canvas: it decodes the
    data, draws the first and the last frame in both scales, and every tick label of the
    deflection axis is a round number (1, 2 or 5 times a power of ten, times a whole number)."""
    p, rs = runs
    html = slew_animation_html(p, rs).data
    script = re.search(r"<script>(.*)</script>", html, re.S).group(1)
    uid = re.search(r'id="([^"]+)"', html).group(1)
    harness = r"""
const texts = [];
function el(tag) {
  const e = {tag, children: [], style: {}, dataset: {}, value: 0, append(...c) { this.children.push(...c); },
             set innerHTML(v) {}, getContext() { return ctx; }};
  return e;
}
const ctx = new Proxy({}, {get(t, k) {
  if (k === "fillText") return (s) => texts.push(String(s));
  if (k in t) return t[k];
  return () => {};
}, set(t, k, v) { t[k] = v; return true; }});
const root = el("div");
global.window = {devicePixelRatio: 1};
global.document = {getElementById: () => root, createElement: el};
global.atob = (b) => Buffer.from(b, "base64").toString("binary");
global.performance = {now: () => 0};
global.requestAnimationFrame = () => 0;
""" + script + r"""
const bar = root.children[1], scrub = bar.children[1], scale = bar.children[4].children[1];
scrub.value = scrub.max; scrub.oninput();
scale.value = "follow"; scale.onchange();
console.log(JSON.stringify({frame: root.dataset.frame, texts}));
"""
    f = tmp_path / "run.js"
    f.write_text(harness.replace(f'"{uid}"', f'"{uid}"'), encoding="utf-8")
    out = subprocess.run([NODE, str(f)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert int(res["frame"]) == 750
    ticks = [float(t) for t in res["texts"] if re.fullmatch(r"-?\d+(\.\d+)?", t)]
    assert ticks
    for t in ticks:
        if t == 0:
            continue
        m = abs(t) / 10 ** np.floor(np.log10(abs(t)))
        assert any(abs(m - k) < 1e-6 for k in range(1, 10)), t
    assert any("deflection magnified ×" in t or "to scale" in t for t in res["texts"])
