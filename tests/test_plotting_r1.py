"""The plotting functions of chapters 2-5 (issue 11) draw on real data and return their artists."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import beamlab  # noqa: E402
from beamlab import figures  # noqa: E402
from beamlab.pd import (pd_closed_loop, pd_family, pd_root_locus, minimum_omega_r,  # noqa: E402
                        rigid_body_design, rigid_body_plant)
from beamlab.thesis import table4_1_gains  # noqa: E402
from beamlab.plotting import hub_pd  # noqa: E402


@pytest.fixture(scope="module")
def params():
    return beamlab.testbed("hughes1992")


def _png(fig) -> bytes:
    png = figures.figure_to_png(fig)
    assert png[:4] == b"\x89PNG"
    return png


# --- chapter 5 -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ch05(params):
    sys = beamlab.plant(params, 5, units="ad", normalisation="hub_angle")
    rigid = rigid_body_plant(sys)
    p, d = table4_1_gains()
    design = rigid_body_design(rigid, p, d)
    w0 = minimum_omega_r(rigid, zeta_r=1.0)
    dots = w0 + 2 * np.pi * 0.1 * np.arange(30)          # a coarse family, fast to compute
    locus = pd_root_locus(sys, pd_family(rigid, dots))
    return {"sys": sys, "rigid": rigid, "p": p, "d": d, "design": design, "w0": w0,
            "dots": dots, "locus": locus,
            "design_poles": np.linalg.eigvals(pd_closed_loop(sys, p, d).A)}


def test_pd_family_plot(ch05):
    w = np.geomspace(ch05["w0"], 2 * np.pi * 4.0, 50)
    fam = pd_family(ch05["rigid"], w)
    out = hub_pd.pd_family_plot(fam, printed_p=ch05["p"], printed_d=ch05["d"],
                                printed_omega_r_hz=ch05["design"].omega_r_hz,
                                omega_r1_rad_s=ch05["w0"], band_hz=(0.5, 4.0))
    np.testing.assert_allclose(out["p"].get_xdata(), w / (2 * np.pi))
    np.testing.assert_array_equal(out["p"].get_ydata(), fam.p)
    np.testing.assert_array_equal(out["d"].get_ydata(), fam.d)
    assert [ln.get_ydata()[0] for ln in out["printed"]] == [ch05["p"], ch05["d"]]
    ax_p, ax_d = out["figure"].axes
    assert ax_p.get_yscale() == "log" and "Table 4.1" in [
        t.get_text() for t in ax_d.get_legend().get_texts()]
    _png(out["figure"])


def test_mode_polyline_covers_every_labelled_pole(ch05):
    locus = ch05["locus"]
    for mode in range(locus.n_flex + 1):
        x, y = hub_pd.mode_polyline(locus, mode)
        z = set(np.round(locus.poles[locus.modes == mode], 9))
        assert z <= set(np.round(x + 1j * y, 9)), mode
    assert [a.size for a in hub_pd.mode_polyline(locus, 99)] == [0, 0]


def test_pd_root_loci_plot(ch05):
    locus = ch05["locus"]
    views = (((-10.0, 0.5), (-10.0, 10.0)), ((-40.0, 1.0), (-50.0, 50.0)))
    out = hub_pd.pd_root_loci_plot(locus, views=views, design_poles=ch05["design_poles"],
                                   markers=ch05["dots"],
                                   annotations=((0, "mode #1", (-4.5, 4.7), (-8.5, 8.0)),))
    assert len(out["panels"]) == 2 and len(out["design"]) == 2
    for panel, ax, (xlim, ylim) in zip(out["panels"], out["figure"].axes, views):
        assert len(panel["lines"]) == 3 and len(panel["dots"]) == 3
        x, y = hub_pd.mode_polyline(locus, 1)
        np.testing.assert_array_equal(panel["lines"][1].get_xdata(), x)
        np.testing.assert_array_equal(panel["open_loop"].get_xdata(), locus.open_loop_poles.real)
        assert ax.get_xlim() == xlim and ax.get_ylim() == ylim
    np.testing.assert_array_equal(out["design"][0].get_ydata(), ch05["design_poles"].imag)
    assert out["annotations"][0].get_text() == "mode #1"
    assert "Fig. 4.4" in out["figure"].get_suptitle()
    _png(out["figure"])
    with pytest.raises(ValueError, match="views"):
        hub_pd.pd_root_loci_plot(locus, views=views[:1], design_poles=ch05["design_poles"])
    with pytest.raises(ValueError, match="marker_size"):
        hub_pd.pd_root_locus_plot(locus, marker_size=0.0)


def test_pd_family_trends_plot(ch05):
    locus = ch05["locus"]
    f = locus.omega_r_hz
    cplx = np.abs(locus.poles.imag) > 1e-9 * np.abs(locus.poles).max(axis=1, keepdims=True)

    def along(mode):
        sel = (locus.modes == mode) & (locus.poles.imag > 0)
        out = np.full(len(locus.poles), np.nan, dtype=complex)
        out[sel.any(axis=1)] = locus.poles[sel]
        return out

    s1, s2 = along(1), along(2)
    sel = np.isin(locus.omega_r_rad_s, ch05["dots"])
    trends = hub_pd.PDFamilyTrends(
        omega_r_hz=f, slowest_real_pole_rad_s=np.where(cplx, np.inf, np.abs(locus.poles)).min(1),
        zeta1=-s1.real / np.abs(s1), zeta2_gain=-s2.real / np.abs(s2) / 0.01,
        speed_hz=ch05["dots"][:-1] / (2 * np.pi) + 0.05,
        mode1_speed_rad_s_per_hz=np.abs(np.diff(s1[sel])) / 0.1,
        real_axis_band_hz=(0.8, 1.0), design_omega_r_hz=ch05["design"].omega_r_hz)
    out = hub_pd.pd_family_trends_plot(trends)
    assert len(out["lines"]) == 4
    for line, y in zip(out["lines"], (trends.slowest_real_pole_rad_s, trends.zeta1,
                                      trends.mode1_speed_rad_s_per_hz, trends.zeta2_gain)):
        np.testing.assert_array_equal(line.get_ydata(), y)
    assert out["text"].get_text() == "Table 4.1"
    assert all(ax.get_xscale() == "log" for ax in out["figure"].axes)
    _png(out["figure"])
    with pytest.raises(ValueError, match="axes"):
        hub_pd.pd_family_trends_plot(trends, axes=out["figure"].axes[:2])


# --- chapter 3 -------------------------------------------------------------------------------

from beamlab import passivity as pv, sensors  # noqa: E402
from beamlab.plotting import positive_real  # noqa: E402


@pytest.fixture(scope="module")
def plant5(params):
    return beamlab.plant(params, 5, units="ad", gauge_positions=[params.gauge_positions[0], 0.1])


def test_strain_law_error_plot(params):
    slope = np.linspace(1e-3, 0.4, 50)
    exact = sensors.nonlinear_strain(1.0, slope, params.gauge_half_depth)
    lin = sensors.linear_strain_relative_error(slope)
    d = params.gauge_half_depth
    series = {k: np.abs(sensors.nonlinear_strain_series(1.0, slope, d, order=k) / exact - 1)
              for k in (2, 4)}
    out = positive_real.strain_law_error_plot(slope, lin, series)
    np.testing.assert_array_equal(out["linear"].get_ydata(), 100 * lin)
    assert len(out["series"]) == 2
    np.testing.assert_array_equal(out["series"][1].get_ydata(), 100 * series[4])
    _png(out["figure"])
    with pytest.raises(ValueError, match="linear_error"):
        positive_real.strain_law_error_plot(slope, lin[:-1], series)


def test_pr_bode_plot(plant5):
    omega = pv.frequency_grid(plant5, f_min_hz=0.1, f_max_hz=100.0)
    tests = [(label, pv.pr_frequency_test(plant5, omega, output=out))
             for out, label in (("hub_rate", "hub rate"), ("gauge1_rate", "gauge at 100 mm"))]
    out = positive_real.pr_bode_plot(tests)
    assert len(out["magnitude"]) == len(out["phase"]) == 2
    np.testing.assert_array_equal(out["magnitude"][0].get_ydata(), np.abs(tests[0][1].response))
    np.testing.assert_allclose(out["phase"][1].get_xdata(), omega / (2 * np.pi))
    assert [ln.get_color() for ln in out["magnitude"]] == [figures.MODE_COLOURS[3],
                                                          positive_real.NOT_PR_COLOUR]
    assert "not positive real" in out["figure"].axes[3].get_title()
    _png(out["figure"])
    with pytest.raises(ValueError, match="PRFrequencyResult"):
        positive_real.pr_bode_plot([("x", np.ones(3))])


def test_pr_bode_plot_ticks_every_panel_marks_the_modes_and_labels_the_band(plant5, params):
    omega = pv.frequency_grid(plant5, f_min_hz=0.1, f_max_hz=100.0)
    tests = [(label, pv.pr_frequency_test(plant5, omega, output=out))
             for out, label in (("hub_rate", "hub rate"), ("gauge1_rate", "gauge at 100 mm"))]
    modes_hz = params.measured_freq_hz[:5]
    out = positive_real.pr_bode_plot(tests, mode_freq_hz=modes_hz)
    fig = out["figure"]
    fig.canvas.draw()
    for ax in fig.axes:                      # frequency tick labels on every panel, plain
        labels = [t.get_text() for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
        assert {"0.1", "1", "10", "100"} <= set(labels), labels
    assert len(out["mode_lines"]) == 4 * len(modes_hz)        # every panel, every mode
    assert sorted({ln.get_xdata()[0] for ln in out["mode_lines"]}) == sorted(modes_hz)
    assert len(out["band_labels"]) == 2 and all("±90°" in t.get_text()
                                                for t in out["band_labels"])
    _png(fig)
    with pytest.raises(ValueError, match="mode_freq_hz"):
        positive_real.pr_bode_plot(tests, mode_freq_hz=[-1.0])


def test_pr_nyquist_plot(plant5):
    omega = pv.frequency_grid(plant5, f_min_hz=0.1, f_max_hz=100.0)
    T = pv.pr_frequency_test(plant5, omega, output="gauge0_rate").response
    panel = positive_real.NyquistPanel("gauge #0", T, np.array([1.0, -0.5, 0.2, 0.1, 0.05]))
    out = positive_real.pr_nyquist_plot([panel, panel])
    assert len(out["curves"]) == 2 and [len(d) for d in out["dots"]] == [5, 5]
    np.testing.assert_array_equal(out["curves"][0].get_xdata(), T.real)
    assert out["dots"][0][1].get_xdata()[0] == -0.5
    _png(out["figure"])
    with pytest.raises(ValueError, match="panels"):
        positive_real.pr_nyquist_plot([])


def test_curvature_sign_plot(params):
    m = beamlab.modes(params, 6)
    xs = np.linspace(0.0, 0.35, 101)
    curv = m.shape(xs, derivative=2)[1:6]
    ratio = curv / curv[:, :1]
    out = positive_real.curvature_sign_plot(xs, ratio, limit_x_m=0.05,
                                            gauge_x_m=params.gauge_positions[0])
    assert len(out["lines"]) == 5
    np.testing.assert_allclose(out["lines"][2].get_xdata(), 1e3 * xs)
    np.testing.assert_array_equal(out["lines"][2].get_ydata(), ratio[2])
    assert out["limit"].get_xdata()[0] == pytest.approx(50.0)
    _png(out["figure"])
    with pytest.raises(ValueError, match="curvature_ratio"):
        positive_real.curvature_sign_plot(xs[:-1], ratio, limit_x_m=0.05, gauge_x_m=0.0065)


def test_feedback_abscissa_plot(params):
    loop = pv.drop_hub_angle_state(beamlab.plant(params, 5, units="ad", outputs=["hub_rate"]))
    gains = np.logspace(-3, 2, 21)
    a = pv.feedback_abscissa(loop, gains, output="hub_rate")
    out = positive_real.feedback_abscissa_plot(gains, [("hub rate (PR)", "C0", a)])
    np.testing.assert_array_equal(out["lines"][0].get_ydata(), a)
    assert out["figure"].axes[0].get_yscale() == "symlog"
    _png(out["figure"])
    with pytest.raises(ValueError, match="gains"):
        positive_real.feedback_abscissa_plot(gains[:-1], [("x", "C0", a)])


# --- chapter 4 -------------------------------------------------------------------------------

from beamlab import identification as ident, labdata  # noqa: E402
from beamlab.plotting import identification as id_plots  # noqa: E402


@pytest.fixture(scope="module")
def lab():
    return labdata.load_lab()


def test_excitation_plot(lab):
    fs = lab.prbn.sample_rate_hz
    n = 1024
    u = lab.prbn.signal("command")[:n]
    f = np.fft.rfftfreq(n, 1 / fs)
    power = (np.abs(np.fft.rfft(u)) ** 2 / n**2 * 2)[1:]
    panel = id_plots.ExcitationPanel("PRBN", np.arange(100) / fs, u[:100], np.abs(u).max(),
                                     ident.crest_factor(u), f[1:], power)
    out = id_plots.excitation_plot([panel, panel], band_hz=(0.5, 40.0))
    assert len(out["signals"]) == len(out["spectra"]) == 2
    np.testing.assert_array_equal(out["signals"][0].get_ydata(), u[:100])
    np.testing.assert_array_equal(out["spectra"][1].get_ydata(), power)
    assert "crest factor" in out["figure"].axes[0].get_title()
    _png(out["figure"])
    with pytest.raises(ValueError, match="panels"):
        id_plots.excitation_plot([], band_hz=(0.5, 40.0))


def test_frf_estimates_plot(lab, params):
    fs = lab.prbn.sample_rate_hz
    truth = labdata.true_plant(params)
    ests = {r.name: ident.lab_frf(r) for r in (lab.prbn, lab.multisine_random,
                                                lab.multisine_crest)}
    ref = ests["multisine_random"]
    true_mag = np.abs(ident.model_frf(truth, ref.freq_hz, "gauge0", dt_s=1 / fs))
    f0 = params.measured_freq_hz[0]
    fz = np.linspace(f0 - 0.6, f0 + 0.6, 50)
    zoom = id_plots.FRFZoom(1, f0, 0.6, fz,
                            np.abs(ident.model_frf(truth, fz, "gauge0", dt_s=1 / fs)))
    out = id_plots.frf_estimates_plot(ests, true_magnitude=true_mag, zooms=[zoom],
                                      duration_s=10.0)
    np.testing.assert_array_equal(out["bode"]["prbn"].get_ydata(), ests["prbn"].magnitude)
    np.testing.assert_array_equal(out["true"].get_ydata(), true_mag)
    assert set(out["zooms"][0]) == {"prbn", "multisine_random", "multisine_crest", "true"}
    x = out["zooms"][0]["prbn"].get_xdata()
    assert x.size > 0 and np.all(np.abs(x - f0) <= 0.6)
    assert len(out["figure"].axes) == 2
    _png(out["figure"])
    with pytest.raises(ValueError, match="true_magnitude"):
        id_plots.frf_estimates_plot(ests, true_magnitude=true_mag[:-1], zooms=[],
                                    duration_s=10.0)


def test_decay_plots(lab):
    d1 = lab.dwell[0]
    t_off = float(d1.meta["t_off_s"])
    f_dwell = float(d1.meta["dwell_freq_hz"])
    plain, coul = ident.decay_fits(d1.t_s, d1.signal("gauge0"), t_off, f_dwell, bandpass=True)
    out = id_plots.decay_fit_plot(plain, coul, plain, zeta_lab=0.0229)
    np.testing.assert_array_equal(out["signal"].get_ydata(), plain.signal)
    np.testing.assert_allclose(out["envelope"].get_xdata(), plain.t_s - t_off)
    tf = np.linspace(*coul.fit_window_s, 200)
    np.testing.assert_array_equal(out["coulomb_fit"].get_ydata(), coul.fitted_envelope(tf))
    assert f"{plain.damping_ratio:.4f}" in out["fit"].get_label()
    _png(out["figure"])
    out = id_plots.band_pass_decay_plot([("a", plain), ("b", coul)], title="two fits")
    assert len(out["envelopes"]) == len(out["fits"]) == 2
    np.testing.assert_array_equal(out["envelopes"][1].get_ydata(), coul.envelope)
    assert out["figure"].get_suptitle() == "two fits"
    _png(out["figure"])
    with pytest.raises(ValueError, match="DecayFit"):
        id_plots.band_pass_decay_plot([("a", 1.0)], title="x")


# --- chapter 2 -------------------------------------------------------------------------------

from beamlab.beam import characteristic  # noqa: E402
from beamlab.plotting import mode_shapes  # noqa: E402


@pytest.fixture(scope="module")
def modes9(params):
    return beamlab.modes(params, 9)


def test_characteristic_plot(params, modes9):
    kl = np.linspace(1e-3, 12.0, 200)
    mu = params.hub_inertia / (params.mass_per_length * params.length**3)
    roots = modes9.kl[1:][modes9.kl[1:] <= 12.0]
    curves = mode_shapes.CharacteristicCurves(kl, characteristic(kl, mu), characteristic(kl, 0.0),
                                              characteristic(kl, np.inf), roots,
                                              params.hub_inertia)
    out = mode_shapes.characteristic_plot(curves)
    np.testing.assert_array_equal(out["testbed"].get_ydata(), curves.testbed)
    np.testing.assert_array_equal(out["clamped"].get_ydata(), curves.clamped)
    np.testing.assert_array_equal(out["roots"].get_xdata(), roots)
    np.testing.assert_allclose(characteristic(roots, mu), 0.0, atol=1e-8)   # they are roots
    assert len(out["legend"].get_texts()) == 4
    _png(out["figure"])
    with pytest.raises(ValueError, match="curves.pinned"):
        mode_shapes.characteristic_plot(mode_shapes.CharacteristicCurves(
            kl, curves.testbed, curves.pinned[:-1], curves.clamped, roots, 0.0))


def test_mode_shape_grid_plot(modes9):
    out = mode_shapes.mode_shape_grid_plot(modes9)
    assert len(out["lines"]) == 4 and len(out["figure"].axes) == 4
    x = out["lines"][2].get_xdata()
    np.testing.assert_allclose(out["lines"][2].get_ydata(), modes9.shape(x)[2])
    assert "Fig. 3.3" in out["figure"].get_suptitle()
    _png(out["figure"])
    with pytest.raises(ValueError, match="shown mode 12"):
        mode_shapes.mode_shape_grid_plot(modes9, shown=(0, 12))


def test_modal_curvature_plot(params, modes9):
    x0 = params.gauge_positions[0]
    out = mode_shapes.modal_curvature_plot(modes9, gauge_x_m=x0)
    assert len(out["lines"]) == 4
    x = out["lines"][0].get_xdata()
    np.testing.assert_allclose(out["lines"][0].get_ydata(), modes9.shape(x, derivative=2)[1])
    assert out["gauge"].get_xdata()[0] == x0
    _png(out["figure"])
    with pytest.raises(ValueError, match="gauge_x_m"):
        mode_shapes.modal_curvature_plot(modes9, gauge_x_m=-1.0)
