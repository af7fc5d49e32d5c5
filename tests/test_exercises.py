"""Exercise self-checks: verdicts and the friendly messages for common slips."""
from __future__ import annotations

import math

import numpy as np
import pytest

from beamlab.exercises import check_array, check_choice, check_number, not_done

F1 = 2.832153      # an expected answer in Hz (any value will do)


@pytest.mark.parametrize("answer", [Ellipsis, None])
def test_not_done_yet(answer):
    """The placeholder `...` (or None) is 'not done yet' (ok None), not a failure."""
    r = check_number("Ex 1", answer, F1, unit="Hz")
    assert r.ok is None and r.status == "not done yet"
    assert "not done yet" in r.message
    assert not_done(answer)
    assert check_array("Ex 1", answer, [1.0, 2.0]).ok is None
    assert check_choice("Ex 1", answer, "a", options=["a", "b"]).ok is None


def test_right_answer():
    """The expected value, within rtol, is right (and numpy scalars/1-element arrays count)."""
    assert check_number("Ex 1", F1, F1, unit="Hz").ok is True
    assert check_number("Ex 1", F1 * (1 + 5e-4), F1, unit="Hz").ok is True
    assert check_number("Ex 1", np.array([F1]), F1, unit="Hz").ok is True
    assert check_number("Ex 1", np.float32(F1), F1, unit="Hz").ok is True


def test_near_miss_is_wrong_and_says_which_way():
    """Outside the tolerance the answer is wrong; the message says too large/small."""
    r = check_number("Ex 1", F1 * 1.05, F1, unit="Hz")
    assert r.ok is False and "too large" in r.message
    r = check_number("Ex 1", F1 * 0.9, F1, unit="Hz")
    assert r.ok is False and "too small" in r.message


def test_rad_per_s_where_hz_expected():
    """An answer 2π too large when Hz is expected is recognised as rad/s."""
    r = check_number("Ex 1", 2 * math.pi * F1, F1, unit="Hz")
    assert r.ok is False and "rad/s" in r.message


def test_hz_where_rad_per_s_expected():
    """An answer 2π too small when rad/s is expected is recognised as Hz."""
    r = check_number("Ex 1", F1, 2 * math.pi * F1, unit="rad/s")
    assert r.ok is False and "Hz" in r.message


def test_degrees_versus_radians():
    """Degrees where radians are expected, and radians where degrees are, are named."""
    r = check_number("Ex 2", math.degrees(0.3), 0.3, unit="rad")
    assert r.ok is False and "degrees" in r.message
    r = check_number("Ex 2", 0.3, math.degrees(0.3), unit="deg")
    assert r.ok is False and "radians" in r.message


def test_millimetres_versus_metres():
    """Millimetres where metres are expected (and the reverse) are named."""
    r = check_number("Ex 3", 1.68, 1.68e-3, unit="m")
    assert r.ok is False and "millimetres" in r.message
    r = check_number("Ex 3", 1.68e-3, 1.68, unit="mm")
    assert r.ok is False and "metres" in r.message


def test_sign_flip():
    """The negated answer is recognised as a sign slip."""
    r = check_number("Ex 4", -8.775e-3, 8.775e-3, unit="V m")
    assert r.ok is False and "sign" in r.message


@pytest.mark.parametrize("answer, words", [("two point eight", "one number"),
                                           ([1.0, 2.0, 3.0], "3 values"),
                                           ({"f": 2.8}, "one number")])
def test_wrong_type(answer, words):
    """A non-number answer is wrong with a message saying one number is expected."""
    r = check_number("Ex 5", answer, F1, unit="Hz")
    assert r.ok is False and words in r.message


def test_non_finite_answer():
    """NaN or inf is wrong (not a crash, not 'too large')."""
    for bad in (math.nan, math.inf):
        r = check_number("Ex 5", bad, F1, unit="Hz")
        assert r.ok is False and "finite" in r.message


def test_hint_is_shown_only_when_not_right():
    """The hint appears in the text of a wrong answer, not of a right one."""
    assert "Hint: eq. 3.8" in str(check_number("Ex", 1.0, F1, hint="eq. 3.8"))
    assert "Hint" not in str(check_number("Ex", F1, F1, hint="eq. 3.8"))


def test_check_array():
    """Arrays: right within tolerance; shape mismatch named; first wrong element explained."""
    expected = np.array([2.83, 7.42, 19.06])
    assert check_array("Ex 6", expected * (1 + 1e-4), expected).ok is True
    r = check_array("Ex 6", expected[:2], expected)
    assert r.ok is False and "(2,)" in r.message and "(3,)" in r.message
    r = check_array("Ex 6", expected.reshape(3, 1), expected)
    assert r.ok is False and "shape" in r.message
    wrong = expected.copy()
    wrong[1] *= 2 * math.pi
    r = check_array("Ex 6", wrong, expected, unit="Hz")
    assert r.ok is False and "element 1" in r.message and "rad/s" in r.message
    assert check_array("Ex 6", ["a", "b", "c"], expected).ok is False


def test_check_choice():
    """Multiple choice: right, wrong, and not one of the options."""
    opts = ["clamped", "pinned"]
    assert check_choice("Ex 7", "pinned", "pinned", options=opts).ok is True
    assert check_choice("Ex 7", "clamped", "pinned", options=opts).ok is False
    r = check_choice("Ex 7", "free", "pinned", options=opts)
    assert r.ok is False and "not one of" in r.message
