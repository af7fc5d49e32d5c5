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

import importlib
import pkgutil
from dataclasses import dataclass
from collections.abc import Mapping
from typing import Callable

import numpy as np

from .rules import Expected, answer_value, judge_number, precision_text, slips, tolerance

__all__ = ["CheckResult", "Expected", "Hints", "Registered", "Reveal", "check_number", "check_array",
           "check_choice", "check_text", "judge", "judge_parts", "not_done", "pending", "near",
           "exercise", "registered", "hint", "model_answer", "precision_text", "slips",
           "tolerance"]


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


def check_number(exercise: str, answer, expected: float, *, unit: str = "",
                 sig_figs: int | None = None, decimals: int | None = None,
                 rtol: float | None = None, atol: float = 0.0, hint: str = "", mistakes=(),
                 given=()) -> CheckResult:
    """Compare a numeric answer with the expected value and explain a miss (see
    :mod:`beamlab.exercises.rules` for the rules, in order).

    Parameters
    ----------
    exercise : str
        The exercise's label, e.g. ``"Exercise 2.1"``.
    answer : object
        The student's answer; ``...`` or ``None`` means not done yet.
    expected : float
        The value computed from the parameters.
    unit : str
        The expected unit ("Hz", "rad/s", "m", "mm", "cm", "deg", "rad", "s", "ms", "dB",
        "%", "µε", "" …), used to recognise slips and to compare angles modulo 360°.
    sig_figs, decimals : int, optional
        The precision the question states; an answer within half a unit of its last digit
        is right.
    rtol, atol : float
        A relative tolerance instead of a stated precision (for a value read off a figure),
        and an absolute one added to either.
    mistakes : sequence of (value, message) or (value, message, rtol)
        Specific wrong answers this exercise invites (the printed value where the chapter
        shows it is wrong, the uncorrected fit, …), explained by their message before the
        generic slips.
    given : sequence of float
        Numbers printed in the question, never accepted as the answer.
    hint : str
        Shown with a verdict that is not "correct".

    Returns
    -------
    CheckResult
        Correct, not done yet, or not yet right with what the answer looks like.
    """
    return judge(exercise, answer, Expected(expected, unit=unit, sig_figs=sig_figs,
                                            decimals=decimals, rtol=rtol, atol=atol,
                                            mistakes=tuple(mistakes), given=tuple(given)),
                 hint=hint)


def judge(exercise: str, answer, spec: Expected, *, hint: str = "") -> CheckResult:
    """The verdict on one answer against what is expected, by the kind of answer.

    Parameters
    ----------
    exercise : str
        The exercise's label.
    answer : object
        The student's answer; ``...`` or ``None`` means not done yet.
    spec : Expected
        What is expected (a number, a whole number, a choice or a text).
    hint : str
        Shown with a verdict that is not "correct".

    Returns
    -------
    CheckResult
        The verdict and its message.

    Raises
    ------
    ValueError
        For ``spec.kind`` "array" or "design", which have checks of their own.
    """
    if not_done(answer):
        return pending(exercise, hint)
    if spec.kind in ("choice", "text"):
        return _judge_text(exercise, answer, spec, hint)
    if spec.kind not in ("number", "count"):
        raise ValueError(f"judge() takes number, count, choice or text answers, not "
                         f"{spec.kind!r}")
    value, problem = answer_value(answer)
    if value is None:
        return CheckResult(exercise, False, problem, hint)
    if spec.kind == "count" and value != int(value):
        return CheckResult(exercise, False, f"{value:g} is not a whole number.", hint)
    ok, message = judge_number(value, spec)
    return CheckResult(exercise, ok, message, "" if ok else hint)


def _normal(text) -> str:
    return " ".join(str(text).split()).casefold()


def _judge_text(exercise, answer, spec, hint):
    if not isinstance(answer, str):
        return CheckResult(exercise, False, f"the answer should be text, not "
                           f"{type(answer).__name__} {answer!r}.", hint)
    given = _normal(answer)
    options = [o for o in spec.options] or [spec.value]
    match = [o for o in options if _normal(o) == given]
    if not match:
        if spec.kind == "choice":
            return CheckResult(exercise, False, f"{answer!r} is not one of {list(options)}.",
                               hint)
        for wrong, meaning, *_ in spec.mistakes:
            if _normal(wrong) == given:
                return CheckResult(exercise, False, f"{answer!r}: {meaning}", hint)
        return CheckResult(exercise, False, f"{answer!r} is not it.", hint)
    if _normal(match[0]) == _normal(spec.value):
        return CheckResult(exercise, True, f"{match[0]!r} is right.")
    for wrong, meaning, *_ in spec.mistakes:
        if _normal(wrong) == given:
            return CheckResult(exercise, False, f"{match[0]!r}: {meaning}", hint)
    return CheckResult(exercise, False, f"{match[0]!r} is not it.", hint)


def judge_parts(exercise: str, answers, specs, *, hint: str = "") -> CheckResult:
    """The verdict on an exercise with several answers (e.g. a frequency and a phase).

    Parameters
    ----------
    exercise : str
        The exercise's label.
    answers : mapping
        Part name → the student's answer.
    specs : mapping
        Part name → :class:`Expected`, in the order the question asks.
    hint : str
        Shown with a verdict that is not "correct".

    Returns
    -------
    CheckResult
        Correct when every part is; not done yet while a part is ``...`` and none is wrong;
        otherwise not yet right, with each part's message.
    """
    results = {name: judge(exercise, answers[name], spec) for name, spec in specs.items()}
    oks = [r.ok for r in results.values()]
    text = "; ".join(f"{name}: {r.message.rstrip('.')}" for name, r in results.items()) + "."
    if all(ok is True for ok in oks):
        return CheckResult(exercise, True, text)
    if any(ok is False for ok in oks):
        return CheckResult(exercise, False, text, hint)
    return CheckResult(exercise, None, text, hint)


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


def check_choice(exercise: str, answer, expected, *, options, hint: str = "",
                 mistakes=()) -> CheckResult:
    """Check a multiple-choice answer given as one of ``options`` (text compared ignoring
    case and surrounding spaces).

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
    mistakes : sequence of (option, message)
        Wrong options worth explaining.

    Returns
    -------
    CheckResult
        Correct, not done yet, not one of the options, or not it.
    """
    if not_done(answer):
        return pending(exercise, hint)
    if all(isinstance(o, str) for o in options):
        return _judge_text(exercise, answer, Expected(expected, options=tuple(options),
                                                      kind="choice", mistakes=tuple(mistakes)),
                           hint)
    if answer not in options:
        return CheckResult(exercise, False, f"{answer!r} is not one of {list(options)}.", hint)
    if answer == expected:
        return CheckResult(exercise, True, f"{answer!r} is right.")
    for wrong, meaning, *_ in mistakes:
        if answer == wrong:
            return CheckResult(exercise, False, f"{answer!r}: {meaning}", hint)
    return CheckResult(exercise, False, f"{answer!r} is not it.", hint)


def check_text(exercise: str, answer, expected: str, *, accept=(), hint: str = "",
               mistakes=()) -> CheckResult:
    """Check a short text answer, ignoring case and surrounding (and repeated) spaces.

    Parameters
    ----------
    exercise : str
        The exercise's label.
    answer : object
        The student's text; ``...`` or ``None`` means not done yet.
    expected : str
        The right answer.
    accept : sequence of str
        Other spellings that are right too.
    hint : str
        Shown with a verdict that is not "correct".
    mistakes : sequence of (text, message)
        Wrong answers worth explaining.

    Returns
    -------
    CheckResult
        Correct, not done yet, or not it (with a named mistake's message).
    """
    if not_done(answer):
        return pending(exercise, hint)
    if isinstance(answer, str) and any(_normal(answer) == _normal(a) for a in accept):
        return CheckResult(exercise, True, f"{answer.strip()!r} is right.")
    return _judge_text(exercise, answer, Expected(expected, kind="text",
                                                  mistakes=tuple(mistakes)), hint)


# --- hints and model answers that a student unfolds ----------------------------------------
@dataclass(frozen=True)
class Reveal:
    """A folded block (a hint or a model answer) that a student opens with a click.

    Parameters
    ----------
    summary : str
        The line shown folded, e.g. "Hint for Exercise 3.5".
    body : str
        The text shown unfolded (Markdown with inline math is kept as text).
    """

    summary: str
    body: str

    def __str__(self) -> str:
        return f"{self.summary}: {self.body}"

    __repr__ = __str__

    def _repr_html_(self) -> str:
        import html
        return (f'<details style="border-left:4px solid #6b6b6b;padding:4px 8px;margin:4px 0">'
                f"<summary><b>{html.escape(self.summary)}</b> (click to open)</summary>"
                f"{html.escape(self.body)}</details>")


def hint(exercise: str, text: str) -> Reveal:
    """A hint to a "why" question, folded until the student opens it.

    Parameters
    ----------
    exercise : str
        The exercise's label.
    text : str
        The hint.

    Returns
    -------
    Reveal
        Shown folded in a notebook output.
    """
    return Reveal(f"Hint for {exercise}", text)


def model_answer(exercise: str, text: str) -> Reveal:
    """A model answer, folded so the student reads it only after trying.

    Parameters
    ----------
    exercise : str
        The exercise's label.
    text : str
        The model answer.

    Returns
    -------
    Reveal
        Shown folded in a notebook output.
    """
    return Reveal(f"Model answer to {exercise} (try it first)", text)


class Hints(Mapping):
    """A chapter's hints: a mapping exercise label → hint text that, called with a label,
    returns the folded hint (``ch03.hint("Exercise 3.5")`` in a notebook).

    Parameters
    ----------
    chapter : str
        The chapter's name for messages, e.g. ``"chapter 3"``.
    texts : mapping
        Exercise label → hint text.
    """

    def __init__(self, chapter: str, texts: Mapping):
        self.chapter = chapter
        self._texts = dict(texts)

    def __getitem__(self, label: str) -> str:
        return self._texts[label]

    def __iter__(self):
        return iter(self._texts)

    def __len__(self) -> int:
        return len(self._texts)

    def __call__(self, label: str) -> Reveal:
        """The hint of exercise ``label``, folded until the student opens it.

        Parameters
        ----------
        label : str
            The exercise's label, e.g. ``"Exercise 3.5"``.

        Returns
        -------
        Reveal
            Shown folded in a notebook output.

        Raises
        ------
        KeyError
            If the chapter has no hint for ``label`` (the message lists those it has).
        """
        if label not in self._texts:
            raise KeyError(f"label = {label!r}: {self.chapter} has hints for "
                           f"{', '.join(self._texts)}")
        return hint(label, self._texts[label])


# --- the registry of every check, for the tests that feed each one its unit's slips ---------
@dataclass(frozen=True)
class Registered:
    """A self-check with the function that gives what it expects.

    Attributes
    ----------
    exercise : str
        The exercise's label.
    check : callable
        The check, called with the answer (or the answers, by part name).
    expected : callable
        ``expected() -> Expected`` or a mapping part name → Expected for a check of several
        answers, computed from the parameters.
    """

    exercise: str
    check: Callable
    expected: Callable


_REGISTRY: dict[str, Registered] = {}


def exercise(label: str, *, expected: Callable):
    """Decorator registering a check under its exercise's label with what it expects.

    Parameters
    ----------
    label : str
        The exercise's label, e.g. ``"Exercise 2.1"``.
    expected : callable
        ``expected() -> Expected`` (or a mapping part name → Expected when the check takes
        several answers as keyword arguments).

    Returns
    -------
    callable
        The decorator; the check is returned unchanged, with ``check.expected`` and
        ``check.exercise`` set.

    Raises
    ------
    ValueError
        If another check is already registered under ``label``.
    """
    def register(check):
        known = _REGISTRY.get(label)
        if known is not None and (known.check.__module__, known.check.__qualname__) != \
                (check.__module__, check.__qualname__):
            raise ValueError(f"{label} is already registered by {known.check.__qualname__}")
        check.expected = expected
        check.exercise = label
        _REGISTRY[label] = Registered(label, check, expected)
        return check
    return register


def registered() -> list[Registered]:
    """Every registered check of every chapter module, in label order.

    Returns
    -------
    list of Registered
        After importing every module of this package.
    """
    for info in pkgutil.iter_modules(__path__):
        if info.name != "rules":
            importlib.import_module(f"{__name__}.{info.name}")

    def key(r):
        parts = r.exercise.split()[-1].split(".")
        return tuple(int(p) if p.isdigit() else 0 for p in parts), r.exercise
    return sorted(_REGISTRY.values(), key=key)
