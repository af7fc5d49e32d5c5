"""The figures of chapters 1, 9 and 10 draw without error on real data (issue 11).

Each plotting function gets what its chapter computes, draws on the Agg backend, and returns
the artists its docstring names; the tests check their number and that their data are the
arrays passed in. Expensive inputs are computed once per module.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure

import beamlab
from beamlab.figures import new_figure
from beamlab.plotting import testbed as testbed_plots   # a module: pytest would collect test*_plot


# --- chapter 1 ---------------------------------------------------------------------------------

def test_testbed_diagram_plot_draws_the_loop():
    p = beamlab.testbed("hughes1992")
    out = testbed_plots.testbed_diagram_plot(p)
    assert isinstance(out["figure"], Figure)
    assert out["title"].get_text() == testbed_plots.DIAGRAM_TITLE
    assert len(out["patches"]) > 10 and len(out["texts"]) > 10
    texts = " ".join(t.get_text() for t in out["texts"])
    assert f"{p.sample_rate_hz:.0f} Hz loop" in texts
    fig, ax = new_figure()
    again = testbed_plots.testbed_diagram_plot(p, ax, title="mine")
    assert again["ax"] is ax and again["figure"] is fig and ax.get_title() == "mine"
    assert len(again["patches"]) == len(out["patches"])


def test_testbed_diagram_plot_rejects_a_non_testbed():
    with pytest.raises(TypeError, match="params must be a beamlab Testbed"):
        testbed_plots.testbed_diagram_plot({"length": 1.0})
