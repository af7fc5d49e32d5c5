"""Exercise machinery: self-checks with specific, friendly messages.

An exercise cell in a chapter notebook looks like::

    first_frequency_hz = ...          # your answer, in Hz
    # BEGIN SOLUTION
    first_frequency_hz = m.freq_hz[1]
    # END SOLUTION
    ch02.check_first_frequency(first_frequency_hz)

The student edition (:mod:`beamlab.student`) deletes the lines from ``# BEGIN SOLUTION`` to
``# END SOLUTION``, so the answer stays ``...`` and the check reports "not done yet" instead
of failing. Every check computes its expected value from the parameters; none is typed in.
Chapter checks live in ``beamlab.exercises.chNN``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CheckResult", "check_number", "check_array", "check_choice", "not_done", "pending",
           "near"]


@dataclass(frozen=True)
class CheckResult:
    """The verdict of a self-check: ``ok`` is True, False, or None for "not done yet"."""

    exercise: str
    ok: bool | None
    message: str
    hint: str = ""

    @property
    def status(self) -> str:
        return {True: "correct", False: "not yet right", None: "not done yet"}[self.ok]

    def __str__(self) -> str:
        mark = {True: "✔", False: "✘", None: "…"}[self.ok]
        text = f"{mark} {self.exercise}: {self.message}"
        return text + (f"\n  Hint: {self.hint}" if self.hint and self.ok is not True else "")

    __repr__ = __str__

    def _repr_html_(self) -> str:
        colour = {True: "#1b7f3b", False: "#b3261e", None: "#6b6b6b"}[self.ok]
        hint = (f"<br><i>Hint:</i> {self.hint}" if self.hint and self.ok is not True else "")
        return (f'<div style="border-left:4px solid {colour};padding:4px 8px;margin:4px 0">'
                f'<b style="color:{colour}">{self.exercise}: {self.status}</b><br>'
                f"{self.message}{hint}</div>")


def not_done(answer) -> bool:
    """True for an answer the student has not filled in (``...`` or ``None``).

    Parameters
    ----------
    answer : object
        The student's answer.

    Returns
    -------
    bool
        Whether it is ``...`` or ``None``.
    """
    return answer is Ellipsis or answer is None


def pending(exercise: str, hint: str = "") -> CheckResult:
    """The "not done yet" verdict for an answer still ``...``.

    Parameters
    ----------
    exercise : str
        The exercise's label, e.g. ``"Exercise 2.1"``.
    hint : str
        A hint shown with the verdict.

    Returns
    -------
    CheckResult
        ``ok`` None.
    """
    return CheckResult(exercise, None, "not done yet: replace the `...` with your answer.", hint)


def near(answer, value: float, *, rtol: float = 1e-4) -> bool:
    """True if ``answer`` is a number within ``rtol`` of ``value`` (False for non-numbers);
    for recognising a specific wrong answer in a check.

    Parameters
    ----------
    answer : object
        The student's answer.
    value : float
        The wrong value to recognise (in the answer's unit).
    rtol : float
        Accepted relative deviation.

    Returns
    -------
    bool
        Whether ``answer`` is a number within ``rtol`` of ``value``.
    """
    if isinstance(answer, (str, bytes, bool)) or not_done(answer):
        return False
    try:
        return abs(float(answer) - value) <= rtol * abs(value)
    except (TypeError, ValueError):
        return False


# Factors a wrong answer is often off by, with what they usually mean.
def _slips(unit: str) -> list[tuple[float, str]]:
    slips = [(-1.0, "the sign is flipped")]
    if unit == "Hz":
        slips.append((2 * math.pi, "looks like rad/s where Hz was expected (divide by 2π)"))
    if unit == "rad/s":
        slips.append((1 / (2 * math.pi), "looks like Hz where rad/s was expected (multiply by 2π)"))
    if unit in ("rad", "rad/s"):
        slips.append((180 / math.pi, "looks like degrees where radians were expected"))
    if unit in ("deg", "°"):
        slips.append((math.pi / 180, "looks like radians where degrees were expected"))
    if unit == "m":
        slips += [(1e3, "looks like millimetres where metres were expected"),
                  (1e2, "looks like centimetres where metres were expected")]
    if unit == "mm":
        slips.append((1e-3, "looks like metres where millimetres were expected"))
    slips += [(2.0, "it is twice the expected value"), (0.5, "it is half the expected value")]
    return slips


def check_number(exercise: str, answer, expected: float, *, unit: str = "", rtol: float = 1e-3,
                 atol: float = 0.0, hint: str = "", mistakes=()) -> CheckResult:
    """Compare a numeric answer with the expected value and explain a near miss.

    Parameters
    ----------
    exercise : str
        The exercise's label, e.g. ``"Exercise 2.1"``.
    answer : object
        The student's answer; ``...`` or ``None`` means not done yet.
    expected : float
        The value computed from the parameters.
    unit : str
        The expected unit ("Hz", "rad/s", "m", "mm", "deg", "rad", …), used to recognise slips.
    rtol, atol : float
        Accepted relative and absolute deviation.
    mistakes : sequence of (value, message) or (value, message, rtol)
        Specific wrong answers this exercise invites (the printed value where the chapter
        shows it is wrong, the uncorrected fit, …), each recognised within its ``rtol``
        (default: the check's) and explained by its message before the generic slips.
    hint : str
        Shown with a verdict that is not "correct".

    Returns
    -------
    CheckResult
        Correct, not done yet, or not yet right with what the answer looks like (a listed
        mistake, a unit slip such as Hz for rad/s, a flipped sign, too large or too small).
    """
    if not_done(answer):
        return pending(exercise, hint)
    u = f" {unit}" if unit else ""
    if isinstance(answer, (str, bytes, bool)):
        return CheckResult(exercise, False, f"the answer should be one number, not "
                           f"{type(answer).__name__} {answer!r}.", hint)
    try:
        value = float(np.asarray(answer, dtype=float).squeeze())
    except (TypeError, ValueError):
        size = np.size(answer) if not isinstance(answer, str) else 1
        what = "one number" + (f", not {size} values" if size > 1 else
                               f", not {type(answer).__name__} {answer!r}")
        return CheckResult(exercise, False, f"the answer should be {what}.", hint)
    if not math.isfinite(value):
        return CheckResult(exercise, False, f"the answer is {value}, not a finite number.", hint)
    tol = max(atol, rtol * abs(expected))
    if abs(value - expected) <= tol:
        return CheckResult(exercise, True, f"{value:.6g}{u} is right (expected {expected:.6g}{u}).")
    for wrong, meaning, *tol in mistakes:
        if near(value, wrong, rtol=tol[0] if tol else rtol):
            return CheckResult(exercise, False, f"{value:.6g}{u}: {meaning}", hint)
    if expected != 0:
        for factor, meaning in _slips(unit):
            if abs(value - factor * expected) <= max(atol, rtol * abs(factor * expected)):
                return CheckResult(exercise, False, f"{value:.6g}{u}: {meaning}.", hint)
    rel = f" ({(value - expected) / expected:+.1%})" if expected else ""
    direction = "too large" if value > expected else "too small"
    return CheckResult(exercise, False, f"{value:.6g}{u} is {direction}{rel}.", hint)


def check_array(exercise: str, answer, expected, *, unit: str = "", rtol: float = 1e-3,
                atol: float = 0.0, hint: str = "") -> CheckResult:
    """Compare an array answer element by element (shape first, then the first mismatch).

    Parameters
    ----------
    exercise : str
        The exercise's label.
    answer : object
        The student's answer (array_like); ``...`` or ``None`` means not done yet.
    expected : array_like
        The values computed from the parameters.
    unit : str
        The expected unit, used to recognise slips in the first wrong element.
    rtol, atol : float
        Accepted relative and absolute deviation per element.
    hint : str
        Shown with a verdict that is not "correct".

    Returns
    -------
    CheckResult
        Correct, not done yet, or what is wrong (the shape, or the first wrong element
        explained as :func:`check_number` would).
    """
    if not_done(answer):
        return pending(exercise, hint)
    expected = np.asarray(expected, dtype=float)
    try:
        value = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        return CheckResult(exercise, False, "the answer should be an array of numbers.", hint)
    if value.shape != expected.shape:
        return CheckResult(exercise, False, f"the answer has shape {value.shape}, expected "
                           f"{expected.shape}.", hint)
    close = np.isclose(value, expected, rtol=rtol, atol=atol)
    if close.all():
        return CheckResult(exercise, True, f"all {value.size} values are right.")
    i = int(np.argmin(close.ravel()))
    sub = check_number(exercise, value.ravel()[i], float(expected.ravel()[i]), unit=unit,
                       rtol=rtol, atol=atol)
    return CheckResult(exercise, False, f"element {i}: {sub.message}", hint)


def check_choice(exercise: str, answer, expected, *, options, hint: str = "") -> CheckResult:
    """Check a multiple-choice answer given as one of ``options``.

    Parameters
    ----------
    exercise : str
        The exercise's label.
    answer : object
        The student's choice; ``...`` or ``None`` means not done yet.
    expected : object
        The right option.
    options : collection
        Every allowed option.
    hint : str
        Shown with a verdict that is not "correct".

    Returns
    -------
    CheckResult
        Correct, not done yet, not one of the options, or not it.
    """
    if not_done(answer):
        return pending(exercise, hint)
    if answer not in options:
        return CheckResult(exercise, False, f"{answer!r} is not one of {list(options)}.", hint)
    if answer == expected:
        return CheckResult(exercise, True, f"{answer!r} is right.")
    return CheckResult(exercise, False, f"{answer!r} is not it.", hint)
