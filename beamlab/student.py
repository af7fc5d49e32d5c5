"""Build the student edition of the workbook: worked solutions out, model answers folded away.

``python -m beamlab.student`` (or ``python3 workbook.py student``, or ``python3 workbook.py open
--student``, which then opens it) reads every notebook in ``notebooks/`` and writes
``student/<same name>``:

* in code cells, the lines from ``# BEGIN SOLUTION`` to ``# END SOLUTION`` are deleted, so the
  placeholder answer ``...`` above them stays and the check below reports "not done yet";
* markdown cells tagged ``solution`` (the model answers to "why" questions) become a collapsed
  block the student unfolds after trying, ``<details><summary>Model answer (try the exercise
  first)</summary>`` + a blank line + the original markdown (equations and all) +
  ``</details>``; the cell's tag ``solution`` becomes ``model-answer``;
* code cells tagged ``solution`` (worked computations, which use the student's answers) are
  replaced by a short note that they are in the instructor's edition;
* a markdown cell tagged ``edition`` (the index's paragraph saying which edition this is) gets
  the student edition's paragraph, :data:`STUDENT_EDITION`;
* all outputs are cleared: the student runs the notebook.

A notebook a student has edited is never overwritten. The build records the hash of what it
wrote in ``student/.beamlab-student.json``; a file whose content no longer matches (or that the
build did not write) is left alone and reported, unless ``--backup`` is given, in which case it
is first renamed to ``NAME.ipynb.bak-YYYYmmdd-HHMMSS`` (and the rename is reported). A file
the build wrote and nobody changed is rewritten whenever the build's output changes (a new
instructor notebook, or a new rule such as the folded model answers replacing the older note).
"""
from __future__ import annotations

import argparse
import copy
import datetime as _dt
import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["BuildReport", "SolutionMarkerError", "build", "strip_notebook", "model_answer",
           "MODEL_ANSWER_SUMMARY", "STUDENT_EDITION", "main"]

ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "# BEGIN SOLUTION", "# END SOLUTION"
MANIFEST = ".beamlab-student.json"
REMOVED_NOTE = "*(The worked solution is in the instructor's edition.)*"
#: The label of a folded model answer, which the student clicks to unfold it.
MODEL_ANSWER_SUMMARY = "Model answer (try the exercise first)"
#: The tag a model answer carries in the student edition (in place of ``solution``).
MODEL_ANSWER_TAG = "model-answer"
#: The tag of the index's paragraph that says which edition this is.
EDITION_TAG = "edition"
#: That paragraph in the student edition (the instructor's edition has its own in
#: ``notebooks/00_index.ipynb``).
STUDENT_EDITION = """\
**This is the student edition** (the folder `student/`). The worked solutions are taken out and
the outputs cleared: run each notebook from the top, and each exercise's check says "not done
yet" until you answer it. Where an exercise asks *why*, a **Model answer** follows its check,
folded: click it to unfold it once you have tried. Your edits here are never overwritten:
`python3 workbook.py open --student` updates only the notebooks you have not changed and opens
this page. The instructor's edition, with the worked solutions and every output, is in
`notebooks/` and opens with `python3 workbook.py open`."""


class SolutionMarkerError(ValueError):
    """A notebook's solution markers are unbalanced (names the notebook and cell)."""


def _strip_source(source: str, where: str) -> str:
    out, inside = [], False
    for lineno, line in enumerate(source.splitlines(keepends=True), 1):
        stripped = line.strip()
        if stripped == BEGIN:
            if inside:
                raise SolutionMarkerError(f"{where}, line {lineno}: {BEGIN} inside a solution")
            inside = True
            continue
        if stripped == END:
            if not inside:
                raise SolutionMarkerError(f"{where}, line {lineno}: {END} without {BEGIN}")
            inside = False
            continue
        if not inside:
            out.append(line)
    if inside:
        raise SolutionMarkerError(f"{where}: {BEGIN} is never closed by {END}")
    return "".join(out)


def model_answer(markdown: str) -> str:
    """A model answer folded into a ``<details>`` block the student unfolds.

    The blank line after ``<summary>`` (and before ``</details>``) makes JupyterLab render the
    answer as markdown, with its equations, inside the block.

    Parameters
    ----------
    markdown : str
        The model answer (the source of a markdown cell tagged ``solution``).

    Returns
    -------
    str
        ``<details>``, the summary :data:`MODEL_ANSWER_SUMMARY`, the answer, ``</details>``.
    """
    return (f"<details>\n<summary>{MODEL_ANSWER_SUMMARY}</summary>\n\n"
            f"{markdown.strip()}\n\n</details>")


def strip_notebook(nb: dict, name: str = "notebook") -> dict:
    """Return the student version of a notebook (a JSON dict); the input is not changed.

    Markdown cells tagged ``solution`` become folded model answers (:func:`model_answer`,
    tagged ``model-answer``); code cells tagged ``solution`` become a note that the worked
    solution is in the instructor's edition; in other code cells the lines from
    ``# BEGIN SOLUTION`` to ``# END SOLUTION`` are deleted (the placeholder answer above them
    stays); a markdown cell tagged ``edition`` gets :data:`STUDENT_EDITION`; outputs,
    execution counts and the saved widget state are cleared.

    Parameters
    ----------
    nb : dict
        The notebook as read by ``json.load`` (nbformat 4).
    name : str
        Its name, for the error messages.

    Returns
    -------
    dict
        The student notebook, a new dict.

    Raises
    ------
    SolutionMarkerError
        From a code cell whose markers do not pair up (naming the notebook and cell).
    """
    nb = copy.deepcopy(nb)
    for i, cell in enumerate(nb.get("cells", [])):
        source = "".join(cell.get("source", ""))
        tags = cell.get("metadata", {}).get("tags", [])
        if "solution" in tags:
            others = [t for t in tags if t != "solution"]
            if cell.get("cell_type") == "markdown":
                source = model_answer(source)
                others.append(MODEL_ANSWER_TAG)
            else:
                cell["cell_type"] = "markdown"
                cell.pop("outputs", None)
                cell.pop("execution_count", None)
                source = REMOVED_NOTE
            cell.setdefault("metadata", {})["tags"] = others
        elif EDITION_TAG in tags and cell.get("cell_type") == "markdown":
            source = STUDENT_EDITION
        elif cell.get("cell_type") == "code":
            source = _strip_source(source, f"{name}, cell {i}")
            cell["outputs"] = []
            cell["execution_count"] = None
        cell["source"] = source
    nb.get("metadata", {}).pop("widgets", None)   # widget state belongs to the executed copy
    return nb


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass
class BuildReport:
    """What :func:`build` did, file by file."""

    written: list[str] = field(default_factory=list)
    unchanged: list[str] = field(default_factory=list)
    refused: list[str] = field(default_factory=list)
    backed_up: list[tuple[str, str]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.refused

    def __str__(self) -> str:
        lines = [f"wrote {name}" for name in self.written]
        lines += [f"up to date: {name}" for name in self.unchanged]
        lines += [f"kept your edited {old} as {new}, then wrote a fresh copy"
                  for old, new in self.backed_up]
        lines += [f"REFUSED to overwrite {name}: it was edited since the last build "
                  "(run again with --backup to keep it as a .bak file and write a fresh copy)"
                  for name in self.refused]
        return "\n".join(lines) or "no notebooks found"


def build(source_dir: Path | str = ROOT / "notebooks", dest_dir: Path | str = ROOT / "student",
          *, backup: bool = False) -> BuildReport:
    """Write the student edition of every notebook in ``source_dir`` into ``dest_dir``.

    Never overwrites a notebook a student edited: such a file is refused (reported in
    :attr:`BuildReport.refused`), or with ``backup=True`` renamed to a ``.bak-<time>`` file
    first.

    Parameters
    ----------
    source_dir : str or pathlib.Path
        The instructor notebooks (default ``notebooks/``).
    dest_dir : str or pathlib.Path
        The student edition folder (default ``student/``), created if missing; a manifest
        there records what was written, to recognise a student's edits.
    backup : bool
        Keep an edited student notebook as ``NAME.ipynb.bak-<date-time>`` and rebuild it,
        instead of refusing it.

    Returns
    -------
    BuildReport
        The notebooks written, up to date, refused and backed up.
    """
    source_dir, dest_dir = Path(source_dir), Path(dest_dir)
    dest_dir.mkdir(parents=True, exist_ok=True)
    manifest_path = dest_dir / MANIFEST
    try:
        manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    except json.JSONDecodeError:
        manifest = {}   # a broken manifest protects nothing: treat every file as edited
    report = BuildReport()
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    for src in sorted(source_dir.glob("*.ipynb")):
        nb = json.loads(src.read_text(encoding="utf-8"))
        text = json.dumps(strip_notebook(nb, src.name), indent=1, ensure_ascii=False) + "\n"
        target = dest_dir / src.name
        if target.exists():
            current = target.read_text(encoding="utf-8")
            if current == text:
                report.unchanged.append(src.name)
                manifest[src.name] = _digest(text)
                continue
            if manifest.get(src.name) != _digest(current):
                if not backup:
                    report.refused.append(src.name)
                    continue
                bak = target.with_name(f"{target.name}.bak-{stamp}")
                n = 1
                while bak.exists():     # never replace an earlier backup
                    n += 1
                    bak = target.with_name(f"{target.name}.bak-{stamp}-{n}")
                target.rename(bak)
                report.backed_up.append((src.name, bak.name))
        target.write_text(text, encoding="utf-8")
        manifest[src.name] = _digest(text)
        report.written.append(src.name)
    manifest_path.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return report


def main(argv: list[str] | None = None) -> int:
    """``python -m beamlab.student [--source DIR] [--dest DIR] [--backup]``.

    Parameters
    ----------
    argv : list of str, optional
        The command-line arguments; default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 when every notebook was written, 1 when one was refused, 2 for a notebook whose
        solution markers do not pair up.
    """
    parser = argparse.ArgumentParser(prog="python -m beamlab.student", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--source", default=str(ROOT / "notebooks"), help="instructor notebooks")
    parser.add_argument("--dest", default=str(ROOT / "student"), help="student edition folder")
    parser.add_argument("--backup", action="store_true",
                        help="keep an edited student notebook as a .bak file, then rebuild it")
    args = parser.parse_args(argv)
    try:
        report = build(args.source, args.dest, backup=args.backup)
    except SolutionMarkerError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(report)
    print(f"student edition in {args.dest}")
    return 0 if report.ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
