r"""The one result type of every time simulation in the workbook.

A hub step of the thesis's loop (``beamlab.simulate``), a batch of fibre-sensed slews
(``beamlab.fibre``), a drive-train slew (``beamlab.drivetrain``) and the PZT loop's response
to a tip force (``beamlab.pzt``) all return a :class:`TimeResponse`: the sample times
``t_s`` [s] and *named signals* whose names carry their units (``hub_angle_deg``,
``tip_m``, ``gauge0_ad``, ``motor_v``), as python-control's ``TimeResponseData`` names its
outputs. A signal is read as an attribute (``r.hub_angle_deg``) or by name
(``r["hub_angle_deg"]``); scalars that describe the run (the commanded step, the options it
ran with) are in ``info`` and read the same way.

What is read off a step, for any response and any of its signals, is here too, once:
:func:`step_metrics` (:class:`StepMetrics`, by ``control.step_info``) with its parts
:func:`rise_time_s` and :func:`settling_time_s` — the workbook's one convention for rise and
settling times, every time a sample time — and :func:`residual_amplitude` and
:func:`steady_state`.

Only numpy, scipy and python-control are imported (no beamlab module): every model module may
use this one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import control as ct
import numpy as np
import scipy.signal as sig

__all__ = ["TimeResponse", "StepMetrics", "step_metrics", "rise_time_s", "settling_time_s",
           "residual_amplitude", "steady_state"]


def _frozen(a) -> np.ndarray:
    out = np.array(a, dtype=float if not np.iscomplexobj(a) else complex)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class TimeResponse:
    """Sampled signals of one simulation (or a batch of them) against time.

    Parameters
    ----------
    t_s : array_like, shape (n,)
        Sample times [s], strictly increasing.
    signals : mapping of str to array_like
        Each signal's samples, shape ``(..., n)``: time is the last axis, any leading axes
        are a batch (e.g. ``(batch, n)`` for several slews run at once). The name ends with
        the unit (``_deg``, ``_rad``, ``_m``, ``_mm``, ``_v``, ``_ad``; none for a
        dimensionless signal such as a strain).
    states : array_like, optional
        The state at each sample, shape ``(n, n_states)`` (or ``(..., n, n_states)``).
    info : mapping of str to object, optional
        What describes the run rather than varies with time: the commanded step, the number
        of modes, the options it ran with, event times.

    Raises
    ------
    ValueError
        If ``t_s`` is not a strictly increasing 1-D array of at least two finite times, a
        signal's last axis is not as long as ``t_s``, a name is not an identifier, or a name
        is used both as a signal and in ``info``.

    Examples
    --------
    >>> r = TimeResponse([0.0, 0.1, 0.2], {"hub_angle_deg": [0.0, 20.0, 40.0]})
    >>> r.hub_angle_deg[-1], r["hub_angle_deg"][1]
    (np.float64(40.0), np.float64(20.0))
    """

    t_s: np.ndarray
    signals: Mapping[str, np.ndarray]
    states: np.ndarray | None = field(default=None, repr=False)
    info: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.asarray(self.t_s, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError(f"t_s has shape {t.shape}: need a strictly increasing 1-D array of "
                             "at least two finite times [s]")
        signals = {}
        for name, values in self.signals.items():
            if not str(name).isidentifier():
                raise ValueError(f"signal name {name!r}: must be an identifier, such as "
                                 "'hub_angle_deg'")
            y = _frozen(values)
            if y.ndim == 0 or y.shape[-1] != t.size:
                raise ValueError(f"signal {name!r} has shape {y.shape}: its last axis must be "
                                 f"time, {t.size} samples as t_s")
            signals[str(name)] = y
        both = sorted(set(signals) & set(self.info))
        if both:
            raise ValueError(f"{', '.join(both)}: named both as a signal and in info")
        object.__setattr__(self, "t_s", _frozen(t))
        object.__setattr__(self, "signals", MappingProxyType(signals))
        object.__setattr__(self, "info", MappingProxyType(dict(self.info)))
        if self.states is not None:
            object.__setattr__(self, "states", _frozen(self.states))

    def __getattr__(self, name: str):
        # Only called when normal lookup fails: signals, then info, as attributes.
        if name.startswith("_"):
            raise AttributeError(name)
        d = self.__dict__
        if name in d.get("signals", {}):
            return d["signals"][name]
        if name in d.get("info", {}):
            return d["info"][name]
        raise AttributeError(f"{type(self).__name__} has no signal or info {name!r}; signals: "
                             f"{', '.join(d.get('signals', {})) or 'none'}; info: "
                             f"{', '.join(d.get('info', {})) or 'none'}")

    def __reduce__(self):
        # the read-only mappings do not pickle: rebuild from plain dicts (copy, pickle, joblib)
        return (type(self), (self.t_s, dict(self.signals), self.states, dict(self.info)))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signal(name)

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.signals) | set(self.info))

    @property
    def signal_names(self) -> tuple[str, ...]:
        """The signals' names, in the order given."""
        return tuple(self.signals)

    @property
    def dt_s(self) -> float:
        """The first sample interval [s] (the interval of a uniformly sampled response)."""
        return float(self.t_s[1] - self.t_s[0])

    def signal(self, name: str) -> np.ndarray:
        """One signal's samples (read-only), shape ``(..., n)``.

        Parameters
        ----------
        name : str
            The signal's name, e.g. ``"hub_angle_deg"``.

        Returns
        -------
        numpy.ndarray

        Raises
        ------
        ValueError
            If there is no such signal; the message lists the signals there are.
        """
        if name not in self.signals:
            raise ValueError(f"signal = {name!r}: choose one of {', '.join(self.signals)}")
        return self.signals[name]

    def window(self, t_from_s: float, t_to_s: float | None = None) -> "TimeResponse":
        """The part of the response from ``t_from_s`` to ``t_to_s`` (default: the end).

        Parameters
        ----------
        t_from_s, t_to_s : float
            The window's ends [s], both included.

        Returns
        -------
        TimeResponse
            The same signals on the samples inside the window (states too, when present);
            ``info`` unchanged.

        Raises
        ------
        ValueError
            If fewer than two samples fall inside the window.
        """
        keep = self.t_s >= t_from_s
        if t_to_s is not None:
            keep &= self.t_s <= t_to_s
        if np.count_nonzero(keep) < 2:
            raise ValueError(f"window [{t_from_s!r}, {t_to_s!r}] s: fewer than two samples of "
                             f"the response ({self.t_s[0]:.4g} to {self.t_s[-1]:.4g} s)")
        states = None
        if self.states is not None:
            states = self.states[..., keep, :]
        return TimeResponse(self.t_s[keep], {k: v[..., keep] for k, v in self.signals.items()},
                            states, self.info)


# --- what is read off a step ------------------------------------------------------------------

def _step_signal(response: TimeResponse, signal: str, target=None) -> np.ndarray:
    """One 1-D, finite signal of ``response`` (and a finite, non-zero ``target``)."""
    if not isinstance(response, TimeResponse):
        raise ValueError(f"response = {type(response).__name__}: pass a TimeResponse")
    y = response.signal(signal)
    if y.ndim != 1:
        raise ValueError(f"signal = {signal!r} has shape {y.shape}: a batch; read one run of "
                         "it (a TimeResponse per run)")
    if target is not None and not (isinstance(target, (int, float, np.floating, np.integer))
                                   and math.isfinite(target) and target != 0):
        raise ValueError(f"target = {target!r} (unit of {signal}): must be finite and non-zero")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"signal = {signal!r}: the response is not finite (an unstable loop)")
    return y


def _info(response, y, target, **kw) -> dict:
    # final_output=0 would make step_info fall back to the last sample: _step_signal refuses 0
    return ct.step_info(y, response.t_s, final_output=float(target), **kw)


def _reaches(y, target, level) -> bool:
    """Whether some sample lies at or beyond ``level`` × ``target`` (on the target's side):
    step_info indexes the first such sample, and fails if there is none."""
    return bool(np.any(np.sign(target) * (y - level * target) >= 0))


def rise_time_s(response: TimeResponse, signal: str, *, target: float,
                level: float = 0.9) -> float:
    """The time [s] a signal takes to reach ``level`` × ``target`` (the thesis's "90 % rise
    time", §5.1, for the default level).

    **The workbook's one rise-time convention** (python-control's ``step_info`` with
    ``RiseTimeLimits=(0, level)``, no interpolation): from the first sample to the first
    sample at or beyond ``level`` × ``target`` (on the target's side of it), so the result is
    a sample time, to ±1/f_s. :func:`step_metrics` and every explorer and check use it.

    Parameters
    ----------
    response : TimeResponse
    signal : str
        The signal's name, e.g. ``"hub_angle_deg"``.
    target : float, keyword-only
        The value the step goes to, in the signal's unit (e.g. the commanded step
        ``response.step_deg`` for the hub angle of a simulated step).
    level : float, keyword-only
        The fraction of the target, in (0, 1].

    Returns
    -------
    float
        The rise time [s]; NaN if the signal never gets there.

    Raises
    ------
    ValueError
        For a level outside (0, 1], an unknown or batched signal, a zero or non-finite target,
        or a signal that is not finite.
    """
    if not (isinstance(level, (int, float)) and 0 < level <= 1):
        raise ValueError(f"level = {level!r}: must lie in (0, 1] (a fraction of the target)")
    y = _step_signal(response, signal, target)
    if not _reaches(y, target, level):
        return math.nan
    return float(_info(response, y, target, RiseTimeLimits=(0.0, level))["RiseTime"])


def settling_time_s(response: TimeResponse, signal: str, *, target: float,
                    threshold: float = 0.02) -> float:
    """The settling time [s]: the first sample after the last one outside ``target`` ±
    ``threshold`` × ``target`` (``control.step_info``'s ``SettlingTimeThreshold``, the
    convention of :func:`rise_time_s`: a sample time, no interpolation).

    Parameters
    ----------
    response : TimeResponse
    signal : str
        The signal's name.
    target : float, keyword-only
        The value the step goes to, in the signal's unit.
    threshold : float, keyword-only
        The band's half-width as a fraction of the target (0.02: the 2 % settling time).

    Returns
    -------
    float
        The settling time [s]; NaN if the signal is still outside the band at the end.

    Raises
    ------
    ValueError
        For a threshold outside (0, 1), an unknown or batched signal, a zero or non-finite
        target, or a signal that is not finite.
    """
    if not (isinstance(threshold, (int, float)) and 0 < threshold < 1):
        raise ValueError(f"threshold = {threshold!r}: must lie in (0, 1) (a fraction of the "
                         "target)")
    y = _step_signal(response, signal, target)
    if not _reaches(y, target, 0.0):        # never on the target's side: outside at the end
        return math.nan
    # the rise limits play no part in the settling time; (0, 0) asks only for a sample there
    return float(_info(response, y, target, RiseTimeLimits=(0.0, 0.0),
                       SettlingTimeThreshold=threshold)["SettlingTime"])


@dataclass(frozen=True)
class StepMetrics:
    """The standard step-response metrics of one signal, by ``control.step_info``.

    Conventions (python-control 0.10 ``step_info`` on sampled data; no interpolation between
    samples, so every time is a sample time, to ±1/f_s; :func:`rise_time_s`):

    ``rise_0_90_s``
        0 → 90 % rise time: ``RiseTimeLimits=(0.0, 0.9)``, from t = 0 to the first sample at
        or above 90 % of the target (the thesis's "90 % rise time", §5.1); NaN if it never
        gets there.
    ``rise_10_90_s``
        10 → 90 % rise time: python-control's default ``RiseTimeLimits=(0.1, 0.9)``; NaN if
        the signal never reaches 90 %.
    ``settling_2pct_s``, ``settling_5pct_s``
        2 % (5 %) settling time (``SettlingTimeThreshold=0.02``, ``0.05``): the first sample
        after the last one outside ±2 % (±5 %) of the target; NaN if the signal is still
        outside at the end.
    ``overshoot_pct``, ``undershoot_pct``
        Peak beyond the target, and excursion to the wrong side of zero, in % of the target.
    ``time_to_target_s``
        First sample at or beyond 100 % of the target (``RiseTimeLimits=(0.0, 1.0)``); NaN if
        the record never gets there (a response that creeps in without overshoot).
    ``target``
        The steady-state value used (``final_output`` of ``step_info``), in the signal's unit.
    """

    rise_0_90_s: float
    rise_10_90_s: float
    settling_2pct_s: float
    settling_5pct_s: float
    overshoot_pct: float
    undershoot_pct: float
    time_to_target_s: float
    target: float


def step_metrics(response: TimeResponse, signal: str, *, target: float) -> StepMetrics:
    """:class:`StepMetrics` of one signal of a step response (``control.step_info``).

    Parameters
    ----------
    response : TimeResponse
    signal : str
        The signal's name, e.g. ``"hub_angle_deg"`` or ``"tip_mm"``.
    target : float, keyword-only
        The steady-state value the metrics refer to, in the signal's unit: the commanded step
        for the hub angle (``response.step_deg`` of a simulated step), the rigid arc
        L·step for the tip (1e3·L·radians(step) mm), the final sample for a signal that has no
        commanded value (``response[signal][-1]``).

    Returns
    -------
    StepMetrics

    Raises
    ------
    ValueError
        For an unknown or batched signal, a zero or non-finite target, a signal that is not
        finite or never on the target's side of zero.
    """
    y = _step_signal(response, signal, target)
    if not _reaches(y, target, 0.0):
        raise ValueError(f"signal = {signal!r} never lies on the side of target = {target!r} "
                         "(its unit): no step towards it")
    base = _info(response, y, target, RiseTimeLimits=(0.0, 0.0), SettlingTimeThreshold=0.02)
    rise_10_90 = (float(_info(response, y, target)["RiseTime"]) if _reaches(y, target, 0.9)
                  else math.nan)
    return StepMetrics(rise_0_90_s=rise_time_s(response, signal, target=target, level=0.9),
                       rise_10_90_s=rise_10_90,
                       settling_2pct_s=float(base["SettlingTime"]),
                       settling_5pct_s=settling_time_s(response, signal, target=target,
                                                       threshold=0.05),
                       overshoot_pct=float(base["Overshoot"]),
                       undershoot_pct=float(base["Undershoot"]),
                       time_to_target_s=rise_time_s(response, signal, target=target, level=1.0),
                       target=float(target))


def residual_amplitude(response: TimeResponse, signal: str, *, t_from_s: float,
                       t_to_s: float | None = None, highpass_hz: float | None = None) -> float:
    """Half the peak-to-peak of a signal from ``t_from_s`` on (to ``t_to_s``), in the signal's
    unit: what a close-up such as the thesis's Fig. 5.3 (from 3.8 s) shows.

    It depends on where the window starts — each mode decays at its own rate — so it is no
    measure of damping (the decay rates are window-independent:
    :func:`beamlab.simulate.damped_components`).

    Parameters
    ----------
    response : TimeResponse
    signal : str
        The signal's name, e.g. ``"gauge0_ad"``.
    t_from_s : float, keyword-only
        The window's start [s].
    t_to_s : float, optional, keyword-only
        The window's end [s] (default: the end of the record).
    highpass_hz : float, optional, keyword-only
        First remove the slow part — a rigid body still creeping to its final value, a
        heavily damped mode — with a 4th-order Butterworth high pass at this frequency [Hz],
        run forwards and backwards (``scipy.signal.sosfiltfilt``, no phase shift), so that
        what is measured is the *oscillation*, not the settling.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For an unknown or batched signal, a high pass at or above the Nyquist frequency, or a
        window that holds no sample.
    """
    y = response.signal(signal)
    if y.ndim != 1:
        raise ValueError(f"signal = {signal!r} has shape {y.shape}: a batch; read one run")
    if highpass_hz is not None:
        nyq = 0.5 / response.dt_s
        if not 0 < highpass_hz < nyq:
            raise ValueError(f"highpass_hz = {highpass_hz!r} Hz: must lie in (0, {nyq:g}) Hz, "
                             "below the Nyquist frequency")
        sos = sig.butter(4, highpass_hz / nyq, "highpass", output="sos")
        y = sig.sosfiltfilt(sos, y - y[-1])
    keep = response.t_s >= t_from_s
    if t_to_s is not None:
        keep &= response.t_s <= t_to_s
    y = y[keep]
    if y.size == 0:
        raise ValueError(f"t_from_s = {t_from_s!r} s, t_to_s = {t_to_s!r} s: no sample of the "
                         f"response ({response.t_s[0]:.3g} to {response.t_s[-1]:.3g} s)")
    return float((y.max() - y.min()) / 2)


def steady_state(response: TimeResponse, signal: str, *, last_s: float = 0.5) -> float:
    """The mean of a signal over the last ``last_s`` seconds of the record, in its unit.

    Parameters
    ----------
    response : TimeResponse
    signal : str
        The signal's name, e.g. ``"hub_angle_deg"``.
    last_s : float, keyword-only
        The length [s] of the end of the record averaged.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For an unknown or batched signal or a ``last_s`` that is not positive.
    """
    if not (isinstance(last_s, (int, float)) and last_s > 0):
        raise ValueError(f"last_s = {last_s!r} s: must be positive")
    y = response.signal(signal)
    if y.ndim != 1:
        raise ValueError(f"signal = {signal!r} has shape {y.shape}: a batch; read one run")
    return float(np.mean(y[response.t_s >= response.t_s[-1] - last_s]))
