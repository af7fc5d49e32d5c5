"""Chapter 8's figures: the 45° step with PD and PD + SPR (thesis Figs 5.2, 5.3, 5.10, 5.11).

Each function draws step runs the chapter simulated (:class:`beamlab.responses.TimeResponse`
with the signals ``hub_angle_deg``, ``gauge0_ad`` [A/D units] and ``tip_mm``, e.g. from
:func:`beamlab.thesis.step_run` or :func:`beamlab.simulate.simulate_continuous_step`) or
responses it computed, and returns its artists; none simulates or designs anything.
"""
from __future__ import annotations

import numpy as np
from matplotlib.ticker import FixedLocator, MultipleLocator, NullFormatter

from ..figures import CONTROLLER_COLOURS, new_figure
from ..figure_cache import stored_figure

__all__ = ["CONTROLLER_LABELS", "step_response_plot", "step_close_up_plot", "envelope_plot",
           "sample_rate_plot", "friction_plot", "gauge0_frequency_plot"]

#: Legend label of each controller.
CONTROLLER_LABELS = {"pd": "PD", "pd+spr": "PD + SPR"}


def _style(c, *, colours, labels, lw_spr, lw_pd):
    if c not in colours or c not in labels:
        raise ValueError(f"controller {c!r} has no colour or label (known: {sorted(colours)})")
    return dict(color=colours[c], lw=lw_spr if c == "pd+spr" else lw_pd, label=labels[c])


@stored_figure
def step_response_plot(runs, axes=None, *, reference_deg=45.0, t_max_s=6.0, arc_mm=None,
                       colours=CONTROLLER_COLOURS, labels=CONTROLLER_LABELS,
                       title="45° hub step, ideal observer, 5 true modes, 500 Hz (cf. Fig. 5.2)"):
    """Fig. 5.2 of the thesis: hub angle, strain gauge #0 and the tip's arc position of a step,
    one line per controller (PD dashed, PD + SPR solid), with the reference and its 90 % line
    and ticks every 0.5 s (minor 0.1 s) to read a rise time.

    Parameters
    ----------
    runs : dict of str to TimeResponse
        Controller ("pd", "pd+spr") → run with ``t_s`` (s), ``hub_angle_deg`` (deg),
        ``gauge0_ad`` (A/D units), ``tip_mm`` (mm: the tip's arc position w(L, t), L·θ plus
        the deflection from the hub's line).
    axes : three matplotlib Axes, optional
        Drawn on a new 1 × 3 figure (13.0 × 3.8 in) when None.
    reference_deg : float
        The commanded hub angle (deg), drawn with its 90 % line.
    t_max_s : float
        Right end of the time axis (s).
    arc_mm : float, optional
        The tip's rigid arc L·θ_ref (mm), drawn with its 90 % line in panel (c).
    colours, labels : dict of str to str
        Colour and legend label per controller.
    title : str
        The figure's title.

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"hub"``, ``"gauge0"``, ``"tip"``: one line per run (in the order of ``runs``);
        ``"reference"``: the reference and 90 % lines (of the hub, then of the tip).

    Raises
    ------
    ValueError
        If a controller has no colour or label.
    """
    if axes is None:
        _, axes = new_figure(1, 3, figsize=(13.0, 3.8))
    out = {"figure": np.ravel(axes)[0].figure, "hub": [], "gauge0": [], "tip": []}
    for c, r in runs.items():
        kw = _style(c, colours=colours, labels=labels, lw_spr=1.6, lw_pd=1.3)
        kw["ls"] = "-" if c == "pd+spr" else "--"
        out["hub"] += axes[0].plot(r.t_s, r.hub_angle_deg, **kw)
        out["gauge0"] += axes[1].plot(r.t_s, r.gauge0_ad, **kw)
        out["tip"] += axes[2].plot(r.t_s, r.tip_mm, **kw)
    out["reference"] = [axes[0].axhline(reference_deg, color="#888888", ls=":", lw=1.0,
                                        label=f"reference {reference_deg:g}°"),
                        axes[0].axhline(0.9 * reference_deg, color="#999999", ls="-.", lw=0.9,
                                        label="90 % of the step")]
    if arc_mm is not None:
        out["reference"] += [axes[2].axhline(arc_mm, color="#888888", ls=":", lw=1.0,
                                             label=f"rigid arc L·{reference_deg:g}°"),
                             axes[2].axhline(0.9 * arc_mm, color="#999999", ls="-.", lw=0.9,
                                             label="90 %")]
        axes[2].legend(loc="lower right", fontsize=8)
    axes[0].yaxis.set_major_locator(FixedLocator([0, 10, 20, 30, 0.9 * reference_deg,
                                                  reference_deg]))
    axes[0].yaxis.set_minor_locator(MultipleLocator(5))
    for ax, sub, unit in zip(axes, ("(a) hub angle", "(b) strain gauge #0",
                                    "(c) tip arc position w(L, t)"),
                             ("angle (deg)", "gauge #0 (AD units)", "w(L) (mm)")):
        ax.set_title(sub)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(unit)
        ax.set_xlim(0, t_max_s)
        ax.xaxis.set_major_locator(MultipleLocator(0.5 if t_max_s <= 6 else 1.0))
        ax.xaxis.set_minor_locator(MultipleLocator(0.1))
        ax.grid(True, which="minor", axis="x", lw=0.3, alpha=0.4)
    axes[0].legend(loc="lower right")
    axes[1].legend(loc="upper right")
    axes[0].figure.suptitle(title)
    return out


@stored_figure
def step_close_up_plot(runs_by_modes, axes=None, *, window_s, arc_mm, fig_axis_ad,
                       colours=CONTROLLER_COLOURS, labels=CONTROLLER_LABELS):
    """Fig. 5.3 of the thesis: gauge #0 and the tip's departure from the rigid arc, close up.

    Parameters
    ----------
    runs_by_modes : dict of int to dict of str to TimeResponse
        Number of true modes → controller → run (``t_s`` s, ``gauge0_ad`` A/D units,
        ``tip_mm`` mm); one column per entry, controllers drawn in the order given.
    axes : 2 × n array of matplotlib Axes, optional
        Drawn on a new 2 × n figure (12.0 × 6.2 in, shared x) when None.
    window_s : (float, float)
        The close-up's time window (s).
    arc_mm : float
        The tip's rigid-body arc L·θ_ref (mm), subtracted from the tip.
    fig_axis_ad : float
        The ± range of Fig. 5.3 (a)'s axis (A/D units), drawn dotted.
    colours, labels : dict of str to str
        Colour and legend label per controller.

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"gauge0"``, ``"tip"``: dict number of modes → list of Line2D (one per controller; the
        tip's in µm); ``"axis"``: the dotted lines of Fig. 5.3's axis range.

    Raises
    ------
    ValueError
        If the window is empty or a controller has no colour or label.
    """
    lo_t, hi_t = window_s
    if not hi_t > lo_t:
        raise ValueError(f"window_s = {window_s} s is empty")
    if axes is None:
        _, axes = new_figure(2, len(runs_by_modes), figsize=(12.0, 6.2), sharex=True)
    out = {"figure": np.ravel(axes)[0].figure, "gauge0": {}, "tip": {}, "axis": []}
    for j, (n, runs) in enumerate(runs_by_modes.items()):
        out["gauge0"][n], out["tip"][n] = [], []
        for c, r in runs.items():
            sel = (r.t_s >= lo_t) & (r.t_s <= hi_t)
            kw = _style(c, colours=colours, labels=labels, lw_spr=2.2, lw_pd=0.9)
            out["gauge0"][n] += axes[0, j].plot(r.t_s[sel], r.gauge0_ad[sel], **kw)
            out["tip"][n] += axes[1, j].plot(r.t_s[sel], 1e3 * (r.tip_mm[sel] - arc_mm), **kw)
        for s in (-1, 1):
            out["axis"].append(axes[0, j].axhline(s * fig_axis_ad, color="#888888", ls=":",
                                                  lw=1.0, label="Fig. 5.3 (a) axis" if s > 0
                                                  else None))
        axes[0, j].set_title(f"({'ab'[j]}) gauge #0 from t = {lo_t:g} s, {n} true modes")
        axes[1, j].set_title(f"({'cd'[j]}) tip − L·45° from t = {lo_t:g} s, {n} true modes")
        axes[0, j].set_ylabel("gauge #0 (AD units)")
        axes[1, j].set_ylabel("tip − rigid arc (µm)")
        axes[1, j].set_xlabel("time (s)")
    axes[0, 0].legend(loc="upper right")
    axes[0, 0].figure.suptitle(f"Close-ups (cf. Fig. 5.3); rigid arc L·45° = {arc_mm:.2f} mm")
    return out


@stored_figure
def envelope_plot(runs_by_modes, envelopes, axes=None, *, t_env_s, window_s, t_from_s=1.0,
                  half_count_ad=0.5, colours=CONTROLLER_COLOURS, labels=CONTROLLER_LABELS):
    """|gauge #0| on a log scale with the fitted decay envelope of each mode (eq. 3.75's form).

    Parameters
    ----------
    runs_by_modes : dict of int to dict of str to TimeResponse
        Number of true modes → controller → run (``t_s`` s, ``gauge0_ad`` A/D units); one
        panel per entry.
    envelopes : dict of int to dict of str to list of array
        The same keys → one envelope (A/D units) per mode, evaluated at ``t_env_s``.
    axes : matplotlib Axes, one per entry, optional
        Drawn on a new 1 × n figure (12.0 × 3.9 in, shared y) when None.
    t_env_s : array of float
        Times (s) of the envelopes.
    window_s : (float, float)
        Fig. 5.3's window (s), shaded.
    t_from_s : float
        Start of the time axis (s).
    half_count_ad : float
        Half an A/D count (A/D units), drawn as a line.
    colours, labels : dict of str to str
        Colour and legend label per controller.

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"signal"``, ``"envelopes"``: dict number of modes → list of Line2D.

    Raises
    ------
    ValueError
        If an envelope does not match ``t_env_s`` in length.
    """
    t_env_s = np.asarray(t_env_s, float)
    if axes is None:
        _, axes = new_figure(1, len(runs_by_modes), figsize=(12.0, 3.9), sharey=True)
    axes = np.ravel(axes)
    out = {"figure": axes[0].figure, "signal": {}, "envelopes": {}}
    for ax, (n, runs) in zip(axes, runs_by_modes.items()):
        out["signal"][n], out["envelopes"][n] = [], []
        for c, r in runs.items():
            sel = r.t_s >= t_from_s
            out["signal"][n] += ax.semilogy(r.t_s[sel], np.abs(r.gauge0_ad[sel]),
                                            color=colours[c], lw=0.6, alpha=0.7,
                                            label=f"|gauge #0|, {labels[c]}")
            for k, env in enumerate(envelopes[n][c]):
                if np.shape(env) != t_env_s.shape:
                    raise ValueError(f"envelopes[{n}][{c!r}][{k}] has shape {np.shape(env)}, "
                                     f"t_env_s {t_env_s.shape} (s)")
                out["envelopes"][n] += ax.semilogy(
                    t_env_s, env, color=colours[c], ls="--", lw=1.0,
                    label=f"mode envelopes, {labels[c]}" if k == 0 else None)
        ax.axhline(half_count_ad, color="#c0392b", lw=1.0, label="half an A/D count")
        ax.axvspan(*window_s, color="#dddddd", alpha=0.5, lw=0, label="Fig. 5.3's window")
        ax.set_ylim(1e-6, 1e3)
        ax.set_xlim(t_from_s, t_env_s[-1])
        ax.set_xlabel("time (s)")
        ax.set_title(f"{n} true modes: gauge #0 and its modes' envelopes")
    axes[0].set_ylabel("|gauge #0| (AD units, log scale)")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].figure.suptitle("Each mode decays on a straight line (a fixed rate); a 12-bit A/D "
                            "sees only what lies above half a count")
    return out


@stored_figure
def sample_rate_plot(t_s, hub_difference_deg, max_difference, axes=None, *, unstable_hz=(),
                     colours=None):
    """The sampled (Tustin) loop against the continuous one, over the sample rate.

    Parameters
    ----------
    t_s : dict of float to array of float
        Sample rate (Hz) → times (s) of its run, for panel (a).
    hub_difference_deg : dict of float to array of float
        The same rates → hub angle, sampled − continuous (deg).
    max_difference : dict of float to (float, float)
        Sample rate (Hz) of each settling loop → (max |hub difference| in deg, max |gauge #0
        difference| in A/D units), for panel (b).
    axes : two matplotlib Axes, optional
        Drawn on a new 1 × 2 figure (12.0 × 3.9 in) when None.
    unstable_hz : sequence of float
        Sample rates (Hz) whose loop does not settle, marked in panel (b).
    colours : dict of float to str, optional
        Line colour per rate of panel (a) (matplotlib's cycle when None).

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"difference"``: the Line2D per rate of panel (a); ``"hub"``, ``"gauge0"``: the two
        Line2D of panel (b) (the gauge's divided by 100); ``"unstable"``: the spans.

    Raises
    ------
    ValueError
        If ``t_s`` and ``hub_difference_deg`` do not have the same rates.
    """
    if set(t_s) != set(hub_difference_deg):
        raise ValueError(f"t_s has rates {sorted(t_s)} Hz, hub_difference_deg "
                         f"{sorted(hub_difference_deg)} Hz")
    if axes is None:
        _, axes = new_figure(1, 2, figsize=(12.0, 3.9))
    colours = colours or {}
    out = {"figure": np.ravel(axes)[0].figure, "difference": []}
    for f in t_s:
        out["difference"] += axes[0].plot(t_s[f], hub_difference_deg[f], color=colours.get(f),
                                          lw=1.2, label=f"{f:.0f} Hz")
    axes[0].axhline(0.0, color="#888888", lw=0.8)
    axes[0].set_xlim(0, 3)
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel("hub angle: sampled − continuous (deg)")
    axes[0].set_title("(a) PD, ideal observer, 5 true modes")
    axes[0].legend(loc="upper right", title="sample rate")
    ok = list(max_difference)
    out["hub"] = axes[1].loglog(ok, [max_difference[f][0] for f in ok], "o-", color="#1f5fa8",
                                label="hub angle (deg)")
    out["gauge0"] = axes[1].loglog(ok, [max_difference[f][1] / 100 for f in ok], "s-",
                                   color="#2e8b57", label="gauge #0 (AD) / 100")
    out["unstable"] = []
    for f in unstable_hz:
        out["unstable"].append(axes[1].axvspan(f * 0.93, f * 1.07, color="#c0392b", alpha=0.25))
        axes[1].text(f * 1.08, 0.05, "unstable", color="#c0392b", rotation=90, va="bottom")
    axes[1].set_xticks([20, 30, 50, 100, 200, 500], ["20", "30", "50", "100", "200", "500"])
    axes[1].set_xticks([], minor=True)
    axes[1].set_xlabel("sample rate f_s (Hz)")
    axes[1].set_ylabel("max |sampled − continuous|")
    axes[1].set_title("(b) where the sampled loop departs")
    axes[1].legend(loc="upper right")
    return out


@stored_figure
def friction_plot(runs_by_observer, dead_band_deg, axes=None, *, observer_names, friction_nm,
                  reference_deg=45.0, t_from_s=1.5, colours=CONTROLLER_COLOURS,
                  labels=CONTROLLER_LABELS):
    """Cf. Fig. 5.10 of the thesis: the hub's approach to 45° with Coulomb friction at the hub.

    Parameters
    ----------
    runs_by_observer : dict of str to dict of str to TimeResponse
        Observer → controller → run (``t_s`` s, ``hub_angle_deg`` deg); one panel per observer.
    dead_band_deg : dict of str to dict of str to float
        The same keys → half-width of the stick band u_c/|G_ψ(0)| (deg), drawn dotted below
        the reference.
    axes : matplotlib Axes, one per observer, optional
        Drawn on a new 1 × n figure (12.0 × 3.9 in, shared y) when None.
    observer_names : dict of str to str
        Observer → its name in the panel title.
    friction_nm : float
        The hub's Coulomb friction τ_c (N·m), in the title.
    reference_deg : float
        The commanded hub angle (deg).
    t_from_s : float
        Start of the time axis (s).
    colours, labels : dict of str to str
        Colour and legend label per controller.

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"hub"``: observer → list of Line2D (one per controller); ``"band"``: observer → the
        dotted band edges.

    Raises
    ------
    ValueError
        If a dead band is negative.
    """
    if axes is None:
        _, axes = new_figure(1, len(runs_by_observer), figsize=(12.0, 3.9), sharey=True)
    axes = np.ravel(axes)
    out = {"figure": axes[0].figure, "hub": {}, "band": {}}
    for ax, (obs, runs) in zip(axes, runs_by_observer.items()):
        out["hub"][obs], out["band"][obs] = [], []
        for c, r in runs.items():
            band = dead_band_deg[obs][c]
            if band < 0:
                raise ValueError(f"dead_band_deg[{obs!r}][{c!r}] = {band} deg is negative")
            sel = r.t_s >= t_from_s
            out["hub"][obs] += ax.plot(r.t_s[sel], r.hub_angle_deg[sel], color=colours[c],
                                       lw=1.4, label=labels[c])
            out["band"][obs].append(ax.axhline(reference_deg - band, color=colours[c], ls=":",
                                               lw=1.0))
        ax.axhline(reference_deg, color="#888888", ls="--", lw=1.0,
                   label=f"reference {reference_deg:g}°")
        ax.set_title(f"hub angle from {t_from_s:g} s, {observer_names[obs]}")
        ax.set_ylim(42.8, 45.2)
        ax.set_xlabel("time (s)")
    axes[0].set_ylabel("hub angle (deg)")
    axes[0].legend(loc="lower right")
    axes[-1].text(1.6, 42.95, "dotted: edge of the stick band, u_c/|G_ψ(0)|", fontsize=8)
    axes[0].figure.suptitle(f"Hub friction τ_c = {friction_nm} N·m (our choice) — cf. Fig. 5.10")
    return out


@stored_figure
def gauge0_frequency_plot(freq_hz, magnitude, axes=None, *, mode_freq_hz,
                          colours=CONTROLLER_COLOURS, labels=CONTROLLER_LABELS):
    """Fig. 5.11 of the thesis: |r → gauge #0| of the closed loop, linear and in decibels,
    with frequency ticks at 1-2-5 values and each mode marked by a grey line with its number
    and frequency.

    Parameters
    ----------
    freq_hz : array of float
        Frequencies (Hz).
    magnitude : dict of str to array of float
        Controller → |r → gauge #0| (A/D units per A/D unit) at ``freq_hz``.
    axes : two matplotlib Axes, optional
        Drawn on a new 1 × 2 figure (12.0 × 4.0 in) when None.
    mode_freq_hz : dict of int to float
        Mode number → frequency (Hz) marked by a grey line.
    colours, labels : dict of str to str
        Colour and legend label per controller (PD dotted, PD + SPR solid).

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"linear"``, ``"db"``: one line per controller.

    Raises
    ------
    ValueError
        If a magnitude does not match ``freq_hz`` or is not positive.
    """
    freq_hz = np.asarray(freq_hz, float)
    for c, m in magnitude.items():
        if np.shape(m) != freq_hz.shape or not np.all(np.asarray(m) > 0):
            raise ValueError(f"magnitude[{c!r}] must be positive (AD/AD), one per frequency "
                             f"({freq_hz.shape} Hz); got shape {np.shape(m)}")
    if axes is None:
        _, axes = new_figure(1, 2, figsize=(12.0, 4.0))
    out = {"figure": np.ravel(axes)[0].figure, "linear": [], "db": []}
    for c, m in magnitude.items():
        ls = "-" if c == "pd+spr" else ":"
        out["linear"] += axes[0].semilogx(freq_hz, m, ls, color=colours[c], lw=1.5,
                                          label=labels[c])
        out["db"] += axes[1].semilogx(freq_hz, 20 * np.log10(m), ls, color=colours[c], lw=1.5,
                                      label=labels[c])
    lo, hi = freq_hz[0], freq_hz[-1]
    ticks = [f for f in (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000)
             if lo <= f <= hi]
    for ax in axes:
        for j, (k, f) in enumerate(mode_freq_hz.items()):
            ax.axvline(f, color="#bbbbbb", lw=0.8)
            ax.text(f * 1.03, 0.95 - 0.07 * (j % 2), f"mode {k}\n{f:.3g} Hz",
                    transform=ax.get_xaxis_transform(), fontsize=8, va="top")
        ax.set_xlabel("frequency (Hz)")
        ax.set_xlim(lo, hi)
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.set_xticks(ticks, [f"{f:g}" for f in ticks])
        ax.xaxis.set_minor_formatter(NullFormatter())
    axes[0].set_ylabel("|r → gauge #0| (AD/AD)")
    axes[1].set_ylabel("|r → gauge #0| (dB)")
    axes[0].set_title("(a) linear")
    axes[1].set_title("(b) decibels")
    axes[0].legend(loc="upper left")
    axes[0].figure.suptitle("Closed-loop frequency response at strain gauge #0 (cf. Fig. 5.11)")
    return out
