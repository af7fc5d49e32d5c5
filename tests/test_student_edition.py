"""The student edition of the real notebooks runs top to bottom without an error.

Solutions are removed, so every exercise check must say "not done yet" instead of failing.
"""
import json
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from beamlab.student import BEGIN, build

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


@pytest.mark.parametrize("name", NAMES)
def test_student_notebook_runs_and_has_no_solutions(edition, name):
    text = (edition / name).read_text()
    assert BEGIN not in text
    nb = nbformat.reads(text, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(edition)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    instructor = json.loads((NOTEBOOKS / name).read_text())
    n_checks = sum("BEGIN SOLUTION" in "".join(c["source"]) for c in instructor["cells"])
    shown = "\n".join(str(o.get("data", {}).get("text/plain", o.get("text", "")))
                      for o in outputs)
    assert shown.count("not done yet") >= n_checks
