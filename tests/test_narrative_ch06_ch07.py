"""Chapters 6 and 7: numbers in the narrative that come from computation are computed.

Three checks on the committed (executed) notebooks:

* every number left in a Markdown cell is a reference (equation, table, figure, section), a
  number the thesis prints (``data/published/hughes1992_*.csv``), a stated workbook choice
  (observer poles, bands, grids, the settings an exercise asks about) or a textbook fact
  (±90°, ±180°, small counts); percentages and angles must be listed explicitly;
* the computed values the narrative used to type are no longer typed, and each is printed by a
  cell (its current value, computed here);
* no exercise's answer appears, to the precision its check accepts, in a Markdown cell or an
  output above the check.
"""
from __future__ import annotations

import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

import beamlab
from beamlab import thesis
from beamlab import observers as ob
from beamlab import published, spr
from beamlab.exercises import ch07
from beamlab.simulate import AD_FULL_SCALE
from beamlab.thesis import NOISE_RANGE, SPEED_RANGE, observer_view_data, speed_grid

ROOT = Path(__file__).resolve().parent.parent
CH06, CH07 = "06_spr_weighting.ipynb", "07_observers.ipynb"
P = beamlab.testbed("hughes1992")


def _load(name):
    return nbformat.read(ROOT / "notebooks" / name, as_version=4)


@pytest.fixture(scope="module")
def notebooks():
    return {name: _load(name) for name in (CH06, CH07)}


def _output_text(cell) -> str:
    parts = []
    for o in cell.get("outputs", []):
        if o.get("output_type") == "stream":
            parts.append(o.get("text", ""))
        data = o.get("data", {})
        parts.append(data.get("text/markdown", data.get("text/plain", "")))
    return "\n".join(parts)


def _markdown(nb) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == "markdown"]


def _outputs(nb) -> str:
    return "\n".join(_output_text(c) for c in nb.cells if c.cell_type == "code")


# --- numbers in Markdown ---------------------------------------------------------------------

_REFERENCE = re.compile(
    r"(?:[Ee]qs?\.?|[Ee]quations?|Tables?|Figs?\.?|Figures?|§+|Theorem|[Cc]hapters?|Exercises?|"
    r"[Ss]ections?|sec\.)\s*\d+(?:\.\d+)*[a-z]?"
    r"(?:\s*(?:[–,-]|and|\\ )\s*\d+(?:\.\d+)*[a-z]?)*")
_EQUATION_TAG = re.compile(r"\(\s*[2-5]\.\d{1,2}(?:\s*,\\?\s*[2-5]\.\d{1,2})*\s*\)")
_NUMBER = re.compile(r"(?<![\w.])([−-]?\d+(?:\.\d+)?)(?:e([−-]?\d+))?(\s?%|\s?°)?")


def _numbers(text: str) -> list[tuple[str, float, str]]:
    """(as written, value, '%' / '°' / '') of each number in a Markdown cell, references,
    headings' section numbers, code spans, exponents and subscripts removed."""
    text = re.sub(r"`[^`]*`", " ", text)
    text = re.sub(r"^#+\s*\d+(?:\.\d+)*", " ", text, flags=re.M)
    text = _REFERENCE.sub(" ", text)
    text = _EQUATION_TAG.sub(" ", text)
    text = re.sub(r"[\^_]\{[^}]*\}|[\^_][−-]?\w", " ", text)
    out = []
    for m in _NUMBER.finditer(text):
        value = float(m.group(1).replace("−", "-")) * 10.0 ** int((m.group(2) or "0")
                                                                   .replace("−", "-"))
        out.append((m.group(0).strip(), value, (m.group(3) or "").strip()))
    return out


def _printed_by_the_thesis() -> set[float]:
    values = set()
    for path in (ROOT / "data" / "published").glob("hughes1992_*.csv"):
        for line in path.read_text(encoding="utf-8").splitlines():
            if not line.startswith("#"):
                values.update(float(x) for x in re.findall(r"(?<![\w.])\d+\.?\d*(?:e-?\d+)?", line))
    return values


#: Workbook choices the chapters state (not results): observer pole damping and the rigid-body
#: reference, the distortion band, the speed and noise grids, the stated designs' settings,
#: Exercise 7.2's speed, chapter 6's gain scan (0.01 to 10^4) and the explorer's factor 100.
CHOICES = {thesis.OBSERVER_ZETA, thesis.RIGID_REFERENCE_HZ, *thesis.DISTORTION_BAND_HZ, *SPEED_RANGE,
           *NOISE_RANGE, *(d[2] for d in thesis.STATED_DESIGNS), *(d[3] for d in thesis.STATED_DESIGNS),
           2.0, 0.01, 100.0,
           # the D/A converter's limit (12 bits) and the scan's speed step, which the text names
           AD_FULL_SCALE - 1, thesis.SPEED_STEP_DECADES}
#: Percentages a question states: Exercise 6.3's "within 10 %", Exercise 7.6's precision.
PERCENT_CHOICES = {CH06: {10.0}, CH07: {0.5}}
#: Angles: the positive-real band, the −180° of a root-locus phase and the 45° step (§5.1).
ANGLES = {90.0, 180.0, thesis.STEP_DEG}


def _allowed(value: float, unit: str, name: str, printed: set[float]) -> bool:
    if unit == "%":
        return value in PERCENT_CHOICES[name]
    if unit == "°":
        return abs(value) in ANGLES
    v = abs(value)
    if float(v).is_integer() and v <= 12:
        return True                      # counts, mode numbers, k1, k2, matrix sizes
    return any(np.isclose(v, a, rtol=1e-9, atol=0) for a in printed | CHOICES)


@pytest.mark.parametrize("name", [CH06, CH07])
def test_markdown_numbers_are_printed_inputs_choices_or_references(notebooks, name):
    printed = _printed_by_the_thesis()
    typed = [(i, written) for i, text in enumerate(_markdown(notebooks[name]))
             for written, value, unit in _numbers(text)
             if not _allowed(value, unit, name, printed)]
    assert not typed, (f"{name}: numbers typed into Markdown that are neither printed by the "
                       f"thesis nor a stated choice (Markdown cell index, text): {typed}")


def test_the_scanner_sees_a_typed_result():
    """The scan is not vacuous: a computed value typed into prose is caught, a reference is not."""
    printed = _printed_by_the_thesis()
    caught = [w for w, v, u in _numbers("mode 0's time constant (0.396 s), to 3 %, −94.9°; "
                                        "eqs 4.31–4.43, Table 4.2, (4.41), §6.3, `alpha0=1.0`")
              if not _allowed(v, u, CH06, printed)]
    assert caught == ["0.396", "3 %", "−94.9°"]


# --- the values the narrative used to type -----------------------------------------------------

def _ch06_moved() -> list[tuple[str, str]]:
    """(as the prose typed it, as a cell now prints it) for chapter 6, computed here."""
    sys_pd = thesis.thesis_pd_system()
    pd_rows = {r.mode: r for r in spr.mode_summary(sys_pd).poles}
    a0 = thesis.alpha0_inferred()
    a3 = thesis.infer_alpha0(mode=3)
    band = {m: thesis.alpha0_rounding_range(mode=m, quantity=q)
            for m, q in ((2, "damping_ratio"), (3, "damping_ratio"), (0, "time_constant_s"))}
    half = {m: 100 * (hi - lo) / (hi + lo) for m, (lo, hi) in band.items()}
    cl = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("coupled")))
    t42 = published.load("hughes1992_table4_2")

    def off(m, q, col):
        return 100 * abs(getattr(cl, q)[m] / t42.value("mode", m, col) - 1)

    pdm = spr.mode_summary(sys_pd)
    gains = {i: [100 * (spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design(
        "decoupled", scaling=sc))).damping_ratio[i] / pdm.damping_ratio[i] - 1)
        for sc in spr.SCALINGS] for i in (2, 3)}
    limit = spr.overdamping_factor(sys_pd, thesis.spr_weights("decoupled"), 1, "decoupled")
    spill = spr.spr_pr_test(thesis.thesis_spr_design("coupled"), "full")
    return [
        ('"0b" at 0.035 s', f"{pd_rows['0b'].time_constant_s:.4f}"),
        ("to ±0.8 %", f"±{half[2]:4.1f} %"),
        ("only to ±3 %", f"±{half[3]:4.1f} %"),
        ("to ±25 %", f"±{half[0]:4.1f} %"),
        ("to 0.1 %", f"to {abs(100 * (a3 / a0 - 1)):.1f} %"),
        ("0.396 s against 0.40", f"{cl.time_constant_s[0]:.3f} s against the printed 0.40"),
        ("modes 1–3 to 0.3 %", f"modes 1–3 to {max(off(m, 'freq_hz', 'f_spr_hz') for m in (1, 2, 3)):.1f} %"),
        ("damping to\n3 %", f"damping to {off(1, 'damping_ratio', 'zeta_spr'):.0f} %"),
        ("mode 3's to 0.03 %", f"mode 3's to {off(3, 'damping_ratio', 'zeta_spr'):.2f} %"),
        ("47–114 %", f"{min(gains[2]):.0f}–{max(gains[2]):.0f} %"),
        ("8–16 %", f"{min(gains[3]):.0f}–{max(gains[3]):.0f} %"),
        ("it is (23, 38)", "alpha_2/alpha_0 =  22.6, alpha_3/alpha_0 =  38.1"),
        ("0.01 at most", "another mode's damping: 0.010"),
        ("about 1.8 times", f"{limit:.2f} x its Table 4.3 value"),
        ("the inferred 0.335", f"{a0:.4f}"),
        ("phase to −95° at 35.3 Hz", f"{spill.phase_min_deg:6.1f}°"),
        ("α₀ = 0.3349", f"\\alpha_0 = {a0:.4f}"),
    ]


#: Typed results replaced by printed inputs or dropped (no cell needs to print them).
DROPPED = {CH06: ["mode 3 gains 0.0146", "ten times the inferred", "(ζ ≈ 0.07 and 0.014)",
                  "6/26 = 0.23", "down by 0.2 Hz"],
           CH07: ["gives the *coupled* row two", "At a noise ratio of 100"]}


def test_chapter6_computed_values_are_printed_not_typed(notebooks):
    nb = notebooks[CH06]
    prose = "\n".join(_markdown(nb))
    flat = re.sub(r"\s+", " ", prose)
    outputs = _outputs(nb)
    for typed, printed in _ch06_moved():
        assert re.sub(r"\s+", " ", typed) not in flat, f"still typed in Markdown: {typed!r}"
        assert printed in outputs, f"no cell prints {printed!r} (was typed as {typed!r})"


@pytest.mark.parametrize("name", [CH06, CH07])
def test_dropped_statements_stay_out(notebooks, name):
    flat = re.sub(r"\s+", " ", "\n".join(_markdown(notebooks[name])))
    for typed in DROPPED[name]:
        assert typed not in flat, f"{name}: {typed!r} is back in the prose"


# --- exercise answers above their checks -----------------------------------------------------

def _text_above(nb, marker: str) -> str:
    """Markdown and outputs of every cell above the first whose source contains ``marker``
    (a check's call, or an exercise's heading)."""
    parts = []
    for c in nb.cells:
        if marker in c.source:
            return "\n".join(parts)
        parts.append(c.source if c.cell_type == "markdown" else _output_text(c))
    raise AssertionError(f"no cell contains {marker!r}")


def _all_numbers(text: str) -> np.ndarray:
    found = re.findall(r"[−-]?\d+\.?\d*(?:e[−-]?\d+)?", text)
    return np.array([float(x.replace("−", "-")) for x in found]) if found else np.zeros(0)


def _answers():
    """(notebook, check, answer, rtol, atol) for the numeric exercises, computed here."""
    s2 = thesis.design_setup(P, 2)
    r = ob.synthesized_output_tf(s2["full"], 3, thesis.thesis_observer(P, "place", speed=1.5),
                                 s2["K"], s2["C_spr"], 2 * np.pi * thesis.FREQ_HZ)
    distortion = observer_view_data(P, "place", speed=2.0, k2=2).distortion
    first_unstable = next(float(s) for s in speed_grid()
                          if not observer_view_data(P, "reduced", speed=float(s), k2=2).stable)
    return [
        (CH06, "ch06.check_alpha0(", thesis.infer_alpha0(mode=0, quantity="time_constant_s"),
         2e-3, 0.0),
        (CH06, "ch06.check_spillover_phase(",
         spr.spr_pr_test(thesis.thesis_spr_design("decoupled"), "full").phase_min_deg, 0.0, 0.5),
        (CH07, "ch07.check_place_distortion(", distortion, 1e-3, 0.0),
        (CH07, "ch07.check_place_distortion(", 100 * distortion, 1e-3, 0.0),   # as a percentage
        (CH07, "ch07.check_spillover_speed(", first_unstable, 1e-3, 0.0),
        (CH07, "ch07.check_fom_frequency(", float(thesis.FREQ_HZ[np.argmin(r.actual.real)]),
         1e-3, 0.0),
        (CH07, "ch07.check_zeta4_with_observer(",
         thesis.evaluate_design(P, "reduced", 0.5).spr_mode("damping", 4), 5e-3, 0.0),
    ]


def test_no_numeric_answer_appears_above_its_check(notebooks):
    leaks = []
    for name, check, answer, rtol, atol in _answers():
        numbers = _all_numbers(_text_above(notebooks[name], check))
        hit = numbers[np.abs(numbers - answer) <= atol + rtol * abs(answer)]
        if hit.size:
            leaks.append((name, check, answer, hit.tolist()))
    assert not leaks, f"answers printed above their checks: {leaks}"


def test_counting_and_choice_answers_are_not_stated_above_their_checks(notebooks):
    """Exercise 7.1 (k1 = 5) and 7.4 (which stated observer is unstable with k2 = 3)."""
    n = 2 * (ch07.REDUCED_ORDER_K1 + 1) - 2
    above = _text_above(notebooks[CH07], "ch07.check_reduced_order_states(")
    assert not re.search(rf"(?<![\d.]){n} (?:more |states|poles)|= *{n}(?![\d.^])", above)
    above = _text_above(notebooks[CH07], "**Exercise 7.4")       # above the question
    assert not re.search(r"k_?2\s*=\s*3|k₂ = 3|k2=3", above)


def test_the_answer_scan_sees_what_chapter_6_prints():
    """Not vacuous: §6.3 prints the α0 inferred from ζ2 and §6.5 the coupled row's lowest
    phase, the answers of Exercises 6.1 and 6.4 before they were changed; the scan finds both."""
    nb = _load(CH06)
    for check, old_answer, rtol, atol in (
            ("ch06.check_alpha0(", thesis.infer_alpha0(), 2e-3, 0.0),
            ("ch06.check_spillover_phase(",
             spr.spr_pr_test(thesis.thesis_spr_design("coupled"), "full").phase_min_deg, 0.0, 0.5)):
        numbers = _all_numbers(_text_above(nb, check))
        assert np.any(np.abs(numbers - old_answer) <= atol + rtol * abs(old_answer)), check
