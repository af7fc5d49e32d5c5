"""The drive-train figures of chapter 10 (Choi et al. 1994, Figs 11–18): the 90° slews with
and without the PZT loop under each added non-linearity, and the verdicts over the unprinted
gear ratio.

Compute and plot apart: the chapter runs :func:`beamlab.drivetrain.simulate` and
:func:`beamlab.pzt_paper.gear_scan`; these functions only draw the results.
"""
from __future__ import annotations

import numpy as np

from ..figures import MODE_COLOURS, new_figure
from ..responses import TimeResponse
from ..figure_cache import stored_figure

__all__ = ["drivetrain_slew_plot", "gear_scan_plot"]

RED, BLUE, TEAL = "#b3261e", "#1f5fa8", "#2a9d8f"

#: How the two runs of each case are drawn: (uses the PZTs, colour, line width, legend label).
RUN_STYLES = ((False, RED, 1.2, "without PZTs"), (True, BLUE, 1.8, "with PZTs"))
#: Line style and drawing order of the two runs: where they overlap (the end-tip error of
#: every case but friction), the dashed run without PZTs is drawn over the solid one.
RUN_DASHES = {False: ("--", 3), True: ("-", 2)}
_SCAN_FIELDS = ("gear_ratio", "friction_fraction", "residual_none", "residual_compliance",
                "residual_compliance_pzt", "duration_s")


@stored_figure
def drivetrain_slew_plot(runs, cases, titles, axes=None, *, every: int = 4, suptitle=None,
                         figsize=(8.4, 9.0)) -> dict:
    """End-tip error and strain at the first gauge for each case, with and without the PZT
    loop (after Figs 11–18 of Choi et al.): one row per case, error left, strain right.

    Parameters
    ----------
    runs : mapping of (case, use_pzt) to TimeResponse
        The computed slews (:func:`beamlab.drivetrain.simulate`: signals ``tip_angle_rad``,
        ``strain1``, ``hub_rad``).
    cases : sequence of str
        The cases to draw, one row each (keys of ``runs`` with ``False`` and ``True``).
    titles : mapping of case to str
        Each row's title.
    axes : array of matplotlib Axes, optional
        Shape (len(cases), 2); a new figure with a shared time axis when None.
    every : int, keyword-only
        Draw every ``every``-th sample (the runs are finer than the figure's pixels).
    suptitle : str, keyword-only, optional
    figsize : tuple of float, keyword-only
        Used only when ``axes`` is None.

    Returns
    -------
    dict
        ``{"figure", "axes", "error": {(case, use_pzt): Line2D}, "strain": {(case, use_pzt):
        Line2D}, "stuck": {case: Text}}``; the error is 90° minus the tip angle, in degrees,
        from 6° (full scale, with a note, where the hub never moves); strain in µε.

    Raises
    ------
    KeyError
        If a case lacks a run with or without the PZTs.
    TypeError
        If a run is not a :class:`beamlab.responses.TimeResponse`.
    ValueError
        If ``every`` is not a positive whole number or ``axes`` has the wrong shape.
    """
    cases = list(cases)
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"every = {every!r} samples: must be a positive whole number")
    for case in cases:
        for use in (False, True):
            if (case, use) not in runs:
                raise KeyError(f"runs has no run for case {case!r} with use_pzt={use}")
            if not isinstance(runs[case, use], TimeResponse):
                raise TypeError(f"runs[{case!r}, {use}] must be a TimeResponse, "
                                f"got {type(runs[case, use]).__name__}")
    shape = (len(cases), 2)
    if axes is None:
        _, axes = new_figure(*shape, figsize=figsize, sharex=True)
    axes = np.asarray(axes, dtype=object)
    if axes.size != 2 * len(cases):
        raise ValueError(f"axes has shape {axes.shape}: this figure needs {shape} axes")
    axes = axes.reshape(shape)
    out = {"figure": axes[0, 0].figure, "axes": axes, "error": {}, "strain": {}, "stuck": {}}
    k = slice(None, None, int(every))
    for row, case in enumerate(cases):
        for use, colour, lw, name in RUN_STYLES:
            r = runs[case, use]
            ls, z = RUN_DASHES[use]
            out["error"][case, use] = axes[row, 0].plot(
                r.t_s[k], 90.0 - np.degrees(r.tip_angle_rad[k]), color=colour, lw=lw, ls=ls,
                zorder=z, label=name)[0]
            out["strain"][case, use] = axes[row, 1].plot(r.t_s[k], 1e6 * r.strain1[k],
                                                         color=colour, lw=lw, ls=ls, zorder=z,
                                                         label=name)[0]
        axes[row, 0].axhline(0, color="0.6", lw=0.6, ls="--")
        moved = np.max(np.abs(runs[case, False].hub_rad)) > 1e-9
        axes[row, 0].set_ylim(-0.5, 6.0 if moved else 95.0)
        if not moved:
            t_mid = 0.5 * float(runs[case, False].t_s[-1])
            out["stuck"][case] = axes[row, 0].text(t_mid, 45.0, "the hub never moves",
                                                   ha="center", fontsize=9)
        axes[row, 0].set_ylabel("end-tip error (deg)")
        axes[row, 1].set_ylabel("strain at x₁ (µε)")
        axes[row, 0].set_title(titles[case], loc="left", fontsize=9)
    axes[0, 1].legend(loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)")
    if suptitle is not None:
        out["figure"].suptitle(suptitle)
    return out


@stored_figure
def gear_scan_plot(scan, axes=None, *, rotor_spring_hz, breakaway_gear_ratio,
                   beam_modes_hz, nyquist_hz, suptitle=None, figsize=(9.6, 3.3)) -> dict:
    """The drive-train verdicts over the gear ratio N (direct drive = 1): the friction case's
    completed slew (Figs 13–14), where the rotor-on-compliance mode lands, and the residual
    strain of the compliance case (Figs 17–18).

    Parameters
    ----------
    scan : GearScan
        From :func:`beamlab.pzt_paper.gear_scan` (any object with its attributes
        ``gear_ratio``, ``friction_fraction``, ``residual_none``, ``residual_compliance``,
        ``residual_compliance_pzt``, ``duration_s``).
    axes : three matplotlib Axes, optional
        A new 1 × 3 figure when None.
    rotor_spring_hz : array of float, keyword-only
        The rotor-on-compliance frequency at each of ``scan.gear_ratio`` [Hz]
        (:func:`beamlab.drivetrain.rotor_spring_frequency_hz`).
    breakaway_gear_ratio : float, keyword-only
        The ratio above which the motor breaks the hub free (dimensionless).
    beam_modes_hz : sequence of float, keyword-only
        Beam frequencies to mark [Hz] (modes 1, 2, ...).
    nyquist_hz : float, keyword-only
        Half the sampling rate [Hz].
    suptitle : str, keyword-only, optional
    figsize : tuple of float, keyword-only
        Used only when ``axes`` is None.

    Returns
    -------
    dict
        ``{"figure", "axes", "friction": Line2D, "completed": Polygon, "breakaway": Line2D,
        "rotor": Line2D, "modes": list of Line2D, "nyquist": Line2D, "residual_none",
        "residual_compliance", "residual_compliance_pzt": Line2D}``; strains in µε.

    Raises
    ------
    TypeError
        If ``scan`` lacks one of those attributes.
    ValueError
        If ``rotor_spring_hz`` does not have one value per gear ratio, or ``axes`` is not
        three axes.
    """
    missing = [a for a in _SCAN_FIELDS if not hasattr(scan, a)]
    if missing:
        raise TypeError(f"scan must be a GearScan (beamlab.pzt_paper.gear_scan), got "
                        f"{type(scan).__name__} without {', '.join(missing)}")
    N = np.asarray(scan.gear_ratio, dtype=float)
    rotor = np.asarray(rotor_spring_hz, dtype=float)
    if rotor.shape != N.shape:
        raise ValueError(f"rotor_spring_hz has shape {rotor.shape}: needs one value (Hz) per "
                         f"gear ratio, shape {N.shape}")
    if axes is None:
        _, axes = new_figure(1, 3, figsize=figsize)
    axes = np.asarray(axes, dtype=object)
    if axes.shape != (3,):
        raise ValueError(f"axes has shape {axes.shape}: this figure needs (3,) axes")
    out = {"figure": axes[0].figure, "axes": axes}
    ax = axes[0]
    out["friction"] = ax.semilogx(N, scan.friction_fraction, "o-", color=RED,
                                  label="model, no PZTs")[0]
    out["completed"] = ax.axhspan(0.9, 1.0, color=BLUE, alpha=0.12,
                                  label="Figs 13–14: completed (±0.1)")
    out["breakaway"] = ax.axvline(breakaway_gear_ratio, color="0.4", ls="--", lw=0.9,
                                  label="break-away ratio")
    ax.set_xlabel("gear ratio N")
    T = float(scan.duration_s)
    ax.set_ylabel(f"fraction of the 90° slew done at {T:g} s")
    ax.set_title("added friction (Figs 13–14)")
    ax.legend(loc="lower right", fontsize=7)
    ax = axes[1]
    out["rotor"] = ax.loglog(N, rotor, "o-", color=TEAL, label="rotor on the compliance")[0]
    out["modes"] = [ax.axhline(f, color=MODE_COLOURS[i], lw=0.9, ls=":", label=f"beam mode {i}")
                    for i, f in enumerate(beam_modes_hz, start=1)]
    out["nyquist"] = ax.axhline(nyquist_hz, color="0.5", lw=0.9, ls="--",
                                label=f"Nyquist ({2 * nyquist_hz:.0f} Hz sampling)")
    ax.set_xlabel("gear ratio N")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title("where the drive's mode lands")
    ax.legend(loc="lower left", fontsize=7)
    ax = axes[2]
    out["residual_none"] = ax.loglog(N, 1e6 * scan.residual_none, "o-", color="0.4",
                                     label="no added non-linearity")[0]
    out["residual_compliance"] = ax.loglog(N, 1e6 * scan.residual_compliance, "s-", color=RED,
                                           label="compliance, no PZTs")[0]
    out["residual_compliance_pzt"] = ax.loglog(N, 1e6 * scan.residual_compliance_pzt, "x--",
                                               color=BLUE, label="compliance + PZTs")[0]
    ax.set_xlabel("gear ratio N")
    ax.set_ylabel(f"residual strain, rms {T / 2:g}–{T:g} s (µε)")
    ax.set_title("compliance (Figs 17–18)")
    ax.legend(loc="upper left", fontsize=7)
    if suptitle is not None:
        out["figure"].suptitle(suptitle)
    return out
