"""Chapter 2's figures: the characteristic equation (eq. 3.7), the normal modes (thesis Fig. 3.3)
and their curvatures (what a strain gauge reads, eqs 3.56-3.60).

Every function draws what the chapter computed (:class:`CharacteristicCurves`, a
:class:`beamlab.beam.Modes`) and returns its artists; none solves for a mode.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import figures
from ..beam import Modes
from ..figure_cache import stored_figure

__all__ = ["CharacteristicCurves", "characteristic_plot", "mode_nodes_m", "mode_shape_grid_plot",
           "modal_curvature_plot", "NEAR_HUB_FRACTION"]

#: A node closer to the hub than this fraction of the length is too close to see in a panel
#: of the whole beam; :func:`mode_shape_grid_plot` says where it is in words.
NEAR_HUB_FRACTION = 0.03


@dataclass(frozen=True)
class CharacteristicCurves:
    """Eq. 3.7 (bounded form, :func:`beamlab.beam.characteristic`) on a grid of kL.

    Attributes
    ----------
    kl : ndarray
        Dimensionless wavenumbers kL.
    testbed, pinned, clamped : ndarray
        Eq. 3.7 at ``kl`` for the testbed's hub, I_h = 0 and I_h → ∞.
    roots_kl : ndarray
        The testbed's roots k_iL within the grid.
    hub_inertia_kg_m2 : float
        The testbed's hub inertia I_h [kg m²] (in the legend).
    """

    kl: np.ndarray
    testbed: np.ndarray
    pinned: np.ndarray
    clamped: np.ndarray
    roots_kl: np.ndarray
    hub_inertia_kg_m2: float


@stored_figure
def characteristic_plot(curves: CharacteristicCurves, ax=None, *,
                        title: str = "Characteristic equation 3.7 and its roots",
                        figure_legend: bool = True) -> dict:
    """Eq. 3.7 against kL for the testbed's hub and the two limits, with the roots.

    Parameters
    ----------
    curves : CharacteristicCurves
        What the chapter evaluated.
    ax : Axes, optional
        A new figure (7.0 × 3.2 in) when None.
    title : str
        The axes' title.
    figure_legend : bool
        One legend below the axes for the whole figure (else a legend in the axes).

    Returns
    -------
    dict
        ``{"figure", "testbed", "pinned", "clamped", "roots"}`` (Line2D each) and ``"legend"``.

    Raises
    ------
    ValueError
        If a curve does not have the shape of ``curves.kl``.
    """
    kl = np.asarray(curves.kl, dtype=float)
    for name in ("testbed", "pinned", "clamped"):
        if np.shape(getattr(curves, name)) != kl.shape:
            raise ValueError(f"curves.{name} must have the shape of curves.kl {kl.shape}, got "
                             f"{np.shape(getattr(curves, name))}")
    if ax is None:
        fig, ax = figures.new_figure(figsize=(7.0, 3.2))
    else:
        fig = ax.figure
    out = {
        "figure": fig,
        "pinned": ax.plot(kl, curves.pinned, ls=":", color="0.4",
                          label=r"pinned-free, $I_h = 0$")[0],
        "clamped": ax.plot(kl, curves.clamped, ls="--", color="0.4",
                           label=r"clamped-free, $I_h \to \infty$")[0],
        "testbed": ax.plot(kl, curves.testbed, color=figures.MODE_COLOURS[1],
                           label=f"thesis hub, $I_h$ = {curves.hub_inertia_kg_m2:g} kg m$^2$")[0],
    }
    roots = np.asarray(curves.roots_kl, dtype=float)
    out["roots"] = ax.plot(roots, np.zeros_like(roots), "o", color=figures.MODE_COLOURS[2],
                           label="roots $k_iL$")[0]
    ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    ax.set_xlim(0, kl.max())
    ax.set_xlabel("dimensionless wavenumber $kL$")
    ax.set_ylabel(r"eq. 3.7 $/\,[\cosh kL\,(1 + I_h k^3/\mu)]$")
    ax.set_title(title)
    out["legend"] = (fig.legend(loc="outside lower center", ncols=4) if figure_legend
                     else ax.legend())
    return out


def mode_nodes_m(modes: Modes, mode: int, *, n_points: int = 20001) -> np.ndarray:
    """The nodes of a mode shape: where φ_mode(x) changes sign along the beam, 0 < x ≤ L.

    The sign changes on a uniform grid, refined by linear interpolation of the shape between
    the two grid points (good to far better than the grid spacing, L/(n_points − 1)).

    Parameters
    ----------
    modes : Modes
        From :func:`beamlab.modes`.
    mode : int
        The mode number (0 = rigid body, which has no node besides the hub).
    n_points : int
        Grid points along the beam.

    Returns
    -------
    numpy.ndarray
        The nodes' distances from the hub [m], increasing (the hub itself, x = 0, excluded).

    Raises
    ------
    ValueError
        If ``mode`` is not among the modes computed.
    """
    if not 0 <= mode < len(modes.freq_hz):
        raise ValueError(f"mode = {mode!r}: not among the {len(modes.freq_hz)} modes computed")
    x = np.linspace(0.0, modes.params.length, int(n_points))[1:]
    phi = modes.shape(x)[mode]
    i = np.nonzero(np.signbit(phi[:-1]) != np.signbit(phi[1:]))[0]
    return x[i] - phi[i] * (x[i + 1] - x[i]) / (phi[i + 1] - phi[i])


@stored_figure
def mode_shape_grid_plot(modes: Modes, axes=None, *, shown=(0, 1, 2, 3)) -> dict:
    """Thesis Fig. 3.3: one panel per normal mode, scaled to unit modal mass.

    Each node (a zero of the shape besides the hub) is marked with an open circle; a node
    within :data:`NEAR_HUB_FRACTION` of the length from the hub is too close to see, and the
    panel says where it is.

    Parameters
    ----------
    modes : Modes
        From :func:`beamlab.modes`.
    axes : sequence of Axes, optional
        One per shown mode; a new 2×2 figure with a shared x axis when None.
    shown : sequence of int
        The mode numbers drawn (0 = rigid body).

    Returns
    -------
    dict
        ``{"figure", "lines": [Line2D per mode], "nodes": [Line2D of node markers per mode],
        "notes": [Text per near-hub note]}``.

    Raises
    ------
    ValueError
        If ``axes`` has fewer Axes than ``shown`` modes, or a mode is not in ``modes``.
    """
    shown = tuple(shown)
    for i in shown:
        if not 0 <= i < len(modes.freq_hz):
            raise ValueError(f"shown mode {i} is not among the {len(modes.freq_hz)} modes computed")
    if axes is None:
        fig, axes = figures.new_figure(2, 2, figsize=(7.6, 5.0), sharex=True)
    axes = np.ravel(axes)
    if axes.size < len(shown):
        raise ValueError(f"axes must hold at least {len(shown)} Axes, got {axes.size}")
    fig = axes[0].figure
    lines = _draw_mode_shape_grid(modes, axes, modes=shown)
    markers, notes = [], []
    near = NEAR_HUB_FRACTION * modes.params.length
    for ax, i in zip(axes, shown):
        nodes = mode_nodes_m(modes, i)
        colour = figures.MODE_COLOURS[i % len(figures.MODE_COLOURS)]
        markers += ax.plot(nodes, np.zeros_like(nodes), "o", ms=5, mfc="white", mec=colour,
                           mew=1.2, zorder=4, label=None)
        close = nodes[nodes < near]
        if close.size:
            where = " and ".join(f"{1e3 * z:.0f} mm" for z in close)
            notes.append(ax.annotate(f"{'a node' if close.size == 1 else 'nodes'} {where} from "
                                     "the hub\n(too close to see here)",
                                     (close[0], 0.0), xytext=(0.05, 0.95), va="top",
                                     textcoords="axes fraction", fontsize=8, color="0.25",
                                     arrowprops={"arrowstyle": "->", "color": "0.4",
                                                 "lw": 0.8}))
    fig.suptitle("First four normal modes, scaled to unit modal mass (cf. thesis Fig. 3.3); "
                 "○ nodes")
    return {"figure": fig, "lines": lines, "nodes": markers, "notes": notes}


@stored_figure
def modal_curvature_plot(modes: Modes, ax=None, *, gauge_x_m: float,
                         shown=(1, 2, 3, 4)) -> dict:
    """Modal curvatures φ_i''(x) along the beam, with a strain gauge's position (eq. 3.56).

    Parameters
    ----------
    modes : Modes
        From :func:`beamlab.modes`.
    ax : Axes, optional
        A new figure (7.0 × 3.2 in) when None.
    gauge_x_m : float
        The gauge's distance from the hub [m], a dashed line.
    shown : sequence of int
        The mode numbers drawn.

    Returns
    -------
    dict
        ``{"figure", "lines": [Line2D per mode], "gauge": Line2D}``.

    Raises
    ------
    ValueError
        If ``gauge_x_m`` is not on the beam.
    """
    length_m = modes.params.length
    if not 0.0 <= gauge_x_m <= length_m:
        raise ValueError(f"gauge_x_m must lie on the beam, 0 ... {length_m:g} m; got "
                         f"{gauge_x_m!r} m")
    if ax is None:
        fig, ax = figures.new_figure(figsize=(7.0, 3.2))
    else:
        fig = ax.figure
    lines = _draw_mode_shapes(modes, ax, modes=tuple(shown), derivative=2)
    gauge = ax.axvline(gauge_x_m, color="0.3", lw=0.8, ls="--")
    ax.annotate("gauge #0", (gauge_x_m, 0), xytext=(0.08, 0.9),
                textcoords="axes fraction", arrowprops={"arrowstyle": "->", "color": "0.3"})
    ax.set_title("Modal curvatures $\\phi_i''(x)$: what a strain gauge at $x$ measures")
    ax.legend(loc="upper right")
    return {"figure": fig, "lines": lines, "gauge": gauge}


# --- drawing helpers (moved here from beamlab.figures, their only user) ------------------

def _mode_label(i: int, m: Modes) -> str:
    if i == 0:
        return "rigid body (0)"
    return f"mode {i}: {m.freq_hz[i]:.2f} Hz"


def _draw_mode_shapes(m: Modes, ax, modes=(0, 1, 2, 3), n_points: int = 301,
                      derivative: int = 0, **line_kw) -> list:
    """Draw mode shapes φ_i(x) (or a derivative) along the beam; returns the Line2D list.

    Parameters
    ----------
    m : Modes
        From :func:`beamlab.modes`.
    ax : matplotlib Axes
        Where to draw.
    modes : sequence of int
        Mode numbers (0 = rigid body).
    derivative : int
        0 shapes, 1 slopes, 2 curvatures.
    """
    x = np.linspace(0.0, m.params.length, n_points)
    phi = m.shape(x, derivative=derivative)
    lines = []
    for i in modes:
        kw = {"color": figures.MODE_COLOURS[i % len(figures.MODE_COLOURS)],
              "label": _mode_label(i, m)}
        kw.update(line_kw)
        lines += ax.plot(x, phi[i], **kw)
    ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    ax.set_xlabel("distance from the hub $x$ (m)")
    ylabel = {0: r"$\phi_i(x)$", 1: r"$\phi_i'(x)$", 2: r"$\phi_i''(x)$"}.get(derivative, "")
    ax.set_ylabel(ylabel + " (unit modal mass)")
    ax.set_xlim(0.0, m.params.length)
    return lines


def _draw_mode_shape_grid(m: Modes, axes, modes=(0, 1, 2, 3)) -> list:
    """Fig. 3.3 of the thesis: one panel per mode, scaled so that a_i = 1."""
    lines = []
    for ax, i in zip(np.ravel(axes), modes):
        lines += _draw_mode_shapes(m, ax, modes=(i,))
        ax.set_title("rigid-body mode" if i == 0 else
                     f"flexible mode {i} ({m.freq_hz[i]:.2f} Hz)")
    return lines
