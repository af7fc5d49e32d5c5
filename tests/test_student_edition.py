"""The student edition of the real notebooks: every solution out, every exercise left to do.

For each exercise cell of the instructor's notebook (a cell with ``# BEGIN SOLUTION``), the
student's cell keeps the placeholder line above the solution (``name = ...``) and the check
below it, and loses every line between the markers; solution explanations are replaced by a
note; outputs are cleared.

That the student edition *runs* — top to bottom without an error, each check saying "not done
yet" — is checked where a student runs it: in JupyterLab in headless Chromium, by
``tests/test_browser.py``, which opens this same build of every notebook (under ``CI=true``
it must run). Running it here too would execute every chapter a third time.
"""
import json
from pathlib import Path

import pytest

from beamlab.student import BEGIN, END, REMOVED_NOTE, build

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
NAMES = sorted(p.name for p in NOTEBOOKS.glob("*.ipynb"))


@pytest.fixture(scope="module")
def edition(tmp_path_factory):
    dest = tmp_path_factory.mktemp("student")
    report = build(NOTEBOOKS, dest)
    assert report.ok and sorted(report.written) == NAMES
    return dest


def test_there_are_notebooks():
    assert "00_index.ipynb" in NAMES and "02_mode_shapes.ipynb" in NAMES


def _source(cell) -> str:
    return "".join(cell["source"])


@pytest.mark.parametrize("name", NAMES)
def test_student_notebook_has_no_solutions_and_keeps_every_check(edition, name):
    text = (edition / name).read_text()
    assert BEGIN not in text and END not in text
    student = json.loads(text)["cells"]
    instructor = json.loads((NOTEBOOKS / name).read_text())["cells"]
    assert len(student) == len(instructor)
    exercises = 0
    for i, (ic, sc) in enumerate(zip(instructor, student)):
        if sc["cell_type"] == "code":
            assert sc["outputs"] == [] and sc["execution_count"] is None, f"{name} cell {i}"
        src = _source(ic)
        if BEGIN in src:
            exercises += 1
            above, rest = src.split(BEGIN, 1)
            solution, below = rest.split(END, 1)
            got = _source(sc)
            assert got.startswith(above) and "..." in above, f"{name} cell {i}: placeholder"
            assert got.rstrip().endswith(below.strip()), f"{name} cell {i}: the check is gone"
            body = [ln for ln in solution.splitlines() if ln.strip()]
            assert not any(ln in got.splitlines() for ln in body), (
                f"{name} cell {i}: a solution line is left")
        if "solution" in ic.get("metadata", {}).get("tags", []):
            assert _source(sc).strip() == REMOVED_NOTE, f"{name} cell {i}: explanation left"
    if name != "00_index.ipynb":
        assert exercises >= 3, f"{name}: {exercises} exercises"
