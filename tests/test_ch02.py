"""Chapter 2: its self-checks and the hub-inertia explorer's callbacks.

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value, then assert on the data of the lines in its figure.
"""
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import beamlab
from beamlab.exercises import ch02
from beamlab.interactive.modes import HUB_INERTIA_RANGE, HubInertiaExplorer, hub_inertia_view_data

from control_sweep import drive_every_control

P = beamlab.testbed("hughes1992")


def test_check_clamped_root():
    """The clamped root passes; the pinned one gets its own message; ... is not done."""
    root = brentq(lambda z: 1 + np.cos(z) * np.cosh(z), 1, 3)
    pinned = brentq(lambda z: np.tan(z) - np.tanh(z), 3.5, 4.5)
    assert ch02.check_clamped_root(root).ok is True
    wrong = ch02.check_clamped_root(pinned)
    assert wrong.ok is False and "pinned-free" in wrong.message
    assert ch02.check_clamped_root(...).ok is None


def test_check_heavier_hub():
    """Doubling the hub lowers mode 1; the unchanged frequency is named as a slip."""
    f = beamlab.modes(P.replace(hub_inertia=2 * P.hub_inertia), 1).freq_hz[1]
    assert ch02.check_heavier_hub(f).ok is True
    assert "rad/s" in ch02.check_heavier_hub(2 * np.pi * f).message
    same = ch02.check_heavier_hub(beamlab.modes(P, 1).freq_hz[1])
    assert same.ok is False and "forget" in same.message


def test_check_node_and_inner_product():
    """The node of mode 1 and the plain L2 product, computed independently."""
    m = beamlab.modes(P, 2)
    xs = np.linspace(0.05, P.length, 500)
    i = np.nonzero(np.diff(np.sign(m.shape(xs)[1])))[0][0]
    node = brentq(lambda s: m.shape([s])[1, 0], xs[i], xs[i + 1])
    assert ch02.check_node_position(node).ok is True
    assert ch02.check_node_position(node * 1e3).ok is False
    inner, _ = quad(lambda x: m.shape([x])[1, 0] * m.shape([x])[2, 0], 0, P.length)
    assert ch02.check_plain_inner_product(inner).ok is True
    zero = ch02.check_plain_inner_product(0.0)
    assert zero.ok is False and "hub term" in zero.message


def test_view_data_limits():
    """At the slider's ends the view's frequency is the limit's to 0.1 % (modes 1-4)."""
    lo, hi = HUB_INERTIA_RANGE
    for mode in range(1, 5):
        assert hub_inertia_view_data(P, lo, mode).freq_hz == pytest.approx(
            hub_inertia_view_data(P, lo, mode).pinned_hz, rel=1e-3)
        assert hub_inertia_view_data(P, hi, mode).freq_hz == pytest.approx(
            hub_inertia_view_data(P, hi, mode).clamped_hz, rel=1e-3)
    with pytest.raises(ValueError, match="mode"):
        hub_inertia_view_data(P, 0.025, 7)


def test_explorer_slider_updates_the_figure():
    """Moving the slider changes the plotted shape and the frequency marker."""
    e = HubInertiaExplorer(P)
    fig = e.widget
    y0 = list(fig.series["shape"]["y"])
    fig.set_value("hub_inertia", 10.0)
    assert fig.last_error is None
    expected = beamlab.modes(P.replace(hub_inertia=10.0), 4, "unit_tip")
    np.testing.assert_allclose(fig.series["shape"]["y"], expected.shape(e.view.x)[1],
                               rtol=0, atol=1e-5)   # sent rounded to 6 digits of the largest
    assert not np.allclose(fig.series["shape"]["y"], y0)
    assert fig.series["point"]["y"][0] == pytest.approx(expected.freq_hz[1], rel=1e-5)
    assert fig.series["marker"]["x"] == [10.0]
    assert f"{expected.freq_hz[1]:#.3g} Hz" in fig.text
    assert fig.values["hub_inertia"] == 10.0 and fig.seq == 1


def test_explorer_mode_selector():
    """Choosing mode 3 plots mode 3 and its limits; an unknown mode is refused."""
    e = HubInertiaExplorer(P)
    e.widget.set_value("mode", 3)
    assert e.view.mode == 3
    m = beamlab.modes(P, 4, "unit_tip")
    np.testing.assert_allclose(e.widget.series["shape"]["y"], m.shape(e.view.x)[3], atol=1e-5)
    assert "mode 3" in e.widget.titles["0"]
    with pytest.raises(ValueError, match="mode"):
        e.widget.set_value("mode", 9)


def test_slider_values_are_clamped_to_its_range():
    """A value beyond the slider's end is clamped, not an error."""
    e = HubInertiaExplorer(P)
    e.widget.set_value("hub_inertia", 1e9)
    assert e.widget.values["hub_inertia"] == e.slider_range[1]
    assert e.slider_range[1] == pytest.approx(HUB_INERTIA_RANGE[1], rel=0.02)


# --- every control over its whole range -------------------------------------------------------


def test_every_control_over_its_whole_range():
    """The hub-inertia explorer: every control at its ends and at random, alone and together."""
    e = HubInertiaExplorer(P)
    statuses = drive_every_control(e.widget)
    assert not any(statuses)


def test_the_slider_reaches_the_thesis_hub_twice_and_half_of_it():
    """Exercise 2.2's doubled hub is a position of the hub-inertia slider."""
    from beamlab.interactive.modes import HUB_INERTIA_STEP_DECADES
    e = HubInertiaExplorer(P)
    lo = e.slider_range[0]
    for factor in (0.5, 1.0, 2.0):
        steps = (np.log10(factor * P.hub_inertia) - np.log10(lo)) / HUB_INERTIA_STEP_DECADES
        assert steps == pytest.approx(round(steps), abs=1e-9)
    spec = next(c for c in e.widget.controls if c["name"] == "hub_inertia")
    assert spec["step"] == HUB_INERTIA_STEP_DECADES


def test_frequency_curves_have_direct_labels_and_the_direction_is_pinned_to_clamped():
    e = HubInertiaExplorer(P)
    base = e.widget.base_series
    assert [base[f"label{i}"]["text"] for i in range(1, 5)] == [[f"mode {i}"] for i in range(1, 5)]
    assert all(base[f"label{i}"]["dy"] < 0 for i in range(1, 5))    # above its line
    v = e.view
    share = (v.pinned_hz - v.freq_hz) / (v.pinned_hz - v.clamped_hz)
    assert f"{share:.0%} of the way from its pinned-free" in e.widget.text
    assert 0.5 < share < 0.55          # the chapter's "about half of the way from pinned"


def test_mode_shape_figure_marks_every_node():
    """Mode i has i nodes besides the hub: the figure marks all of them and names the one too
    close to the hub to see."""
    from beamlab.plotting import mode_shapes as mp
    m = beamlab.modes(P, 4)
    out = mp.mode_shape_grid_plot(m)
    counts = [len(line.get_xdata()) for line in out["nodes"]]
    assert counts == [0, 1, 2, 3]
    assert mp.mode_nodes_m(m, 1)[0] == pytest.approx(ch02.check_node_position.expected().value,
                                                     rel=1e-6)
    assert len(out["notes"]) == 1 and "14 mm" in out["notes"][0].get_text()
    with pytest.raises(ValueError, match="mode"):
        mp.mode_nodes_m(m, 7)
