"""The rules every numeric self-check follows (beamlab.exercises.rules), against hand-worked
cases: the precision asked, near misses, unit slips, angles modulo 360°, text answers."""
from __future__ import annotations

import math

import pytest

from beamlab.exercises import (Expected, check_choice, check_number, check_text, judge,
                               judge_parts, slips, tolerance)

F = 2.054_913     # any value will do


def test_stated_precision_accepts_the_rounded_value():
    """To 3 significant figures, the text's own rounding (2.05) and more digits pass."""
    for answer in (2.05, 2.055, 2.0549, F):
        assert check_number("Ex", answer, F, unit="Hz", sig_figs=3).ok is True, answer
    assert check_number("Ex", 2.06, F, unit="Hz", sig_figs=3).ok is False


def test_tolerance_is_half_a_unit_of_the_last_digit():
    """3 significant figures of 2.05… is ±0.005; 2 decimals of 123.4 is ±0.005."""
    assert tolerance(Expected(F, sig_figs=3)) == pytest.approx(0.005, rel=1e-6)
    assert tolerance(Expected(123.4, decimals=2)) == pytest.approx(0.005, rel=1e-6)
    assert tolerance(Expected(0.000123, sig_figs=2)) == pytest.approx(5e-6, rel=1e-6)


def test_too_few_digits_is_close():
    """2.1 for 2.0549 to 3 figures: "close: give more digits", never "too small (-0.0 %)"."""
    r = check_number("Ex", 2.1, F, unit="Hz", sig_figs=3)
    assert r.ok is False and "close: give more digits" in r.message
    assert "to 3 significant figures" in r.message
    r = check_number("Ex", 2.0, 1.996, sig_figs=4)
    assert r.ok is False and "give more digits" in r.message and "-0.0" not in r.message


def test_near_miss_with_enough_digits_says_how_far_with_its_sign():
    r = check_number("Ex", 2.07, F, unit="Hz", sig_figs=3)
    assert r.ok is False and "close but not right" in r.message and "+0.73 %" in r.message
    r = check_number("Ex", 2.04, F, unit="Hz", sig_figs=3)
    assert "-0.73 %" in r.message


def test_far_miss_says_which_way_with_signed_percent():
    r = check_number("Ex", 3.0, F, unit="Hz", sig_figs=3)
    assert r.ok is False and "too large" in r.message and "+46 %" in r.message
    r = check_number("Ex", 1.0, F, unit="Hz", sig_figs=3)
    assert "too small" in r.message and "-51 %" in r.message


def test_a_number_from_the_question_is_never_accepted():
    """Ex 4.4 used to accept 58.0, a number printed in the question."""
    r = check_number("Ex", 58.0, 58.2, rtol=1e-2, given=(58.0,))
    assert r.ok is False and "given in the question" in r.message
    assert check_number("Ex", 58.2, 58.2, rtol=1e-2, given=(58.0,)).ok is True


@pytest.mark.parametrize("unit, factor, word", [
    ("Hz", 2 * math.pi, "rad/s"), ("rad/s", 1 / (2 * math.pi), "Hz"),
    ("deg", math.pi / 180, "radians"), ("rad", 180 / math.pi, "degrees"),
    ("m", 1e3, "millimetres"), ("m", 1e2, "centimetres"), ("mm", 1e-3, "metres"),
    ("mm", 0.1, "centimetres"), ("cm", 1e-2, "metres"), ("cm", 10, "millimetres"),
    ("s", 1e3, "milliseconds"), ("ms", 1e-3, "seconds"), ("%", 1e-2, "fraction"),
    ("", 1e2, "percentage"), ("µε", 1e-6, "strain"), ("deg", 1e3, "1000"),
    ("", 1e3, "1000"), ("Hz", -1, "sign")])
def test_unit_slips_are_named(unit, factor, word):
    r = check_number("Ex", F * factor, F, unit=unit, sig_figs=3)
    assert r.ok is False and word in r.message, r.message


def test_decibel_slips():
    db = 20 * math.log10(F)
    assert "ratio" in check_number("Ex", F, db, unit="dB", sig_figs=3).message
    assert "10·log10" in check_number("Ex", db / 2, db, unit="dB", sig_figs=3).message
    assert "decibels" in check_number("Ex", db, F, unit="", sig_figs=3).message


def test_log10_slip():
    r = check_number("Ex", math.log10(123.4), 123.4, unit="Hz", sig_figs=3)
    assert r.ok is False and "log10" in r.message


@pytest.mark.parametrize("answer", [45.0 + 360, 45.0 - 360, 45.0 + 720])
def test_angles_compare_modulo_360(answer):
    assert check_number("Ex", answer, 45.0, unit="deg", sig_figs=3).ok is True
    assert check_number("Ex", math.radians(answer), math.radians(45.0), unit="rad",
                        sig_figs=3).ok is True


def test_angle_near_the_wrap():
    assert check_number("Ex", -179.9, 179.95, unit="deg", decimals=0).ok is True


def test_text_answers_ignore_case_and_spaces():
    assert check_text("Ex", "  Pole   Placement ", "pole placement").ok is True
    assert check_text("Ex", "LQE", "pole placement").ok is False
    assert check_choice("Ex", " Aluminium_6061", "aluminium_6061",
                        options=["aluminium_6061", "steel"]).ok is True
    r = check_choice("Ex", "copper", "aluminium_6061", options=["aluminium_6061", "steel"])
    assert r.ok is False and "not one of" in r.message


def test_parts_are_each_checked():
    specs = {"corner frequency": Expected(F, unit="Hz", sig_figs=3),
             "phase lag": Expected(45.0, unit="deg", sig_figs=2)}
    assert judge_parts("Ex", {"corner frequency": 2.05, "phase lag": 45}, specs).ok is True
    r = judge_parts("Ex", {"corner frequency": 2.05, "phase lag": math.radians(45)}, specs)
    assert r.ok is False and "phase lag" in r.message and "radians" in r.message
    assert judge_parts("Ex", {"corner frequency": 2.05, "phase lag": ...}, specs).ok is None


def test_count_answers_are_whole_numbers():
    spec = Expected(3, unit="count", kind="count")
    assert judge("Ex", 3, spec).ok is True
    assert "whole number" in judge("Ex", 3.5, spec).message


def test_every_unit_has_its_slips_before_the_generic_ones():
    assert "rad/s" in slips("Hz")[0].meaning
    assert slips("Hz")[-1].meaning.startswith("it is half")


def test_precision_must_be_stated_sensibly():
    with pytest.raises(ValueError, match="sig_figs"):
        Expected(1.0, sig_figs=0)
    with pytest.raises(ValueError, match="not both"):
        Expected(1.0, sig_figs=2, decimals=1)
