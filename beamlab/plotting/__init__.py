"""Plotting functions in python-control's style: compute and plot apart.

Each module here draws one topic's figures from the data objects the core computes (a mode
set, a frequency response, a root locus, a step response, ...):
``<name>_plot(data, ax=None, **options)`` draws on ``ax`` (a new figure when None), styled by
:mod:`beamlab.figures`, and returns its artists (lines, collections, texts) so that a caller
can restyle them. A plotting function never computes a design: it imports only core modules,
never :mod:`beamlab.thesis` or the consumers, and the chapter cells pass it what they computed.

The modules, one per topic: :mod:`~beamlab.plotting.testbed` (chapter 1), ``mode_shapes`` (2),
``positive_real`` (3), ``identification`` (4), ``hub_pd`` (5), ``spr_weighting`` (6),
``observers`` (7), ``step_runs`` (8), ``fibre`` (9), ``pzt`` and ``drivetrain`` (10).
"""
from __future__ import annotations

import numpy as np

from .. import figures

__all__ = ["axes_of_shape", "figure_and_axes"]


def figure_and_axes(axes=None, nrows: int = 1, ncols: int = 1, *, figsize=(6.4, 3.6), **kwargs):
    """The figure and axes a plotting function draws on: new ones, or the caller's.

    Parameters
    ----------
    axes : Axes or array of Axes, optional
        The caller's axes (any nesting), ``nrows * ncols`` of them; a new figure from
        :func:`beamlab.figures.new_figure` when None.
    nrows, ncols : int
        The grid the figure needs.
    figsize : (float, float), keyword-only
        Size [in] of a new figure.
    **kwargs
        Passed to ``Figure.subplots`` for a new figure (``sharex``, ``gridspec_kw``, ...).

    Returns
    -------
    (Figure, Axes or ndarray of Axes)
        Squeezed as ``Figure.subplots`` squeezes: one Axes for 1 × 1, a 1-D array for one row
        or column, else an ``(nrows, ncols)`` array.

    Raises
    ------
    ValueError
        If ``axes`` does not hold ``nrows * ncols`` Axes.
    """
    if axes is None:
        return figures.new_figure(nrows, ncols, figsize=figsize, **kwargs)
    a = np.asarray(axes, dtype=object)
    if a.size != nrows * ncols:
        raise ValueError(f"axes must hold {nrows * ncols} Axes, got {a.size}")
    first = a.flat[0]
    if nrows == 1 and ncols == 1:
        return first.figure, first
    if nrows == 1 or ncols == 1:
        return first.figure, a.ravel()
    return first.figure, a.reshape((nrows, ncols))


def axes_of_shape(axes, shape: tuple[int, ...], *, name: str = "axes"):
    """The caller's axes as an array of the shape a figure needs (None passes through).

    Parameters
    ----------
    axes : array_like of Axes or None
    shape : tuple of int
        The shape the figure needs, e.g. ``(2, 3)``.
    name : str, keyword-only
        The parameter's name, for the error message.

    Returns
    -------
    ndarray of Axes, or None
        ``None`` when ``axes`` is None (the caller then makes a new figure).

    Raises
    ------
    ValueError
        If ``axes`` does not have ``shape``.
    """
    if axes is None:
        return None
    a = np.asarray(axes, dtype=object)
    if a.shape != tuple(shape):
        raise ValueError(f"{name} has shape {a.shape}: this figure needs {tuple(shape)} axes")
    return a

