"""beamlab.animation: the slew animation's data and its self-contained HTML."""
import json
import re

import numpy as np
import pytest

import beamlab
from beamlab import simulate as sm
from beamlab.thesis import step_gains
from beamlab.animation import slew_animation_data, slew_animation_html, slew_frames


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


def test_data_and_html_are_deterministic(runs):
    p, rs = runs
    d = slew_animation_data(p, rs)
    assert [s["label"] for s in d["series"]] == ["PD", "PD + SPR"]
    assert len(d["t"]) == 61 and len(d["series"][0]["B"][0]) == len(d["x_mm"])
    assert d["magnify"] > 0 and d["peak_mm"] > 0
    h1, h2 = slew_animation_html(p, rs).data, slew_animation_html(p, rs).data
    assert h1 == h2                                  # same id, same payload: stable for nbval
    assert "beamlabSlew(" in h1 and "<canvas" not in h1   # the canvas is made by the script
    payload = json.loads(re.search(r'beamlabSlew\("[^"]+", (\{.*\})\);', h1).group(1))
    assert payload["step_deg"] == 45.0
    assert len(h1) < 300_000


def test_bad_input(runs):
    p, rs = runs
    with pytest.raises(ValueError, match="responses"):
        slew_animation_data(p, {})
    with pytest.raises(ValueError, match="magnify"):
        slew_animation_data(p, rs, magnify=-1.0)
    with pytest.raises(ValueError, match="frame_interval_s"):
        slew_animation_data(p, rs, frame_interval_s=0.0)


def test_colours_follow_the_caller(runs):
    p, rs = runs
    d = slew_animation_data(p, rs, colours=["#d98c1f", "#1f5fa8"])
    assert [s["colour"] for s in d["series"]] == ["#d98c1f", "#1f5fa8"]
    with pytest.raises(ValueError, match="colours: 1 given for 2 responses"):
        slew_animation_data(p, rs, colours=["#000000"])
