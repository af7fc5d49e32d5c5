"""The student edition: solutions stripped, model answers folded, outputs cleared, student
edits never overwritten; and ``workbook.py open --student``, which builds it and opens it."""
from __future__ import annotations

import copy
import datetime
import importlib.util
import json
import os
import sys
import types
from pathlib import Path

import pytest

from beamlab import student
from beamlab.student import (MODEL_ANSWER_SUMMARY, REMOVED_NOTE, STUDENT_EDITION,
                             SolutionMarkerError, build, model_answer, strip_notebook)

ROOT = Path(__file__).resolve().parents[1]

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


MODEL = "The answer is $f_1 = 2.83$ Hz because …\n\n* the hub turns;\n* $$\\omega = 2\\pi f$$\n"


def _sample():
    return _notebook(_markdown("# Chapter 2\n"),
                     _code("import beamlab\nm = beamlab.modes(beamlab.testbed(), 3)\n"),
                     _code(EXERCISE),
                     _markdown(MODEL, tags=["solution"]))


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


def test_solution_tagged_code_cells_are_replaced():
    """A code cell tagged 'solution' becomes the short markdown note (and loses the tag)."""
    nb = _sample()
    nb["cells"].append(_code("print('worked answer')\n", tags=["solution", "keep"]))
    out = strip_notebook(nb)
    cell = out["cells"][4]
    assert cell["cell_type"] == "markdown" and cell["source"] == REMOVED_NOTE
    assert cell["metadata"]["tags"] == ["keep"]
    assert "outputs" not in cell and "execution_count" not in cell
    assert "worked answer" not in json.dumps(out)


def test_solution_tagged_markdown_becomes_a_folded_model_answer():
    """A markdown cell tagged 'solution' is kept whole inside a collapsed <details> block."""
    out = strip_notebook(_sample())
    cell = out["cells"][3]
    assert cell["cell_type"] == "markdown"
    assert cell["metadata"]["tags"] == ["model-answer"]
    assert cell["source"] == model_answer(MODEL)
    head = f"<details>\n<summary>{MODEL_ANSWER_SUMMARY}</summary>\n\n"
    assert cell["source"].startswith(head)
    assert cell["source"].endswith("\n\n</details>")
    assert "<details open" not in cell["source"]                # collapsed until clicked
    # the markdown itself, math and list, unchanged between the blank lines
    assert cell["source"][len(head):-len("\n\n</details>")] == MODEL.strip()
    assert MODEL_ANSWER_SUMMARY == "Model answer (try the exercise first)"


def test_model_answer_of_a_list_of_lines():
    """nbformat's list-of-lines source gives the same block as the joined text."""
    nb = _notebook(_markdown(MODEL.splitlines(keepends=True), tags=["solution"]))
    assert strip_notebook(nb)["cells"][0]["source"] == model_answer(MODEL)


def test_edition_paragraph_is_replaced():
    """The index's markdown cell tagged 'edition' says, in the student edition, which it is."""
    nb = _notebook(_markdown("**This is the instructor's edition** …\n", tags=["edition"]),
                   _markdown("Other text.\n"))
    out = strip_notebook(nb)
    assert out["cells"][0]["source"] == STUDENT_EDITION
    assert out["cells"][0]["metadata"]["tags"] == ["edition"]
    assert "This is the student edition" in STUDENT_EDITION
    assert "python3 workbook.py open" in STUDENT_EDITION        # how to reach the other one
    assert out["cells"][1]["source"] == "Other text.\n"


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


def _old_rule(nb, name="notebook"):
    """strip_notebook as it was before model answers were folded: every solution cell was
    replaced by REMOVED_NOTE."""
    nb = copy.deepcopy(nb)
    for cell in nb["cells"]:
        if "solution" in cell.get("metadata", {}).get("tags", []):
            cell["cell_type"], cell["source"] = "markdown", REMOVED_NOTE
            cell["metadata"]["tags"].remove("solution")
    return strip_notebook(nb, name)


def test_an_edition_built_by_the_old_rule_is_updated(dirs, monkeypatch):
    """A notebook written by the older build (the note instead of the model answer) and not
    edited since is rewritten with the folded model answer; an edited one still is not."""
    src, dest = dirs
    monkeypatch.setattr(student, "strip_notebook", _old_rule)
    build(src, dest)
    old = (dest / "ch01.ipynb").read_text(encoding="utf-8")
    assert REMOVED_NOTE in old and "<details>" not in old
    edited = _edit(dest / "ch02.ipynb")
    monkeypatch.undo()
    report = build(src, dest)
    assert report.written == ["ch01.ipynb"] and report.refused == ["ch02.ipynb"]
    cells = json.loads((dest / "ch01.ipynb").read_text(encoding="utf-8"))["cells"]
    assert cells[3]["source"] == model_answer(MODEL)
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


# --- workbook.py open --student ----------------------------------------------------------------

def _workbook():
    spec = importlib.util.spec_from_file_location("workbook_open_test", ROOT / "workbook.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)            # defines functions only; main() is not run
    return module


@pytest.fixture
def opened(dirs, monkeypatch):
    """workbook.py with its environment, folders and server start replaced: the student build
    runs for real (this Python, ``-m beamlab.student`` in the repository), JupyterLab does
    not start; ``launched`` records what would have been started."""
    src, dest = dirs
    wb = _workbook()
    launched = []
    monkeypatch.setattr(wb, "ensure_environment", lambda: None)
    monkeypatch.setattr(wb, "venv_bin", lambda name: Path(sys.executable) if name == "python"
                        else Path("/venv/bin") / name)
    monkeypatch.setattr(wb, "NOTEBOOKS", src)
    monkeypatch.setattr(wb, "STUDENT", dest)
    monkeypatch.setattr(wb, "launch", lambda cmd, env, folder: launched.append((cmd, env, folder)))
    wb.warmups = []                    # the background warm-ups open would have started
    monkeypatch.setattr(wb, "start_warmup", lambda env: wb.warmups.append(env))
    return wb, launched


def _option(cmd, name):
    values = [a.split("=", 1)[1] for a in cmd if a.startswith(name + "=")]
    assert len(values) == 1, (name, cmd)
    return values[0]


def test_open_student_builds_the_edition_and_opens_its_index(opened, dirs, capsys):
    """open --student --no-browser --port N: the edition is built, JupyterLab is started on it
    at 127.0.0.1 from port N, with a token in its environment and in the printed URL."""
    wb, launched = opened
    src, dest = dirs
    wb.main(["open", "--student", "--no-browser", "--port", "18931"])
    assert sorted(p.name for p in dest.glob("*.ipynb")) == ["ch01.ipynb", "ch02.ipynb"]
    assert "<details>" in (dest / "ch01.ipynb").read_text(encoding="utf-8")
    (cmd, env, folder), = launched
    assert folder == dest and _option(cmd, "--ServerApp.root_dir") == str(dest)
    assert _option(cmd, "--ServerApp.ip") == "127.0.0.1"
    port = int(_option(cmd, "--ServerApp.port"))
    assert 18931 <= port < 18981
    assert "--no-browser" in cmd
    assert _option(cmd, "--LabApp.default_url") == "/lab/tree/00_index.ipynb"
    token = env["JUPYTER_TOKEN"]
    assert len(token) >= 32
    assert not any("token" in a.lower() or "password" in a.lower() for a in cmd)  # auth kept
    out = capsys.readouterr().out
    assert f"http://127.0.0.1:{port}/lab/tree/00_index.ipynb?token={token}" in out
    assert "student edition" in out


def test_open_student_leaves_an_edited_notebook_alone_names_it_and_still_opens(opened, dirs,
                                                                                capsys):
    """A notebook the student edited is not overwritten; open --student says which and opens."""
    wb, launched = opened
    src, dest = dirs
    build(src, dest)
    edited = _edit(dest / "ch02.ipynb")
    (src / "ch02.ipynb").write_text(json.dumps(_notebook(_code("y = 2\n"))), encoding="utf-8")
    wb.main(["open", "--student", "--no-browser"])
    assert (dest / "ch02.ipynb").read_bytes() == edited
    out = capsys.readouterr().out
    assert "left alone" in out and "ch02.ipynb" in out.split("left alone", 1)[1]
    assert len(launched) == 1 and launched[0][2] == dest


def test_open_student_stops_when_the_edition_cannot_be_made(opened, dirs):
    """Unbalanced solution markers: no server, a message, a non-zero exit."""
    wb, launched = opened
    src, _ = dirs
    (src / "ch03.ipynb").write_text(json.dumps(_notebook(_code("# BEGIN SOLUTION\n"))),
                                    encoding="utf-8")
    with pytest.raises(SystemExit) as exc:
        wb.main(["open", "--student", "--no-browser"])
    assert "student edition could not be made" in str(exc.value.code)
    assert launched == []


def test_open_student_stops_when_the_build_fails_without_naming_a_notebook(opened, monkeypatch):
    """Exit code 1 but no notebook refused (a crash, e.g. an import error): no server."""
    wb, launched = opened
    monkeypatch.setattr(wb, "student_command", lambda backup=False: [
        sys.executable, "-c", "import sys; print('Traceback ...'); sys.exit(1)"])
    with pytest.raises(SystemExit) as exc:
        wb.main(["open", "--student"])
    assert "could not be made (exit code 1)" in str(exc.value.code)
    assert launched == []


def test_open_without_student_opens_the_instructor_edition(opened, dirs):
    """Plain open: notebooks/ as the root, nothing built."""
    wb, launched = opened
    src, dest = dirs
    wb.main(["open", "--no-browser"])
    (cmd, env, folder), = launched
    assert folder == src and _option(cmd, "--ServerApp.root_dir") == str(src)
    assert not dest.exists()
    assert "--no-browser" in cmd and env["JUPYTER_TOKEN"]


def test_open_starts_the_background_warmup_unless_asked_not_to(opened, dirs):
    """open fills the persistent cache in the background (beamlab.warmup --if-cold on every
    chapter, not the index), without the server's token; --no-warmup does not."""
    wb, launched = opened
    src, _ = dirs
    for name in ("00_index.ipynb", "01_first.ipynb", "02_second.ipynb"):
        (src / name).write_text(json.dumps(_notebook(_code("x = 0\n"))), encoding="utf-8")
    wb.main(["open", "--no-browser"])
    (env,) = wb.warmups
    assert "JUPYTER_TOKEN" in launched[0][1]
    cmd = wb.warmup_command()
    assert cmd[1:4] == ["-m", "beamlab.warmup", "--if-cold"]
    assert [Path(c).name for c in cmd[4:]] == ["01_first.ipynb", "02_second.ipynb"]
    wb.main(["open", "--no-browser", "--no-warmup"])
    assert len(wb.warmups) == 1 and len(launched) == 2


def test_start_warmup_runs_detached_at_low_priority_without_the_token(monkeypatch):
    """The warm-up outlives the launcher (its own session), runs at nice 19 and never sees
    the server's token."""
    wb = _workbook()
    started = []
    monkeypatch.setattr(wb, "venv_bin", lambda name: Path(sys.executable))
    monkeypatch.setattr(wb.subprocess, "Popen", lambda cmd, **kw: started.append((cmd, kw)))
    wb.start_warmup({"JUPYTER_TOKEN": "secret", "PATH": os.environ.get("PATH", "")})
    (cmd, kw), = started
    assert cmd[1:4] == ["-m", "beamlab.warmup", "--if-cold"]
    assert "JUPYTER_TOKEN" not in kw["env"] and "PATH" in kw["env"]
    if os.name != "nt":
        assert kw["start_new_session"] is True and callable(kw["preexec_fn"])
