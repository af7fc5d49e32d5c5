"""Chapter 7: the observer explorer's callbacks and the self-checks.

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value, then assert on the data of the series in its figure.
"""

import numpy as np
import pytest

import beamlab
from beamlab import thesis
import beamlab.observers
from beamlab.exercises import ch07
from beamlab.interactive.observers import ObserverExplorer
from beamlab.observers import max_relative_distortion, synthesized_output_tf
from beamlab.thesis import (DESIGN_FLEX, FAST_PLACE_MAXITER, FREQ_HZ, design_setup,
                            observer_view_data, speed_grid, thesis_observer)

from control_sweep import sweep_settings

P = beamlab.testbed("hughes1992")


@pytest.fixture(scope="module")
def explorer():
    return ObserverExplorer(P)


def _y(widget, name):
    return np.asarray(widget.series[name]["y"], float)


def test_k2_zero_gives_the_ideal_response(explorer):
    """Without unmodelled modes every observer reproduces eq. 4.53 (to the 6 digits shown)."""
    w = explorer.widget
    w.set_value("k2", 0)
    for kind in ("place", "lqe", "reduced"):
        w.set_value("kind", kind)
        assert np.allclose(_y(w, "actual_mag"), _y(w, "ideal_mag"), atol=1e-3)
        assert w.status == "" and "stable · max distortion 0.5–20 Hz = 0.0 %" in w.text


def test_unmodelled_modes_distort_and_status_reports(explorer):
    """k2 = 2: the place curve departs from the ideal; the status number is the view's, with
    the fast placement the explorer asks for by name (within 1e-4 of the accurate one)."""
    w = explorer.widget
    w.set_value("kind", "place")
    w.set_value("speed", 1.5)
    w.set_value("k2", 2)
    v = observer_view_data(P, "place", speed=1.5, k2=2, place_maxiter=FAST_PLACE_MAXITER)
    assert np.allclose(_y(w, "actual_mag"), v.actual_mag_db, rtol=1e-5, atol=1e-4)
    assert np.max(np.abs(_y(w, "actual_mag") - _y(w, "ideal_mag"))) > 1.0
    assert f"{100 * v.distortion:.1f} %" in w.text
    accurate = observer_view_data(P, "place", speed=1.5, k2=2)
    assert v.distortion == pytest.approx(accurate.distortion, rel=1e-4)
    # independent: the distortion from synthesized_output_tf directly (to round-off)
    s = design_setup(P, 2)
    o = thesis_observer(P, "place", speed=1.5, place_maxiter=FAST_PLACE_MAXITER)
    r = synthesized_output_tf(s["full"], DESIGN_FLEX, o, s["K"], s["C_spr"], 2 * np.pi * FREQ_HZ)
    assert v.distortion == pytest.approx(max_relative_distortion(r, 0.5, 20.0), rel=1e-8)


def test_spillover_is_shown_as_status(explorer):
    """The reduced-order observer at 1.5× destabilises modes 4-5: said plainly, drawn red."""
    w = explorer.widget
    w.set_value("kind", "reduced")
    w.set_value("speed", 1.5)
    w.set_value("k2", 2)
    assert "UNSTABLE" in w.status
    assert w.series["actual_mag"]["color"] == "#c0392b"
    w.set_value("speed", 0.5)
    assert w.status == "" and "closed loop stable" in w.text


def test_lqe_noise_slider_and_k2_four(explorer):
    """The noise ratio changes the LQE curve; k2 = 4 (a mode 7) works."""
    w = explorer.widget
    w.set_value("kind", "lqe")
    w.set_value("k2", 2)
    w.set_value("noise", 1e-6)
    a = _y(w, "actual_mag")
    w.set_value("noise", 1.0)
    assert np.max(np.abs(_y(w, "actual_mag") - a)) > 0.5
    w.set_value("k2", 4)
    assert "closed loop" in w.text
    assert design_setup(P, 4)["full"].nstates == 2 * (DESIGN_FLEX + 4 + 1)


def test_invalid_design_is_status_not_traceback(explorer):
    """At 10× the reduced-order [C1; T] is singular: a status message, no exception."""
    w = explorer.widget
    w.set_value("kind", "reduced")
    w.set_value("speed", 10.0)
    assert "no observer" in w.status or "closed loop" in w.text
    with pytest.raises(ValueError, match="k2"):
        design_setup(P, 5)


def test_checks():
    # Exercise 7.1 asks for k1 = 5 and three sensors; the chapter's k1 = 3, two-sensor
    # observer (6 states) is printed above it
    n3 = thesis_observer(P, "reduced", speed=0.5).A_ro.shape[0]
    n = n3 + 2 * (ch07.REDUCED_ORDER_K1 - DESIGN_FLEX) - 1    # two more per mode, one less
    assert n == 9 and ch07.check_reduced_order_states(n).ok is True
    r = ch07.check_reduced_order_states(2 * (ch07.REDUCED_ORDER_K1 + 1))
    assert r.ok is False and "full-order" in r.message
    assert "chapter's own observer" in ch07.check_reduced_order_states(n3).message
    assert "sensors" in ch07.check_reduced_order_states(n + 1).message
    assert ch07.check_reduced_order_states(...).ok is None
    assert "whole number" in ch07.check_reduced_order_states(9.5).message
    # the built observer has that many states
    full5 = design_setup(P, 2)["full"]
    sensors = full5[[list(full5.output_labels).index(s) for s in ch07.REDUCED_ORDER_SENSORS], :]
    w = 2 * np.pi * np.asarray(P.measured_freq_hz[:5])
    poles = [*beamlab.observers.pole_pairs(0.5 * w[:4], 0.7), -0.5 * w[4]]
    assert beamlab.observers.reduced_order_observer(sensors, poles).A_ro.shape[0] == n

    d = observer_view_data(P, "place", speed=2.0, k2=2).distortion
    assert ch07.check_place_distortion(d).ok is True
    assert ch07.check_place_distortion(float(f"{d:.3g}")).ok is True
    assert "percentage" in ch07.check_place_distortion(100 * d).message
    assert "zero" in ch07.check_place_distortion(0.0).message
    assert "give more digits" in ch07.check_place_distortion(float(f"{d:.2g}")).message

    first = next(float(s) for s in speed_grid()
                 if not observer_view_data(P, "reduced", speed=float(s), k2=2).stable)
    assert ch07.check_spillover_speed(first).ok is True
    assert ch07.check_spillover_speed(float(f"{first:.3g}")).ok is True
    grid = [float(s) for s in speed_grid()]
    before = grid[grid.index(first) - 1]
    assert "still stable" in ch07.check_spillover_speed(before).message
    assert "past the first" in ch07.check_spillover_speed(grid[grid.index(first) + 3]).message
    assert "stable closed loop" in ch07.check_spillover_speed(grid[0]).message
    assert ch07.check_spillover_speed(...).ok is None

    # Exercise 7.4: with k2 = 3 exactly one stated design is unstable; with k2 = 2 none is
    k2 = ch07.UNSTABLE_K2
    views = {k: observer_view_data(P, k, speed=sp, noise_ratio=1e-4, k2=k2)
             for k, sp in (("place", 1.5), ("lqe", 1.0), ("reduced", 0.5))}
    stable = {k: v.stable for k, v in views.items()}
    assert all(observer_view_data(P, k, speed=sp, noise_ratio=1e-4, k2=2).stable
               for k, sp in (("place", 1.5), ("lqe", 1.0), ("reduced", 0.5)))
    unstable = [k for k, ok in stable.items() if not ok]
    assert unstable == ["lqe"]
    # the crossing pole is mode 6's, the mode the solution names
    s3 = design_setup(P, k2)
    loop = beamlab.observers.observer_closed_loop(s3["full"], DESIGN_FLEX,
                                                  thesis_observer(P, "lqe"), s3["K"],
                                                  s3["C_spr"])
    poles = beamlab.observers.unmodelled_mode_poles(loop.A, (4, 5, 6))
    assert poles[6].real > 0 and poles[4].real < 0 and poles[5].real < 0
    sigma = views["lqe"].max_closed_loop_real
    assert sigma == pytest.approx(poles[6].real, rel=1e-6)
    t2 = np.log(2) / sigma
    right = ch07.check_unstable_observer(kind=unstable[0], doubling_time_s=t2)
    assert right.ok is True
    assert ch07.check_unstable_observer(kind="LQE", doubling_time_s=float(f"{t2:.3g}")).ok
    other = next(k for k in stable if stable[k])
    wrong = ch07.check_unstable_observer(kind=other, doubling_time_s=t2)
    assert wrong.ok is False and "stays stable" in wrong.message
    assert "e-folding" in ch07.check_unstable_observer(kind="lqe", doubling_time_s=1 / sigma
                                                       ).message \
        or "grows by e" in ch07.check_unstable_observer(kind="lqe",
                                                        doubling_time_s=1 / sigma).message
    assert "not one of" in ch07.check_unstable_observer(kind="kalman",
                                                        doubling_time_s=t2).message
    assert ch07.check_unstable_observer().ok is None


def test_hints_fold_for_every_exercise():
    for i in range(1, 7):
        r = ch07.hint(f"Exercise 7.{i}")
        assert r.summary == f"Hint for Exercise 7.{i}" and r.body
    with pytest.raises(KeyError):
        ch07.hint("Exercise 6.1")


@pytest.mark.parametrize("kind,speed", [("place", 1.5), ("lqe", 1.0), ("reduced", 0.5),
                                        ("reduced", 1.5)])
def test_fast_response_equals_synthesized_output_tf(kind, speed):
    """The explorer's modal evaluation equals control.frequency_response (eqs 4.53, 4.62)."""
    s = design_setup(P, 2)
    r = synthesized_output_tf(s["full"], DESIGN_FLEX, thesis_observer(P, kind, speed=speed),
                              s["K"], s["C_spr"], 2 * np.pi * FREQ_HZ)
    v = observer_view_data(P, kind, speed=speed, k2=2)
    assert np.allclose(v.actual_mag_db, 20 * np.log10(np.abs(r.actual)), atol=1e-8)
    assert np.allclose(v.ideal_mag_db, 20 * np.log10(np.abs(r.ideal)), atol=1e-8)
    assert v.distortion == pytest.approx(max_relative_distortion(r, 0.5, 20.0), rel=1e-8)
    assert v.stable == r.stable


def test_fom_frequency_check():
    """Exercise 7.5: the infimum of Re T for the stated pole placement lies at mode 4, outside
    the working band; the in-band minimum and rad/s are named slips."""
    s = design_setup(P, 2)
    r = synthesized_output_tf(s["full"], DESIGN_FLEX, thesis_observer(P, "place", speed=1.5),
                              s["K"], s["C_spr"], 2 * np.pi * FREQ_HZ)
    f = FREQ_HZ[np.argmin(r.actual.real)]
    assert f == pytest.approx(P.measured_freq_hz[3], rel=0.03)      # mode 4, 35.4 Hz
    assert ch07.check_fom_frequency(freq_hz=f, mode=4).ok is True
    assert ch07.check_fom_frequency(freq_hz=float(f"{f:.4g}"), mode=4).ok is True
    assert ch07.check_fom_frequency(freq_hz=f, mode=5).ok is False
    # the question asks for the grid point: mode 4's printed 35.4 Hz (above the exercise) is close
    printed = ch07.check_fom_frequency(freq_hz=P.measured_freq_hz[3], mode=4)
    assert printed.ok is False and "grid point" in printed.message
    assert "rad/s" in ch07.check_fom_frequency(freq_hz=2 * np.pi * f, mode=4).message
    band = (FREQ_HZ >= 0.5) & (FREQ_HZ <= 20)
    assert "inside 0.5–20 Hz" in ch07.check_fom_frequency(
        freq_hz=FREQ_HZ[band][np.argmin(r.actual.real[band])], mode=4).message
    assert ch07.check_fom_frequency().ok is None


def test_zeta4_with_observer_check():
    """Exercise 7.6: ζ₄ under PD + SPR on the stated reduced-order estimate; the ideal-state
    value and the PD value are named slips."""
    from beamlab import spr
    from beamlab.thesis import evaluate_design
    z = evaluate_design(P, "reduced", 0.5).spr_mode("damping", 4)
    ideal = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design())).damping_ratio[4]
    assert z > ideal
    assert ch07.check_zeta4_with_observer(zeta4=z, vs_ideal="above").ok is True
    assert ch07.check_zeta4_with_observer(zeta4=float(f"{z:.3g}"), vs_ideal="above").ok is True
    assert ch07.check_zeta4_with_observer(zeta4=z * 1.003, vs_ideal="above").ok is False
    assert "give more digits" in ch07.check_zeta4_with_observer(
        zeta4=float(f"{z:.2g}"), vs_ideal="above").message
    assert "ideal-state" in ch07.check_zeta4_with_observer(zeta4=ideal, vs_ideal="above").message
    assert "percentage" in ch07.check_zeta4_with_observer(zeta4=100 * z,
                                                          vs_ideal="above").message
    assert ch07.check_zeta4_with_observer(zeta4=z, vs_ideal="below").ok is False
    assert ch07.check_zeta4_with_observer(zeta4=z * 1.05, vs_ideal="above").ok is False


# --- issue 12: a control that does not apply is disabled; the slider's grid; every control --

def test_noise_ratio_is_disabled_under_pole_placement(explorer):
    """The on_change result disables the noise slider for place and reduced, the speed
    slider for the LQE, and the text line says so (until LiveFigure shows "disabled")."""
    w = explorer.widget
    for kind, noise_off, speed_off in (("place", True, False), ("reduced", True, False),
                                       ("lqe", False, True)):
        out = explorer._on_change({**w.values, "kind": kind})
        assert out["disabled"] == {"noise": noise_off, "speed": speed_off}
        again = explorer._on_change({**w.values, "kind": kind})     # the cached path too
        assert again["disabled"] == out["disabled"]
        w.set_value("kind", kind)
        assert ("applies to the LQE only" in w.text) is noise_off
        assert ("does not apply to the LQE" in w.text) is speed_off
    w.set_value("kind", "place")


def test_speed_slider_reaches_1_5_and_2_exactly(explorer):
    from beamlab.interactive.observers import speed_slider_grid
    lo, hi, step = speed_slider_grid()
    spec = explorer.widget._specs["speed"]
    assert (spec["min"], spec["max"], spec["step"]) == (lo, hi, step)
    for v in (1.5, 2.0):
        k = (np.log10(v) - np.log10(lo)) / step
        assert abs(k - round(k)) < 1e-9, (v, k)
    assert lo <= thesis.SPEED_RANGE[0] and hi >= thesis.SPEED_RANGE[1]
    assert abs(step - thesis.SPEED_STEP_DECADES) < 0.005
    with pytest.raises(ValueError, match="marks"):
        speed_slider_grid((1.5, 1.5))


def test_every_control_over_its_whole_range(explorer):
    """Every control at its ends and 20 seeded random combinations: no exception, nothing
    non-finite drawn silently, an unstable loop or a design that cannot be built stated."""
    w = explorer.widget
    settings = sweep_settings(w.controls)
    for change in settings:
        w.set_values(**change)
        assert w.last_error is None, (change, w.last_error)
        for name, s in w.series.items():
            y = np.asarray([v for v in s.get("y", []) if v is not None], dtype=float)
            if y.size and not np.all(np.isfinite(y)):
                assert w.status, f"{name}: non-finite values drawn and no status says why"
        v = explorer.view
        if v is None:
            assert "no observer" in w.status
        elif not v.stable:
            assert "UNSTABLE" in w.status
    w.set_values(kind="place", speed=1.5, k2=2)
