"""Chapter 9: its self-checks and the slew explorer's callbacks (driven directly, since nbval
cannot see into widget outputs)."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import beamlab
from beamlab.exercises import ch09
from beamlab.fibre_report import DEADBAND_V, SLEW_DEG, slew_view_data
from beamlab.interactive.fibre import SlewExplorer

P = beamlab.testbed("vt_fiber1989")


def test_check_linear_range():
    x = brentq(lambda x: 1 - math.sin(x) / x - 0.05, 1e-6, 3.0)
    assert ch09.check_linear_range(x).ok is True
    one = ch09.check_linear_range(brentq(lambda x: 1 - math.sin(x) / x - 0.01, 1e-6, 3.0))
    assert one.ok is False and "1 %" in one.message
    assert "degrees" in ch09.check_linear_range(math.degrees(x)).message
    assert ch09.check_linear_range(...).ok is None


def test_check_lag_phase():
    s = 1.1j
    phase = math.degrees(np.angle((s**2 + 6.6 * s + 21.6) / (s**2 + 0.44 * s + 0.098)))
    assert ch09.check_lag_phase(phase).ok is True
    printed = ch09.check_lag_phase(-140.0)
    assert printed.ok is False and "round number" in printed.message


def test_check_cofs_departure():
    """Computed independently from eq. 5's factors, by the angle condition."""
    zeros = [0, 0, 0, -0.02 + 7.7j, -0.02 - 7.7j, -0.1 + 23.8j, -0.1 - 23.8j, -0.2 + 42.4j,
             -0.2 - 42.4j]
    poles = [-0.02 + 1.1j, -0.02 - 1.1j, -0.05 + 8.7j, -0.05 - 8.7j, -0.13 + 25j, -0.13 - 25j,
             -0.2 + 43j, -0.2 - 43j]
    p1 = poles[0]
    phi = 180 + math.degrees(sum(np.angle(p1 - z) for z in zeros)
                             - sum(np.angle(p1 - p) for p in poles[1:]))
    phi = (phi + 180) % 360 - 180
    assert ch09.check_cofs_departure(phi).ok is True
    printed = ch09.check_cofs_departure(-14.0)
    assert printed.ok is False and "does not give it" in printed.message


def test_check_first_pole_compensator_phase():
    from beamlab.fibre_report import report_design
    w = report_design(P).uncompensated[0].imag
    g = (1j * w + 2) / ((1j * w + 7) * (1j * w + 30))
    assert ch09.check_first_pole_compensator_phase(math.degrees(np.angle(g))).ok is True
    assert ch09.check_first_pole_compensator_phase(60.0).ok is False


@pytest.fixture(scope="module")
def explorer():
    return SlewExplorer(P)


def test_explorer_updates_and_is_fast(explorer):
    """Moving the slew slider changes the plotted slews; each update is a cheap lookup."""
    fig = explorer.widget
    fig.set_values(slew=15.0, deadband=0.0, saturation="none")
    assert fig.last_error is None and fig.kernel_ms < 15.0
    v = slew_view_data(P, 15.0, 0.0)
    np.testing.assert_allclose(fig.series["tip_closed"]["y"], 1e3 * v.tip_closed_m,
                               rtol=1e-5, atol=1e-6 * np.abs(1e3 * v.tip_closed_m).max())
    assert fig.series["target"]["y"][0] == pytest.approx(1e3 * P.length * math.radians(15), rel=1e-5)
    assert "folds back" in fig.text
    fig.set_value("slew", 1.0)
    assert "inside the 5 % linear range" in fig.text
    # the fibre signal is bounded by I_p/2 in every grid cell
    assert max(abs(y) for y in fig.series["fib_closed"]["y"]) <= 1.0


def test_explorer_deadband(explorer):
    """Below the deadband (k_p * slew = 2.04 V < 2.5 V) the motor never moves: flat tip
    lines; without it the same slew moves the tip."""
    fig = explorer.widget
    fig.set_values(slew=1.0, deadband=2.5)
    assert fig.last_error is None and "the motor never moves" in fig.text
    assert np.all(np.asarray(fig.series["tip_open"]["y"]) == 0.0)
    assert np.all(np.asarray(fig.series["fib_closed"]["y"]) == 0.0)
    fig.set_values(slew=1.0, deadband=0.0)
    assert np.abs(np.asarray(fig.series["tip_open"]["y"])).max() > 1.0


def test_explorer_saturation(explorer):
    """The amplifier limit toggle picks the saturated runs; every motor voltage stays inside,
    and the status line says when the limit clips."""
    fig = explorer.widget
    fig.set_values(slew=15.0, deadband=0.0, saturation="3")
    assert fig.last_error is None and "±3 V" in fig.text
    assert fig.status.startswith("amplifier saturated") and "±3 V" in fig.status
    limited = slew_view_data(P, 15.0, 0.0, 3.0)
    free = slew_view_data(P, 15.0, 0.0)
    assert limited.peak_phase_rad < free.peak_phase_rad
    np.testing.assert_allclose(fig.series["tip_open"]["y"], 1e3 * limited.tip_open_m,
                               rtol=1e-5, atol=1e-3)
    assert max(abs(y) for y in fig.series["motor"]["y"]) <= 3.0 + 1e-6
    assert max(abs(y) for y in fig.series["command"]["y"]) > 3.0
    assert sorted(fig.series["limit"]["y"]) == [-3.0, 3.0]
    # at 1° the command (k_p × 1° ≈ 2 V) never reaches ±3 V: the text says why nothing changes
    fig.set_values(slew=1.0, deadband=0.0, saturation="3")
    assert fig.status == "" and "not reached" in fig.text
    fig.set_values(saturation="none")
    assert fig.series["limit"]["y"] == [] and "no amplifier limit" in fig.text


def test_explorer_opens_with_the_limit_working():
    """The default slew shows the amplifier limit at work (issue 12): clipped command, motor
    voltage held at the limit, and the status line saying so."""
    from beamlab.interactive.fibre import DEFAULT_SATURATION, DEFAULT_SLEW_DEG
    fig = SlewExplorer(P).widget
    assert fig.values["slew"] == DEFAULT_SLEW_DEG and fig.values["saturation"] == DEFAULT_SATURATION
    assert fig.last_error is None and fig.status.startswith("amplifier saturated")
    sat = float(DEFAULT_SATURATION)
    motor = np.asarray(fig.series["motor"]["y"], dtype=float)
    assert np.isclose(np.abs(motor).max(), sat, rtol=1e-5)
    assert np.count_nonzero(np.isclose(np.abs(motor), sat, rtol=1e-5)) > 10
    limited = slew_view_data(P, DEFAULT_SLEW_DEG, 0.0, sat)
    free = slew_view_data(P, DEFAULT_SLEW_DEG, 0.0)
    assert limited.ringing_m()[1] != pytest.approx(free.ringing_m()[1], rel=0.05)


def test_every_control_over_its_whole_range(explorer):
    """Every control at its minimum and maximum and in a seeded random sample of combinations:
    no error, every series finite, and the status line says when the amplifier saturates."""
    fig = explorer.widget
    spec = {c["name"]: c for c in fig.controls}
    sats = [v for _, v in spec["saturation"]["options"]]
    settings = [dict(slew=spec["slew"][k], deadband=spec["deadband"][k], saturation=s)
                for k in ("min", "max") for s in sats]
    rng = np.random.default_rng(0)
    for _ in range(20):
        settings.append(dict(slew=float(rng.uniform(spec["slew"]["min"], spec["slew"]["max"])),
                             deadband=float(rng.uniform(spec["deadband"]["min"],
                                                        spec["deadband"]["max"])),
                             saturation=str(rng.choice(sats))))
    for values in settings:
        fig.set_values(**values)
        assert fig.last_error is None, (values, fig.last_error)
        for name, s in fig.series.items():
            for key in ("x", "y"):
                if key in s:
                    assert np.all(np.isfinite(np.asarray(s[key], dtype=float))), (values, name)
        v = explorer.view
        clipped = max(v.clipped_s) > 0
        assert fig.status.startswith("amplifier saturated") == clipped, (values, fig.status)


def test_view_data_grid_checks():
    assert 2.0 in DEADBAND_V and 1.0 in SLEW_DEG
    with pytest.raises(ValueError, match="saturation_v"):
        slew_view_data(P, 1.0, 0.0, 7.0)
    with pytest.raises(ValueError, match="slew_deg"):
        slew_view_data(P, 0.7, 0.0)


def test_check_slewing_departure():
    """Computed by hand from eq. 9 read with 33 rad/s; the printed 85, the literal 3.3 reading
    and the 180-deg slip are named."""
    zeros = [0, -1.15, -0.5 + 61j, -0.5 - 61j]
    poles = [-0.4 + 4.8j, -0.4 - 4.8j, -1.3 + 33j, -1.3 - 33j]
    p1 = poles[0]
    phi = math.degrees(sum(np.angle(p1 - z) for z in zeros) - sum(np.angle(p1 - p) for p in poles[1:]))
    phi = (phi + 180) % 360 - 180
    assert ch09.check_slewing_departure(phi).ok is True
    printed = ch09.check_slewing_departure(85.0)
    assert printed.ok is False and "whole-degree" in printed.message
    turned = ch09.check_slewing_departure((phi + 360) % 360 - 180)
    assert turned.ok is False and "180 deg" in turned.message
    lit = [-0.4 + 4.8j, -0.4 - 4.8j, -1.3 + 3.3j, -1.3 - 3.3j]
    a = math.degrees(sum(np.angle(lit[0] - z) for z in zeros) - sum(np.angle(lit[0] - p) for p in lit[1:]))
    literal = ch09.check_slewing_departure((a + 180) % 360 - 180)
    assert literal.ok is False and "3.3" in literal.message
    assert ch09.check_slewing_departure(...).ok is None


def test_checks_accept_the_precision_their_questions_state():
    """Exercise 9.1 asks for 3 significant figures, 9.2–9.5 for one decimal place: the rounded
    answers pass, too few digits is "close", and a number from the question is refused."""
    x = ch09.check_linear_range.expected().value
    assert ch09.check_linear_range(round(x, 3)).ok is True
    short = ch09.check_linear_range(round(x, 2))
    assert short.ok is False and "give more digits" in short.message
    assert "given in the question" in ch09.check_linear_range(0.05).message
    for check in (ch09.check_lag_phase, ch09.check_cofs_departure,
                  ch09.check_first_pole_compensator_phase, ch09.check_slewing_departure):
        e = check.expected()
        assert e.decimals == 1 and check(round(e.value, 1)).ok is True, check.exercise
    assert "given in the question" in ch09.check_slewing_departure(4.8).message
    required = ch09.check_first_pole_compensator_phase(
        beamlab.fibre_report.report_design(P).required_deg[0])
    assert required.ok is False and "asks for" in required.message


def test_hints_of_the_why_parts():
    for label in ("Exercise 9.4", "Exercise 9.5"):
        h = ch09.hint(label)
        assert h.summary == f"Hint for {label}" and h.body
        assert "<details" in h._repr_html_()
    with pytest.raises(KeyError, match="Exercise 9.4"):
        ch09.hint("Exercise 9.1")


def test_root_locus_plot_says_rad_s_and_shows_hz():
    """The loci are in the report's rad/s, with a right-hand axis in Hz (Im s / 2π)."""
    import matplotlib
    matplotlib.use("Agg")
    from beamlab import phase_compensation as pc
    from beamlab.fibre_report import locus_gains, report_tf, SLEWING_BEAM_READING
    from beamlab.plotting import fibre as fplot
    out = fplot.root_locus_plot([fplot.Locus(pc.root_locus(
        report_tf(9, reading=SLEWING_BEAM_READING), locus_gains("slewing_beam")))],
        ylim=(0, 45))
    assert out["ax"].get_ylabel() == "Im s (rad/s)"
    sec = out["hz_axis"]
    assert "Hz" in sec.get_ylabel()
    # the secondary axis maps rad/s to Hz
    import io
    out["figure"].savefig(io.BytesIO(), format="png")      # lays the secondary axis out
    assert tuple(sec.yaxis.get_view_interval()) == pytest.approx((0.0, 45 / (2 * math.pi)))
    import matplotlib.pyplot as plt
    plt.close(out["figure"])


def test_root_locus_panels_plot_draws_each_panel_as_root_locus_plot_does():
    """Chapter 9's rows of loci: one panel per LocusPanel, each with its limits, title and
    marks; a figure of its own (so its PNG is stored), or the caller's axes."""
    import matplotlib
    matplotlib.use("Agg")
    from beamlab import figures
    from beamlab import phase_compensation as pc
    from beamlab.fibre_report import locus_gains, report_tf, SLEWING_BEAM_READING
    from beamlab.plotting import fibre as fplot
    rl = pc.root_locus(report_tf(9, reading=SLEWING_BEAM_READING), locus_gains("slewing_beam"))
    marked = np.array([-1.0 + 5.0j])
    panels = [fplot.LocusPanel((fplot.Locus(rl),), "left", xlim=(-6, 3), ylim=(0, 45)),
              fplot.LocusPanel((fplot.Locus(rl, "#c0392b", "k < 0"),), "right", xlim=(-25, 3),
                               ylim=(0, 40), marked_poles=marked, marked_label="chosen")]
    out = fplot.root_locus_panels_plot(panels)
    assert [p["ax"].get_title() for p in out["panels"]] == ["left", "right"]
    assert out["panels"][1]["ax"].get_xlim() == (-25, 3)
    assert out["panels"][1]["marked"].get_label() == "chosen"
    assert out["panels"][0]["marked"] is None
    assert tuple(out["figure"].get_size_inches()) == (11.0, 4.2)
    assert out["figure"].canvas.key                        # its own figure: stored
    fig, axes = figures.new_figure(1, 2)
    mine = fplot.root_locus_panels_plot(panels, axes)
    assert mine["figure"] is fig and fig.canvas.key is None
    with pytest.raises(ValueError, match="panels is empty"):
        fplot.root_locus_panels_plot([])
    with pytest.raises(TypeError, match="LocusPanel"):
        fplot.root_locus_panels_plot([fplot.Locus(rl)])
    with pytest.raises(ValueError, match="axes"):
        fplot.root_locus_panels_plot(panels, axes[:1])


def test_a_setting_shown_again_is_the_same_figure():
    """A setting shown before (the amplifier toggle pressed back) is the figure a fresh
    explorer draws for it, and its curves share one time axis (packed once a message)."""
    ex, fresh = SlewExplorer(P), SlewExplorer(P)
    fig = ex.widget
    fig.set_values(slew=12.0, deadband=0.1, saturation="3")
    fig.set_value("saturation", "none")
    fig.set_value("saturation", "3")
    want = fresh.update(12.0, 0.1, 3.0)
    assert {k: fig.series[k] for k in want["series"]} == want["series"]
    assert (fig.text, fig.status) == (want["text"], want["status"])
    assert ex.view.saturation_v == fresh.view.saturation_v == 3.0
    xs = [fig.series[k]["x"] for k in ("fib_open", "tip_closed", "motor")]
    assert xs[0] is xs[1] is xs[2]
