"""The one set of rules every numeric self-check follows: precision, near misses, unit slips.

A question states the precision it asks for ("to 3 significant figures", "to 1 decimal
place"); :class:`Expected` carries that precision with the computed value, and
:func:`judge_number` applies the rules in this order:

1. a number copied from the question (``Expected.given``) is never accepted;
2. an answer within half a unit of the last digit asked for is right (so the text's own
   rounded value passes), angles compared modulo 360° (2π rad);
3. a specific wrong answer the exercise invites (``Expected.mistakes``) is named;
4. a unit slip is named: Hz ↔ rad/s, deg ↔ rad, m ↔ mm ↔ cm, s ↔ ms, dB ↔ ratio,
   percent ↔ fraction, µε ↔ strain, a factor 1000, the log10 of the value, a flipped sign,
   twice or half the value (:func:`slips`);
5. an answer that is the expected value rounded to fewer digits than asked is "close: give
   more digits"; one within 2 % is close but not right to the precision asked;
6. otherwise the answer is too large or too small, with the signed relative deviation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

__all__ = ["Expected", "Slip", "slips", "tolerance", "precision_text", "answer_value",
           "judge_number", "NEAR_MISS_RTOL"]

#: Relative deviation below which a wrong answer is called close.
NEAR_MISS_RTOL = 0.02

_TWO_PI = 2 * math.pi


@dataclass(frozen=True)
class Expected:
    """What an exercise expects: the computed value with its unit and the precision asked.

    Parameters
    ----------
    value : float or str or array_like
        The value computed from the parameters (a string for text and choice answers).
    unit : str
        The answer's unit: ``"Hz"``, ``"rad/s"``, ``"deg"``, ``"rad"``, ``"m"``, ``"mm"``,
        ``"cm"``, ``"s"``, ``"ms"``, ``"dB"``, ``"%"``, ``"µε"``, ``"AD"``, ``""`` for a
        dimensionless number (``"1"`` is the same), ``"count"`` for a whole number.
    sig_figs : int, optional
        Significant figures the question asks for.
    decimals : int, optional
        Decimal places the question asks for (instead of ``sig_figs``).
    atol : float
        An absolute tolerance added to the precision's (e.g. for a value read off a plot).
    rtol : float, optional
        A relative tolerance instead of a stated precision, for answers a student reads off a
        figure (the question then says "within 2 %").
    mistakes : tuple of (value, message) or (value, message, rtol)
        Specific wrong answers the exercise invites, explained by their message.
    given : tuple of float
        Numbers printed in the question; an answer equal to one is never accepted.
    options : tuple
        The allowed answers of a choice (``kind="choice"``).
    kind : str
        ``"number"``, ``"count"``, ``"choice"``, ``"text"``, ``"array"`` or ``"design"`` (a
        check whose answer is an object, e.g. a set of weights; ``value`` is then an example
        of a right answer).

    Raises
    ------
    ValueError
        If both ``sig_figs`` and ``decimals`` are given, or either is not a positive integer.
    """

    value: Any
    unit: str = ""
    sig_figs: int | None = None
    decimals: int | None = None
    atol: float = 0.0
    rtol: float | None = None
    mistakes: tuple = ()
    given: tuple = ()
    options: tuple = ()
    kind: str = "number"

    def __post_init__(self):
        if self.sig_figs is not None and self.decimals is not None:
            raise ValueError("give sig_figs or decimals, not both")
        if self.sig_figs is not None and (isinstance(self.sig_figs, bool)
                                          or int(self.sig_figs) != self.sig_figs
                                          or self.sig_figs < 1):
            raise ValueError(f"sig_figs must be a positive whole number, got {self.sig_figs!r}")
        if self.decimals is not None and (isinstance(self.decimals, bool)
                                          or int(self.decimals) != self.decimals
                                          or self.decimals < 0):
            raise ValueError(f"decimals must be a whole number ≥ 0, got {self.decimals!r}")
        if self.kind not in ("number", "count", "choice", "text", "array", "design"):
            raise ValueError(f"kind must be number, count, choice, text, array or design, "
                             f"got {self.kind!r}")
        object.__setattr__(self, "mistakes", tuple(self.mistakes))
        object.__setattr__(self, "given", tuple(float(g) for g in self.given))
        object.__setattr__(self, "options", tuple(self.options))


@dataclass(frozen=True)
class Slip:
    """A common slip: the wrong answer it produces from the right one, and what it means.

    Parameters
    ----------
    wrong : callable
        ``wrong(expected) -> float``: the answer the slip gives.
    meaning : str
        What the slip is, said to the student.
    """

    wrong: Callable[[float], float] = field(repr=False)
    meaning: str


def _factor(f: float) -> Callable[[float], float]:
    return lambda v: f * v


_UNIT_SLIPS: dict[str, list[Slip]] = {
    "Hz": [Slip(_factor(_TWO_PI), "looks like rad/s where Hz was expected (divide by 2π)"),
           Slip(_factor(1 / _TWO_PI), "looks like it was divided by 2π once too often")],
    "rad/s": [Slip(_factor(1 / _TWO_PI), "looks like Hz where rad/s was expected "
                                         "(multiply by 2π)"),
              Slip(_factor(180 / math.pi), "looks like deg/s where rad/s was expected")],
    "rad": [Slip(_factor(180 / math.pi), "looks like degrees where radians were expected")],
    "deg": [Slip(_factor(math.pi / 180), "looks like radians where degrees were expected")],
    "m": [Slip(_factor(1e3), "looks like millimetres where metres were expected"),
          Slip(_factor(1e2), "looks like centimetres where metres were expected")],
    "cm": [Slip(_factor(1e-2), "looks like metres where centimetres were expected"),
           Slip(_factor(10.0), "looks like millimetres where centimetres were expected")],
    "mm": [Slip(_factor(1e-3), "looks like metres where millimetres were expected"),
           Slip(_factor(0.1), "looks like centimetres where millimetres were expected")],
    "s": [Slip(_factor(1e3), "looks like milliseconds where seconds were expected")],
    "ms": [Slip(_factor(1e-3), "looks like seconds where milliseconds were expected")],
    "dB": [Slip(lambda v: 10 ** (v / 20), "looks like the ratio where decibels were expected "
                                          "(20·log10 of it)"),
           Slip(lambda v: v / 2, "looks like 10·log10 where 20·log10 (an amplitude ratio) "
                                 "was expected")],
    "%": [Slip(_factor(1e-2), "looks like a fraction where a percentage was expected "
                              "(multiply by 100)")],
    "": [Slip(_factor(1e2), "looks like a percentage where a fraction was expected "
                            "(divide by 100)"),
         Slip(lambda v: 20 * math.log10(v) if v > 0 else math.nan,
              "looks like decibels where the plain ratio was expected")],
    "µε": [Slip(_factor(1e-6), "looks like strain where microstrain was expected "
                               "(multiply by 10⁶)")],
}
_UNIT_SLIPS["1"] = _UNIT_SLIPS[""]
_UNIT_SLIPS["°"] = _UNIT_SLIPS["deg"]

_GENERIC_SLIPS = [
    Slip(lambda v: -v, "the sign is flipped"),
    Slip(lambda v: math.log10(v) if v > 0 else math.nan,
         "looks like the log10 of the value, not the value"),
    Slip(_factor(2.0), "it is twice the expected value"),
    Slip(_factor(0.5), "it is half the expected value"),
]
_THOUSAND = [Slip(_factor(1e3), "it is a factor 1000 too large (a unit prefix?)"),
             Slip(_factor(1e-3), "it is a factor 1000 too small (a unit prefix?)")]


def slips(unit: str) -> list[Slip]:
    """The common slips for an answer in ``unit``, the unit's own first.

    Parameters
    ----------
    unit : str
        The expected unit (see :class:`Expected`).

    Returns
    -------
    list of Slip
        The unit's conversions (Hz ↔ rad/s, deg ↔ rad, m ↔ mm ↔ cm, s ↔ ms, dB ↔ ratio,
        percent ↔ fraction, µε ↔ strain), a factor 1000 where the unit has no prefix slip of
        its own, then the log10 of the value, a flipped sign, twice and half.
    """
    own = list(_UNIT_SLIPS.get(unit, []))
    covers_thousand = unit in ("m", "mm", "s", "ms")
    return own + ([] if covers_thousand else list(_THOUSAND)) + list(_GENERIC_SLIPS)


def _period(unit: str) -> float | None:
    return 360.0 if unit in ("deg", "°") else _TWO_PI if unit == "rad" else None


def _difference(value: float, expected: float, unit: str) -> float:
    d = value - expected
    period = _period(unit)
    if period is not None:
        d = (d + period / 2) % period - period / 2
    return d


def _half_ulp(expected: float, sig_figs: int) -> float:
    if expected == 0:
        return 0.5 * 10.0 ** (-sig_figs)
    exponent = math.floor(math.log10(abs(expected)))
    return 0.5 * 10.0 ** (exponent - sig_figs + 1)


def tolerance(spec: Expected) -> float:
    """The accepted absolute deviation of a numeric answer.

    Parameters
    ----------
    spec : Expected
        The expected value with its precision.

    Returns
    -------
    float
        Half a unit of the last digit asked for (plus ``atol``), or ``rtol`` times the value,
        or, with no precision stated, 10⁻³ of the value (plus ``atol``).
    """
    value = float(spec.value)
    slack = 1 + 1e-9
    if spec.sig_figs is not None:
        return _half_ulp(value, spec.sig_figs) * slack + spec.atol
    if spec.decimals is not None:
        return 0.5 * 10.0 ** (-spec.decimals) * slack + spec.atol
    rtol = 1e-3 if spec.rtol is None else spec.rtol
    return max(spec.atol, rtol * abs(value))


def precision_text(spec: Expected) -> str:
    """How the precision asked for reads in a message, e.g. "to 3 significant figures".

    Parameters
    ----------
    spec : Expected
        The expected value with its precision.

    Returns
    -------
    str
        The phrase, or ``""`` when the check uses a relative tolerance.
    """
    if spec.sig_figs is not None:
        s = spec.sig_figs
        return f"to {s} significant figure{'s' if s != 1 else ''}"
    if spec.decimals is not None:
        d = spec.decimals
        return f"to {d} decimal place{'s' if d != 1 else ''}"
    unit = "" if spec.unit in ("", "1", "count") else f" {spec.unit}"
    if spec.rtol is not None and spec.rtol > 0:
        return f"within {spec.rtol * 100:.2g} %"
    if spec.atol > 0:
        return f"within ±{spec.atol:.3g}{unit}"
    return ""


def answer_value(answer) -> tuple[float | None, str]:
    """The answer as one finite float, or why it is not one.

    Parameters
    ----------
    answer : object
        The student's answer (not ``...``).

    Returns
    -------
    value : float or None
        The number, or None if the answer is not one finite number.
    problem : str
        What is wrong with it ("" when ``value`` is a number).
    """
    if isinstance(answer, (str, bytes, bool)):
        return None, f"the answer should be one number, not {type(answer).__name__} {answer!r}."
    try:
        value = float(np.asarray(answer, dtype=float).squeeze())
    except (TypeError, ValueError):
        size = np.size(answer)
        what = (f"one number, not {size} values" if size > 1 else
                f"one number, not {type(answer).__name__} {answer!r}")
        return None, f"the answer should be {what}."
    if not math.isfinite(value):
        return None, f"the answer is {value}, not a finite number."
    return value, ""


def _digits(value: float) -> int:
    """Significant digits in how the number was typed (its shortest repr): 2.1 → 2."""
    text = repr(abs(float(value))).lower()
    mantissa = text.split("e")[0].replace(".", "").lstrip("0").rstrip("0")
    return max(1, len(mantissa))


def _decimal_places(value: float) -> int:
    text = repr(float(value))
    if "e" in text or "." not in text:
        return 0
    return len(text.split(".")[1].rstrip("0"))


def _fmt(value: float) -> str:
    return f"{value:.6g}"


def _close(a: float, b: float, tol: float) -> bool:
    return math.isfinite(b) and abs(a - b) <= tol


def judge_number(answer: float, spec: Expected) -> tuple[bool, str]:
    """Apply the rules of this module to one numeric answer.

    Parameters
    ----------
    answer : float
        The student's answer, already a finite number (see :func:`answer_value`).
    spec : Expected
        What is expected.

    Returns
    -------
    ok : bool
        Whether the answer is right.
    message : str
        What the answer is (right; a number from the question; a named mistake; a unit slip;
        close: give more digits; too large or too small by a signed percentage).
    """
    expected = float(spec.value)
    unit = "" if spec.unit in ("1", "count") else spec.unit
    u = f" {unit}" if unit else ""
    asked = precision_text(spec)
    tol = tolerance(spec)
    shown = _fmt(answer) + u
    for g in spec.given:
        if abs(answer - g) <= 1e-9 * max(1.0, abs(g)):
            return False, (f"{shown} is a number given in the question, not the answer to it.")
    if abs(_difference(answer, expected, spec.unit)) <= tol:
        return True, f"{shown} is right" + (f" ({asked})." if asked else ".")
    rel_tol = tol / abs(expected) if expected else 0.0
    for wrong, meaning, *own in spec.mistakes:
        w = float(wrong)
        wtol = (own[0] * abs(w)) if own else max(rel_tol * abs(w), spec.atol)
        if _close(answer, w, wtol):
            return False, f"{shown}: {meaning}"
    if expected != 0:
        for slip in slips(spec.unit):
            try:
                w = float(slip.wrong(expected))
            except (ValueError, OverflowError, ZeroDivisionError):
                continue
            if _close(answer, w, max(rel_tol * abs(w), spec.atol)):
                return False, f"{shown}: {slip.meaning}."
    given_digits = _digits(answer)
    if spec.sig_figs is not None and given_digits < spec.sig_figs:
        if abs(_difference(answer, expected, spec.unit)) <= \
                _half_ulp(expected, given_digits) * (1 + 1e-9):
            return False, f"{shown} is close: give more digits ({asked})."
    if spec.decimals is not None:
        places = _decimal_places(answer)
        if places < spec.decimals and abs(_difference(answer, expected, spec.unit)) <= \
                0.5 * 10.0 ** (-places) * (1 + 1e-9):
            return False, f"{shown} is close: give more digits ({asked})."
    diff = _difference(answer, expected, spec.unit)
    if expected == 0:
        return False, f"{shown} is {'too large' if diff > 0 else 'too small'}."
    rel = diff / abs(expected)
    pct = f"{rel * 100:+.2g} %"
    if abs(rel) <= NEAR_MISS_RTOL:
        return False, (f"{shown} is close but not right {asked or 'to the precision asked'}"
                       f" ({pct}): check the last digits.")
    return False, f"{shown} is {'too large' if diff > 0 else 'too small'} ({pct})."
