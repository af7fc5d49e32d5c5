"""The figures of chapters 1, 9 and 10 draw without error on real data (issue 11).

Each plotting function gets what its chapter computes, draws on the Agg backend, and returns
the artists its docstring names; the tests check their number and that their data are the
arrays passed in. Expensive inputs are computed once per module.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure

import beamlab
from beamlab.figures import new_figure
from beamlab.plotting import testbed as testbed_plots   # a module: pytest would collect test*_plot


# --- chapter 1 ---------------------------------------------------------------------------------

def test_testbed_diagram_plot_draws_the_loop():
    p = beamlab.testbed("hughes1992")
    out = testbed_plots.testbed_diagram_plot(p)
    assert isinstance(out["figure"], Figure)
    assert out["title"].get_text() == testbed_plots.DIAGRAM_TITLE
    assert len(out["patches"]) > 10 and len(out["texts"]) > 10
    texts = " ".join(t.get_text() for t in out["texts"])
    assert f"{p.sample_rate_hz:.0f} Hz loop" in texts
    fig, ax = new_figure()
    again = testbed_plots.testbed_diagram_plot(p, ax, title="mine")
    assert again["ax"] is ax and again["figure"] is fig and ax.get_title() == "mine"
    assert len(again["patches"]) == len(out["patches"])


def test_testbed_diagram_plot_rejects_a_non_testbed():
    with pytest.raises(TypeError, match="params must be a beamlab Testbed"):
        testbed_plots.testbed_diagram_plot({"length": 1.0})


# --- chapter 9 ---------------------------------------------------------------------------------

from beamlab import fibre  # noqa: E402
from beamlab import fibre_report as fr  # noqa: E402
from beamlab import phase_compensation as pc  # noqa: E402
from beamlab.plotting import fibre as fplot  # noqa: E402


@pytest.fixture(scope="module")
def vt():
    return beamlab.testbed("vt_fiber1989")


def test_fibre_response_plot_draws_eqs_6_and_12():
    gamma = np.linspace(0, 4 * np.pi, 81)
    dg = np.linspace(-2 * np.pi, 2 * np.pi, 81)
    quad = np.radians([270, 630])
    data = fplot.FibreResponse(gamma, fibre.intensity(gamma), quad, fibre.intensity(quad), dg,
                               fibre.fibre_output(dg), linear_output=0.5 * dg,
                               linear_range_rad=fibre.linear_range(fr.LINEAR_RANGE_ERROR))
    out = fplot.fibre_response_plot(data)
    a0, a1 = out["axes"]
    assert len(a0.lines) == 2 and len(a1.lines) == 2
    np.testing.assert_allclose(out["intensity"].get_xdata(), np.degrees(gamma))
    np.testing.assert_array_equal(out["intensity"].get_ydata(), data.intensity)
    np.testing.assert_allclose(out["quadrature"].get_xdata(), [270, 630])
    np.testing.assert_array_equal(out["output"].get_ydata(), data.output)
    np.testing.assert_array_equal(out["linear"].get_ydata(), 0.5 * dg)
    labels = [t.get_text() for t in a1.get_legend().get_texts()]
    assert labels == ["5 % linear range (Exercise 9.1)", "eq. 12: (I_p/2) sin ΔΓ",
                      "linear approximation K ∫ε dz"]
    assert a0.get_xlabel() == "optical phase Γ (deg)" and a1.get_ylabel() == "I_f / I_p"
    with pytest.raises(TypeError, match="FibreResponse"):
        fplot.fibre_response_plot({"gamma_rad": gamma})
    with pytest.raises(ValueError, match="shape"):
        fplot.fibre_response_plot(data, axes=[a0])


def test_root_locus_plot_draws_every_branch(vt):
    kp, kv, k_fibre = fr.report_gains(vt)
    loop3 = pc.loop_system(vt, fr.DESIGN_MODES, kp_v_rad=kp, kv_v_s_rad=kv)
    gains = np.r_[0, np.logspace(0, 3.6, 50)]
    up, down = pc.root_locus(loop3, gains), pc.root_locus(loop3, -gains)
    marked = pc.fibre_compensated_poles(vt, fr.DESIGN_MODES, kp_v_rad=kp, kv_v_s_rad=kv,
                                        loop_gain=k_fibre, compensator=fr.compensator())
    zeros = np.array([-1.0 + 2.0j])
    out = fplot.root_locus_plot([fplot.Locus(up), fplot.Locus(down, "#c0392b", "k < 0")],
                                zeros=zeros, marked_poles=marked, marked_label="marked",
                                xlim=(-12, 4), ylim=(0, 45), title="t")
    assert [len(b) for b in out["branches"]] == [up.poles.shape[1], down.poles.shape[1]]
    for j, line in enumerate(out["branches"][0]):
        np.testing.assert_array_equal(line.get_xdata(), up.poles[:, j].real)
        np.testing.assert_array_equal(line.get_ydata(), up.poles[:, j].imag)
    np.testing.assert_array_equal(out["open_loop"][1].get_xdata(), down.poles[0].real)
    np.testing.assert_array_equal(out["marked"].get_ydata(), np.asarray(marked).imag)
    np.testing.assert_array_equal(out["zeros"].get_xdata(), [-1.0])
    labels = [t.get_text() for t in out["ax"].get_legend().get_texts()]
    assert labels == ["k > 0", "open-loop poles", "k < 0", "zeros", "marked"]
    assert out["ax"].get_xlim() == (-12, 4) and out["ax"].get_title() == "t"
    assert out["ax"].get_xlabel() == "Re s (1/s)" and out["ax"].get_ylabel() == "Im s (rad/s)"
    with pytest.raises(ValueError, match="empty"):
        fplot.root_locus_plot([])
    with pytest.raises(TypeError, match="Locus"):
        fplot.root_locus_plot([up])


@pytest.fixture(scope="module")
def damping_scans(vt):
    return (("model", fr.report_damping_scan(vt, n_gains=121)),
            ("eq. 9", fr.slewing_beam_damping_scan()))


def test_damping_scan_plot_draws_both_readings(damping_scans):
    out = fplot.damping_scan_plot(damping_scans, printed=(16.0, 28.0),
                                  ratio_band=(27.5 / 16.5, 28.5 / 15.5))
    assert out["axes"].shape == (2, 3)
    assert len(out["change"]) == 2 * 2 * 2 and len(out["ratio"]) == 2 * 2
    for (reading, name, m), line in out["change"].items():
        s = dict(damping_scans)[name]
        np.testing.assert_array_equal(line.get_xdata(), s.gains / s.stability_limit)
        np.testing.assert_array_equal(line.get_ydata(), s.change(reading)[:, m - 1])
    for (reading, name), line in out["ratio"].items():
        np.testing.assert_array_equal(line.get_ydata(), dict(damping_scans)[name].ratio(reading))
    assert out["axes"][1, 0].get_ylabel() == "damping change (% of itself)"
    with pytest.raises(ValueError, match="reading"):
        fplot.damping_scan_plot(damping_scans, printed=(16, 28), ratio_band=(1, 2),
                                readings=("percent",))
    with pytest.raises(TypeError, match="DampingScan"):
        fplot.damping_scan_plot([("x", 1.0)], printed=(16, 28), ratio_band=(1, 2))


def test_slew_plot_draws_fibre_and_tip(vt):
    views = [fr.slew_view_data(vt, 1.0, 0.0), fr.slew_view_data(vt, 5.0, 2.0)]
    out = fplot.slew_plot(views, ["a", "b"], fibre_band=0.3)
    assert out["axes"].shape == (2, 2) and len(out["fibre"]) == 2 and len(out["tip"]) == 2
    for v, (fo, fc), (to, tc, target) in zip(views, out["fibre"], out["tip"]):
        np.testing.assert_array_equal(fo.get_xdata(), v.t_s)
        np.testing.assert_array_equal(fc.get_ydata(), v.fibre_closed)
        np.testing.assert_array_equal(to.get_ydata(), 1e3 * v.tip_open_m)
        np.testing.assert_array_equal(tc.get_ydata(), 1e3 * v.tip_closed_m)
        assert target.get_ydata()[0] == pytest.approx(1e3 * v.tip_target_m)
    assert out["axes"][1, 0].get_ylabel() == "tip position (mm)"
    assert [a.get_title() for a in out["axes"][0]] == ["a", "b"]
    with pytest.raises(ValueError, match="titles"):
        fplot.slew_plot(views, ["a"], fibre_band=0.3)


# --- chapter 10 --------------------------------------------------------------------------------

from beamlab import drivetrain as dt  # noqa: E402
from beamlab import pzt, pzt_paper  # noqa: E402
from beamlab.plotting import drivetrain as dt_plot  # noqa: E402
from beamlab.plotting import pzt as pzt_plot  # noqa: E402


@pytest.fixture(scope="module")
def rpi():
    return beamlab.testbed("rpi_pzt1994")


def test_modal_strain_plot_draws_modes_superposition_and_sites(rpi):
    x = np.linspace(0.0, rpi.length, 101)
    panels = []
    for n in (3, 4):
        res = pzt.placement(rpi, n)
        panels.append(pzt_plot.ModalStrain(
            x, 0.5 * rpi.thickness * pzt.clamped_free_modes(rpi, n).shape(x, derivative=2)[1:n + 1],
            pzt.superposed_strain(rpi, n, x), res.x_m, res.strain))
    actual = [0.0254, 0.3269]
    out = pzt_plot.modal_strain_plot(panels, actual_x_m=actual)
    assert [len(m) for m in out["modes"]] == [3, 4]
    assert [len(a) for a in out["actual"]] == [2, 2]
    for d, lines, sup, sites in zip(panels, out["modes"], out["superposed"], out["sites"]):
        np.testing.assert_allclose(lines[0].get_xdata(), 100 * x)
        np.testing.assert_allclose(lines[-1].get_ydata(), 1e3 * d.modal_strain[-1])
        np.testing.assert_allclose(sup.get_ydata(), 1e3 * np.abs(d.superposed))
        np.testing.assert_allclose(sites.get_xdata(), 100 * d.sites_x_m)
    assert out["axes"][1].get_title() == "modes 1–4 (cf. Fig. 10)"
    assert out["actual"][0][1].get_xdata()[0] == pytest.approx(32.69)
    with pytest.raises(TypeError, match="ModalStrain"):
        pzt_plot.modal_strain_plot([x])


def test_lqr_disturbance_plot_draws_both_loops(rpi):
    from beamlab.interactive.pzt import lqr_view_data
    kinds = ("step", "sine", "square", "step+sine")
    views = [lqr_view_data(rpi, modal_weight=1.0, pzt_weight=1.0, disturbance=kind, freq_hz=10.0)
             for kind in kinds]
    out = pzt_plot.lqr_disturbance_plot(views, list(kinds), suptitle="s")
    assert out["axes"].shape == (2, 2) and len(out["with"]) == len(out["without"]) == 4
    for v, w, wo in zip(views, out["with"], out["without"]):
        np.testing.assert_array_equal(w.get_xdata(), v.with_pzt.t_s)
        np.testing.assert_array_equal(w.get_ydata(), 1e3 * v.with_pzt.tip_m)
        np.testing.assert_array_equal(wo.get_ydata(), 1e3 * v.without_pzt.tip_m)
    assert out["axes"][1, 0].get_xlabel() == "time t (s)"
    assert out["axes"][0, 0].get_ylabel() == "tip deflection (mm)"
    with pytest.raises(ValueError, match="titles"):
        pzt_plot.lqr_disturbance_plot(views, ["a"])


def test_drivetrain_slew_plot_draws_error_and_strain(rpi):
    runs = {("none", u): pzt_paper.slew(rpi, "none", use_pzt=u, duration_s=1.0)
            for u in (False, True)}
    out = dt_plot.drivetrain_slew_plot(runs, ["none"], {"none": "t"}, every=2)
    assert out["axes"].shape == (1, 2) and len(out["error"]) == len(out["strain"]) == 2
    for use in (False, True):
        r = runs["none", use]
        np.testing.assert_array_equal(out["error"]["none", use].get_xdata(), r.t_s[::2])
        np.testing.assert_allclose(out["error"]["none", use].get_ydata(),
                                   90.0 - np.degrees(r.tip_angle_rad[::2]))
        np.testing.assert_allclose(out["strain"]["none", use].get_ydata(), 1e6 * r.strain1[::2])
    assert out["axes"][0, 1].get_ylabel() == "strain at x₁ (µε)"
    with pytest.raises(ValueError, match="every"):
        dt_plot.drivetrain_slew_plot(runs, ["none"], {"none": "t"}, every=0)
    with pytest.raises(KeyError, match="backlash"):
        dt_plot.drivetrain_slew_plot(runs, ["backlash"], {"backlash": "t"})
    with pytest.raises(TypeError, match="TimeResponse"):
        dt_plot.drivetrain_slew_plot({("none", False): runs["none", False], ("none", True): 1},
                                     ["none"], {"none": "t"})


def test_gear_scan_plot_draws_the_three_verdicts(rpi):
    scan = pzt_paper.gear_scan(rpi, n=3, duration_s=1.0)
    N = scan.gear_ratio
    rotor = np.array([pzt_paper.rotor_spring_hz(rpi, gear_ratio=n) for n in N])
    out = dt_plot.gear_scan_plot(scan, rotor_spring_hz=rotor, breakaway_gear_ratio=2.0,
                                 beam_modes_hz=[1.0, 5.0, 15.0], nyquist_hz=250.0)
    np.testing.assert_array_equal(out["friction"].get_xdata(), N)
    np.testing.assert_array_equal(out["rotor"].get_ydata(), rotor)
    np.testing.assert_allclose(out["residual_compliance_pzt"].get_ydata(),
                               1e6 * scan.residual_compliance_pzt)
    assert len(out["modes"]) == 3 and out["nyquist"].get_ydata()[0] == 250.0
    labels = [t.get_text() for t in out["axes"][1].get_legend().get_texts()]
    assert labels[-1] == "Nyquist (500 Hz sampling)"
    assert out["axes"][0].get_ylabel() == "fraction of the 90° slew done at 1 s"
    assert pzt_paper.gear_scan(rpi, n=3, duration_s=1.0) is scan      # computed once
    with pytest.raises(TypeError, match="residual_none"):
        dt_plot.gear_scan_plot(object(), rotor_spring_hz=rotor, breakaway_gear_ratio=2.0,
                               beam_modes_hz=[], nyquist_hz=250.0)
    with pytest.raises(ValueError, match="rotor_spring_hz"):
        dt_plot.gear_scan_plot(scan, rotor_spring_hz=rotor[:2], breakaway_gear_ratio=2.0,
                               beam_modes_hz=[], nyquist_hz=250.0)
