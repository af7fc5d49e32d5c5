"""The stored PNG of a static figure (beamlab.figure_cache): served only for the same, unchanged
figure, drawn exactly as matplotlib would draw it, and never for anything else."""
from __future__ import annotations

import ast
import io
import os
import subprocess
import sys
from pathlib import Path

import matplotlib as mpl
from matplotlib.backend_bases import FigureCanvasBase
import numpy as np
import pytest
from IPython.core.pylabtools import print_figure

from beamlab import cache, figure_cache, figures
from beamlab.plotting import fibre as fplot

ROOT = Path(__file__).resolve().parents[1]
PLOTTING = ROOT / "beamlab" / "plotting"


@pytest.fixture
def store(tmp_path, monkeypatch):
    """A fresh cache folder of this test's own."""
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", str(tmp_path / "cache"))
    cache._state.clear()
    yield tmp_path / "cache"
    cache._state.clear()


def response(scale: float = 1.0) -> fplot.FibreResponse:
    gamma = np.linspace(0.0, 4 * np.pi, 201)
    dg = np.linspace(-2 * np.pi, 2 * np.pi, 201)
    quad = np.radians([270.0, 630.0])
    return fplot.FibreResponse(gamma, scale * (1 + np.cos(gamma)) / 2, quad,
                               scale * (1 + np.cos(quad)) / 2, dg, scale * np.sin(dg) / 2,
                               0.5 * dg, 0.8)


def drawn(fig, **options) -> bytes:
    """What matplotlib draws for ``fig`` (the cache bypassed)."""
    buf = io.BytesIO()
    FigureCanvasBase.print_figure(fig.canvas, buf, **options)
    return buf.getvalue()


def stored_files(store: Path) -> list[Path]:
    return sorted(store.rglob("figures/*.png"))


def test_a_figure_is_drawn_once_then_served_as_drawn(store):
    first = fplot.fibre_response_plot(response())["figure"]
    assert isinstance(first.canvas, figure_cache.StoredCanvas) and first.canvas.key
    png = print_figure(first, "png")                        # IPython's inline display
    assert first.canvas.served == 0 and len(stored_files(store)) == 1
    second = fplot.fibre_response_plot(response())["figure"]
    assert second.canvas.key == first.canvas.key
    assert print_figure(second, "png") == png and second.canvas.served == 1
    assert png == drawn(fplot.fibre_response_plot(response())["figure"], format="png",
                        facecolor=second.get_facecolor(), edgecolor=second.get_edgecolor(),
                        dpi=second.dpi, bbox_inches="tight")


def test_the_same_call_by_keyword_or_with_its_defaults_spelled_out_is_served(store):
    png = print_figure(fplot.fibre_response_plot(response())["figure"], "png")
    same = fplot.fibre_response_plot(data=response(), axes=None, figsize=(10.0, 3.4))["figure"]
    assert print_figure(same, "png") == png and same.canvas.served == 1


def test_a_changed_figure_is_drawn_not_served(store):
    png = print_figure(fplot.fibre_response_plot(response())["figure"], "png")
    out = fplot.fibre_response_plot(response())
    out["axes"][0].set_title("a student's own title")
    changed = print_figure(out["figure"], "png")
    assert out["figure"].canvas.served == 0 and changed != png
    line = fplot.fibre_response_plot(response())["intensity"]
    line.set_color("red")                                    # restyling an artist counts too
    assert print_figure(line.figure, "png") != png and line.figure.canvas.served == 0


def test_other_arguments_other_options_other_settings_are_not_served(store):
    png = print_figure(fplot.fibre_response_plot(response())["figure"], "png")
    other = fplot.fibre_response_plot(response(0.5))["figure"]
    assert print_figure(other, "png") != png and other.canvas.served == 0
    hi = fplot.fibre_response_plot(response())["figure"]
    assert print_figure(hi, "png", dpi=150) != png and hi.canvas.served == 0
    with mpl.rc_context({"lines.antialiased": False, "text.antialiased": False}):
        aliased = fplot.fibre_response_plot(response())["figure"]
        assert print_figure(aliased, "png") != png and aliased.canvas.served == 0
    n = len(stored_files(store))
    svg = fplot.fibre_response_plot(response())["figure"]
    assert print_figure(svg, "svg").startswith("<?xml") and svg.canvas.served == 0
    assert len(stored_files(store)) == n                    # only PNG is stored


def test_a_figure_on_the_callers_axes_is_never_marked(store):
    fig, axes = figures.new_figure(1, 2, figsize=(6.4, 3.0))
    out = fplot.fibre_response_plot(response(), axes)
    assert out["figure"] is fig and fig.canvas.key is None
    print_figure(fig, "png")
    assert stored_files(store) == []


def test_a_damaged_file_is_redrawn_and_replaced(store):
    png = print_figure(fplot.fibre_response_plot(response())["figure"], "png")
    (path,) = stored_files(store)
    path.write_bytes(b"not a png")
    again = fplot.fibre_response_plot(response())["figure"]
    assert print_figure(again, "png") == png and again.canvas.served == 0
    assert path.read_bytes() == png


def test_with_the_cache_off_every_figure_is_drawn(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", "off")
    cache._state.clear()
    try:
        figs = [fplot.fibre_response_plot(response())["figure"] for _ in range(2)]
        assert print_figure(figs[0], "png") == print_figure(figs[1], "png")
        assert [f.canvas.served for f in figs] == [0, 0]
        path = tmp_path / "f.png"
        figs[0].savefig(path)                                # a file path: drawn as usual
        assert path.read_bytes().startswith(b"\x89PNG")
    finally:
        cache._state.clear()


def test_the_stored_name_is_the_same_in_another_process(store):
    code = ("from beamlab import figure_cache; from beamlab.plotting import fibre as fplot; "
            "import sys; sys.path.insert(0, 'tests'); from test_figure_cache import response; "
            "f = fplot.fibre_response_plot(response())['figure']; "
            "print(figure_cache.png_path(f.canvas.key, {'format': 'png', 'dpi': 100.0}).name)")
    names = {subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True, check=True,
                            env={**os.environ, "PYTHONHASHSEED": seed}).stdout.strip()
             for seed in ("1", "2")}
    assert len(names) == 1 and len(names.pop()) == 44


def test_print_options_outside_the_known_ones_are_drawn(store):
    assert figure_cache.png_path("k", {"format": "png", "bbox_extra_artists": []}) is None
    assert figure_cache.png_path("k", {"format": "png", "metadata": {"a": "b"}}) is None
    assert figure_cache.png_path("k", {"format": "pdf"}) is None
    assert figure_cache.png_path("k", {"format": "png", "dpi": 100.0}) is not None


def _decorated_plots(path: Path) -> dict[str, bool]:
    tree = ast.parse(path.read_text())
    return {node.name: any(isinstance(d, ast.Name) and d.id == "stored_figure"
                           for d in node.decorator_list)
            for node in tree.body
            if isinstance(node, ast.FunctionDef) and node.name.endswith("_plot")}


@pytest.mark.parametrize("path", sorted(p for p in PLOTTING.glob("*.py")
                                        if p.name != "__init__.py"), ids=lambda p: p.stem)
def test_every_plotting_function_stores_its_figure(path):
    plots = _decorated_plots(path)
    assert plots, f"{path.name} has no *_plot function"
    assert [name for name, ok in plots.items() if not ok] == []
