"""The student edition: solutions stripped, outputs cleared, student edits never overwritten."""
from __future__ import annotations

import datetime
import json
import types

import pytest

from beamlab import student
from beamlab.student import REMOVED_NOTE, SolutionMarkerError, build, strip_notebook

EXERCISE = ("first_frequency_hz = ...          # your answer, in Hz\n"
            "# BEGIN SOLUTION\n"
            "first_frequency_hz = m.freq_hz[1]\n"
            "# END SOLUTION\n"
            "ch02.check_first_frequency(first_frequency_hz)\n")


def _code(source, tags=(), outputs=None):
    return {"cell_type": "code", "execution_count": 7, "metadata": {"tags": list(tags)},
            "outputs": outputs if outputs is not None else
            [{"output_type": "stream", "name": "stdout", "text": "2.83\n"}],
            "source": source}


def _markdown(source, tags=()):
    return {"cell_type": "markdown", "metadata": {"tags": list(tags)}, "source": source}


def _notebook(*cells):
    return {"cells": list(cells), "metadata": {"kernelspec": {"name": "python3"},
                                               "widgets": {"state": {}}},
            "nbformat": 4, "nbformat_minor": 5}


def _sample():
    return _notebook(_markdown("# Chapter 2\n"),
                     _code("import beamlab\nm = beamlab.modes(beamlab.testbed(), 3)\n"),
                     _code(EXERCISE),
                     _markdown("The answer is 2.83 Hz because …\n", tags=["solution"]))


# --- strip_notebook -------------------------------------------------------------------------

def test_solution_lines_are_removed_and_the_rest_kept():
    """Lines from BEGIN to END SOLUTION go; the placeholder and the check stay, in order."""
    out = strip_notebook(_sample(), "ch02.ipynb")
    assert out["cells"][2]["source"] == (
        "first_frequency_hz = ...          # your answer, in Hz\n"
        "ch02.check_first_frequency(first_frequency_hz)\n")
    assert out["cells"][1]["source"] == "import beamlab\nm = beamlab.modes(beamlab.testbed(), 3)\n"
    assert out["cells"][0]["source"] == "# Chapter 2\n"


def test_source_as_list_of_lines_and_indented_markers():
    """nbformat's list-of-lines sources and indented markers are handled."""
    nb = _notebook(_code(["def f():\n", "    x = ...\n", "    # BEGIN SOLUTION\n",
                          "    x = 42\n", "    # END SOLUTION\n", "    return x\n"]))
    out = strip_notebook(nb)
    assert out["cells"][0]["source"] == "def f():\n    x = ...\n    return x\n"


def test_solution_tagged_cells_are_replaced():
    """A cell tagged 'solution' becomes the short markdown note (and loses the tag)."""
    nb = _sample()
    nb["cells"].append(_code("print('worked answer')\n", tags=["solution", "keep"]))
    out = strip_notebook(nb)
    for cell in (out["cells"][3], out["cells"][4]):
        assert cell["cell_type"] == "markdown" and cell["source"] == REMOVED_NOTE
        assert "solution" not in cell["metadata"]["tags"]
        assert "outputs" not in cell and "execution_count" not in cell
    assert out["cells"][4]["metadata"]["tags"] == ["keep"]
    assert "2.83 Hz because" not in json.dumps(out)


def test_outputs_are_cleared_and_input_unchanged():
    """Code cells lose outputs and execution counts; widget state goes; the input is intact."""
    nb = _sample()
    before = json.dumps(nb, sort_keys=True)
    out = strip_notebook(nb)
    for cell in out["cells"]:
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [] and cell["execution_count"] is None
    assert "widgets" not in out["metadata"]
    assert json.dumps(nb, sort_keys=True) == before


@pytest.mark.parametrize("source", [
    "x = ...\n# BEGIN SOLUTION\nx = 1\n",                                # never closed
    "x = 1\n# END SOLUTION\n",                                           # END without BEGIN
    "# BEGIN SOLUTION\n# BEGIN SOLUTION\nx = 1\n# END SOLUTION\n",       # nested
])
def test_unbalanced_markers(source):
    """Unbalanced markers raise SolutionMarkerError naming the notebook and the cell."""
    nb = _notebook(_markdown("intro\n"), _code(source))
    with pytest.raises(SolutionMarkerError, match=r"ch09\.ipynb, cell 1"):
        strip_notebook(nb, "ch09.ipynb")


# --- build ----------------------------------------------------------------------------------

@pytest.fixture
def dirs(tmp_path):
    """A source folder with two synthetic notebooks and an empty destination."""
    src, dest = tmp_path / "notebooks", tmp_path / "student"
    src.mkdir()
    (src / "ch01.ipynb").write_text(json.dumps(_sample()), encoding="utf-8")
    (src / "ch02.ipynb").write_text(json.dumps(_notebook(_code(EXERCISE))), encoding="utf-8")
    return src, dest


def _edit(path, text="my own answer = 2.83"):
    nb = json.loads(path.read_text(encoding="utf-8"))
    nb["cells"].append(_code(text))
    path.write_text(json.dumps(nb, indent=1), encoding="utf-8")
    return path.read_bytes()


def test_first_build_writes_stripped_notebooks(dirs):
    """The first build writes every notebook, stripped."""
    src, dest = dirs
    report = build(src, dest)
    assert report.written == ["ch01.ipynb", "ch02.ipynb"] and report.ok
    nb = json.loads((dest / "ch02.ipynb").read_text(encoding="utf-8"))
    assert "m.freq_hz[1]" not in nb["cells"][0]["source"]
    assert nb == strip_notebook(_notebook(_code(EXERCISE)))


def test_second_build_reports_unchanged(dirs):
    """Rebuilding with no changes rewrites nothing and reports the files up to date."""
    src, dest = dirs
    build(src, dest)
    mtime = (dest / "ch01.ipynb").stat().st_mtime_ns
    report = build(src, dest)
    assert report.written == [] and report.unchanged == ["ch01.ipynb", "ch02.ipynb"]
    assert (dest / "ch01.ipynb").stat().st_mtime_ns == mtime


def test_updated_source_rewrites_an_unedited_copy(dirs):
    """An instructor change reaches a student copy the student has not touched."""
    src, dest = dirs
    build(src, dest)
    (src / "ch02.ipynb").write_text(json.dumps(_notebook(_code("y = 2\n"))), encoding="utf-8")
    report = build(src, dest)
    assert report.written == ["ch02.ipynb"] and report.unchanged == ["ch01.ipynb"]
    assert "y = 2" in (dest / "ch02.ipynb").read_text(encoding="utf-8")


def test_edited_notebook_is_refused(dirs):
    """A student-edited notebook is not overwritten: refused, and its bytes are unchanged."""
    src, dest = dirs
    build(src, dest)
    edited = _edit(dest / "ch01.ipynb")
    report = build(src, dest)
    assert report.refused == ["ch01.ipynb"] and not report.ok
    assert "REFUSED" in str(report)
    assert (dest / "ch01.ipynb").read_bytes() == edited
    assert report.unchanged == ["ch02.ipynb"]
    # refusing again later still protects it (the manifest did not adopt the edited file)
    assert build(src, dest).refused == ["ch01.ipynb"]
    assert (dest / "ch01.ipynb").read_bytes() == edited


def test_backup_keeps_the_edits_and_writes_a_fresh_copy(dirs):
    """backup=True renames the edited file to .bak-* (edits intact) and writes a fresh copy."""
    src, dest = dirs
    build(src, dest)
    fresh = (dest / "ch01.ipynb").read_bytes()
    edited = _edit(dest / "ch01.ipynb")
    report = build(src, dest, backup=True)
    assert [old for old, _ in report.backed_up] == ["ch01.ipynb"]
    bak_name = report.backed_up[0][1]
    assert bak_name.startswith("ch01.ipynb.bak-")
    assert (dest / bak_name).read_bytes() == edited
    assert (dest / "ch01.ipynb").read_bytes() == fresh
    assert "ch01.ipynb" in report.written and report.ok
    assert build(src, dest).unchanged == ["ch01.ipynb", "ch02.ipynb"]


def test_backups_in_the_same_second_do_not_overwrite_each_other(dirs, monkeypatch):
    """Two backup builds within one clock second must keep both sets of student edits."""
    src, dest = dirs

    class _Frozen(datetime.datetime):
        @classmethod
        def now(cls, tz=None):
            return cls(2024, 5, 1, 12, 0, 0)

    monkeypatch.setattr(student, "_dt", types.SimpleNamespace(datetime=_Frozen))
    build(src, dest)
    first = _edit(dest / "ch01.ipynb", "first attempt = 1")
    build(src, dest, backup=True)
    second = _edit(dest / "ch01.ipynb", "second attempt = 2")
    build(src, dest, backup=True)
    kept = {p.read_bytes() for p in dest.glob("ch01.ipynb.bak-*")}
    assert first in kept and second in kept


def test_unknown_notebook_in_destination_is_not_overwritten(dirs):
    """A notebook the build did not write (no manifest entry) is refused, not replaced."""
    src, dest = dirs
    dest.mkdir()
    mine = json.dumps(_notebook(_code("my notes\n"))).encode()
    (dest / "ch02.ipynb").write_bytes(mine)
    report = build(src, dest)
    assert report.refused == ["ch02.ipynb"] and report.written == ["ch01.ipynb"]
    assert (dest / "ch02.ipynb").read_bytes() == mine


def test_broken_manifest_protects_every_differing_file(dirs):
    """With an unreadable manifest, files that differ from the build are refused."""
    src, dest = dirs
    build(src, dest)
    edited = _edit(dest / "ch02.ipynb")
    (dest / student.MANIFEST).write_text("{not json", encoding="utf-8")
    report = build(src, dest)
    assert report.refused == ["ch02.ipynb"] and report.unchanged == ["ch01.ipynb"]
    assert (dest / "ch02.ipynb").read_bytes() == edited


def test_build_stops_on_marker_error(dirs):
    """A notebook with unbalanced markers fails the build, naming it."""
    src, dest = dirs
    (src / "ch03.ipynb").write_text(json.dumps(_notebook(_code("# BEGIN SOLUTION\nx = 1\n"))),
                                    encoding="utf-8")
    with pytest.raises(SolutionMarkerError, match=r"ch03\.ipynb, cell 0"):
        build(src, dest)


def test_command_line_exit_codes(dirs, capsys):
    """main(): 0 on success, 1 when a notebook is refused, 2 on a marker error."""
    src, dest = dirs
    args = ["--source", str(src), "--dest", str(dest)]
    assert student.main(args) == 0
    _edit(dest / "ch01.ipynb")
    assert student.main(args) == 1
    assert "REFUSED" in capsys.readouterr().out
    assert student.main(args + ["--backup"]) == 0
    (src / "ch03.ipynb").write_text(json.dumps(_notebook(_code("# END SOLUTION\n"))),
                                    encoding="utf-8")
    assert student.main(args) == 2
    assert "ch03.ipynb" in capsys.readouterr().err
