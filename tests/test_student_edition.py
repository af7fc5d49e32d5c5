"""The student edition of the real notebooks, round trip: built into a temporary folder, every
notebook valid, every solution out, every model answer folded, the index saying which edition
it is, a student's edit left alone on a rebuild; and, in both editions, every link between
notebooks resolving and every source shown readable.

For each exercise cell of the instructor's notebook (a cell with ``# BEGIN SOLUTION``), the
student's cell keeps the placeholder line above the solution (``name = ...``) and the check
below it, and loses every line between the markers; markdown cells tagged ``solution`` become
folded model answers, code cells tagged ``solution`` a note; outputs are cleared.

That the student edition *runs* — top to bottom without an error, each check saying "not done
yet" — is checked where a student runs it: in JupyterLab in headless Chromium, by
``tests/test_browser.py``, which opens this same build of every notebook (under ``CI=true``
it must run). Running it here too would execute every chapter a third time.

Sources and paths: a notebook's markdown and outputs (and what the package prints for a
reader: the parameter tables, the ledger) must cite a document by author, year and title
(``beamlab.published.cite``), never by its OCR copy's hashed file name
(``000_53b84f25f8cb6385.txt``), and must not point to a folder the repository does not have
(``shared/seeds/``, ``../shared/reference/``).
"""
from __future__ import annotations

import ast
import contextlib
import io
import json
import re
from pathlib import Path

import nbformat
import pytest

from beamlab import published
from beamlab.student import (BEGIN, END, MODEL_ANSWER_TAG, REMOVED_NOTE, STUDENT_EDITION, build,
                             model_answer)

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
NAMES = sorted(p.name for p in NOTEBOOKS.glob("*.ipynb"))
INDEX = "00_index.ipynb"

#: The capstone notebook ("Design your own controller", after chapter 8): the index links it
#: already; until it is committed, that one link may point to a missing file. Once the file
#: exists it is checked like every other link.
PENDING = {"08b_capstone_design.ipynb"}

#: Exercises a notebook has at least: a chapter three, the index none, the capstone its one
#: design exercise.
MIN_EXERCISES = {INDEX: 0, "08b_capstone_design.ipynb": 1}

#: Folders a notebook may name that are made, not committed (.gitignore).
GENERATED = {"student", ".venv", "test-output"}

#: Hashed source names and missing folders that notebooks not edited here still show: each
#: (edition, notebook) with where and the fix. Strict: once fixed, the test fails until the
#: entry is removed.
KNOWN: dict = {}   # (edition, notebook) → why a known leak is still there: none now


@pytest.fixture(scope="module")
def edition(tmp_path_factory):
    dest = tmp_path_factory.mktemp("student")
    report = build(NOTEBOOKS, dest)
    assert report.ok and sorted(report.written) == NAMES
    return dest


def _folder(which: str, edition: Path) -> Path:
    return NOTEBOOKS if which == "instructor" else edition


def test_there_are_notebooks():
    assert INDEX in NAMES and "02_mode_shapes.ipynb" in NAMES


def _source(cell) -> str:
    return "".join(cell["source"])


def _tags(cell) -> list[str]:
    return cell.get("metadata", {}).get("tags", [])


@pytest.mark.parametrize("name", NAMES)
def test_student_notebook_is_valid_nbformat(edition, name):
    """Every notebook of the edition opens as nbformat 4 and validates."""
    nb = nbformat.read(edition / name, as_version=4)
    nbformat.validate(nb)
    assert nb.nbformat == 4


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
        if "solution" in _tags(ic):
            assert "solution" not in _tags(sc), f"{name} cell {i}"
            if ic["cell_type"] == "markdown":
                assert _source(sc) == model_answer(src), f"{name} cell {i}: not a folded answer"
                assert MODEL_ANSWER_TAG in _tags(sc)
            else:
                assert _source(sc).strip() == REMOVED_NOTE, f"{name} cell {i}: computation left"
    assert exercises >= MIN_EXERCISES.get(name, 3), f"{name}: {exercises} exercises"


def test_every_model_answer_is_a_collapsed_details_block(edition):
    """Every markdown solution of every chapter is a <details> block, closed, with a blank line
    after the summary (so the markdown and its equations render inside)."""
    n = 0
    for name in NAMES:
        for cell in json.loads((edition / name).read_text())["cells"]:
            if MODEL_ANSWER_TAG in _tags(cell):
                n += 1
                text = _source(cell)
                assert re.fullmatch(r"<details>\n<summary>Model answer \(try the exercise first\)"
                                    r"</summary>\n\n.+\S\n\n</details>", text, re.S), text[:80]
    instructor = sum("solution" in _tags(c) and c["cell_type"] == "markdown"
                     for name in NAMES for c in json.loads((NOTEBOOKS / name).read_text())["cells"])
    assert n == instructor and n >= 20


def _edition_paragraph(folder: Path) -> str:
    cells = [c for c in json.loads((folder / INDEX).read_text())["cells"] if "edition" in _tags(c)]
    assert len(cells) == 1, "the index has one markdown cell tagged 'edition'"
    assert cells[0]["cell_type"] == "markdown"
    return _source(cells[0])


def test_each_index_says_which_edition_it_is_and_how_to_reach_the_other(edition):
    instructor, student = _edition_paragraph(NOTEBOOKS), _edition_paragraph(edition)
    assert "instructor's edition" in instructor and "This is the instructor's edition" in instructor
    assert "python3 workbook.py open --student" in instructor
    assert student == STUDENT_EDITION
    assert "This is the student edition" in student and "instructor's edition" in student
    assert re.search(r"`python3 workbook.py open`", student)
    assert "student edition" not in instructor.split(".")[0]        # says its own edition first


def test_rebuild_after_a_student_edit_leaves_the_edit_alone(tmp_path):
    """The student answers an exercise and saves; a rebuild refuses that notebook, byte for byte
    kept, and reports the others up to date."""
    dest = tmp_path / "student"
    build(NOTEBOOKS, dest)
    path = dest / "02_mode_shapes.ipynb"
    nb = nbformat.read(path, as_version=4)
    cell = next(c for c in nb.cells if c.cell_type == "code" and "= ..." in c.source)
    cell.source = cell.source.replace("= ...", "= 2.83  # my answer", 1)
    nbformat.write(nb, path)
    edited = path.read_bytes()
    report = build(NOTEBOOKS, dest)
    assert report.refused == ["02_mode_shapes.ipynb"] and not report.written
    assert sorted(report.unchanged) == [n for n in NAMES if n != "02_mode_shapes.ipynb"]
    assert path.read_bytes() == edited


# --- links and paths, in both editions ----------------------------------------------------------

URL = re.compile(r"\b[a-z][a-z0-9+.-]*:(?://)?\S+")
SCHEME = re.compile(r"^[a-z][a-z0-9+.-]*:")
LINKS = [re.compile(r"\]\(\s*<?([^)\s>]+)"),                     # [text](target)
         re.compile(r"(?:href|src)\s*=\s*[\"']([^\"']+)")]        # <a href="target">
SEG = r"[A-Za-z_][\w.-]+"
EXT = r"\.(?:md|py|ipynb|toml|csv|mat|txt|json|cfg|html|png)\b"
PATHS = [re.compile(r"`((?:\.\.?/)*" + SEG + r"/[^`\s]*)`"),            # `dir/...`
         re.compile(r"(?<![\w/.-])((?:\.\.?/)+[\w./-]+)"),               # ../anything
         re.compile(r"(?<![\w/.-])((?:" + SEG + r"/)+[\w.-]+" + EXT + ")")]  # dir/file.ext
HASHED = re.compile(r"\b\d{3}_[0-9a-f]{16}(?:\.txt)?\b")


def _texts(nb) -> list[tuple[str, str]]:
    """(where, text) of every markdown cell and every textual output."""
    out = []
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "markdown":
            out.append((f"cell {i} (markdown)", _source(cell)))
        for o in cell.get("outputs", []):
            if "text" in o:
                out.append((f"cell {i} (output)", "".join(o["text"])))
            for mime, value in o.get("data", {}).items():
                if mime.startswith("text/"):
                    out.append((f"cell {i} ({mime} output)", "".join(value)))
    return out


def bad_links(text: str, folder: Path) -> list[str]:
    """Link targets in ``text`` that are not a file in ``folder`` (an ``#anchor`` aside)."""
    bad = []
    for pattern in LINKS:
        for m in pattern.finditer(text):
            target = m.group(1).split("#", 1)[0]
            if not target or SCHEME.match(target):
                continue
            if "/" in target or not (folder / target).is_file():
                if target in PENDING and not (NOTEBOOKS / target).exists():
                    continue
                bad.append(target)
    return bad


def _in_repository(path: Path) -> bool:
    path = path.resolve()
    return path.exists() and path.is_relative_to(ROOT)


def bad_paths(text: str, folder: Path) -> list[str]:
    """Hashed document file names, and paths in ``text`` that are in the repository neither
    from the notebook's folder (``notebooks/`` or ``student/``, or the temporary folder of a
    build) nor from its top (nor are a made folder such as ``student/``). A folder beside the
    repository (``../shared/``) does not count: a fresh clone does not have it."""
    bad = HASHED.findall(text)
    text = URL.sub(" ", text)
    beside = ROOT / ("notebooks" if folder == NOTEBOOKS else "student")
    for pattern in PATHS:
        for m in pattern.finditer(text):
            path = m.group(1)
            first = path.lstrip("./").split("/", 1)[0]
            if first in GENERATED or (folder / path).is_file() \
                    or _in_repository(beside / path) or _in_repository(ROOT / path):
                continue
            bad.append(path)
    return bad


def test_the_link_and_path_checks_can_fail(tmp_path):
    (tmp_path / "01_testbed.ipynb").write_text("{}")
    assert bad_links("see [Chapter 1](01_testbed.ipynb#goals)", tmp_path) == []
    assert bad_links("see [Chapter 2](02_mode_shapes.ipynb)", tmp_path) == ["02_mode_shapes.ipynb"]
    assert bad_links("[x](../notebooks/01_testbed.ipynb)", tmp_path) != []       # other folder
    assert bad_links('<a href="03_x.ipynb">3</a> [w](https://example.org/a.ipynb)', tmp_path) \
        == ["03_x.ipynb"]
    assert bad_paths("OCR text in `shared/seeds/`, indexed there", tmp_path) == ["shared/seeds/"]
    assert bad_paths("checked against ../shared/reference/README.md", tmp_path) \
        == ["../shared/reference/README.md"]
    assert bad_paths("see ../../shared/seeds/ and ../data/README.md", NOTEBOOKS) \
        == ["../../shared/seeds/"]
    assert bad_paths("seed `001_be06fe2759450d1f.txt`", tmp_path) == ["001_be06fe2759450d1f.txt"]
    assert bad_paths("<td>000_53b84f25f8cb6385.txt Table A.1 (l)</td>", tmp_path) != []
    assert bad_paths("see `data/README.md`, data/lab/README.md and `student/`; 2 rad/s, "
                     "$1/(2\\pi)$, https://ntrs.nasa.gov/x/y.txt", tmp_path) == []


@pytest.mark.parametrize("which", ["instructor", "student"])
@pytest.mark.parametrize("name", NAMES)
def test_every_link_resolves_in_the_same_folder(edition, which, name):
    folder = _folder(which, edition)
    nb = json.loads((folder / name).read_text())
    bad = [(where, t) for where, text in _texts(nb) for t in bad_links(text, folder)]
    assert not bad, f"{which} edition, {name}: links to missing files {bad}"


def test_the_index_links_every_chapter_and_the_capstone():
    text = "\n".join(t for _, t in _texts(json.loads((NOTEBOOKS / INDEX).read_text())))
    linked = {m.group(1) for m in LINKS[0].finditer(text)}
    assert set(NAMES) - {INDEX} <= linked
    assert PENDING <= linked
    index = text.index("(08_step_responses.ipynb)")
    assert index < text.index("(08b_capstone_design.ipynb)") < text.index("(09_")


@pytest.mark.parametrize("which", ["instructor", "student"])
@pytest.mark.parametrize("name", NAMES)
def test_sources_are_readable_and_paths_exist(request, edition, which, name):
    if (which, name) in KNOWN:
        request.applymarker(pytest.mark.xfail(strict=True, reason=KNOWN[which, name]))
    folder = _folder(which, edition)
    nb = json.loads((folder / name).read_text())
    bad = [(where, p) for where, text in _texts(nb) for p in bad_paths(text, folder)]
    assert not bad, f"{which} edition, {name}: hashed names or missing paths {bad}"


# --- what the package shows a reader -------------------------------------------------------------

def _string_constants(path: Path):
    """(line, text) of every string constant in a module, docstrings and published.SOURCES
    (the file names' one home) aside."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant):
            skip.add(id(body[0].value))                                # a docstring
        if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", "") == "SOURCES":
            skip |= {id(n) for n in ast.walk(node.value)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and id(node) not in skip:
            yield node.lineno, node.value


def test_package_strings_name_no_hashed_file_or_missing_folder():
    """No message, label or template of the package spells a hashed name or a missing folder
    (docstrings aside: they are the developers')."""
    bad = []
    for path in sorted((ROOT / "beamlab").rglob("*.py")):
        for line, text in _string_constants(path):
            if HASHED.search(text) or re.search(r"shared/|seeds/|/work/", text):
                bad.append(f"{path.relative_to(ROOT)}:{line}: {text[:60]!r}")
    assert not bad, bad


def test_cite_turns_every_file_name_into_author_and_title():
    for key, file in published.SOURCES.items():
        long, short = published.cite(f"{file} Table 1 (l)"), published.cite(file, short=True)
        assert long == f"{published.CITATIONS[key]}, Table 1 (l)"
        assert short == published.SHORT_CITATIONS[key]
        assert not HASHED.search(long + short)
    assert published.cite("seed 000_53b84f25f8cb6385.txt, p. 3", short=True) == "Hughes 1992, p. 3"
    assert published.cite("inferred") == "inferred"
    assert published.CITATIONS["hughes1992"].startswith("Hughes 1992, Single Link Flexible Beam")


@pytest.mark.parametrize("testbed", sorted(published.SOURCES))
def test_parameter_tables_cite_readably(testbed):
    from beamlab import tables, testbed as load
    table = tables.parameter_table(load(testbed))
    text = str(table) + getattr(table, "_repr_html_", lambda: "")()
    assert not bad_paths(text, NOTEBOOKS), bad_paths(text, NOTEBOOKS)[:3]


def test_ledger_text_cites_readably():
    from beamlab import reproduce
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        reproduce.main([])
    assert not HASHED.search(out.getvalue()), HASHED.findall(out.getvalue())[:3]
