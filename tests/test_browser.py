"""Every notebook of the student edition in a real JupyterLab, in headless Chromium, as a
student opens it: runs clean, every exercise check says "not done yet", widgets render, every
control updates its figure when moved, and every slew animation draws and plays.

It builds the student edition (``beamlab.student.build``) into a temporary folder, starts
JupyterLab there on 127.0.0.1 with a token in a throwaway home, opens each notebook in a
fresh workspace, runs all cells, and fails on any error output, any "Error displaying
widget", any uncaught page error or console error from the workbook's own code, an exercise
check that does not say "not done yet", or a control that does not update its figure when
moved once. One screenshot per notebook (and per live figure) goes to
``test-output/browser/``. The instructor's edition runs under nbval; the student edition's
static properties (no solution left, placeholders and checks kept) are
``tests/test_student_edition.py``'s.

Chromium is Debian's package; under ``CI=true`` the test installs it with apt-get when it is
missing and must run. Elsewhere (a student's laptop without Chromium) it skips, saying why.
"""
import json
import math
import os
import re
import struct
from pathlib import Path

import pytest

import labdriver as ld
from beamlab.student import build

OUT = ld.ROOT / "test-output" / "browser"
NOTEBOOKS = sorted(p.name for p in ld.NOTEBOOKS.glob("*.ipynb"))
ON_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _chromium():
    path = ld.find_chromium() or (ld.install_chromium() if ON_CI or os.geteuid() == 0 else None)
    if path:
        return path
    reason = ("no Chromium found and it could not be installed (Debian's `chromium` package; "
              "as root: apt-get install chromium)")
    if ON_CI:
        pytest.fail("the browser test must run under CI: " + reason)
    pytest.skip(reason)


#: Every code cell's outputs as text, read from the notebook's model (not the page: JupyterLab
#: does not keep cells far outside the viewport in the DOM).
_OUTPUT_TEXT_JS = """() => {
  const cells = window.jupyterapp.shell.currentWidget.content.model.cells;
  const out = [];
  for (let i = 0; i < cells.length; i++) {
    const c = cells.get(i);
    if (c.type !== 'code') continue;
    for (const o of c.outputs.toJSON()) {
      if (o.text) out.push([].concat(o.text).join(''));
      if (o.data && o.data['text/plain']) out.push([].concat(o.data['text/plain']).join(''));
    }
  }
  return out.join('\\n');
}"""


def _exercise_count(name: str) -> int:
    """Exercise cells of the instructor's notebook ``name`` (cells with a worked solution)."""
    nb = json.loads((ld.NOTEBOOKS / name).read_text())
    return sum("# BEGIN SOLUTION" in "".join(c["source"]) for c in nb["cells"])


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    chromium = _chromium()
    try:
        import playwright  # noqa: F401
    except ImportError:
        if ON_CI:
            pytest.fail("playwright is not installed (it is in environment.txt)")
        pytest.skip("playwright is not installed")
    OUT.mkdir(parents=True, exist_ok=True)
    edition = tmp_path_factory.mktemp("student")
    report = build(ld.NOTEBOOKS, edition)
    assert report.ok and sorted(report.written) == NOTEBOOKS, report
    with ld.running_lab(notebook_dir=edition) as lab, ld.browser(chromium) as ctx:
        pg = ctx.new_page()
        pg.lab = lab
        pg.problems = []
        # Our own code's failures: uncaught exceptions, and console errors that are not
        # JupyterLab's own start-up noise (e.g. the offline news/extension manager fetches).
        pg.on("pageerror", lambda exc: pg.problems.append(f"page error: {exc}"))
        pg.on("console", lambda m: pg.problems.append(f"console: {m.text}")
              if m.type == "error" and _ours(m) else None)
        yield pg


def _ours(message) -> bool:
    where = (message.location or {}).get("url", "") + " " + message.text
    return any(k in where for k in ("beamlab", "anywidget", "live.js", "Error displaying",
                                    "widget"))


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_in_jupyterlab(page, name):
    """The student's notebook runs clean in JupyterLab, every exercise check says "not done
    yet" (the solutions are out), and each live control updates its figure."""
    before = len(page.problems)
    run = ld.open_and_run(page, page.lab, name)
    stem = Path(name).stem
    page.screenshot(path=str(OUT / f"{stem}.png"))
    assert not run.errors, f"{name}: error outputs in JupyterLab:\n" + "\n".join(run.errors)
    shown = page.evaluate(_OUTPUT_TEXT_JS)
    assert shown.count("not done yet") >= _exercise_count(name), (
        f"{name}: {shown.count('not done yet')} checks say 'not done yet', "
        f"{_exercise_count(name)} exercises")
    widgets = ld.live_widgets(page)
    for k, widget in enumerate(widgets):
        widget.scroll_into_view_if_needed()
        page.wait_for_timeout(300)
        assert int(widget.get_attribute("data-frame") or 0) >= 1, f"{name}: figure {k} not drawn"
        for i, control in enumerate(ld.controls(widget)):
            if ld.is_disabled(widget, control["name"]):   # it does nothing in this mode
                continue
            result = ld.timed_move(widget, control, i)
            assert result["seq_after"] > result["seq_before"], (
                f"{name}: moving {control['name']} did not reach the kernel")
            assert not result["status"].startswith("cannot show"), (
                f"{name}: moving {control['name']} failed: {result['status']}")
        widget.screenshot(path=str(OUT / f"{stem}-figure{k}.png"))
    for k, anim in enumerate(page.query_selector_all(".beamlab-animation")):
        # The slew animation (beamlab.animation): its script ran, drew, and plays.
        anim.scroll_into_view_if_needed()
        assert anim.query_selector("canvas"), f"{name}: animation {k} did not draw (no canvas)"
        start = anim.get_attribute("data-frame")
        anim.query_selector("button.beamlab-anim-play").click()
        try:                # a few frames at its slow-motion default; a loaded machine is slow
            page.wait_for_function("([el, start]) => el.dataset.frame !== start",
                                   arg=[anim, start], timeout=5000)
        except Exception:  # noqa: BLE001 - said as the assertion below
            pass
        assert anim.get_attribute("data-frame") != start, f"{name}: animation {k} does not play"
        anim.screenshot(path=str(OUT / f"{stem}-animation{k}.png"))
    assert page.problems[before:] == [], "\n".join(page.problems[before:])


def test_dragging_coalesces_to_the_latest_value(page):
    """A burst of 20 slider events makes fewer kernel updates, and the last value wins."""
    ld.open_and_run(page, page.lab, "02_mode_shapes.ipynb")
    widget = ld.live_widgets(page)[0]
    widget.scroll_into_view_if_needed()
    result = ld.drag(widget, "hub_inertia", n=20)
    assert 1 <= result["updates"] < result["events"], result
    assert math.isclose(result["kernel_value"], 10 ** result["last_position"], rel_tol=1e-9)


def test_figure_interactions(page):
    """Chapter 2's live figure, as a student uses it: the cursor read-out names the nearest
    curve point with its units; a drag zooms one panel (its tick labels change) and the zoom
    survives a slider move; a double-click and the reset button restore the panel's own
    limits; the PNG button downloads the view; a typed value is set exactly, or clamped, or
    refused with a message; a control the kernel disables greys out; a long status wraps
    inside the figure."""
    name = "02_mode_shapes.ipynb"
    if ld.current_notebook(page) != name:          # the test above leaves it open
        ld.open_and_run(page, page.lab, name)
    before = len(page.problems)
    widget = ld.live_widgets(page)[0]
    widget.scroll_into_view_if_needed()

    # Cursor read-out over the frequency panel (log-log), with the axes' units.
    text = ld.hover(widget, panel=1, fx=0.15, fy=0.6)      # away from the slider's dot
    assert re.fullmatch(r"mode \d: hub inertia Iₕ = [\d.]+(e\u2212?\d+)? kg m², "
                        r"natural frequency = [\d.]+ Hz", text), text
    widget.screenshot(path=str(OUT / "02_mode_shapes-readout.png"))
    page.mouse.move(1, 1)
    widget.locator(".beamlab-cursor").wait_for(state="hidden", timeout=5000)

    # Drag-to-zoom on the log-log panel; the other panel keeps its limits.
    view0 = ld.figure_view(widget)
    view1 = ld.drag_zoom(widget, 1, (0.2, 0.2), (0.6, 0.7))
    (lo, hi), (zlo, zhi) = view0[1]["xlim"], view1[1]["xlim"]
    assert lo < zlo < zhi < hi and view1[1]["ylim"] != view0[1]["ylim"], view1[1]
    assert view1[1]["xticks"] != view0[1]["xticks"] and view1[1]["yticks"] != view0[1]["yticks"]
    assert view1[0]["xlim"] == view0[0]["xlim"] and not view1[0]["zoomed"]
    # The zoom survives an update from a slider move.
    result = ld.timed_move(widget, {"name": "hub_inertia", "kind": "logslider"})
    assert result["seq_after"] > result["seq_before"]
    assert ld.figure_view(widget)[1]["xlim"] == view1[1]["xlim"]
    # A double-click restores the panel's own limits.
    restored = ld.double_click(widget, 1)[1]
    assert restored["xlim"] == view0[1]["xlim"] and restored["xticks"] == view0[1]["xticks"]
    # A zoom of the linear panel, undone by the reset button.
    assert ld.drag_zoom(widget, 0, (0.1, 0.1), (0.5, 0.5))[0]["xlim"] != view0[0]["xlim"]
    assert ld.reset_zoom(widget, 0)[0]["xlim"] == view0[0]["xlim"]

    # PNG export: a download of the whole canvas at the device pixel ratio.
    with page.expect_download(timeout=10000) as download:
        widget.locator(".beamlab-tools button", has_text="PNG").click()
    data = Path(download.value.path()).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, len(data)
    width, height = struct.unpack(">II", data[16:24])
    dpr, css = page.evaluate("() => window.devicePixelRatio"), widget.locator("canvas.beamlab-canvas")
    assert (width, height) == tuple(round(dpr * v) for v in
                                    css.evaluate("c => [c.clientWidth, c.clientHeight]"))
    assert download.value.suggested_filename.endswith(".png")

    # Typed values: exact, clamped with a message, or refused with one.
    values = lambda: json.loads(widget.get_attribute("data-values"))  # noqa: E731
    seq = int(widget.get_attribute("data-seq"))
    assert ld.type_value(widget, "hub_inertia", "0.5") == ""
    page.wait_for_function("([el, s]) => Number(el.dataset.seq) > s",
                           arg=[widget.element_handle(), seq], timeout=10000)
    assert values()["hub_inertia"] == 0.5
    assert "not a number" in ld.type_value(widget, "hub_inertia", "half")
    note = ld.type_value(widget, "hub_inertia", "1e9")
    assert "is outside" in note and "kg m²" in note, note
    page.wait_for_function("el => JSON.parse(el.dataset.values).hub_inertia !== 0.5",
                           arg=widget.element_handle(), timeout=10000)
    top = widget.locator("[data-control='hub_inertia'] input[type=range]").evaluate(
        "s => 10 ** Number(s.max)")
    assert math.isclose(values()["hub_inertia"], top, rel_tol=1e-9)

    def from_kernel(call: str, until_js: str) -> None:
        """Call ``call`` on this figure's LiveFigure in the kernel; wait for ``until_js``."""
        ld.run_in_kernel(page, "import gc\nfrom beamlab.live import LiveFigure\n"
                               f"[f.{call} for f in gc.get_objects()"
                               " if isinstance(f, LiveFigure) and 'hub_inertia' in f.values]")
        page.wait_for_function(until_js, arg=widget.element_handle(), timeout=10000)

    # A control disabled from the kernel (LiveFigure.set_disabled) greys out, and back.
    from_kernel("set_disabled('mode', True)",
                "el => el.querySelector(\"[data-control='mode'] button\").disabled")
    assert ld.is_disabled(widget, "mode") and not ld.is_disabled(widget, "hub_inertia")
    from_kernel("set_disabled('mode', False)",
                "el => !el.querySelector(\"[data-control='mode'] button\").disabled")
    # A long status (chapter 8's diverging LQE design says what happened to each controller)
    # is wrapped inside the figure, not cut off at its edges; a short one stays one line.
    status = ("PD and PD + SPR: the sampled loop does NOT settle (it diverges or rings on in a "
              "limit cycle) · " * 4).strip()
    from_kernel(f"show_status({status!r})", "el => Number(el.dataset.statusLines) > 1")
    assert 1 < int(widget.get_attribute("data-status-lines")) <= 6
    assert int(widget.get_attribute("data-status-width")) <= css.evaluate("c => c.clientWidth")
    widget.screenshot(path=str(OUT / "02_mode_shapes-status.png"))
    from_kernel("show_status('amplifier saturated')", "el => el.dataset.statusLines === '1'")
    from_kernel("show_status('')", "el => el.dataset.statusLines === '0'")
    widget.screenshot(path=str(OUT / "02_mode_shapes-interactions.png"))
    assert page.problems[before:] == [], "\n".join(page.problems[before:])
