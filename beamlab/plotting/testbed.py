"""The testbed's figures (chapter 1): the signal loop of thesis Fig. 3.2.

Compute and plot apart: the gains written in the blocks come from
:func:`beamlab.plant.gain_chain` through :func:`beamlab.figures.draw_testbed_diagram`; this
module only places the diagram on an axes and returns what it drew.
"""
from __future__ import annotations

from ..figures import draw_testbed_diagram, new_figure
from ..params import Testbed

__all__ = ["testbed_diagram_plot"]

#: The title chapter 1 gives the diagram.
DIAGRAM_TITLE = "The testbed's signal loop (after thesis Fig. 3.2)"


def testbed_diagram_plot(params: Testbed, ax=None, *, title: str = DIAGRAM_TITLE,
                         figsize=(9.0, 4.1)) -> dict:
    """Block diagram of the testbed's signal loop (after thesis Fig. 3.2).

    Parameters
    ----------
    params : Testbed
        The testbed whose gain chain (eqs 3.19, 3.24, 3.59–3.64) is written in the blocks.
    ax : matplotlib Axes, optional
        Where to draw; a new figure from :func:`beamlab.figures.new_figure` when None.
    title : str, keyword-only
        The axes title.
    figsize : tuple of float, keyword-only
        Figure size in inches, used only when ``ax`` is None.

    Returns
    -------
    dict
        ``{"figure": Figure, "ax": Axes, "patches": list of Patch, "texts": list of Text,
        "title": Text}``: the boxes and arrows, the labels, and the title.

    Raises
    ------
    TypeError
        If ``params`` is not a :class:`beamlab.params.Testbed`.
    """
    if not isinstance(params, Testbed):
        raise TypeError(f"params must be a beamlab Testbed, got {type(params).__name__}")
    if ax is None:
        _, ax = new_figure(figsize=figsize)
    n_patches, n_texts = len(ax.patches), len(ax.texts)
    draw_testbed_diagram(ax, params)
    title_text = ax.set_title(title)
    return {"figure": ax.figure, "ax": ax, "patches": list(ax.patches[n_patches:]),
            "texts": list(ax.texts[n_texts:]), "title": title_text}
