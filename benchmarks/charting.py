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

Each implementation's ω_r slider is moved ``--moves`` times after one warm-up (arrow keys, 10
right then 10 left, as ``benchmarks/sliders.py``), timed from the key press (captured on the
document before any handler) to the first animation frame after the figure has redrawn:
``live`` and ``uplot`` set ``data-frame`` after drawing (uPlot's ``draw`` hook of every panel
the update touched); for ``bqplot``, after each of the four figures' SVG has changed (the step's
and the command's path ``d``, and the pole markers of both s-plane views). The implementations
take turns, in reversed order every other round, so that the machine's load falls on them
alike. Kernel ms: the explorer's update and the comparison of series (as LiveFigure's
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
          "explorer = HubPDExplorer(beamlab.testbed('hughes1992'))\n")
CELLS = {
    "live": _SETUP + "display(explorer.widget)\n",
    "uplot": (f"import sys\nsys.path.insert(0, {str(CHARTING)!r})\nimport uplot_figure\n" + _SETUP
              + "fig = uplot_figure.from_pd_explorer(explorer)\ndisplay(fig)\n"),
    "bqplot": (f"import sys\nsys.path.insert(0, {str(CHARTING)!r})\nimport bq_figure\n" + _SETUP
               + "fig = bq_figure.from_pd_explorer(explorer)\ndisplay(fig.widget)\n"),
}

# bqplot: window.__painted resolves at the first animation frame after all four figures'
# SVG has changed (the step's and the command's path, the s-plane views' pole markers).
_WATCH_BQ_JS = """() => {
  window.__t0 = null; window.__t1 = null;
  const figs = [0, 1, 2, 3].map(k => document.querySelector(`.charting-bq-${k}`));
  const need = new Set([0, 1, 2, 3]);
  window.__painted = new Promise(resolve => {
    const obs = new MutationObserver(records => {
      for (const r of records) {
        const k = figs.findIndex(f => f.contains(r.target));
        if (k < 0) continue;
        if (k < 2 || (r.type === 'attributes' && r.attributeName === 'd')) need.delete(k);
      }
      if (!need.size) {
        obs.disconnect();
        requestAnimationFrame(() => { window.__t1 = performance.now(); resolve(true); });
      }
    });
    for (const f of figs) obs.observe(f, {attributes: true, childList: true, subtree: true});
  });
}"""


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


def _kernel_timings(ld, page, root: Path, name: str, moves: int) -> list[dict]:
    path = root / f"{name}.timings.json"
    ld.run_in_kernel(page, f"import json; json.dump(fig.timings, open({str(path)!r}, 'w'))")
    return json.loads(path.read_text())[-moves:]


def measure(ld, page, lab, root: Path, impl: str, name: str, moves: int,
            shots: str = "") -> dict:
    """Open one implementation's notebook, run it, time ``moves`` moves of its ω_r slider."""
    run = ld.open_and_run(page, lab, name)
    samples = []
    if impl in ("live", "uplot"):
        css = ".beamlab-live" if impl == "live" else ".charting-uplot"
        widget = page.locator(f".jp-OutputArea-output {css}").first
        widget.scroll_into_view_if_needed()
        page.wait_for_function("el => Number(el.dataset.frame || 0) >= 1",
                               arg=widget.element_handle(), timeout=20000)
        page.wait_for_timeout(300)
        for i in range(moves + 1):
            s = ld.timed_move(widget, CONTROL, i)
            if i:
                samples.append(s)
    else:
        handle = page.locator(".jp-OutputArea-output .widget-slider .noUi-handle").first
        page.locator(".charting-bq-3").first.wait_for(state="visible", timeout=20000)
        page.locator(".charting-bq-0").first.scroll_into_view_if_needed()
        page.wait_for_timeout(300)
        page.evaluate(ld.ARM_JS)
        lo, hi = (float(handle.get_attribute(a)) for a in ("aria-valuemin", "aria-valuemax"))
        for i in range(moves + 1):
            value = float(handle.get_attribute("aria-valuenow"))
            right = (i // 10) % 2 == 0
            right = False if value >= hi else True if value <= lo else right
            page.evaluate(_WATCH_BQ_JS)
            handle.focus()
            page.keyboard.press("ArrowRight" if right else "ArrowLeft")
            if not page.evaluate(ld.AWAIT_PAINT_JS, 10000):
                raise AssertionError(f"bqplot: move {i} did not redraw the four figures in 10 s")
            if i:
                samples.append({"latency_ms": page.evaluate("() => window.__t1 - window.__t0")})
    row = {"implementation": impl, "notebook": name, "open_run_s": run.seconds,
           "errors": run.errors, "latency_ms": _summary([s["latency_ms"] for s in samples])}
    if impl == "live":
        row["kernel_ms"] = _summary([s["kernel_ms"] for s in samples])
        row["round_trip_ms"] = _summary([s["round_trip_ms"] for s in samples])
        row["draw_ms"] = _summary([s["draw_ms"] for s in samples])
    else:
        timings = _kernel_timings(ld, page, root, name, moves)
        row["kernel_ms"] = _summary([t["kernel_ms"] for t in timings])
        row["send_ms"] = _summary([t["send_ms"] for t in timings])
        if impl == "uplot":
            row["round_trip_ms"] = _summary([s["round_trip_ms"] for s in samples])
            row["draw_ms"] = _summary([s["draw_ms"] for s in samples])
    if shots:
        target = page.locator(".charting-bq-0").first.locator("xpath=../../..") if impl == "bqplot" \
            else widget
        target.screenshot(path=str(Path(shots) / f"{name}.png"))
    page.evaluate("() => window.jupyterapp.shell.currentWidget.sessionContext.shutdown()")
    page.wait_for_timeout(500)
    return row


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


def run(moves: int, rounds: int, site: str, shots: str = "") -> dict:
    sys.path.insert(0, str(ROOT / "tests"))
    import labdriver as ld
    import nbformat

    chromium = ld.find_chromium()
    if not chromium:
        raise SystemExit("no Chromium at /usr/bin/chromium (apt-get install chromium)")
    root = Path(tempfile.mkdtemp(prefix="beamlab-charting-"))
    order = []
    for r in range(rounds):
        impls = IMPLEMENTATIONS if r % 2 == 0 else IMPLEMENTATIONS[::-1]
        for impl in impls:
            name = f"{impl}_round{r + 1}.ipynb"
            nb = nbformat.v4.new_notebook()
            nb.cells = [nbformat.v4.new_code_cell(CELLS[impl])]
            nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                         "language": "python"}
            nbformat.write(nb, str(root / name))
            order.append((r + 1, impl, name))
    env = {"PYTHONPATH": _pythonpath(site)}
    if site and (Path(site) / "share" / "jupyter").is_dir():
        env["JUPYTER_PATH"] = str(Path(site) / "share" / "jupyter")
    rows, console = [], []
    with ld.running_lab(root, extra_env=env) as lab, ld.browser(chromium) as ctx:
        page = ctx.new_page()
        page.on("console", lambda m: console.append(m.text) if m.type == "error" else None)
        for rnd, impl, name in order:
            try:
                row = measure(ld, page, lab, root, impl, name, moves, shots)
            except Exception as exc:  # noqa: BLE001 - an implementation that fails costs its row
                row = {"implementation": impl, "notebook": name, "error": str(exc)[:800]}
            row["round"] = rnd
            rows.append(row)
            print(f"  round {rnd} {impl}: " + (f"median {row['latency_ms']['median']:.1f} ms"
                                              if "latency_ms" in row else row["error"]),
                  file=sys.stderr, flush=True)
    return {"rows": rows, "console_errors": console[:20]}


def _fmt(d: dict | None, key: str = "median", digits: int = 1) -> str:
    return "–" if not d or d.get("n", 0) == 0 else f"{d[key]:.{digits}f}"


def format_rows(rows: list[dict]) -> str:
    head = ("round", "implementation", "median ms", "p95 ms", "min–max ms", "kernel ms",
            "send ms", "round trip ms", "draw ms")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['round']} | {r['implementation']} | not measured: {r['error']} |")
            continue
        lat = r["latency_ms"]
        lines.append("| " + " | ".join([
            str(r["round"]), r["implementation"], _fmt(lat), _fmt(lat, "p95"),
            f"{lat['min']:.1f}–{lat['max']:.1f}", _fmt(r.get("kernel_ms"), digits=2),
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
    out.update(run(args.moves, args.rounds, args.site, args.screenshots))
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
