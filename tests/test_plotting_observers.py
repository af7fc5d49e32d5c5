"""Chapter 7's figures (beamlab.plotting.observers) draw on real data (issue 11).

Each plotting function gets what chapter 7 computes (observer views, the ledger's scan, the
stated designs), draws on the Agg backend and returns the artists its docstring names; the
tests check that their data are the arrays passed in, and the titles, axis labels (with their
units) and legends the chapter shows. Expensive inputs are computed once per module.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure

import beamlab
from beamlab import published, spr, thesis
from beamlab.figures import new_figure
from beamlab.plotting import observers as obs_plots

P = beamlab.testbed("hughes1992")
BAND = thesis.DISTORTION_BAND_HZ


@pytest.fixture(scope="module")
def views():
    designs = [*thesis.STATED_DESIGNS, ("reduced order, poles 1.5x", "reduced", 1.5, 1e-4)]
    return {label: thesis.observer_view_data(P, kind, speed=speed, noise_ratio=rho, k2=2)
            for label, kind, speed, rho in designs}


@pytest.fixture(scope="module")
def scan():
    return thesis.ledger_scan(P)


@pytest.fixture(scope="module")
def series(scan):
    return {k: scan.series(k) for k in ("place", "reduced", "lqe")}


def _legend_texts(ax) -> list[str]:
    legend = ax.get_legend()
    assert legend is not None, ax.get_title()
    return [t.get_text() for t in legend.get_texts()]


def test_synthesized_output_plot_draws_one_view(views):
    v = views["pole placement, poles 1.5x"]
    out = obs_plots.synthesized_output_plot(v, label="actual")
    assert isinstance(out["figure"], Figure)
    (mag, phase) = out["axes"]
    ideal_mag, ideal_phase = out["ideal"]
    actual_mag, actual_phase = out["actual"]
    assert np.array_equal(ideal_mag.get_ydata(), v.ideal_mag_db)
    assert np.array_equal(actual_phase.get_ydata(), v.actual_phase_deg)
    assert np.array_equal(actual_mag.get_xdata(), v.freq_hz)
    assert ideal_mag.get_linestyle() == "--"
    assert phase.get_xlabel() == "frequency (Hz)" and mag.get_xscale() == "log"
    # the positive-real band spans ±90°
    band = out["pr_band"]
    assert (band.get_y(), band.get_y() + band.get_height()) == pytest.approx((-90, 90))
    fig, axes = new_figure(2, 1)
    bare = obs_plots.synthesized_output_plot(v, axes, ideal=False, pr_band=False)
    assert bare["figure"] is fig and bare["ideal"] is None and bare["pr_band"] is None
    assert len(axes[0].lines) == 1
    with pytest.raises(ValueError, match="2 Axes"):
        obs_plots.synthesized_output_plot(v, axes[:1])


def test_observer_comparison_plot_is_figs_5_4_to_5_6(views):
    out = obs_plots.observer_comparison_plot(views, band_hz=BAND, k1=thesis.DESIGN_FLEX)
    axes = out["axes"]
    assert axes.shape == (2, 4) and len(out["columns"]) == 4 and len(out["bands"]) == 8
    assert out["figure"].get_suptitle() == ("Torque reference → synthesized output, ideal vs "
                                            "actual (k1 = 3, k2 = 2)")
    assert axes[0, 0].get_ylabel() == "|T(jω)| (dB)"
    assert axes[1, 0].get_ylabel() == "phase of T (deg)"
    assert all(ax.get_xlabel() == "frequency (Hz)" for ax in axes[1])
    assert _legend_texts(axes[0, 0]) == ["ideal (eq. 4.53)", "actual, k2 = 2"]
    for j, (label, v) in enumerate(views.items()):
        col = out["columns"][j]
        assert np.array_equal(col["actual"][0].get_ydata(), v.actual_mag_db)
        title = axes[0, j].get_title()
        assert title.startswith(label) and (("UNSTABLE" in title) == (not v.stable))
        assert col["actual"][0].get_color() == ("#1f5fa8" if v.stable else "#c0392b")
    assert not views["reduced order, poles 1.5x"].stable      # the red column is drawn
    assert axes[1, 0].get_ylim() == (-400, 200)
    assert axes[0, 0].get_xlim() == pytest.approx((0.1, 1000.0))
    # the distortion band, shaded in every panel
    span = out["bands"][0]
    assert (span.get_x(), span.get_x() + span.get_width()) == pytest.approx(BAND)


def test_observer_comparison_plot_refuses_mixed_plants(views):
    other = thesis.observer_view_data(P, "lqe", k2=0)
    with pytest.raises(ValueError, match="k2"):
        obs_plots.observer_comparison_plot({"a": views["LQE, noise ratio 1e-4"], "b": other},
                                           band_hz=BAND, k1=3)
    with pytest.raises(ValueError, match="empty"):
        obs_plots.observer_comparison_plot({}, band_hz=BAND, k1=3)
    with pytest.raises(ValueError, match="band_hz"):
        obs_plots.observer_comparison_plot(views, band_hz=(20.0, 0.5), k1=3)


def test_spr_rows_comparison_plot_is_fig_5_8():
    chosen = (("pole placement 1.5x", "place", 1.5), ("LQE 1e-4", "lqe", 1.0),
              ("reduced order 0.5x", "reduced", 0.5))
    by_row = {row: {label: thesis.observer_view_data(P, kind, speed=speed, k2=2, spr=row)
                    for label, kind, speed in chosen} for row in ("coupled", "decoupled")}
    out = obs_plots.spr_rows_comparison_plot(by_row, band_hz=BAND, k1=thesis.DESIGN_FLEX)
    axes = out["axes"]
    assert axes.shape == (2, 2)
    assert out["figure"].get_suptitle() == ("Coupled vs decoupled synthesized outputs with "
                                            "observers (cf. Fig. 5.8)")
    assert [ax.get_title() for ax in axes[0]] == ["coupled SPR output, k1 = 3, k2 = 2",
                                                  "decoupled SPR output, k1 = 3, k2 = 2"]
    assert axes[0, 0].get_ylabel() == "|T(jω)| (dB)" and axes[1, 0].get_ylabel() == "phase (deg)"
    for j, (row, views) in enumerate(by_row.items()):
        legend = axes[0, j].get_legend()
        assert legend.get_title().get_text() == "max distortion 0.5–20 Hz"
        assert _legend_texts(axes[0, j]) == ["ideal"] + [
            f"{label}: {100 * v.distortion:.0f} %" for label, v in views.items()]
        # one ideal line and one positive-real band per column
        assert len(axes[0, j].lines) == 4 and len(axes[1, j].patches) == 1
        drawn = out["columns"][row]
        assert np.array_equal(drawn[2]["actual"][1].get_ydata(),
                              views["reduced order 0.5x"].actual_phase_deg)
    with pytest.raises(ValueError, match="colours"):
        obs_plots.spr_rows_comparison_plot(by_row, band_hz=BAND, k1=3, colours=("k",))


def test_observer_scan_plot_draws_the_scan(scan, series):
    stated = thesis.stated_designs(P)
    order = {k: scan.order_holds(k, stated) for k in series}
    out = obs_plots.observer_scan_plot(series, stated, order_holds=order, band_hz=BAND,
                                       k1=thesis.DESIGN_FLEX, k2=scan.k2)
    axes = out["axes"]
    assert axes.shape == (2, 3)
    assert out["figure"].get_suptitle().startswith("Observer scan, k1 = 3, k2 = 2: distortion")
    assert [ax.get_title() for ax in axes[0]] == ["pole placement", "reduced order", "LQE"]
    assert axes[0, 0].get_ylabel() == "max distortion 0.5–20 Hz (%)"
    assert axes[1, 0].get_ylabel() == "right-half-plane zeros of T"
    assert axes[1, 0].get_xlabel() == "speed (× the design modes' frequencies)"
    assert axes[1, 2].get_xlabel() == "noise ratio (sensor / process)"
    for j, kind in enumerate(("place", "reduced", "lqe")):
        s = series[kind]
        stable, unstable, star = out["distortion"][kind]
        y = np.asarray(stable.get_ydata(), float)
        assert np.array_equal(np.isfinite(y), s.stable)
        assert np.allclose(y[s.stable], 100 * s.distortion[s.stable])
        assert len(unstable.get_xdata()) == np.count_nonzero(s.built & ~s.stable)
        assert star.get_ydata()[0] == pytest.approx(100 * stated[kind].distortion)
        texts = _legend_texts(axes[0, j])
        assert "stable loop" in texts and "stated design" in texts
        assert (obs_plots.ORDER_LABELS[kind] in texts) == bool(order[kind].any())
        assert "coupled row, stable" in _legend_texts(axes[1, j])
    # the thesis's order holds somewhere at equal speed, shaded once per run of speeds
    assert out["shading"]["place"] and order["place"].any()
    with pytest.raises(ValueError, match="order_holds"):
        obs_plots.observer_scan_plot(series, stated, order_holds={**order, "lqe": [True]},
                                     band_hz=BAND, k1=3, k2=2)
    with pytest.raises(ValueError, match="lacks the kinds"):
        obs_plots.observer_scan_plot({"place": series["place"]}, stated, order_holds=order,
                                     band_hz=BAND, k1=3, k2=2)


def test_unmodelled_damping_plot_draws_modes_4_and_5(series):
    t42 = published.load("hughes1992_table4_2")
    ideal = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("coupled")))
    printed = {m: t42.value("mode", m, "zeta_spr") for m in (4, 5)}
    out = obs_plots.unmodelled_damping_plot(
        series, printed=printed, ideal={m: ideal.damping_ratio[m] for m in (4, 5)},
        open_loop={m: P.measured_damping_ratio[m - 1] for m in (4, 5)}, k2=2)
    axes = out["axes"]
    assert axes.shape == (2, 3)
    assert out["figure"].get_suptitle() == ("Modes 4 and 5 under PD + SPR closed on each "
                                            "observer's estimate (k2 = 2; gaps: unstable loop)")
    assert [ax.get_title() for ax in axes[0]] == [
        "pole placement (stable PD + SPR loops)", "reduced order (stable PD + SPR loops)",
        "LQE (stable PD + SPR loops)"]
    assert [axes[i, 0].get_ylabel() for i in (0, 1)] == ["damping ratio ζ4", "damping ratio ζ5"]
    assert _legend_texts(axes[0, 0]) == ["ζ4, PD + SPR on the estimate", "Table 4.2, PD + SPR",
                                         "ideal states (chapter 6)", "open loop (Table 3.1)"]
    for (m, kind), line in out["damping"].items():
        assert np.array_equal(line.get_ydata(), series[kind].spr_damping[m], equal_nan=True)
        assert out["references"][m, kind][0].get_ydata()[0] == printed[m]
    assert axes[1, 0].get_yscale() == "log"
    with pytest.raises(ValueError, match="printed has no positive"):
        obs_plots.unmodelled_damping_plot(series, printed={4: 0.0026}, ideal=printed,
                                          open_loop=printed, k2=2)
