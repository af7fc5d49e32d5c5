"""Chapters 1-4: numbers that result from a computation are printed by a cell, not typed.

Two checks on the committed (executed) notebooks:

* ``TYPED``: per chapter, the computed values its Markdown used to type, each with the unit (or
  word) that followed it. None may appear in a Markdown cell again (to the digits listed), and
  each must appear, to those digits, in some cell output: the narrative refers to the cell
  that prints it (or a cell writes that passage with ``IPython.display.Markdown``).
* No exercise is given away: no number in the Markdown or in the outputs above an exercise's
  cell (solution cells and other exercises' cells aside, as the student edition removes or
  empties them) passes that exercise's own check.
"""
from __future__ import annotations

import importlib
import re
from functools import lru_cache
from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"

#: chapter -> the computed values its narrative used to type, as "<digits> <what followed>".
TYPED = {
    "01_testbed.ipynb": [
        "3.19 rad/s", "0.51 Hz", "0.285 N m/V", "2.8 N m", "0.0879°", "1.68 mm", "27 %", "69 %",
        "1.3 %", "37.0 Hz", "75 %", "36°", "13°", "0.35 µε", "470 µε", "80 Hz", "3.0 :",
        "0.54 ,", "0.74 ,", "1.63 ,", "2.39 (", "3.2 times", "2.14 mm", "2.15 mm", "35 %",
        "4.2 Hz", "652 counts", "2396 counts"],
    "02_mode_shapes.ipynb": [
        "0.196 kg", "0.128", "4.4", "0.004 Hz", "0.3 %", "6.6 %"],
    "03_sensors_positive_realness.ipynb": [
        "0.088°", "2.09 m", "0.014 rad", "0.03 %", "0.6 rad/s", "4 rad/s", "81 mm", "0.58 s",
        "0.0816 rad", "4.7°", "151 mm", "277 mm", "0.012$", "81.25 mm", "2.6 µm"],
    "04_identification.ipynb": [
        "2.6 times", "3.8 to", "1.5 times", "0.122 Hz", "0.13 Hz", "0.18 Hz", "0.061 Hz",
        "65.5 s", "8.19 s", "815 lines", "0.61 and", "3.79/", "1.46 ≈", "6.7 times", "8 dB",
        "57.997 Hz", "57.983 Hz", "0.14 of", "0.003 Hz", "0.55", "1.57", "0.052 %"],
}

NUMBER = r"(?<![\d.])[-+−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?!\.?\d)"


@lru_cache(maxsize=None)
def _notebook(name: str):
    return nbformat.read(NOTEBOOKS / name, as_version=4)


def _output_text(cell) -> str:
    parts = []
    for out in cell.get("outputs", []):
        if out.output_type == "stream":
            parts.append(out.text)
        elif out.output_type in ("execute_result", "display_data"):
            data = out.get("data", {})
            parts += [data[k] for k in ("text/markdown", "text/plain") if k in data]
    return "\n".join(parts)


def _is_exercise(cell) -> bool:
    return cell.cell_type == "code" and "# BEGIN SOLUTION" in cell.source


def _is_solution(cell) -> bool:
    return "solution" in cell.metadata.get("tags", [])


def _typed_pattern(entry: str) -> re.Pattern:
    digits, _, after = entry.partition(" ")
    if not after and not digits[-1].isdigit():      # "0.088°", "0.012$": the sign follows
        digits, after = re.match(r"([\d.]+)(.*)", entry).groups()
    suffix = r"\s*" + re.escape(after) if after else ""
    return re.compile(r"(?<![\d.])" + re.escape(digits) + r"(?!\.?\d)" + suffix)


def _digits(entry: str) -> str:
    return re.match(r"[\d.]+", entry).group(0).rstrip(".")


def _printed_to(digits: str, text: str) -> bool:
    """True if some number in ``text`` reads ``digits`` when rounded to as many decimals."""
    decimals = len(digits.partition(".")[2])
    for token in re.findall(NUMBER, text):
        value = abs(float(token.replace("−", "-")))
        if f"{value:.{decimals}f}" == digits:
            return True
    return False


CASES = [(name, entry) for name, entries in TYPED.items() for entry in entries]


@pytest.mark.parametrize("name, entry", CASES)
def test_computed_number_is_printed_not_typed(name, entry):
    nb = _notebook(name)
    pattern = _typed_pattern(entry)
    typed = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "markdown" and pattern.search(c.source)]
    assert not typed, f"{name}: {entry!r} is typed in Markdown cell(s) {typed}"
    outputs = "\n".join(_output_text(c) for c in nb.cells if c.cell_type == "code")
    assert _printed_to(_digits(entry), outputs), (
        f"{name}: no cell output prints {_digits(entry)} (for {entry!r})")


def test_patterns_catch_the_old_typing():
    """The check can fail: the old sentences are caught, a different number is not."""
    assert _typed_pattern("27 %").search("brass is 27 % lower")
    assert _typed_pattern("0.0879°").search("$360°/2^{12}$ = 0.0879° and")
    assert _typed_pattern("3.8 to").search("the peak down from 3.8 to 1.5 times")
    assert not _typed_pattern("3.8 to").search("(§3.8.4) to")
    assert not _typed_pattern("1.3 %").search("within 11.3 % of")
    assert _printed_to("0.0879", "hub angle   0.08789  deg")
    assert _printed_to("2396", "k = -2395.6 AD units")
    assert not _printed_to("2.5", "gets 2.6 times the power")


# Exercises not given away above their checks: tests/test_exercise_fairness.py, for every
# registered check (it replaced the scan that lived here).
