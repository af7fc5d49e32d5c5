"""Issue 12: one figure update, driven by one slider, in three charting implementations.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/charting.py [--moves 20] [--rounds 2]
                                                            [--site /tmp/chartsite] [--json]

The figure is chapter 5's explorer (:class:`beamlab.interactive.pd.HubPDExplorer`: the
root locus's close-up and wide view, the 45° step with its 90 % line, and the D/A command
against its ±2047 AD band; four panels, about 3500 locus points, 601-point curves), moved by
its ω_r slider; every implementation computes the update with the explorer's own ``update``
in the kernel, in one JupyterLab session (started as ``tests/labdriver.py`` does: 127.0.0.1,
a token, TCP_NODELAY; headless Debian Chromium through Playwright):

``live``
    beamlab's own widget (``beamlab.live``, the hand-written canvas), as chapter 5 shows it.
``uplot``
    uPlot 1.6.32 through anywidget (``benchmarks/charting/uplot_figure.*``), the same protocol
    as ``beamlab.live`` (one request in flight, only the changed series, one float32 buffer).
``bqplot``
    bqplot 0.13.1 (``benchmarks/charting/bq_figure.py``): a Figure per panel, a mark per series,
    an ipywidgets slider whose observer assigns the marks' x/y traits.

Each implementation runs in its own notebook and kernel, in turn in one lab session, the
order rotating every round, so that the machine's load falls on the three alike; its ω_r
slider is moved ``--moves`` times after one warm-up (arrow keys, 10 right then 10 left, as
``benchmarks/sliders.py``). Before each move the kernel is idle and the page quiet for 300 ms
(untimed), so that no move is charged with the previous one's trailing work (``--one-kernel``
puts the three in one notebook and interleaves their moves instead). A move is timed from the key
press (captured on the document before any handler) to the first animation frame after the
figure has redrawn: ``live`` and ``uplot`` set ``data-frame`` after drawing (uPlot's ``draw``
hook of every panel the update touched); for ``bqplot``, after each of the four figures' SVG
has changed (the step's and the command's path ``d``, and the pole markers of both s-plane
views); *settled* is the first frame after bqplot's last change to its cell's output (its
titles, legends and text line follow the curves). Kernel ms: the explorer's update and the comparison of series (as LiveFigure's
``kernel_ms``); send ms: packing and sending them (uPlot) or assigning the marks' traits
(bqplot: ipywidgets serialises and sends each).

bqplot is not part of the workbook's environment: install it into a scratch folder given as
``--site`` (its labextension comes with the wheel), e.g.

    .venv/bin/pip install --no-deps --target /tmp/chartsite bqplot==0.13.1 bqscales==0.3.7 \\
        traittypes==0.2.3 pandas tzdata

and uPlot's files are vendored in ``benchmarks/charting/`` (``npm pack uplot@1.6.32``,
``dist/uPlot.iife.min.js`` and ``dist/uPlot.min.css``, MIT). Without either the script stops
with exit status 2. Nothing here is asserted: timings are measured, never tested.
"""
from __future__ import annotations

import argparse
import gzip
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CHARTING = HERE / "charting"
UPLOT_FILES = ("uPlot.iife.min.js", "uPlot.min.css", "uPlot.LICENSE")
IMPLEMENTATIONS = ("live", "uplot", "bqplot")
CONTROL = {"name": "omega_r", "kind": "logslider"}

_SETUP = ("import beamlab\nfrom beamlab.interactive.pd import HubPDExplorer\n"
          "{var} = HubPDExplorer(beamlab.testbed('hughes1992'))\n")
_PATH = f"import sys\nsys.path.insert(0, {str(CHARTING)!r})\n"
#: One cell per implementation, in one notebook (one kernel) per round. Each builds its own
#: explorer; ``ufig`` and ``bfig`` keep their kernel timings.
CELLS = {
    "live": _SETUP.format(var="live_explorer") + "display(live_explorer.widget)\n",
    "uplot": (_PATH + "import uplot_figure\n" + _SETUP.format(var="u_explorer")
              + "ufig = uplot_figure.from_pd_explorer(u_explorer)\ndisplay(ufig)\n"),
    "bqplot": (_PATH + "import bq_figure\n" + _SETUP.format(var="b_explorer")
               + "bfig = bq_figure.from_pd_explorer(b_explorer)\ndisplay(bfig.widget)\n"),
}
TIMINGS_VAR = {"uplot": "ufig", "bqplot": "bfig"}

# bqplot: window.__painted resolves at the first animation frame after all four figures'
# SVG has changed (the step's and the command's path, the s-plane views' pole markers); the
# observer stays on the cell's whole output until the page is quiet, and window.__tLast is
# the first animation frame after its last change (titles, legend, text line included).
_WATCH_BQ_JS = """() => {
  window.__t0 = null; window.__t1 = null; window.__tLast = null;
  const figs = [0, 1, 2, 3].map(k => document.querySelector(`.charting-bq-${k}`));
  const out = figs[0].closest('.jp-OutputArea-output');
  const need = new Set([0, 1, 2, 3]);
  window.__painted = new Promise(resolve => {
    const obs = new MutationObserver(records => {
      requestAnimationFrame(() => { window.__tLast = performance.now(); });
      if (!need.size) return;
      for (const r of records) {
        const k = figs.findIndex(f => f.contains(r.target));
        if (k < 0) continue;
        if (k < 2 || (r.type === 'attributes' && r.attributeName === 'd')) need.delete(k);
      }
      if (!need.size) {
        requestAnimationFrame(() => { window.__t1 = performance.now(); resolve(true); });
      }
    });
    window.__bqObserver = obs;
    obs.observe(out, {attributes: true, childList: true, subtree: true, characterData: true});
  });
}"""

# Resolves once nothing in the page has changed for `ms` (between moves, untimed: the
# previous move's trailing work, e.g. bqplot's titles and legends, is not charged to the next).
QUIET_JS = """(ms) => new Promise(resolve => {
  let last = performance.now();
  const obs = new MutationObserver(() => { last = performance.now(); });
  obs.observe(document.body, {attributes: true, childList: true, subtree: true, characterData: true});
  const check = () => {
    if (performance.now() - last >= ms) { obs.disconnect(); resolve(true); }
    else setTimeout(check, 50);
  };
  setTimeout(check, 50);
})"""


def default_site() -> str:
    """The scratch folder holding bqplot: $CHARTING_SITE, else /tmp/chartsite if present."""
    site = os.environ.get("CHARTING_SITE", "")
    return site or ("/tmp/chartsite" if Path("/tmp/chartsite").is_dir() else "")


def _pythonpath(site: str) -> str:
    parts = [site] if site else []
    parts += [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return os.pathsep.join(parts)


def bqplot_labextension(site: str) -> Path | None:
    """bqplot's prebuilt labextension folder, in the scratch site or the environment."""
    for base in ([Path(site)] if site else []) + [Path(sys.prefix)]:
        d = base / "share" / "jupyter" / "labextensions" / "bqplot"
        if d.is_dir():
            return d
    return None


def missing(site: str) -> list[str]:
    """What is missing to run the benchmark (empty if nothing)."""
    problems = [f"benchmarks/charting/{name} is missing (cd /tmp && npm pack uplot@1.6.32; take "
                f"dist/uPlot.iife.min.js, dist/uPlot.min.css and LICENSE as uPlot.LICENSE)"
                for name in UPLOT_FILES if not (CHARTING / name).is_file()]
    env = dict(os.environ, PYTHONPATH=_pythonpath(site))
    probe = subprocess.run([sys.executable, "-c", "import bqplot; print(bqplot.__version__)"],
                           env=env, capture_output=True, text=True)
    if probe.returncode != 0:
        problems.append(f"bqplot cannot be imported (site {site or 'none'}): install it with "
                        "pip install --no-deps --target /tmp/chartsite bqplot==0.13.1 "
                        "bqscales==0.3.7 traittypes==0.2.3 pandas tzdata, and pass --site")
    elif bqplot_labextension(site) is None:
        problems.append("bqplot's labextension (share/jupyter/labextensions/bqplot) is missing")
    return problems


def _summary(values: list[float]) -> dict:
    values = sorted(v for v in values if v == v)
    if not values:
        return {"median": float("nan"), "p95": float("nan"), "min": float("nan"),
                "max": float("nan"), "n": 0}
    p95 = values[min(len(values) - 1, round(0.95 * (len(values) - 1)))]
    return {"median": statistics.median(values), "p95": p95, "min": values[0],
            "max": values[-1], "n": len(values)}


def _kernel_timings(ld, page, root: Path, impl: str, moves: int) -> list[dict]:
    path = root / f"{impl}.timings.json"
    ld.run_in_kernel(page, f"import json; json.dump({TIMINGS_VAR[impl]}.timings, "
                           f"open({str(path)!r}, 'w'))")
    return json.loads(path.read_text())[-moves:]


class Mover:
    """Moves one implementation's ω_r slider once and times it (see the module's docstring)."""

    def __init__(self, ld, page, impl: str):
        self.ld, self.page, self.impl = ld, page, impl
        if impl in ("live", "uplot"):
            css = ".beamlab-live" if impl == "live" else ".charting-uplot"
            self.widget = page.locator(f".jp-OutputArea-output {css}").first
            page.wait_for_function("el => Number(el.dataset.frame || 0) >= 1",
                                   arg=self.widget.element_handle(), timeout=30000)
            self.anchor = self.widget
        else:
            self.handle = page.locator(".jp-OutputArea-output .widget-slider .noUi-handle").first
            page.locator(".charting-bq-3").first.wait_for(state="visible", timeout=30000)
            self.anchor = page.locator(".charting-bq-0").first

    def move(self, i: int) -> dict:
        ld, page = self.ld, self.page
        self.anchor.scroll_into_view_if_needed()
        # Between moves, untimed: the kernel idle (the previous figure's echoes handled).
        page.wait_for_function(ld.KERNEL_IDLE_JS, timeout=30000, polling=50)
        page.evaluate(QUIET_JS, 300)
        page.evaluate(ld.ARM_JS)
        if self.impl != "bqplot":
            sample = ld.timed_move(self.widget, CONTROL, i)
            sample["settled_ms"] = sample["latency_ms"]     # one draw: drawn is settled
            return sample
        handle = self.handle
        lo, hi = (float(handle.get_attribute(a)) for a in ("aria-valuemin", "aria-valuemax"))
        value = float(handle.get_attribute("aria-valuenow"))
        right = (i // 10) % 2 == 0
        right = False if value >= hi else True if value <= lo else right
        page.evaluate(_WATCH_BQ_JS)
        handle.focus()
        page.keyboard.press("ArrowRight" if right else "ArrowLeft")
        if not page.evaluate(ld.AWAIT_PAINT_JS, 10000):
            raise AssertionError(f"bqplot: move {i} did not redraw the four figures in 10 s")
        latency = page.evaluate("() => window.__t1 - window.__t0")
        page.evaluate(QUIET_JS, 300)
        settled = page.evaluate("() => { window.__bqObserver.disconnect(); "
                                "return window.__tLast - window.__t0; }")
        return {"latency_ms": latency, "settled_ms": settled}


def measure_notebook(ld, page, lab, root: Path, name: str, impls: tuple, moves: int,
                     shots: str = "") -> list[dict]:
    """Open a notebook holding the figures of ``impls`` (one kernel), run it, and move their
    ω_r sliders in turn, ``moves`` times each after a warm-up (the order rotating each move)."""
    run = ld.open_and_run(page, lab, name)
    movers = {impl: Mover(ld, page, impl) for impl in impls}
    samples = {impl: [] for impl in impls}
    for i in range(moves + 1):
        k = i % len(impls)
        for impl in impls[k:] + impls[:k]:
            s = movers[impl].move(i)
            if i:
                samples[impl].append(s)
    rows = []
    for impl in impls:
        got = samples[impl]
        row = {"implementation": impl, "notebook": name, "open_run_s": run.seconds,
               "errors": run.errors, "latency_ms": _summary([s["latency_ms"] for s in got]),
               "settled_ms": _summary([s["settled_ms"] for s in got])}
        if impl == "live":
            row["kernel_ms"] = _summary([s["kernel_ms"] for s in got])
        else:
            timings = _kernel_timings(ld, page, root, impl, moves)
            row["kernel_ms"] = _summary([t["kernel_ms"] for t in timings])
            row["send_ms"] = _summary([t["send_ms"] for t in timings])
        if impl != "bqplot":
            row["round_trip_ms"] = _summary([s["round_trip_ms"] for s in got])
            row["draw_ms"] = _summary([s["draw_ms"] for s in got])
        rows.append(row)
        if shots:
            movers[impl].anchor.scroll_into_view_if_needed()
            target = movers[impl].anchor.locator("xpath=../../..") if impl == "bqplot" \
                else movers[impl].anchor
            target.screenshot(path=str(Path(shots) / f"{name}-{impl}.png"))
    page.evaluate("() => window.jupyterapp.shell.currentWidget.sessionContext.shutdown()")
    page.wait_for_timeout(500)
    return rows


def sizes(site: str) -> dict:
    """Bytes (and gzip bytes) of each implementation's browser code."""
    def size(paths):
        data = b"".join(Path(p).read_bytes() for p in paths)
        return {"bytes": len(data), "gzip_bytes": len(gzip.compress(data, 9)), "files": len(paths)}
    live_dir = ROOT / "beamlab" / "live"
    out = {"live": size([live_dir / "live.js", live_dir / "live.css"]),
           "uplot": size([CHARTING / "uPlot.iife.min.js", CHARTING / "uPlot.min.css"]),
           "uplot_glue": size([CHARTING / "uplot_figure.js"])}
    ext = bqplot_labextension(site)
    if ext:
        out["bqplot"] = size(sorted((ext / "static").glob("*.js")))
        scales = ext.parent / "bqscales" / "static"
        if scales.is_dir():
            out["bqscales"] = size(sorted(scales.glob("*.js")))
    return out


def run(moves: int, rounds: int, site: str, shots: str = "", one_kernel: bool = False) -> dict:
    sys.path.insert(0, str(ROOT / "tests"))
    import labdriver as ld
    import nbformat

    chromium = ld.find_chromium()
    if not chromium:
        raise SystemExit("no Chromium at /usr/bin/chromium (apt-get install chromium)")
    root = Path(tempfile.mkdtemp(prefix="beamlab-charting-"))
    # Each implementation in its own notebook and kernel, in turn, the order rotating every
    # round; or (one_kernel) the three in one notebook, their moves interleaved.
    plan = []
    for r in range(rounds):
        k = r % len(IMPLEMENTATIONS)
        order = IMPLEMENTATIONS[k:] + IMPLEMENTATIONS[:k]
        for impls in ([order] if one_kernel else [(impl,) for impl in order]):
            name = f"round{r + 1}_{'_'.join(impls)}.ipynb"
            nb = nbformat.v4.new_notebook()
            nb.cells = [nbformat.v4.new_code_cell(CELLS[impl]) for impl in impls]
            nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                         "language": "python"}
            nbformat.write(nb, str(root / name))
            plan.append((r + 1, name, impls))
    env = {"PYTHONPATH": _pythonpath(site)}
    if site and (Path(site) / "share" / "jupyter").is_dir():
        env["JUPYTER_PATH"] = str(Path(site) / "share" / "jupyter")
    rows, console = [], []
    # A viewport tall enough for the three figures: no scrolling between moves (scrolling
    # made bqplot's figures relayout while the next move was timed).
    with ld.running_lab(root, extra_env=env) as lab, ld.browser(chromium, height=3600) as ctx:
        page = ctx.new_page()
        page.on("console", lambda m: console.append(m.text) if m.type == "error" else None)
        for rnd, name, impls in plan:
            try:
                got = measure_notebook(ld, page, lab, root, name, impls, moves, shots)
            except Exception as exc:  # noqa: BLE001 - a round that fails costs its rows
                got = [{"implementation": "all", "notebook": name, "error": str(exc)[:800]}]
            for row in got:
                row["round"] = rnd
                print(f"  round {rnd} {row['implementation']}: " + (
                    f"median {row['latency_ms']['median']:.1f} ms" if "latency_ms" in row
                    else row["error"]), file=sys.stderr, flush=True)
            rows += got
    return {"rows": rows, "console_errors": console[:20]}


def _fmt(d: dict | None, key: str = "median", digits: int = 1) -> str:
    return "–" if not d or d.get("n", 0) == 0 else f"{d[key]:.{digits}f}"


def format_rows(rows: list[dict]) -> str:
    head = ("round", "implementation", "median ms", "p95 ms", "min–max ms", "settled median ms",
            "kernel ms",
            "send ms", "round trip ms", "draw ms")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['round']} | {r['implementation']} | not measured: {r['error']} |")
            continue
        lat = r["latency_ms"]
        lines.append("| " + " | ".join([
            str(r["round"]), r["implementation"], _fmt(lat), _fmt(lat, "p95"),
            f"{lat['min']:.1f}–{lat['max']:.1f}", _fmt(r.get("settled_ms")),
            _fmt(r.get("kernel_ms"), digits=2),
            _fmt(r.get("send_ms"), digits=2), _fmt(r.get("round_trip_ms")),
            _fmt(r.get("draw_ms"), digits=2)]) + " |")
    return "\n".join(lines)


def format_sizes(s: dict) -> str:
    return "\n".join(f"  {k}: {v['bytes'] / 1024:.1f} KiB in {v['files']} file(s), "
                     f"{v['gzip_bytes'] / 1024:.1f} KiB gzipped" for k, v in s.items())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--moves", type=int, default=20, help="timed moves per round (20)")
    parser.add_argument("--rounds", type=int, default=2, help="rounds, each implementation "
                        "once per round, the order reversed every other round (2)")
    parser.add_argument("--site", default=default_site(),
                        help="folder with bqplot installed by pip --target (default "
                             "$CHARTING_SITE or /tmp/chartsite)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--one-kernel", action="store_true",
                        help="the three figures in one notebook and kernel, their moves "
                             "interleaved (they slow each other down: see charting.md)")
    parser.add_argument("--screenshots", default="", metavar="DIR",
                        help="save a PNG of each implementation's figure after its moves")
    args = parser.parse_args(argv)
    problems = missing(args.site)
    if problems:
        for p in problems:
            print(f"charting.py: {p}", file=sys.stderr)
        return 2
    sys.path.insert(0, str(HERE))
    import scaling

    t0 = time.monotonic()
    out = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
           "machine": scaling.machine_info(), "load_before": os.getloadavg()}
    out["one_kernel"] = args.one_kernel
    out.update(run(args.moves, args.rounds, args.site, args.screenshots, args.one_kernel))
    out["load_after"] = os.getloadavg()
    out["sizes"] = sizes(args.site)
    out["seconds"] = time.monotonic() - t0
    if args.json:
        json.dump(out, sys.stdout, indent=1, default=float)
        print()
        return 0
    print(out["date"])
    print(scaling.format_machine(out["machine"]))
    print(f"load average before {out['load_before'][0]:.1f}, after {out['load_after'][0]:.1f}")
    print()
    print(format_rows(out["rows"]))
    print()
    print("browser code:")
    print(format_sizes(out["sizes"]))
    if out["console_errors"]:
        print("\nconsole errors:\n  " + "\n  ".join(out["console_errors"]))
    print(f"\n(took {out['seconds']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
