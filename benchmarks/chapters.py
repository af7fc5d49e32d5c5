"""Time to interactive of every chapter, in a real JupyterLab: opening a notebook to its first
interactive figure answering a control.

    .venv/bin/python benchmarks/chapters.py [--json] [--only 05] [--repeat 1]

Starts JupyterLab as the browser test does (127.0.0.1, a token, TCP_NODELAY, the launcher's
settings) in headless Chromium. For each run it loads a fresh JupyterLab page, then does what
a student does: opens the notebook from the loaded JupyterLab (the ``docmanager:open`` command, as
a double-click in the file browser: a new kernel starts), runs all cells, and moves the first
control of the first live figure as soon as that figure is on the page. A kernel runs cells in
order, so the move is answered only when every cell above and below it has run. Measured, from
the open command:

* ``kernel_s``: the kernel is idle (started);
* ``figure_s``: the first live figure is drawn;
* ``interactive_s``: that figure has redrawn in answer to the move (time to interactive);
* ``all_done_s``: every cell has run.

The notebook is then closed and its kernel shut down, so chapters do not compete. With the
persistent cache (``beamlab.cache``, in a fresh folder of the benchmark's own), each chapter
is timed ``cold`` (nothing stored: a first opening; the folder is emptied before each such
run) and then ``warm`` (what the runs before it stored: every later opening, and the first one
once ``workbook.py open``'s background warm-up has run). Nothing here is asserted: timings
are measured, never tested.
"""
from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "tests"))

import labdriver as ld  # noqa: E402

#: The target the issue sets for every chapter's time to interactive.
TARGET_S = 10.0

_OPEN_JS = """(path) => window.jupyterapp.commands.execute('docmanager:open',
                                                         {path, factory: 'Notebook'})"""
_CURRENT_IS_JS = """(name) => {
  const w = window.jupyterapp.shell.currentWidget;
  return !!w && !!w.context && w.context.path.endsWith(name);
}"""
_CLOSE_JS = """async () => {
  const app = window.jupyterapp;
  const w = app.shell.currentWidget;
  if (w && w.sessionContext) { await w.sessionContext.shutdown(); }
  if (w) { w.dispose(); }
}"""


def chapter_names(only: str | None = None) -> list[str]:
    """The chapter notebooks, in order (those starting with ``only`` if given)."""
    names = sorted(p.name for p in ld.NOTEBOOKS.glob("[0-9][0-9]*.ipynb"))
    names = [n for n in names if not n.startswith("00_")]
    return [n for n in names if only is None or n.startswith(only)]


def time_chapter(page, name: str, *, timeout_s: float = 120.0) -> dict:
    """Open ``name`` in the loaded JupyterLab, run all, move the first figure's first control."""
    t0 = time.monotonic()
    page.evaluate(_OPEN_JS, name)
    page.wait_for_function(_CURRENT_IS_JS, arg=name, timeout=timeout_s * 1000)
    page.wait_for_function(ld.KERNEL_IDLE_JS, timeout=timeout_s * 1000, polling=100)
    kernel_s = time.monotonic() - t0
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    live = page.locator(".jp-NotebookPanel:not(.lm-mod-hidden) .jp-OutputArea-output .beamlab-live")
    out = {"chapter": name, "kernel_s": round(kernel_s, 2)}
    try:
        live.first.wait_for(state="visible", timeout=timeout_s * 1000)
    except Exception:  # noqa: BLE001 - a chapter without a live figure
        live = None
    if live is not None:
        widget = live.first
        page.wait_for_function("(el) => Number(el.dataset.frame || 0) > 0",
                               arg=widget.element_handle(), timeout=timeout_s * 1000)
        out["figure_s"] = round(time.monotonic() - t0, 2)
        control = ld.controls(widget)[0]
        ld.timed_move(widget, control, 0, timeout_ms=timeout_s * 1000)
        out["interactive_s"] = round(time.monotonic() - t0, 2)
        out["control"] = control["name"]
    page.wait_for_function(ld.ALL_DONE_JS, timeout=timeout_s * 1000, polling=250)
    out["all_done_s"] = round(time.monotonic() - t0, 2)
    page.evaluate(_CLOSE_JS)
    page.wait_for_timeout(500)
    return out


def run(names, *, repeat: int = 1, cache: str = "both") -> list[dict]:
    """Time every chapter ``repeat`` times; the median of each figure.

    ``cache`` (:mod:`beamlab.cache`, in a fresh folder of its own): ``"cold"`` times each chapter
    with nothing stored (a first open; the folder is emptied before each cold run), ``"warm"`` after one untimed run of every chapter
    (every later open), ``"both"`` the cold pass, then the warm one; ``"off"`` with the cache
    turned off.
    """
    rows = []
    folder = tempfile.mkdtemp(prefix="beamlab-bench-cache-")
    env = {"BEAMLAB_CACHE_DIR": "off" if cache == "off" else folder}
    passes = {"cold": ["cold"], "warm": ["fill", "warm"], "both": ["cold", "warm"],
              "off": ["off"]}[cache]
    try:
        with ld.running_lab(extra_env=env) as lab, ld.browser() as ctx:
            page = ctx.new_page()

            def fresh_page():
                # a fresh JupyterLab page for every run: the page's state after dozens of
                # opened and closed notebooks is not a student's
                page.goto(f"{lab.url}lab?reset&token={lab.token}")
                page.wait_for_function("() => !!window.jupyterapp && window.jupyterapp.shell",
                                       timeout=60000)
                page.wait_for_timeout(1500)

            if "fill" in passes:
                for name in names:
                    fresh_page()
                    time_chapter(page, name)
            for name in names:           # each chapter cold, then warm: the same machine state
                for label in (p for p in passes if p != "fill"):
                    runs = []
                    for _ in range(repeat):
                        if label == "cold":       # every cold run starts from nothing stored
                            _empty(folder)
                        fresh_page()
                        runs.append(time_chapter(page, name))
                    row = {"chapter": name, "cache": label,
                           "control": runs[0].get("control", "")}
                    for key in ("kernel_s", "figure_s", "interactive_s", "all_done_s"):
                        values = [r[key] for r in runs if key in r]
                        if values:
                            row[key] = round(statistics.median(values), 2)
                    rows.append(row)
                    print(f"  {name}: {row}", file=sys.stderr, flush=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return rows


def _empty(folder: str) -> None:
    """Remove everything stored under the cache folder (the lab's kernels keep using it)."""
    for child in Path(folder).iterdir():
        if child.is_dir():
            shutil.rmtree(child, ignore_errors=True)
        else:
            child.unlink(missing_ok=True)


def table(rows) -> str:
    """The rows as a Markdown table."""
    lines = ["| chapter | cache | kernel idle (s) | first figure (s) | interactive (s) "
             f"| all cells (s) | ≤ {TARGET_S:g} s |", "|---|---|---:|---:|---:|---:|:-:|"]
    for r in rows:
        inter = r.get("interactive_s")
        ok = "—" if inter is None else ("yes" if inter <= TARGET_S else "no")
        lines.append(f"| {r['chapter']} | {r.get('cache', '')} | {r['kernel_s']:.1f} | {r.get('figure_s', float('nan')):.1f}"
                     f" | {inter if inter is not None else float('nan'):.1f} | "
                     f"{r['all_done_s']:.1f} | {ok} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", help="chapters whose file name starts with this, e.g. 05")
    parser.add_argument("--repeat", type=int, default=1, help="runs per chapter (median)")
    parser.add_argument("--cache", choices=("both", "cold", "warm", "off"), default="both",
                        help="the persistent cache (beamlab.cache) in a fresh folder: a cold "
                             "pass, a warm one (after every chapter ran once), both (default) "
                             "or off")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)
    if ld.find_chromium() is None:
        print("needs Chromium (/usr/bin/chromium, Debian's chromium package)", file=sys.stderr)
        return 2
    rows = run(chapter_names(args.only), repeat=args.repeat, cache=args.cache)
    print(json.dumps(rows, indent=1) if args.json else table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
