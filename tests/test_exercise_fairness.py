"""Every self-check, enumerated from the registry, is fed the slips of its unit; and no
exercise can be read off the student edition above its check.

The first part calls each registered check with its computed answer (right), with the answer
rounded to fewer digits than the question asks ("close: give more digits"), with the numbers
the question prints (never accepted), and with every slip of its unit (Hz ↔ rad/s, deg ↔ rad,
m ↔ mm ↔ cm, s ↔ ms, dB ↔ ratio, percent ↔ fraction, a factor 1000, log10, a flipped sign):
each wrong answer must be refused, with a message naming the slip and a hint.

The second part reads every chapter as the student edition shows it: the markdown and code
above an exercise's check (solutions stripped, model answers included as text) and the outputs
the chapter prints above it (the committed, executed instructor notebooks, without the outputs
of solution cells). No number there may agree with the expected answer to the precision the
question asks.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from beamlab import student
from beamlab.exercises import (Expected, precision_text, registered, slips, tolerance)
from beamlab.exercises import rules

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
REGISTRY = registered()
LABELS = [r.exercise for r in REGISTRY]


def _parts(reg) -> dict:
    spec = reg.expected()
    return dict(spec) if not isinstance(spec, Expected) else {None: spec}


def _call(reg, parts: dict, answers: dict):
    if list(parts) == [None]:
        return reg.check(answers[None])
    return reg.check(**answers)


def _right(parts: dict) -> dict:
    return {name: spec.value for name, spec in parts.items()}


def test_every_chapter_check_is_registered():
    """Every public check_* of every exercise module is in the registry (so the tests below
    see it)."""
    import importlib
    import pkgutil

    import beamlab.exercises as ex
    missing = []
    for info in pkgutil.iter_modules(ex.__path__):
        if info.name == "rules":
            continue
        mod = importlib.import_module(f"beamlab.exercises.{info.name}")
        for name in getattr(mod, "__all__", []):
            fn = getattr(mod, name)
            if name.startswith("check_") and not hasattr(fn, "expected"):
                missing.append(f"{info.name}.{name}")
    assert not missing, f"checks not registered with @exercise(...): {missing}"


@pytest.mark.parametrize("label", LABELS)
def test_right_answer_passes_and_not_done_is_pending(label):
    reg = next(r for r in REGISTRY if r.exercise == label)
    parts = _parts(reg)
    r = _call(reg, parts, _right(parts))
    assert r.ok is True, r.message
    r = _call(reg, parts, {name: ... for name in parts})
    assert r.ok is None and r.hint, "an unanswered exercise shows its hint"


def _numeric(parts):
    return {n: s for n, s in parts.items() if s.kind in ("number", "count")}


@pytest.mark.parametrize("label", LABELS)
def test_every_slip_of_the_unit_is_refused_and_named(label):
    reg = next(r for r in REGISTRY if r.exercise == label)
    parts = _parts(reg)
    for name, spec in _numeric(parts).items():
        e = float(spec.value)
        if e == 0 or spec.kind == "count":
            continue
        tol = tolerance(spec)
        mistakes = [m[1] for m in spec.mistakes]
        for slip in slips(spec.unit):
            try:
                wrong = float(slip.wrong(e))
            except (ValueError, OverflowError):
                continue
            if not math.isfinite(wrong) or abs(rules._difference(wrong, e, spec.unit)) <= tol:
                continue          # e.g. a flipped sign of an angle of 180°
            answers = _right(parts) | {name: wrong}
            r = _call(reg, parts, answers)
            assert r.ok is False, f"{label} {name or ''}: {slip.meaning} was accepted"
            assert r.hint, f"{label}: a wrong answer has no hint"
            named = slip.meaning in r.message or any(m.rstrip(".") in r.message for m in mistakes) \
                or "given in the question" in r.message
            assert named, f"{label} {name or ''}: {wrong!r} ({slip.meaning}) said {r.message!r}"


@pytest.mark.parametrize("label", LABELS)
def test_too_few_digits_is_close_and_question_numbers_are_refused(label):
    reg = next(r for r in REGISTRY if r.exercise == label)
    parts = _parts(reg)
    for name, spec in _numeric(parts).items():
        if spec.kind == "number" and spec.rtol is None:
            assert spec.sig_figs is not None or spec.decimals is not None, \
                f"{label}: the question must state its precision (sig_figs or decimals)"
        e = float(spec.value)
        if spec.sig_figs and spec.sig_figs >= 2 and e != 0:
            short = float(f"{e:.{spec.sig_figs - 1}g}")
            if abs(short - e) > tolerance(spec) and short not in spec.given:
                r = _call(reg, parts, _right(parts) | {name: short})
                assert r.ok is False and ("give more digits" in r.message
                                          or any(m[1] in r.message for m in spec.mistakes)), \
                    f"{label}: {short} said {r.message!r}"
        for g in spec.given:
            r = _call(reg, parts, _right(parts) | {name: g})
            assert r.ok is False, f"{label}: the question's number {g} was accepted"


# --- nothing above a check gives its answer away ---------------------------------------------
_NUMBER = re.compile(r"(?<![\w.])[-−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.]*\d)")
_FIELD = re.compile(r"\{[^{}]*\}")
_CALL = re.compile(r"\b(ch\d\d|capstone)\.(check_\w+)\(")


def _text_of_outputs(cell) -> str:
    out = []
    for o in cell.get("outputs", []):
        if o.get("output_type") == "stream":
            out.append("".join(o.get("text", "")))
        for mime in ("text/plain", "text/markdown", "text/html", "text/latex"):
            data = o.get("data", {}).get(mime)
            if data:
                out.append("".join(data))
    return "\n".join(out)


def _has_solution(cell) -> bool:
    return student.BEGIN in "".join(cell.get("source", ""))


def _readable_numbers(text: str) -> list[tuple[float, str]]:
    found = []
    for m in _NUMBER.finditer(text):
        token = m.group(0).replace("−", "-")
        try:
            found.append((float(token), token))
        except ValueError:
            continue
    return found


#: A number printed with another prefix of the answer's unit gives it away too: the factor
#: that turns the printed number into the answer's unit (mm printed, m asked: 1e-3).
SCALES = {"m": (1.0, 1e-3, 1e-2), "mm": (1.0, 1e3, 10.0), "cm": (1.0, 1e2, 0.1),
          "s": (1.0, 1e-3), "ms": (1.0, 1e3), "µε": (1.0, 1e6)}


def _gives_away(token: str, value: float, spec: Expected) -> bool:
    e = float(spec.value)
    if all(abs(abs(value * k) - abs(e)) > tolerance(spec)
           for k in SCALES.get(spec.unit, (1.0,))):
        return False
    digits = rules._digits(value)
    if spec.sig_figs:
        return digits >= spec.sig_figs
    if spec.decimals is not None:
        return rules._decimal_places(value) >= spec.decimals
    return digits >= 3


def _exercise_sites():
    regs = {(r.check.__module__.rsplit(".", 1)[-1], r.check.__name__): r for r in REGISTRY}
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        stripped = student.strip_notebook(nb, path.name)["cells"]
        for i, cell in enumerate(nb["cells"]):
            if cell["cell_type"] != "code":
                continue
            for m in _CALL.finditer("".join(stripped[i]["source"])):
                reg = regs.get((m.group(1), m.group(2)))
                if reg is not None:
                    yield path.name, i, reg


SITES = list(_exercise_sites())


def test_every_registered_check_is_asked_in_a_chapter():
    asked = {reg.exercise for _, _, reg in SITES}
    assert asked == set(LABELS), f"registered but never called: {set(LABELS) - asked}"


@pytest.mark.parametrize("name, index, reg", SITES,
                         ids=[f"{n[:2]}-{r.exercise}" for n, _, r in SITES])
def test_no_answer_is_readable_above_its_check(name, index, reg):
    nb = json.loads((NOTEBOOKS / name).read_text(encoding="utf-8"))
    stripped = student.strip_notebook(nb, name)["cells"]
    above = []
    for j in range(index + 1):
        cell = stripped[j]
        source = "".join(cell["source"])
        if j == index:
            source = source[:source.find(reg.check.__name__)]
        if cell["cell_type"] == "code":      # f-string fields' formats are not numbers shown
            source = _FIELD.sub("{}", source)
        above.append(("source", j, source))
        if j < index and cell["cell_type"] == "code" and not _has_solution(nb["cells"][j]):
            above.append(("output", j, _text_of_outputs(nb["cells"][j])))
    leaks = []
    for name_part, spec in _parts(reg).items():
        if spec.kind != "number":
            continue
        for where, j, text in above:
            for value, token in _readable_numbers(text):
                if _gives_away(token, value, spec):
                    leaks.append(f"cell {j} {where}: {token!r} ≈ {spec.value:.6g} "
                                 f"({precision_text(spec) or 'rtol'})")
    assert not leaks, f"{name} {reg.exercise}: the answer can be read above its check: {leaks}"
