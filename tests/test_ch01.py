"""Chapter 1: material comparison (beamlab.materials), the explorer and the self-checks.

nbval cannot see into widget outputs, so the explorer is driven here directly: set a
control's value (as the browser does), then assert on the data of the series in its figure.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import beamlab
from beamlab import materials as mat
from beamlab import published
from beamlab.exercises import ch01
from beamlab.figures import MODE_COLOURS
from beamlab.interactive.testbed import (FREQ_AXIS_HZ, LENGTH_RANGE_M, THICKNESS_RANGE_M,
                                         MaterialExplorer, material_view_data)

from control_sweep import drive_every_control

AL = "aluminium_6061"


# --- materials ------------------------------------------------------------------------------

def test_table_1_1_is_read_from_the_published_file():
    t = published.load("hughes1992_table1_1")
    rows = mat.table_1_1()
    assert [m.key for m in rows] == [r["material"] for r in t.rows]
    assert mat.material_keys() == ("aluminium_6061", "steel_302", "brass_ca230", "plexiglas")
    for m, r in zip(rows, t.rows):
        assert m.density == float(r["density"])
        assert m.youngs_modulus == float(r["youngs_modulus"])
        assert m.printed_wave_speed_m_s == float(r["sqrt_e_over_rho"])


def test_wave_speed_reproduces_table_1_1_to_its_printed_rounding():
    t = published.load("hughes1992_table1_1")
    for m in mat.table_1_1():
        printed = t.text("material", m.key, "sqrt_e_over_rho")
        assert abs(m.wave_speed_m_s - float(printed)) <= published.half_unit(printed)
        assert m.wave_speed_m_s == pytest.approx(math.sqrt(m.youngs_modulus / m.density))


def test_thesis_material_matches_the_testbed(hughes):
    al = mat.material(AL)
    assert al.density == hughes.density and al.youngs_modulus == hughes.youngs_modulus
    assert al.wave_speed_m_s == pytest.approx(hughes.wave_speed)


def test_limit_roots_are_the_textbook_ones(clamped_free_kl, pinned_free_kl):
    pinned, clamped = mat.limit_kl(6)
    np.testing.assert_allclose(pinned, pinned_free_kl[:6], rtol=1e-10)
    np.testing.assert_allclose(clamped, clamped_free_kl[:6], rtol=1e-10)
    with pytest.raises(ValueError):
        pinned[0] = 1.0          # read-only, shared through the cache


def test_eq_1_1_is_eq_3_8_in_the_two_limits(hughes):
    band = mat.frequency_band_hz(AL, hughes.thickness, hughes.length, n_modes=4)
    sweep = beamlab.hub_inertia_sweep(hughes, [hughes.hub_inertia], n=4)
    np.testing.assert_allclose(band.pinned_hz, sweep.pinned_hz, rtol=1e-12)
    np.testing.assert_allclose(band.clamped_hz, sweep.clamped_hz, rtol=1e-12)
    # The real hub lies between the limits, and reproduces Table 3.1's calculated column.
    hub = mat.hub_frequencies_hz(AL, hughes.thickness, hughes.length)
    assert np.all(band.clamped_hz < hub) and np.all(hub < band.pinned_hz)
    t = published.load("hughes1992_table3_1")
    for i in range(1, 5):
        assert hub[i - 1] == pytest.approx(t.value("mode", i, "f_calc_hz"), abs=0.01)


def test_eq_1_1_scales_with_thickness_wave_speed_and_length():
    base = mat.frequency_band_hz(AL, 1e-3, 1.0)
    assert mat.frequency_band_hz(AL, 3e-3, 1.0).pinned_hz == pytest.approx(3 * base.pinned_hz)
    assert mat.frequency_band_hz(AL, 1e-3, 2.0).clamped_hz == pytest.approx(
        base.clamped_hz / 4)
    steel = mat.frequency_band_hz("steel_302", 1e-3, 1.0)
    ratio = mat.material("steel_302").wave_speed_m_s / mat.material(AL).wave_speed_m_s
    assert steel.pinned_hz == pytest.approx(ratio * base.pinned_hz)


def test_depth_does_not_change_the_limits_but_the_hub_frequencies(hughes):
    deeper = hughes.replace(depth=2 * hughes.depth)
    a = mat.hub_frequencies_hz(AL, hughes.thickness, hughes.length, base=hughes)
    b = mat.hub_frequencies_hz(AL, hughes.thickness, hughes.length, base=deeper)
    assert np.all(b > a)          # a heavier beam: the same hub is relatively lighter
    assert mat.hub_frequencies_hz(AL, hughes.thickness, hughes.length,
                                  hub_inertia=0.0) == pytest.approx(
        mat.frequency_band_hz(AL, hughes.thickness, hughes.length).pinned_hz, rel=1e-9)


def test_thickness_for_frequency_inverts_eq_1_1(hughes):
    for limit in ("clamped", "pinned"):
        w = mat.thickness_for_frequency_m(AL, hughes.length, 4, 50.0, limit)
        band = mat.frequency_band_hz(AL, w, hughes.length)
        assert getattr(band, f"{limit}_hz")[3] == pytest.approx(50.0, rel=1e-12)


def test_mass_sag_and_the_lightest_material(hughes):
    assert mat.beam_mass_kg(AL, hughes.thickness, hughes.length, hughes.depth) == \
        pytest.approx(hughes.mass_per_length * hughes.length)
    # Cantilever under its own weight about the stiff axis: q L^4 / (8 E I_z).
    q = hughes.density * mat.STANDARD_GRAVITY * hughes.thickness * hughes.depth
    iz = hughes.thickness * hughes.depth**3 / 12
    assert mat.self_weight_sag_m(AL, hughes.length, hughes.depth) == pytest.approx(
        q * hughes.length**4 / (8 * hughes.youngs_modulus * iz))
    masses = {k: mat.mass_for_frequency_kg(k, 1.0, 0.1, 4, 50.0) for k in mat.material_keys()}
    assert min(masses, key=masses.get) == AL


@pytest.mark.parametrize("call, words", [
    (lambda: mat.frequency_band_hz(AL, -1e-3, 1.0), ["thickness_m", "-0.001", "m"]),
    (lambda: mat.frequency_band_hz(AL, 1e-3, 0.0), ["length_m", "0.0", "m"]),
    (lambda: mat.frequency_band_hz(AL, 1e-3, float("nan")), ["length_m", "nan"]),
    (lambda: mat.frequency_band_hz("wood", 1e-3, 1.0), ["material", "wood", "steel_302"]),
    (lambda: mat.frequency_band_hz(AL, 1e-3, 1.0, n_modes=0), ["n_modes", "0"]),
    (lambda: mat.wave_speed_m_s(-1.0, 1.0), ["youngs_modulus", "Pa"]),
    (lambda: mat.self_weight_sag_m(AL, 1.0, "deep"), ["depth_m", "'deep'", "m"]),
    (lambda: mat.thickness_for_frequency_m(AL, 1.0, 4, 50.0, "free"), ["limit", "free"]),
    (lambda: mat.thickness_for_frequency_m(AL, 1.0, 0, 50.0), ["mode", "0"]),
    (lambda: mat.thickness_for_frequency_m(AL, 1.0, 4, -5.0), ["freq_hz", "-5.0", "Hz"]),
    (lambda: mat.hub_frequencies_hz(AL, 1e-3, 1.0, hub_inertia=-1.0),
     ["hub_inertia", "-1.0", "kg m^2"]),
])
def test_bad_input_names_the_parameter_value_and_unit(call, words):
    with pytest.raises(ValueError) as info:
        call()
    for word in words:
        assert word in str(info.value)


# --- explorer -------------------------------------------------------------------------------

@pytest.fixture
def explorer(hughes):
    return MaterialExplorer(hughes)


def _close(sent, expected):
    """Series numbers are sent rounded to 6 significant digits."""
    expected = np.asarray(expected, dtype=float)
    np.testing.assert_allclose(sent, expected, rtol=1e-5, atol=1e-5 * np.max(np.abs(expected)))


def _bands(fig):
    """The plotted bands as rows (clamped-free bottom, pinned-free top), modes 1..n."""
    return np.column_stack([fig.series["bands"]["y"], fig.series["bands"]["y2"]])


def test_view_data_is_the_materials_computation(hughes):
    v = material_view_data(hughes, "brass_ca230", 2e-3, 1.2)
    band = mat.frequency_band_hz("brass_ca230", 2e-3, 1.2)
    np.testing.assert_allclose(v.pinned_hz, band.pinned_hz)
    np.testing.assert_allclose(v.hub_hz, mat.hub_frequencies_hz("brass_ca230", 2e-3, 1.2))
    assert v.depth_m == hughes.depth and v.hub_inertia == hughes.hub_inertia


def test_explorer_starts_on_the_thesis_beam(explorer, hughes):
    fig = explorer.widget
    assert fig.last_error is None and fig.status == ""
    assert fig.values == {"material": AL, "reset": 0, "thickness": hughes.thickness * 1e3,
                          "length": hughes.length}
    m = beamlab.modes(hughes, 4)
    _close(fig.series["hub"]["y"], m.freq_hz[1:])
    band = mat.frequency_band_hz(AL, hughes.thickness, hughes.length)
    expected = np.column_stack([band.clamped_hz, band.pinned_hz])
    _close(_bands(fig), expected)
    # The thesis beam's outlines (static) coincide with the bands at the start.
    outline = fig.base_series["thesis_bands"]
    _close(np.column_stack([outline["y"], outline["y2"]]), expected)
    assert fig.series["bands"]["colors"] == list(MODE_COLOURS[1:5])
    assert fig.series["hub_labels"]["text"][3] == "37.0 Hz"
    assert "37.0 Hz" in fig.text and "Aluminium" in fig.titles["0"]
    assert fig.base_series["target"]["y"] == [50.0]
    assert fig.base_series["nyquist"]["y"] == [hughes.sample_rate_hz / 2]
    _close(fig.series["ratios"]["x2"], [1.0, 1.0])        # the thesis beam relative to itself


def test_thickness_slider_scales_the_limits_in_proportion(explorer, hughes):
    fig = explorer.widget
    before = _bands(fig)
    fig.set_value("thickness", 2 * hughes.thickness * 1e3)     # mm, as the slider shows
    assert fig.last_error is None
    _close(_bands(fig), 2 * before)
    # The hub frequencies rise by more than double: the thicker beam makes the hub
    # relatively lighter, so the modes move towards the top (pinned-free) of their bands.
    hub = np.array(fig.series["hub"]["y"])
    base = beamlab.modes(hughes, 4).freq_hz[1:]
    assert np.all(hub > 2 * base) and np.all(hub < _bands(fig)[:, 1])
    assert explorer.view.thickness_m == pytest.approx(2 * hughes.thickness)
    assert f"w = {2 * hughes.thickness * 1e3:.3g} mm" in fig.titles["0"]


def test_material_changes_the_bands_as_the_wave_speed(explorer, hughes):
    fig = explorer.widget
    before = _bands(fig)
    for key in ("steel_302", "plexiglas"):
        fig.set_value("material", key)
        ratio = mat.material(key).wave_speed_m_s / mat.material(AL).wave_speed_m_s
        _close(_bands(fig), ratio * before)                    # eq. 1.1: f ∝ √(E/ρ)
        assert mat.material(key).name in fig.titles["0"]
    with pytest.raises(ValueError, match="wood"):
        fig.set_value("material", "wood")                      # not an option of the menu


def test_length_slider_and_the_mass_and_sag_bars(explorer, hughes):
    fig = explorer.widget
    fig.set_values(length=1.5, material="plexiglas")
    band = mat.frequency_band_hz("plexiglas", hughes.thickness, 1.5)
    _close(fig.series["bands"]["y"], band.clamped_hz)
    # Mass and sag, relative to the thesis beam: the bars run from 1 to the ratio.
    mass_ratio, sag_ratio = fig.series["ratios"]["x"]
    assert mass_ratio == pytest.approx(explorer.view.mass_kg / explorer.reference.mass_kg,
                                       rel=1e-5)
    assert mass_ratio < 1 and fig.series["ratios"]["x2"][0] == 1.0
    assert fig.series["ratios"]["x2"][1] == pytest.approx(
        (1.5 / hughes.length) ** 4 * mat.material(AL).wave_speed_m_s ** 2
        / mat.material("plexiglas").wave_speed_m_s ** 2, rel=1e-5)
    assert sag_ratio == 1.0


def test_reset_button_returns_to_the_thesis_beam(explorer, hughes):
    fig = explorer.widget
    start = {k: list(v["y"]) for k, v in fig.series.items()}
    fig.set_values(material="steel_302", thickness=5.0, length=0.8)
    assert not np.allclose(fig.series["hub"]["y"], start["hub"])
    for click in (1, 2):           # the browser counts clicks; every count is a click
        fig.set_value("reset", click)
        assert fig.last_error is None
        assert fig.values == {"material": AL, "reset": 0, "thickness": hughes.thickness * 1e3,
                              "length": hughes.length}
        for key, y in start.items():
            assert fig.series[key]["y"] == y, key
        fig.set_value("length", 0.8)
    # The other controls act from the reset state, not from the state before it.
    fig.set_value("reset", 1)
    fig.set_value("length", 1.5)
    assert explorer.view.material.key == AL
    assert explorer.view.thickness_m == pytest.approx(hughes.thickness)


def test_slider_ranges_stay_on_the_frequency_axis(explorer):
    fig = explorer.widget
    spec = {c["name"]: c for c in fig.controls}["thickness"]
    assert spec["min"] == pytest.approx(THICKNESS_RANGE_M[0] * 1e3, rel=0.03)
    assert spec["max"] == pytest.approx(THICKNESS_RANGE_M[1] * 1e3, rel=0.03)
    for key, w, length in (("plexiglas", spec["min"], LENGTH_RANGE_M[1]),
                           (AL, spec["max"], LENGTH_RANGE_M[0])):
        fig.set_values(material=key, thickness=w, length=length)
        assert fig.last_error is None and fig.status == ""
        y, y2 = fig.series["bands"]["y"], fig.series["bands"]["y2"]
        assert FREQ_AXIS_HZ[0] < min(y) and max(y2) < FREQ_AXIS_HZ[1]
        ratios = fig.series["ratios"]["x"] + fig.series["ratios"]["x2"]
        xlim = fig.figure["panels"][1]["x"]["lim"]
        assert xlim[0] < min(ratios) and max(ratios) < xlim[1]
    fig.set_value("thickness", 1e3)                  # beyond the slider: clamped to its end
    assert fig.values["thickness"] == spec["max"] and fig.status == ""


def test_invalid_position_shows_a_status_and_does_not_raise(explorer):
    """The sliders cannot leave their ranges, but update itself refuses bad input plainly."""
    fig = explorer.widget
    changes = explorer.update(AL, -1e-3, 1.0)
    assert explorer.view is None
    assert "thickness_m" in changes["status"] and "cannot show" in changes["text"]
    assert all(len(s.get("y", [])) == 0 for s in changes["series"].values())  # all hidden
    # The same path from the controls: the figure shows the status, not an exception.
    fig._on_change = lambda values: explorer.update(values["material"], -1e-3,
                                                    values["length"])
    fig.set_value("length", 1.2)
    assert fig.last_error is None
    assert fig.status.startswith("cannot show this beam: thickness_m = -0.001 m")
    assert fig.series["bands"]["y"] == [] and fig.series["hub"]["y"] == []
    assert fig.titles["0"] == "no beam to show"
    fig._on_change = explorer._on_change            # and it recovers
    fig.set_value("length", 1.0)
    assert fig.status == "" and len(fig.series["bands"]["y"]) == 4
    assert explorer.view is not None


def test_block_diagram_draws_the_gain_chain(hughes):
    from beamlab import figures
    from beamlab.plotting import testbed as testbed_figures
    fig, ax = figures.new_figure(figsize=(9, 4))
    testbed_figures.testbed_diagram_plot(hughes, ax)
    texts = " ".join(t.get_text() for t in ax.texts)
    for word in ("12-bit D/A", "potentiometer", "signal conditioner", "1333", "204.8",
                 "3.183", "500 Hz"):
        assert word in texts
    figures.figure_to_png(fig)


# --- self-checks ----------------------------------------------------------------------------

def _solutions(hughes):
    chain = beamlab.gain_chain(hughes)
    from scipy.optimize import brentq
    w50 = brentq(lambda w: mat.hub_frequencies_hz(AL, w, hughes.length)[3] - 50.0, 1e-3, 3e-3,
                 xtol=1e-14)
    return {
        ch01.check_strain_resolution: 1e6 * hughes.gauge_half_depth / abs(chain.curvature_to_ad),
        ch01.check_mass_ratio: (8028 / 2713) * (5041.3 / 4937.3),
        ch01.check_carbon_fibre_mass_ratio: (1600 / 2713) * (5041.3 / (135e9 / 1600) ** 0.5),
        ch01.check_fourth_frequency: beamlab.modes(hughes, 4).freq_hz[4],
        ch01.check_thickness_for_50hz: 1e3 * w50,
    }


def _corner(hughes):
    fc = 1 / (2 * math.pi * hughes.electrical_time_constant_s)
    return fc, math.degrees(math.atan(58.0 / fc))


def test_right_answers_pass_and_placeholders_are_not_done(hughes):
    for check, answer in _solutions(hughes).items():
        assert check(answer).ok is True, check.__name__
        res = check(...)
        assert res.ok is None and "not done yet" in res.message
        assert check(None).ok is None
    fc, lag = _corner(hughes)
    assert ch01.check_corner_frequency(freq_hz=fc, lag_deg=lag).ok is True
    assert ch01.check_corner_frequency().ok is None


def test_the_stated_precision_accepts_the_texts_rounded_values(hughes):
    """Each question states its precision; the value rounded to it passes, one digit fewer is
    'close: give more digits'."""
    fc, lag = _corner(hughes)
    assert ch01.check_corner_frequency(freq_hz=79.6, lag_deg=36).ok is True
    res = ch01.check_corner_frequency(freq_hz=80, lag_deg=36)
    assert res.ok is False and "give more digits" in res.message
    assert ch01.check_strain_resolution(0.352).ok is True
    assert ch01.check_mass_ratio(3.02).ok is True
    assert ch01.check_fourth_frequency(36.99).ok is True
    res = ch01.check_fourth_frequency(37.0)       # what the explorer shows: 3 figures
    assert res.ok is False and "give more digits" in res.message
    assert ch01.check_thickness_for_50hz(2.143).ok is True
    res = ch01.check_thickness_for_50hz(2.14)     # the explorer's slider gets this far
    assert res.ok is False and "give more digits" in res.message


def test_exercise_1_1_checks_the_phase_lag_too(hughes):
    fc, lag = _corner(hughes)
    res = ch01.check_corner_frequency(freq_hz=fc, lag_deg=...)
    assert res.ok is None and "lag_deg" in res.message
    res = ch01.check_corner_frequency(freq_hz=fc, lag_deg=90 - lag)
    assert res.ok is False and "90° minus the lag" in res.message and res.hint
    res = ch01.check_corner_frequency(freq_hz=fc, lag_deg=math.radians(lag))
    assert res.ok is False and "radians" in res.message
    res = ch01.check_corner_frequency(freq_hz=fc, lag_deg=58.0)
    assert res.ok is False and "given in the question" in res.message
    res = ch01.check_corner_frequency(freq_hz=fc,
                                      lag_deg=math.degrees(math.atan(58.0 * 0.002)))
    assert res.ok is False and "500 Hz bandwidth" in res.message


def test_hints_of_the_chapter():
    for label in ("Exercise 1.1", "Exercise 1.5"):
        r = ch01.hint(label)
        assert label in r.summary and r.body == ch01.HINTS[label]
        assert "<details" in r._repr_html_()
    with pytest.raises(KeyError, match="Exercise 1.9"):
        ch01.hint("Exercise 1.9")


def test_the_checks_reproduce_the_thesis_numbers():
    # sec. 1.4.1's published resolutions follow from the same gain chain the checks use.
    p = beamlab.testbed("hughes1992")
    t = published.load("hughes1992_text")
    res_deg = math.degrees(1 / beamlab.gain_chain(p).angle_to_ad)
    assert abs(res_deg - t.value("quantity", "hub_angle_resolution_deg", "value")) <= \
        published.half_unit(t.text("quantity", "hub_angle_resolution_deg", "value"))


def _corner_only(freq_hz):
    return ch01.check_corner_frequency(freq_hz=freq_hz, lag_deg=36)


@pytest.mark.parametrize("check, answer, words", [
    (_corner_only, 500.0, ["rad/s", "500 Hz bandwidth", "2π"]),
    (_corner_only, 40.0, ["too small"]),
    (ch01.check_strain_resolution, 3.5223e-7, ["microstrain", "10⁶"]),
    (ch01.check_strain_resolution, 0.3522 * 1333, ["conditioner", "1333"]),
    (ch01.check_strain_resolution, 1e6 / 2395.3, ["curvature", "d/2"]),
    (ch01.check_strain_resolution, 0.3522 * 0.79375 / 0.8438, ["surface", "eq. 3.30"]),
    (ch01.check_mass_ratio, 8028 / 2713, ["density ratio alone"]),
    (ch01.check_mass_ratio, 1 / 3.0214, ["aluminium over steel"]),
    (ch01.check_carbon_fibre_mass_ratio, 1600 / 2713, ["density ratio alone"]),
    (ch01.check_carbon_fibre_mass_ratio, 5041.3 / 9185.6, ["thickness ratio", "alone"]),
    (ch01.check_carbon_fibre_mass_ratio, 2713 / 1600 * 9185.6 / 5041.3, ["aluminium over"]),
    (ch01.check_carbon_fibre_mass_ratio, 1600 / 2713 * 9185.6 / 5041.3, ["upside down"]),
    (ch01.check_carbon_fibre_mass_ratio, 135.0, ["question"]),
    (ch01.check_fourth_frequency, 36.8735, ["clamped-free limit"]),
    (ch01.check_fourth_frequency, 54.370, ["pinned-free limit"]),
    (ch01.check_fourth_frequency, 35.4, ["measured", "Table 3.1"]),
    (ch01.check_fourth_frequency, 19.0566, ["mode 3", "freq_hz[4]"]),
    (ch01.check_fourth_frequency, 2 * math.pi * 36.9936, ["rad/s"]),
    (ch01.check_fourth_frequency, 50.0, ["given in the question"]),
    (ch01.check_fourth_frequency, "37 Hz", ["one number"]),
    (ch01.check_thickness_for_50hz, 2.15263, ["clamped-free estimate"]),
    (ch01.check_thickness_for_50hz, 1.45991, ["pinned-free estimate"]),
    (ch01.check_thickness_for_50hz, 2.14316e-3, ["metres where millimetres"]),
])
def test_typical_slips_get_specific_messages(check, answer, words):
    res = check(answer)
    assert res.ok is False
    text = res.message
    for word in words:
        assert word in text, (word, text)
    assert res.hint


# --- every control over its whole range -------------------------------------------------------


def test_every_control_over_its_whole_range(hughes):
    """The material explorer: every control at its ends and at random, alone and together."""
    explorer = MaterialExplorer(hughes)
    statuses = drive_every_control(explorer.widget)
    assert not any(statuses)          # every beam in the sliders' ranges can be shown


def test_a_label_never_sits_on_the_50_hz_line(hughes):
    """A diamond's label near the 50 Hz target (or the Nyquist line) is moved off it."""
    explorer = MaterialExplorer(hughes)
    fig = explorer.widget
    up = explorer.update(AL, 1e-3 * ch01.check_thickness_for_50hz.expected().value,
                         hughes.length)["series"]
    assert "50.0 Hz" in up["hub_labels_up"]["text"]       # mode 4 at 50 Hz: label above
    assert "50.0 Hz" not in up["hub_labels"]["text"]
    assert up["hub_labels_up"]["dy"] < 0 < up["hub_labels_down"]["dy"]
    assert fig.series["hub_labels"]["text"][3] == "37.0 Hz"  # thesis beam: nothing moved
