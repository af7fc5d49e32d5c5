"""Slider latency of every interactive control in the workbook, in a real JupyterLab.

    .venv/bin/python benchmarks/sliders.py [--json] [--moves 20] [--quick] [--skip-scaling]
                                           [--only 05] [--interactions]

Starts JupyterLab on 127.0.0.1 with a token (as ``workbook.py open`` does, TCP_NODELAY
included), opens each chapter in headless Chromium through Playwright (Debian's
``/usr/bin/chromium``), runs all cells, and moves each control of each live figure ``--moves``
times (a control disabled in the figure's current mode is skipped: it does nothing), timing
each move from the event that changes the control (a key press, a click or a
selection, captured on the document before any handler) to the first paint after the figure has
redrawn (awaited, not polled, so that the harness adds no work to the page). For each figure it also builds, in a scratch
folder, the usual ``ipywidgets.interact`` + inline-matplotlib version of the same figure (the
same explorer computing the same view, drawn by :func:`beamlab.live.static.to_matplotlib`) and
times its first slider the same way in the same run: the baseline ratio.

With ``--interactions``, also the figure's own interactions of each live figure (browser only):
the cursor read-out's work per frame over 20 pointer positions per panel, and a drag-zoom of
each panel, from the button's release to the zoomed figure's paint.

Then the kernel-side cost against model size and the kernel's memory after running every
chapter (``benchmarks/scaling.py``). Prints tables, or one JSON object with ``--json``.
Nothing here is asserted: timings are measured, never tested.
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
sys.path.insert(0, str(HERE))

import labdriver as ld  # noqa: E402
import scaling  # noqa: E402

#: Targets (issue 12): every control's latency median and p95, and the kernel work's median.
TARGET_MEDIAN_MS, TARGET_P95_MS, TARGET_KERNEL_MS = 35.0, 60.0, 15.0

#: The live figures of each chapter and how to build the same explorer for the baseline:
#: "module:Class", or "module:Class@testbed" for an explorer of another testbed.
FIGURES = {
    "01_testbed.ipynb": ["beamlab.interactive.testbed:MaterialExplorer"],
    "02_mode_shapes.ipynb": ["beamlab.interactive.modes:HubInertiaExplorer"],
    "03_sensors_positive_realness.ipynb": ["beamlab.interactive.sensors:GaugeExplorer"],
    "05_hub_pd_root_locus.ipynb": ["beamlab.interactive.pd:HubPDExplorer"],
    "06_spr_weighting.ipynb": ["beamlab.interactive.spr:SPRExplorer"],
    "04_identification.ipynb": ["beamlab.interactive.identification:IdentificationExplorer"],
    "07_observers.ipynb": ["beamlab.interactive.observers:ObserverExplorer"],
    "08_step_responses.ipynb": ["beamlab.interactive.steps:StepExplorer"],
    "08b_capstone_design.ipynb": ["beamlab.interactive.capstone:CapstoneExplorer"],
    "09_fibre_phase_compensation.ipynb": ["beamlab.interactive.fibre:SlewExplorer@vt_fiber1989"],
    # The slew explorer has no slider (one menu), so only the LQR figure gets a baseline;
    # both figures' controls are measured live.
    "10_pzt_lqr_drivetrain.ipynb": ["beamlab.interactive.pzt:LqrExplorer@rpi_pzt1994"],
}

BASELINE_CELL = '''\
%matplotlib inline
import importlib, json
import ipywidgets as w
from IPython.display import display
import beamlab
from beamlab.live.static import to_matplotlib
target, _, testbed = {target!r}.partition("@")     # "module:Class[@testbed]"
module, name = target.split(":")
explorer = getattr(importlib.import_module(module), name)(beamlab.testbed(testbed or "hughes1992"))
fig = explorer.widget

def ipy_control(spec):
    """The ipywidgets control an interact user would write for a LiveFigure control."""
    kind = spec["kind"]
    if kind == "slider":
        step = None if spec["step"] == "any" else spec["step"]
        return w.FloatSlider(value=spec["value"], min=spec["min"], max=spec["max"],
                             step=step or (spec["max"] - spec["min"]) / 200,
                             description=spec["label"])
    if kind == "logslider":
        import math
        return w.FloatLogSlider(value=spec["value"], base=10, min=math.log10(spec["min"]),
                                max=math.log10(spec["max"]), step=spec["step"],
                                description=spec["label"])
    if kind in ("toggle", "dropdown"):
        cls = w.ToggleButtons if kind == "toggle" else w.Dropdown
        return cls(options=[(l, v) for l, v in spec["options"]], value=spec["value"],
                   description=spec["label"])
    if kind == "checkbox":
        return w.Checkbox(value=spec["value"], description=spec["label"])
    return w.fixed(spec["value"])

def show(**values):
    fig.set_values(**values)
    display(to_matplotlib(fig))

w.interact(show, **{{c["name"]: ipy_control(c) for c in fig.controls}})
'''

# Baseline timing: the first paint after a new figure image has loaded into the output
# (awaited through window.__painted, as the live figures' timing in tests/labdriver.py).
_WATCH_IMG_JS = """(out) => {
  window.__t0 = null; window.__t1 = null;
  const old = out.querySelector('img');
  window.__painted = new Promise(resolve => {
    const obs = new MutationObserver(() => {
      const img = out.querySelector('img');
      if (img && img !== old) {
        obs.disconnect();
        (img.decode ? img.decode() : Promise.resolve()).catch(() => {}).then(() =>
          requestAnimationFrame(() => { window.__t1 = performance.now(); resolve(true); }));
      }
    });
    obs.observe(out, {childList: true, subtree: true});
  });
}"""


def _summary(values: list[float]) -> dict:
    values = sorted(values)
    p95 = values[min(len(values) - 1, round(0.95 * (len(values) - 1)))]
    return {"median": statistics.median(values), "p95": p95, "min": values[0],
            "max": values[-1], "n": len(values)}


def measure_interactions(name: str, k: int, widget, moves: int) -> list[dict]:
    """The cursor read-out's work per frame and a drag-zoom's latency, per panel."""
    rows = []
    for panel in range(len(ld.figure_view(widget))):
        hover = [ld.timed_hover(widget, panel, 0.05 + 0.9 * i / max(moves - 1, 1),
                                0.2 + 0.6 * (i % 5) / 4) for i in range(moves)]
        widget.page.mouse.move(1, 1)
        zoom = ld.timed_zoom(widget, panel, (0.3, 0.3), (0.6, 0.6))
        ld.reset_zoom(widget, panel)
        rows.append({"chapter": name, "figure": k, "panel": panel,
                     "hover_ms": _summary([v for v in hover if v == v]),
                     "zoom_latency_ms": zoom["latency_ms"], "zoom_draw_ms": zoom["draw_ms"]})
    widget.page.mouse.move(1, 1)        # off the figures: the next figure's controls timed alone
    return rows


def _off(widget, name: str) -> bool:
    """Whether the control's first input or button is disabled now."""
    return widget.locator(f"[data-control='{name}']").locator("input, select, button") \
        .first.is_disabled()


def _reenable(widget, control: dict, i: int) -> bool:
    """Move another slider (untimed) until a control its own move disabled (the capstone's
    "run with the hardware effects" button, once that run is shown) applies again; False if
    no slider does it in three moves."""
    others = [c for c in ld.controls(widget) if c["kind"] in ("slider", "logslider")
              and not _off(widget, c["name"])]
    for k in range(3 if others else 0):
        ld.timed_move(widget, others[0], i + k)
        if not _off(widget, control["name"]):
            return True
    return False


def measure_live(page, lab, name: str, moves: int, interactions: list | None = None) -> list[dict]:
    """Time every control of every live figure in one notebook (and, given a list, append the
    figure interactions' timings to it)."""
    ld.open_and_run(page, lab, name)
    rows = []
    for k, widget in enumerate(ld.live_widgets(page)):
        widget.scroll_into_view_if_needed()
        page.wait_for_timeout(300)
        for control in ld.controls(widget):
            if ld.is_disabled(widget, control["name"]):
                continue                               # does nothing in this mode
            samples = []
            for i in range(moves + 1):
                if _off(widget, control["name"]) and not _reenable(widget, control, i):
                    break                 # a control its own move disables, nothing to undo it
                sample = ld.timed_move(widget, control, i)
                if i:                                  # the first move is a warm-up
                    samples.append(sample)
            if not samples:
                continue
            rows.append({
                "chapter": name, "figure": k, "control": control["name"],
                "kind": control["kind"],
                "latency_ms": _summary([s["latency_ms"] for s in samples]),
                "kernel_ms": _summary([s["kernel_ms"] for s in samples]),
                "round_trip_ms": _summary([s["round_trip_ms"] for s in samples]),
                "draw_ms": _summary([s["draw_ms"] for s in samples]),
            })
        if interactions is not None:
            interactions += measure_interactions(name, k, widget, moves)
    return rows


def measure_baseline(page, lab, target: str, moves: int) -> dict:
    """Time the first slider of the interact + inline-matplotlib version of a figure."""
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(BASELINE_CELL.format(target=target))]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    name = f"baseline_{target.split(':')[1]}.ipynb"
    nbformat.write(nb, str(Path(lab.root) / name))
    ld.open_and_run(page, lab, name)
    handle = page.locator(".jp-OutputArea-output .widget-slider .noUi-handle,"
                          ".jp-OutputArea-output .widget-slider input").first
    out = page.locator(".jp-OutputArea-output .widget-output").first
    out.scroll_into_view_if_needed()
    page.evaluate(ld.ARM_JS)
    # Back and forth in runs of ten, turning at either end so that no key press is lost at a
    # slider's limit (a slider of a few steps, e.g. chapter 4's record length, or chapter 9's
    # slew of 14 steps starting at 10).
    lo, hi = (float(handle.get_attribute(a) or "nan") for a in ("aria-valuemin", "aria-valuemax"))
    right = True
    samples = []
    for i in range(moves + 1):
        value = float(handle.get_attribute("aria-valuenow") or "nan")
        if i and i % 10 == 0:
            right = not right
        if value >= hi:
            right = False
        elif value <= lo:
            right = True
        page.evaluate(_WATCH_IMG_JS, out.element_handle())
        handle.focus()
        page.keyboard.press("ArrowRight" if right else "ArrowLeft")
        if not page.evaluate(ld.AWAIT_PAINT_JS, 20000):
            raise AssertionError(f"the baseline figure of {target} did not redraw within 20 s")
        if i:                                              # the first move is a warm-up
            samples.append(page.evaluate("() => window.__t1 - window.__t0"))
    return {"target": target, "latency_ms": _summary(samples)}


def run(moves: int = 20, only: str = "", interactions: bool = False) -> dict:
    """Every chapter's controls and each figure's baseline, in one JupyterLab session."""
    scratch = Path(tempfile.mkdtemp(prefix="beamlab-bench-"))
    for nb in ld.NOTEBOOKS.glob("*.ipynb"):
        shutil.copy(nb, scratch / nb.name)     # never touch the real notebooks
    chromium = ld.find_chromium() or ld.install_chromium()
    if not chromium:
        raise SystemExit("no Chromium: install Debian's chromium package (apt-get install "
                         "chromium)")
    result = {"controls": [], "baselines": []}
    if interactions:
        result["interactions"] = []
    try:
        with ld.running_lab(scratch) as lab, ld.browser(chromium) as ctx:
            lab.root = scratch
            page = ctx.new_page()
            for name in sorted(n for n in FIGURES if n.startswith(only)):
                try:                         # a chapter that fails costs its rows, not the run
                    result["controls"] += measure_live(page, lab, name, moves,
                                                       result.get("interactions"))
                except Exception as exc:  # noqa: BLE001 - reported in the result
                    result.setdefault("errors", []).append(f"{name}: {exc}"[:500])
                    continue
                for target in FIGURES[name]:
                    try:                     # a baseline that fails costs its row, not the run
                        row = measure_baseline(page, lab, target, moves)
                    except AssertionError as exc:
                        row = {"target": target, "error": str(exc)}
                    result["baselines"].append({"chapter": name, **row})
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    for b in result["baselines"]:
        if "error" in b:
            continue
        live_rows = [r for r in result["controls"] if r["chapter"] == b["chapter"]
                     and r["kind"] in ("slider", "logslider")]
        if live_rows:
            live = live_rows[0]
            b["live_control"] = live["control"]
            b["ratio"] = b["latency_ms"]["median"] / live["latency_ms"]["median"]
    return result


def format_controls(result: dict) -> str:
    head = ("chapter", "control", "kind", "median ms", "p95 ms", "kernel ms", "round trip ms",
            "draw ms", "target")
    rows = [head]
    for r in result["controls"]:
        ok = r["latency_ms"]["median"] <= TARGET_MEDIAN_MS \
            and r["latency_ms"]["p95"] <= TARGET_P95_MS \
            and r["kernel_ms"]["median"] <= TARGET_KERNEL_MS
        rows.append((r["chapter"], r["control"], r["kind"], f"{r['latency_ms']['median']:.1f}",
                     f"{r['latency_ms']['p95']:.1f}", f"{r['kernel_ms']['median']:.2f}",
                     f"{r['round_trip_ms']['median']:.1f}", f"{r['draw_ms']['median']:.1f}",
                     "met" if ok else "MISSED"))
    widths = [max(len(str(row[j])) for row in rows) for j in range(len(head))]
    lines = ["| " + " | ".join(str(c).ljust(w) for c, w in zip(row, widths)) + " |"
             for row in rows]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    lines.append("")
    lines.append("Baseline (ipywidgets.interact + inline matplotlib, same figure, same run):")
    for b in result["baselines"]:
        if "error" in b:
            lines.append(f"  {b['chapter']}: not measured ({b['error']})")
            continue
        lines.append(f"  {b['chapter']}: median {b['latency_ms']['median']:.0f} ms, p95 "
                     f"{b['latency_ms']['p95']:.0f} ms; live '{b.get('live_control')}' is "
                     f"{b.get('ratio', float('nan')):.1f}x faster")
    for error in result.get("errors", []):
        lines.append(f"  not measured: {error}")
    if result.get("interactions"):
        lines += ["", "Figure interactions (browser only): read-out work per frame, drag-zoom "
                  "release to paint:"]
        for r in result["interactions"]:
            lines.append(f"  {r['chapter']} figure {r['figure']} panel {r['panel']}: read-out "
                         f"median {r['hover_ms']['median']:.2f} ms (max "
                         f"{r['hover_ms']['max']:.2f}); zoom {r['zoom_latency_ms']:.1f} ms "
                         f"(draw {r['zoom_draw_ms']:.1f} ms)")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--moves", type=int, default=20, help="moves per control (20)")
    parser.add_argument("--quick", action="store_true", help="fewer repeats in the scaling")
    parser.add_argument("--only", default="", help="only chapters whose file starts so")
    parser.add_argument("--skip-scaling", action="store_true",
                        help="only the slider latencies")
    parser.add_argument("--interactions", action="store_true",
                        help="also time the cursor read-out and drag-zoom of each figure")
    args = parser.parse_args(argv)
    t0 = time.monotonic()
    out = {"date": time.strftime("%Y-%m-%d"), "machine": scaling.machine_info()}
    out["sliders"] = run(args.moves, args.only, args.interactions)
    if not args.skip_scaling:
        out["scaling"] = scaling.run_scaling(repeats=3 if args.quick else 7)
        out["memory"] = scaling.chapter_memory()
    out["seconds"] = time.monotonic() - t0
    if args.json:
        json.dump(out, sys.stdout, indent=1, default=float)
        print()
        return 0
    print(scaling.format_machine(out["machine"]))
    print()
    print(format_controls(out["sliders"]))
    if "scaling" in out:
        print()
        print(scaling.format_scaling(out["scaling"]))
        print()
        print(scaling.format_memory(out["memory"]))
    print(f"\n(benchmark took {out['seconds']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
