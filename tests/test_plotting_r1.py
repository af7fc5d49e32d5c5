"""The plotting functions of chapters 2-5 (issue 11) draw on real data and return their artists."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import beamlab  # noqa: E402
from beamlab import figures  # noqa: E402
from beamlab.pd import (pd_closed_loop, pd_family, pd_root_locus, minimum_omega_r,  # noqa: E402
                        rigid_body_design, rigid_body_plant, table4_1_gains)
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
    w0 = minimum_omega_r(rigid, 1.0)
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
