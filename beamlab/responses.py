r"""The one result type of every time simulation in the workbook.

A hub step of the thesis's loop (``beamlab.simulate``), a batch of fibre-sensed slews
(``beamlab.fibre``), a drive-train slew (``beamlab.drivetrain``) and the PZT loop's response
to a tip force (``beamlab.pzt``) all return a :class:`TimeResponse`: the sample times
``t_s`` [s] and *named signals* whose names carry their units (``hub_angle_deg``,
``tip_m``, ``gauge0_ad``, ``motor_v``), as python-control's ``TimeResponseData`` names its
outputs. A signal is read as an attribute (``r.hub_angle_deg``) or by name
(``r["hub_angle_deg"]``); scalars that describe the run (the commanded step, the options it
ran with) are in ``info`` and read the same way.

Only numpy is imported: every model module may use this one.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

__all__ = ["TimeResponse"]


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
