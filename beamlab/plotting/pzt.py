"""The PZT figures of chapter 10 (Choi et al. 1994): superposed modal strain and the optimal
PZT sites (Figs 7–8, Tables 1–2), and the LQR of eq. 28 under tip-force disturbances
(Figs 4–7).

Compute and plot apart: the chapter computes the strains (:func:`beamlab.pzt.superposed_strain`,
:func:`beamlab.pzt.placement`) and the responses; these functions only draw them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import axes_of_shape
from ..figures import MODE_COLOURS, new_figure
from ..figure_cache import stored_figure

__all__ = ["ModalStrain", "modal_strain_plot", "lqr_disturbance_plot"]

RED, BLUE = "#b3261e", "#1f5fa8"


@dataclass(frozen=True, eq=False)
class ModalStrain:
    """One panel of the strain figure: surface strain per metre of modal tip deflection.

    ``modal_strain[i]`` is mode i+1's strain along ``x_m`` [m from the clamp] (half the
    thickness times the curvature of the clamped-free shape), ``superposed`` the superposition
    of eq. 30, and ``sites_x_m``, ``sites_strain`` the optimal sites (Table 1) and the
    superposition there."""

    x_m: np.ndarray
    modal_strain: np.ndarray
    superposed: np.ndarray
    sites_x_m: np.ndarray
    sites_strain: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(np.shape(self.modal_strain)[0])


@stored_figure
def modal_strain_plot(panels, axes=None, *, actual_x_m=(), figsize=(8.4, 3.2)) -> dict:
    """Superposed modal strain with the optimal (Table 1) and actual (Table 2) PZT sites, one
    panel per number of modes (cf. Figs 7–8 of Choi et al.).

    Parameters
    ----------
    panels : sequence of ModalStrain
        The computed strains, one panel each (modes 1–n).
    axes : sequence of matplotlib Axes, optional
        One per panel; a new figure with a shared strain axis when None.
    actual_x_m : sequence of float, keyword-only
        The sites the beam was built with [m from the clamp] (dashed verticals).
    figsize : tuple of float, keyword-only
        Used only when ``axes`` is None.

    Returns
    -------
    dict
        ``{"figure", "axes", "modes": list of list of Line2D, "superposed": list of Line2D,
        "sites": list of Line2D, "actual": list of list of Line2D}``; x drawn in cm, strain in
        units of 10⁻³ per m, |superposition| as its magnitude.

    Raises
    ------
    TypeError
        If a panel is not a :class:`ModalStrain`.
    ValueError
        If ``axes`` does not hold one axes per panel.
    """
    panels = list(panels)
    for d in panels:
        if not isinstance(d, ModalStrain):
            raise TypeError(f"panels must hold ModalStrain objects, got {type(d).__name__}")
    if axes is None:
        _, axes = new_figure(1, len(panels), figsize=figsize, sharey=True)
    axes = axes_of_shape(np.atleast_1d(np.asarray(axes, dtype=object)), (len(panels),))
    out = {"figure": axes[0].figure, "axes": axes, "modes": [], "superposed": [], "sites": [],
           "actual": []}
    for ax, d in zip(axes, panels):
        n = d.n_modes
        out["modes"].append([
            ax.plot(100 * d.x_m, 1e3 * d.modal_strain[i - 1], lw=0.9,
                    color=MODE_COLOURS[i], alpha=0.6, label=f"mode {i}")[0]
            for i in range(1, n + 1)])
        out["superposed"].append(ax.plot(100 * d.x_m, 1e3 * np.abs(d.superposed), color="k",
                                         lw=2.0, label="|superposition|")[0])
        out["sites"].append(ax.plot(100 * d.sites_x_m, 1e3 * np.abs(d.sites_strain), "o",
                                    color="k", ms=6, mfc="white", label="optimal sites")[0])
        out["actual"].append([ax.axvline(100 * xa, color="0.4", lw=0.9, ls="--")
                              for xa in actual_x_m])
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_title(f"modes 1–{n} (cf. Fig. {6 + n})")
        ax.set_xlabel("distance from the clamp x (cm)")
    axes[0].set_ylabel("strain per m of modal tip deflection (×10⁻³)")
    axes[0].legend(loc="lower left", fontsize=7, ncols=2)
    out["figure"].suptitle(
        "Superposed modal strain: optimal (Table 1) and actual (Table 2, dashed) sites")
    return out


@stored_figure
def lqr_disturbance_plot(views, titles, axes=None, *, suptitle=None,
                         figsize=(8.4, 5.0)) -> dict:
    """Tip deflection with and without the PZT loop under tip-force disturbances (the LQR of
    eq. 28; cf. Figs 4–7 of Choi et al.), one panel per disturbance.

    Parameters
    ----------
    views : sequence of LQR views
        Objects with ``without_pzt`` and ``with_pzt`` responses, each a
        :class:`beamlab.responses.TimeResponse` with the signal ``tip_m`` [m] (as
        ``beamlab.interactive.pzt.LqrView``).
    titles : sequence of str
        One title per panel.
    axes : array of matplotlib Axes, optional
        Shape (2, 2) for four views, else one row; a new figure with a shared time axis
        when None.
    suptitle : str, keyword-only, optional
    figsize : tuple of float, keyword-only
        Used only when ``axes`` is None.

    Returns
    -------
    dict
        ``{"figure", "axes", "without": list of Line2D, "with": list of Line2D}``; tip
        deflections drawn in mm.

    Raises
    ------
    ValueError
        If ``titles`` does not match ``views``, a view has no response with the PZTs, or
        ``axes`` has the wrong shape.
    """
    views, titles = list(views), list(titles)
    if len(titles) != len(views):
        raise ValueError(f"titles has {len(titles)} entries for {len(views)} views")
    for v, title in zip(views, titles):
        if v.with_pzt is None:
            raise ValueError(f"view {title!r} has no response with the PZTs: {v.message}")
    shape = (2, 2) if len(views) == 4 else (1, len(views))
    if axes is None:
        _, axes = new_figure(*shape, figsize=figsize, sharex=True)
    axes = np.asarray(axes, dtype=object)
    if axes.size != len(views):
        raise ValueError(f"axes has shape {axes.shape}: this figure needs {shape} axes")
    axes = axes.reshape(shape)
    out = {"figure": axes.flat[0].figure, "axes": axes, "without": [], "with": []}
    for ax, v, title in zip(axes.ravel(), views, titles):
        out["without"].append(ax.plot(v.without_pzt.t_s, 1e3 * v.without_pzt.tip_m,
                                      color=RED, ls="--", zorder=3, label="without PZTs")[0])
        out["with"].append(ax.plot(v.with_pzt.t_s, 1e3 * v.with_pzt.tip_m, color=BLUE, lw=2.0,
                                   label="with PZTs")[0])
        ax.set_title(title)
        ax.axhline(0, color="0.6", lw=0.6)
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("tip deflection (mm)")
    axes[0, 0].legend(loc="lower right")
    if suptitle is not None:
        out["figure"].suptitle(suptitle)
    return out
