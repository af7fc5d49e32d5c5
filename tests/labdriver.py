"""Drive the workbook in a real JupyterLab with headless Chromium (Playwright).

Used by the browser test (``tests/test_browser.py``) and the slider benchmark
(``benchmarks/sliders.py``). JupyterLab runs on 127.0.0.1 with a random token, in a throwaway
home, with ``window.jupyterapp`` exposed so that cells can be run by command. Chromium is
Debian's (``/usr/bin/chromium``); Playwright's own browser download does not work here.
"""
from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

from beamlab.labserver import SERVER_ARG

ROOT = Path(__file__).resolve().parent.parent


def _launcher_settings() -> dict:
    """The JupyterLab settings ``workbook.py open`` writes (its LAB_OVERRIDES, which say
    why), so that the tests and the benchmark run the lab a student gets."""
    spec = importlib.util.spec_from_file_location("beamlab_launcher", ROOT / "workbook.py")
    launcher = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(launcher)
    return launcher.LAB_OVERRIDES


LAB_OVERRIDES = _launcher_settings()
NOTEBOOKS = ROOT / "notebooks"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def find_chromium() -> str | None:
    """Path of a usable Chromium, or None."""
    for candidate in (CHROMIUM, shutil.which("chromium"), shutil.which("chromium-browser")):
        if candidate and Path(candidate).exists():
            return candidate
    return None


def install_chromium() -> str | None:
    """Install Debian's chromium with apt-get (as root); return its path or None."""
    if find_chromium():
        return find_chromium()
    if os.geteuid() != 0 or not shutil.which("apt-get"):
        return None
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "update", "-qq"], env=env, check=False,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    subprocess.run(["apt-get", "install", "-y", "-qq", "chromium"], env=env, check=False,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return find_chromium()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Lab:
    """A running JupyterLab server."""

    url: str
    token: str
    process: subprocess.Popen
    home: Path
    log: Path

    def notebook_url(self, name: str) -> str:
        # ?reset: a fresh workspace, so no restored tabs hold hidden copies of cells
        return f"{self.url}lab/tree/{name}?reset&token={self.token}"


@contextlib.contextmanager
def running_lab(notebook_dir: Path = NOTEBOOKS, python: str = sys.executable,
                timeout_s: float = 60.0, extra_args=(), extra_env=None):
    """Start JupyterLab on 127.0.0.1 with a token; stop it (and its kernels) on exit."""
    home = Path(tempfile.mkdtemp(prefix="beamlab-lab-"))
    env = dict(os.environ)
    env.update(HOME=str(home), JUPYTER_CONFIG_DIR=str(home / "config"),
               JUPYTER_DATA_DIR=str(home / "data"), JUPYTER_RUNTIME_DIR=str(home / "runtime"),
               IPYTHONDIR=str(home / "ipython"), MPLCONFIGDIR=str(home / "mpl"),
               JUPYTER_PLATFORM_DIRS="1")
    # As `workbook.py open`: one BLAS thread for the kernels unless told otherwise.
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    settings = home / "lab-settings"
    settings.mkdir()
    (settings / "overrides.json").write_text(json.dumps(LAB_OVERRIDES))
    env["JUPYTERLAB_SETTINGS_DIR"] = str(home / "user-settings")
    token, port = secrets.token_urlsafe(24), _free_port()
    cmd = [python, "-m", "jupyter", "lab", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
           "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}",
           "--LabApp.expose_app_in_browser=True", f"--ServerApp.root_dir={notebook_dir}",
           f"--LabServerApp.app_settings_dir={settings}",
           # TCP_NODELAY on kernel websockets, as `workbook.py open` (beamlab/labserver.py)
           SERVER_ARG]
    if os.geteuid() == 0:
        cmd.append("--allow-root")
    cmd += list(extra_args)
    env.update(extra_env or {})
    log = home / "lab.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    lab = Lab(url=f"http://127.0.0.1:{port}/", token=token, process=proc, home=home, log=log)
    try:
        deadline = time.monotonic() + timeout_s
        while True:
            if proc.poll() is not None:
                raise RuntimeError(f"JupyterLab exited ({proc.returncode}):\n{log.read_text()}")
            try:
                with urllib.request.urlopen(f"{lab.url}api/status?token={token}", timeout=2):
                    break
            except (urllib.error.URLError, ConnectionError, OSError):
                if time.monotonic() > deadline:
                    raise RuntimeError(f"JupyterLab did not start:\n{log.read_text()}")
                time.sleep(0.3)
        yield lab
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
        shutil.rmtree(home, ignore_errors=True)


@contextlib.contextmanager
def browser(chromium: str | None = None, width: int = 1280, height: int = 1600):
    """A headless Chromium page (Playwright persistent context); closed on exit."""
    from playwright.sync_api import sync_playwright

    profile = tempfile.mkdtemp(prefix="beamlab-chromium-")
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            profile, executable_path=chromium or find_chromium(), headless=True,
            args=CHROMIUM_ARGS, viewport={"width": width, "height": height})
        try:
            yield ctx
        finally:
            ctx.close()
            shutil.rmtree(profile, ignore_errors=True)


@dataclass
class NotebookRun:
    """What opening a notebook and running all its cells showed."""

    name: str
    errors: list[str] = field(default_factory=list)        # error outputs, widget failures
    console_errors: list[str] = field(default_factory=list)
    n_widgets: int = 0
    seconds: float = 0.0


KERNEL_IDLE_JS = """() => {
  const app = window.jupyterapp; if (!app) return false;
  const w = app.shell.currentWidget;
  if (!w || !w.sessionContext || !w.sessionContext.session) return false;
  const k = w.sessionContext.session.kernel;
  return !!k && k.status === 'idle' && !w.sessionContext.pendingInput;
}"""

ALL_DONE_JS = """() => {
  const w = window.jupyterapp.shell.currentWidget;
  const cells = w.content.widgets.filter(c => c.model.type === 'code');
  const busy = cells.some(c => { const p = c.node.querySelector('.jp-InputPrompt');
                                 return p && p.textContent.includes('*'); });
  const k = w.sessionContext.session.kernel;
  return !busy && k.status === 'idle' && cells.every(c => c.model.executionCount !== null);
}"""


def open_and_run(page, lab: Lab, name: str, timeout_s: float = 180.0) -> NotebookRun:
    """Open ``name`` in a fresh workspace, run all cells, wait until done; report problems."""
    run = NotebookRun(name)
    t0 = time.monotonic()
    page.goto(lab.notebook_url(name))
    page.wait_for_function(KERNEL_IDLE_JS, timeout=timeout_s * 1000, polling=200)
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    page.wait_for_timeout(500)
    page.wait_for_function(ALL_DONE_JS, timeout=timeout_s * 1000, polling=250)
    page.wait_for_timeout(1500)        # widget views render after the kernel goes idle
    run.seconds = time.monotonic() - t0
    run.errors += page.eval_on_selector_all(
        ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']",
        "els => els.map(e => e.innerText).filter(t => /Error|Traceback/.test(t))")
    run.errors += page.eval_on_selector_all(
        ".jp-OutputArea-output", "els => els.map(e => e.innerText)"
        ".filter(t => t.includes('Error displaying widget') || t.includes('Traceback'))")
    run.n_widgets = page.eval_on_selector_all(
        ".jp-OutputArea-output .widget-vbox, .jp-OutputArea-output .beamlab-live",
        "els => els.length")
    return run


# --- driving LiveFigure controls -------------------------------------------------------------

ARM_JS = """() => {
  if (window.__beamlabArmed) return;
  window.__beamlabArmed = true;
  window.__t0 = null;
  // The first event that changes a control starts the clock (capture phase: before any
  // handler): a key press, a click, a selection. A click, not the mouse button going down:
  // a button acts on release, and the time the button is held (Playwright's two protocol
  // round trips here, a person's finger) is not the figure's latency.
  for (const type of ['keydown', 'click', 'input', 'change']) {
    document.addEventListener(type, () => { if (window.__t0 === null) window.__t0 = performance.now(); }, true);
  }
}"""

# Arms a watch on one figure: window.__painted resolves at the first animation frame after the
# figure has redrawn (the next paint). Awaited, not polled: a polling predicate (Playwright's
# polling="raf") runs on the page's main thread every frame and forces frames of its own, which
# on a slow machine added a fifth to the latency it measured (chapter 5's ω_r: 73 ms polled, 59
# awaited, the same code).
_WATCH_JS = """(el) => {
  window.__t0 = null; window.__t1 = null;
  const start = Number(el.dataset.frame);
  window.__painted = new Promise(resolve => {
    const obs = new MutationObserver(() => {
      if (Number(el.dataset.frame) > start) {
        obs.disconnect();
        requestAnimationFrame(() => { window.__t1 = performance.now(); resolve(true); });
      }
    });
    obs.observe(el, {attributes: true, attributeFilter: ['data-frame']});
  });
}"""
# Waits for window.__painted (or gives up after ms): true if the figure redrew.
AWAIT_PAINT_JS = """(ms) => Promise.race([window.__painted,
  new Promise(resolve => setTimeout(() => resolve(false), ms))])"""


def live_widgets(page):
    """The LiveFigure views on the page, in document order."""
    loc = page.locator(".jp-OutputArea-output .beamlab-live")
    return [loc.nth(i) for i in range(loc.count())]


def controls(widget) -> list[dict]:
    """[{name, kind}] of a LiveFigure view's controls."""
    return widget.evaluate("el => Array.from(el.querySelectorAll('[data-control]'))"
                           ".map(c => ({name: c.dataset.control, kind: c.dataset.kind}))")


def is_disabled(widget, name: str) -> bool:
    """Whether a control is disabled now (greyed, and every element of it disabled)."""
    return widget.evaluate("""(el, name) => {
      const c = el.querySelector(`[data-control='${name}']`);
      const parts = Array.from(c.querySelectorAll('input, select, button'));
      return c.getAttribute('aria-disabled') === 'true' && parts.every(p => p.disabled);
    }""", name)


def move(widget, control: dict, i: int = 0) -> None:
    """Move one control once (the i-th move: sliders go right 10 times, then left)."""
    c = widget.locator(f"[data-control='{control['name']}']")
    kind = control["kind"]
    if kind in ("slider", "logslider"):
        slider = c.locator("input[type=range]")
        value, lo, hi = slider.evaluate("s => [Number(s.value), Number(s.min), Number(s.max)]")
        right = (i // 10) % 2 == 0
        if value >= hi:          # at an end, a key towards it would change nothing
            right = False
        elif value <= lo:
            right = True
        slider.focus()
        c.page.keyboard.press("ArrowRight" if right else "ArrowLeft")
    elif kind == "toggle":
        buttons = c.locator("button")
        n = buttons.count()
        pressed = [j for j in range(n) if "pressed" in (buttons.nth(j).get_attribute("class") or "")]
        nxt = ((pressed[0] if pressed else 0) + 1) % n
        buttons.nth(nxt).click()
    elif kind == "dropdown":
        sel = c.locator("select")
        n = sel.locator("option").count()
        current = sel.evaluate("s => s.selectedIndex")
        sel.select_option(index=(current + 1) % n)
    elif kind in ("checkbox", "button"):
        c.locator("input, button").first.click()
    else:
        raise ValueError(f"unknown control kind {kind!r}")


def timed_move(widget, control: dict, i: int = 0, timeout_ms: float = 10000) -> dict:
    """Move a control once and time input event → the updated figure's next paint."""
    page = widget.page
    page.evaluate(ARM_JS)
    seq0 = int(widget.get_attribute("data-seq") or 0)
    handle = widget.element_handle()
    page.evaluate(_WATCH_JS, handle)
    move(widget, control, i)
    if not page.evaluate(AWAIT_PAINT_JS, timeout_ms):   # name the control: "a timeout" says nothing
        raise AssertionError(f"moving control {control['name']!r} ({control['kind']}, move {i}) "
                             f"did not redraw its figure within {timeout_ms} ms")
    out = page.evaluate("() => ({latency_ms: window.__t1 - window.__t0})")
    out.update(kernel_ms=float(widget.get_attribute("data-kernel-ms") or "nan"),
               round_trip_ms=float(widget.get_attribute("data-round-trip-ms") or "nan"),
               draw_ms=float(widget.get_attribute("data-draw-ms") or "nan"),
               seq_before=seq0, seq_after=int(widget.get_attribute("data-seq") or 0),
               status=widget.get_attribute("data-status") or "")
    return out


def wait_settled(widget, quiet_ms: int = 400, timeout_ms: int = 10000) -> None:
    """Wait until the view's seq has not changed for ``quiet_ms``."""
    page = widget.page
    last, still, waited = widget.get_attribute("data-seq"), 0, 0
    while still < quiet_ms and waited < timeout_ms:
        page.wait_for_timeout(50)
        waited += 50
        now = widget.get_attribute("data-seq")
        still = still + 50 if now == last else 0
        last = now


def drag(widget, name: str, n: int = 20) -> dict:
    """Send ``n`` slider input events in one burst (a fast drag); report what the kernel did."""
    seq0 = int(widget.get_attribute("data-seq") or 0)
    last = widget.evaluate("""(el, args) => {
      const input = el.querySelector(`[data-control='${args.name}'] input[type=range]`);
      const lo = Number(input.min), hi = Number(input.max);
      let v = lo;
      for (let k = 1; k <= args.n; k++) {
        v = lo + (hi - lo) * k / (args.n + 1);
        input.value = String(v);
        input.dispatchEvent(new Event('input', {bubbles: true}));
      }
      return Number(input.value);
    }""", {"name": name, "n": n})
    wait_settled(widget)
    values = json.loads(widget.get_attribute("data-values") or "{}")
    return {"events": n, "updates": int(widget.get_attribute("data-seq") or 0) - seq0,
            "last_position": last, "kernel_value": values.get(name)}


# --- the figure's own interactions (cursor read-out, zoom, export) ---------------------------

def current_notebook(page) -> str | None:
    """The path of the notebook JupyterLab shows, or None."""
    return page.evaluate("() => { const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;"
                         " return w && w.context ? w.context.path : null; }")


def run_in_kernel(page, code: str) -> None:
    """Execute ``code`` silently in the current notebook's kernel and wait until it is done."""
    page.evaluate("""async (code) => {
      const k = window.jupyterapp.shell.currentWidget.sessionContext.session.kernel;
      await k.requestExecute({code, silent: true, store_history: false}).done;
    }""", code)


def figure_view(widget) -> list[dict]:
    """What each panel of a LiveFigure view shows after its last draw: ``box`` (CSS px in the
    canvas), ``xlim``, ``ylim``, the tick labels ``xticks``, ``yticks`` and ``zoomed``."""
    return widget.evaluate("el => el.beamlabView")


def panel_point(widget, panel: int, fx: float, fy: float) -> tuple[float, float]:
    """Page coordinates of the point at fractions (fx, fy) of a panel's axes box, from its
    top left corner."""
    bb = widget.locator("canvas.beamlab-overlay").bounding_box()
    box = figure_view(widget)[panel]["box"]
    return (bb["x"] + box["x0"] + fx * (box["x1"] - box["x0"]),
            bb["y"] + box["y0"] + fy * (box["y1"] - box["y0"]))


def hover(widget, panel: int, fx: float = 0.5, fy: float = 0.5) -> str:
    """Move the pointer over a panel; return the cursor read-out's text once it shows."""
    widget.page.mouse.move(*panel_point(widget, panel, fx, fy), steps=3)
    readout = widget.locator(".beamlab-cursor")
    readout.wait_for(state="visible", timeout=5000)
    return readout.inner_text()


def _await_view(widget, panel: int, zoomed: bool) -> None:
    widget.page.wait_for_function("([el, i, z]) => el.beamlabView && el.beamlabView[i].zoomed === z",
                                  arg=[widget.element_handle(), panel, zoomed], timeout=5000)


def drag_zoom(widget, panel: int, start: tuple, end: tuple) -> list[dict]:
    """Drag a rectangle on a panel (corners as fractions of its axes box); return the view
    once the panel has redrawn zoomed."""
    mouse = widget.page.mouse
    mouse.move(*panel_point(widget, panel, *start))
    mouse.down()
    mouse.move(*panel_point(widget, panel, *end), steps=6)
    mouse.up()
    _await_view(widget, panel, True)
    return figure_view(widget)


def double_click(widget, panel: int) -> list[dict]:
    """Double-click a zoomed panel; return the view once it has redrawn unzoomed."""
    widget.page.mouse.dblclick(*panel_point(widget, panel, 0.5, 0.5))
    _await_view(widget, panel, False)
    return figure_view(widget)


def reset_zoom(widget, panel: int) -> list[dict]:
    """Press the figure's "reset" button; return the view once ``panel`` is unzoomed."""
    widget.locator(".beamlab-tools button", has_text="reset").click()
    _await_view(widget, panel, False)
    return figure_view(widget)


def timed_hover(widget, panel: int, fx: float, fy: float) -> float:
    """Move the pointer to a point of a panel; return the read-out's work in that frame
    (hit test, read-out box and overlay) [ms], read after the frame."""
    page = widget.page
    page.mouse.move(*panel_point(widget, panel, fx, fy))
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    return float(widget.get_attribute("data-hover-ms") or "nan")


def timed_zoom(widget, panel: int, start: tuple, end: tuple) -> dict:
    """Drag-zoom a panel as :func:`drag_zoom`, timed from the button's release to the next
    paint of the zoomed figure; returns ``latency_ms`` and the redraw's ``draw_ms``."""
    page = widget.page
    page.evaluate(_WATCH_JS, widget.element_handle())
    page.evaluate("() => document.addEventListener('pointerup', () => { window.__t0 = "
                  "performance.now(); }, {capture: true, once: true})")
    drag_zoom(widget, panel, start, end)
    if not page.evaluate(AWAIT_PAINT_JS, 10000):
        raise AssertionError(f"zooming panel {panel} did not redraw its figure")
    return {"latency_ms": page.evaluate("() => window.__t1 - window.__t0"),
            "draw_ms": float(widget.get_attribute("data-draw-ms") or "nan")}


def type_value(widget, name: str, text: str) -> str:
    """Type ``text`` into a slider's value box and press Enter; return the box's note (why a
    value was refused or clamped; empty if it was taken as typed)."""
    box = widget.locator(f"[data-control='{name}'] input.beamlab-value")
    box.fill(text)
    box.press("Enter")
    return widget.locator(f"[data-control='{name}'] .beamlab-value-note").inner_text()
