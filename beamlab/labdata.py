r"""The workbook's "laboratory" data (chapter 4): the synthetic testbed and its MATLAB files.

The thesis identified its beam on the real testbed (§3.8) and kept every experiment's input
and output vectors in MATLAB ``.mat`` files (§2.2). Those records are not available, so
``data/lab/`` holds **synthetic** records made by ``scripts/make_lab_data.py`` from a
higher-order "true" plant built on the *measured* frequencies and damping ratios of
Table 3.1. Identifying Table 3.1 from them is therefore a test of the identification
methods, not a reproduction of the thesis's experiment.

What lies between the D/A command and the A/D readings of the synthetic lab
(:class:`LabConditions`):

* the plant: :func:`beamlab.plant` with the rigid body and six flexible modes (Table 3.1's
  measured f_i and ζ_i, the rigid pole −1/τ_0), ``units="ad"``, ``normalisation="hub_angle"``;
* the strain-gauge conditioner's second-order low pass, ζ = 1 at 100 Hz (eq. 3.61), on the
  gauge channel — dynamics the thesis's modal model leaves out;
* hub Coulomb friction, a smoothed ``τ_c tanh(ψ̇/ψ̇_s)`` on the *hub's* angular rate (so it
  also brakes the flexible modes that turn the hub), held over each sample — its level is a
  choice of the workbook: the thesis reports "significant nonlinear effects when small
  signals are applied … assumed to be due to coulomb friction" (§3.8.4) but no value;
* white sensor noise, then 12-bit rounding and clipping to [−2048, 2047] (eqs 3.63–3.66);
  the command is a D/A integer too.

The plant is advanced exactly between samples (zero-order hold, :func:`beamlab.linsys.zoh`).

:func:`load_record` and :func:`load_lab` read the files with ``scipy.io.loadmat``; a missing
file, a missing key, a wrong shape or a non-finite value raises
:class:`beamlab.params.DataFileError` naming the file and the key.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import control as ct
import numpy as np
import scipy.io

from .params import DATA_DIR, DataFileError, Testbed, check_value
from .plant import gain_chain, plant
from .simulate import AD_FULL_SCALE, CONDITIONER_DAMPING, CONDITIONER_FREQ_HZ
from .linsys import zoh

__all__ = ["LAB_DIR", "LAB_SEED", "SIGNAL_KEYS", "RECORD_FILES", "LabConditions",
           "LabRecord", "LabData", "true_plant", "simulate_record", "load_record", "load_lab"]

#: Folder of the synthetic laboratory records.
LAB_DIR = DATA_DIR / "lab"
#: The generator's base seed (``numpy.random.default_rng``); record j uses ``LAB_SEED + j``.
LAB_SEED = 19920701
#: Signal vectors every record holds (AD units), as the testbed software stored them:
#: the plant input (D/A command) and the two sensors the thesis's controllers read.
SIGNAL_KEYS = ("command", "hub_angle", "gauge0")
#: The record files, in the generator's order (which fixes their seeds).
RECORD_FILES = ("prbn", "multisine_random", "multisine_crest",
                *(f"dwell_mode{i}" for i in range(1, 7)))


@dataclass(frozen=True)
class LabConditions:
    """The synthetic testbed between D/A and A/D (see the module notes).

    Attributes
    ----------
    n_flex : int
        Flexible modes of the true plant (Table 3.1 measures six).
    sample_rate_hz : float
        The software loop's 500 Hz (§3.2).
    coulomb_friction_nm : float
        Hub Coulomb friction τ_c [N·m] (a workbook choice; 0 = none).
    slip_rate_rad_s : float
        Hub rate ψ̇_s [rad/s] of the tanh smoothing (below it friction grows linearly).
    sensor_noise_ad : float
        Standard deviation of the white noise on each sensor before rounding [AD units].
    quantise : bool
        12-bit rounding and clipping of the readings and of the command.
    conditioner : bool
        The gauge conditioner's low pass (eq. 3.61) on the gauge channel.
    """

    n_flex: int = 6
    sample_rate_hz: float = 500.0
    coulomb_friction_nm: float = 0.002
    slip_rate_rad_s: float = 0.002
    sensor_noise_ad: float = 0.5
    quantise: bool = True
    conditioner: bool = True

    def __post_init__(self):
        check_value("n_flex", self.n_flex, "int", "1")
        check_value("sample_rate_hz", self.sample_rate_hz, "positive", "Hz")
        check_value("coulomb_friction_nm", self.coulomb_friction_nm, "nonnegative", "N·m")
        check_value("slip_rate_rad_s", self.slip_rate_rad_s, "positive", "rad/s")
        check_value("sensor_noise_ad", self.sensor_noise_ad, "nonnegative", "AD units")

    @property
    def dt_s(self) -> float:
        return 1.0 / self.sample_rate_hz


def true_plant(params: Testbed, conditions: LabConditions = LabConditions()) -> ct.StateSpace:
    """The linear part of the synthetic lab: command [AD] → hub angle, hub rate, gauge #0 [AD].

    The modal plant of :func:`beamlab.plant` (``n_flex`` modes, Table 3.1's measured values,
    AD units, hub-angle normalisation) with, if ``conditions.conditioner``, two more states:
    the conditioner's low pass ω_c²/(s² + 2ζ_cω_c s + ω_c²) (eq. 3.61) between the gauge and
    its A/D. Outputs ``hub_angle``, ``hub_rate``, ``gauge0`` (after the conditioner).

    Parameters
    ----------
    params : Testbed
        The thesis testbed (``testbed("hughes1992")``).
    conditions : LabConditions
        The lab's settings (modes, conditioner, ...).

    Returns
    -------
    control.StateSpace
        Input ``command`` [AD units], outputs ``hub_angle``, ``hub_rate`` (per s), ``gauge0``
        [AD units].
    """
    base = plant(params, conditions.n_flex, units="ad", normalisation="hub_angle",
                 outputs=["hub_angle", "hub_rate", "gauge0"])
    A, B, C = (np.asarray(m, float) for m in (base.A, base.B, base.C))
    states = list(base.state_labels)
    if conditions.conditioner:
        # f'' + 2ζω f' + ω² f = ω² gauge: two states appended, the gauge output becomes f.
        w = 2 * math.pi * CONDITIONER_FREQ_HZ
        n = A.shape[0]
        A = np.block([[A, np.zeros((n, 2))],
                      [np.zeros((2, n)), np.array([[0.0, 1.0],
                                                   [-w**2, -2 * CONDITIONER_DAMPING * w]])]])
        A[n + 1, :n] = w**2 * C[2]
        B = np.vstack([B, np.zeros((2, 1))])
        C = np.hstack([C, np.zeros((3, 2))])
        C[2] = 0.0
        C[2, n] = 1.0
        states += ["conditioner", "conditioner_dot"]
    return ct.ss(A, B, C, np.zeros((3, 1)), states=states, inputs=["command"],
                 outputs=["hub_angle", "hub_rate", "gauge0"], name="lab_true_plant")


def simulate_record(params: Testbed, command, conditions: LabConditions = LabConditions(),
                    seed: int = LAB_SEED) -> dict[str, np.ndarray]:
    """Run the synthetic lab on one command record (open loop, from rest).

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    command : array_like
        The D/A command, one value per sample [AD units]; rounded and clipped to the 12-bit
        range if ``conditions.quantise``.
    conditions : LabConditions
        The lab's settings: sample period, modes, friction, noise, quantisation.
    seed : int
        Seed of the sensor-noise generator.

    Returns
    -------
    dict
        ``command``, ``hub_angle``, ``gauge0`` [AD units] (float64 arrays; integers when
        quantising). Sample k reads the sensors at t_k, before the command u_k, held over
        [t_k, t_{k+1}), acts (the software's read-then-write order).

    Raises
    ------
    ValueError
        If ``command`` has fewer than 2 samples or a non-finite one.
    """
    u = np.asarray(command, dtype=float).ravel()
    if u.size < 2 or not np.all(np.isfinite(u)):
        raise ValueError(f"command: need at least 2 finite samples [AD units], got {u.size}")
    lo, hi = -AD_FULL_SCALE, AD_FULL_SCALE - 1
    if conditions.quantise:
        u = np.clip(np.round(u), lo, hi)
    sys = true_plant(params, conditions)
    A, B, C = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    Phi, Gam = zoh(A, B, conditions.dt_s)
    gam = Gam[:, 0]
    chain = gain_chain(params)
    # Friction in command units, on the hub's rate in rad/s (the hub_rate row is in AD/s).
    u_c = conditions.coulomb_friction_nm / chain.command_to_torque
    rate_row = C[1] / chain.angle_to_ad / conditions.slip_rate_rad_s
    rows = C[[0, 2]]
    x = np.zeros(A.shape[0])
    y = np.empty((u.size, 2))
    for k in range(u.size):
        y[k] = rows @ x
        u_eff = u[k]
        if u_c > 0:
            u_eff -= u_c * math.tanh(rate_row @ x)
        x = Phi @ x + gam * u_eff
    rng = np.random.default_rng(seed)
    if conditions.sensor_noise_ad > 0:
        y = y + rng.normal(0.0, conditions.sensor_noise_ad, y.shape)
    if conditions.quantise:
        y = np.clip(np.round(y), lo, hi)
    return {"command": u, "hub_angle": y[:, 0], "gauge0": y[:, 1]}


@dataclass(frozen=True, eq=False)
class LabRecord:
    """One experiment's vectors, as stored (AD units) with the record's settings.

    ``meta`` holds the record's other scalars and vectors (e.g. ``period_samples``,
    ``n_periods``, ``lines`` for a multisine; ``dwell_freq_hz``, ``t_off_s`` for a sine dwell).
    """

    name: str
    path: Path
    sample_rate_hz: float
    command: np.ndarray
    hub_angle: np.ndarray
    gauge0: np.ndarray
    description: str = ""
    meta: Mapping[str, object] = field(default_factory=dict)

    @property
    def t_s(self) -> np.ndarray:
        return np.arange(self.command.size) / self.sample_rate_hz

    @property
    def n_samples(self) -> int:
        return int(self.command.size)

    def signal(self, name: str) -> np.ndarray:
        """``command``, ``hub_angle`` or ``gauge0`` as float64.

        Parameters
        ----------
        name : str
            ``"command"``, ``"hub_angle"`` or ``"gauge0"``.

        Returns
        -------
        numpy.ndarray
            The vector [AD units].

        Raises
        ------
        ValueError
            For any other name.
        """
        if name not in SIGNAL_KEYS:
            raise ValueError(f"signal = {name!r}: choose one of {', '.join(SIGNAL_KEYS)}")
        return np.asarray(getattr(self, name), dtype=float)


@dataclass(frozen=True, eq=False)
class LabData:
    """Every record of ``data/lab``: PRBN, the two multisines, the six sine dwells."""

    prbn: LabRecord
    multisine_random: LabRecord
    multisine_crest: LabRecord
    dwell: tuple[LabRecord, ...]

    def record(self, name: str) -> LabRecord:
        """One record by its file name.

        Parameters
        ----------
        name : str
            ``"prbn"``, ``"multisine_random"``, ``"multisine_crest"`` or ``"dwell_mode1"``
            … ``"dwell_mode6"``.

        Returns
        -------
        LabRecord
            That record.
        """
        if name.startswith("dwell_mode"):
            i = int(name.removeprefix("dwell_mode"))
            return self.dwell[i - 1]
        return getattr(self, name)


# Record kinds: which extra keys each must hold (name → required numeric scalars).
_EXTRA = {"prbn": ("clock_divider", "amplitude_ad"),
          "multisine": ("period_samples", "n_periods"),
          "dwell": ("dwell_freq_hz", "t_off_s", "amplitude_ad")}


def _kind(name: str) -> str:
    return "multisine" if name.startswith("multisine") else (
        "dwell" if name.startswith("dwell") else "prbn")


def _scalar(path: Path, mat: dict, key: str) -> float:
    if key not in mat:
        raise DataFileError(f"{path.name}: no key {key!r} (keys: {', '.join(_keys(mat))})")
    arr = np.asarray(mat[key])
    if arr.size != 1 or not np.issubdtype(arr.dtype, np.number):
        raise DataFileError(f"{path.name}: key {key!r} must be one number, got an array of "
                            f"shape {arr.shape} ({arr.dtype})")
    v = float(arr.ravel()[0])
    if not math.isfinite(v):
        raise DataFileError(f"{path.name}: key {key!r} = {v!r} is not finite")
    return v


def _keys(mat: dict) -> list[str]:
    return sorted(k for k in mat if not k.startswith("__"))


def load_record(path) -> LabRecord:
    """Read one lab record (a ``.mat`` file) and validate it.

    Required keys: ``fs_hz`` (one positive number, the sample rate [Hz]); ``command``,
    ``hub_angle``, ``gauge0`` (1 × n or n × 1 vectors of the same length, finite, AD units);
    ``description`` (text); and per kind (from the file name) the scalars ``clock_divider``,
    ``amplitude_ad`` (PRBN), ``period_samples``, ``n_periods`` and the vector ``lines``
    (multisine), ``dwell_freq_hz``, ``t_off_s``, ``amplitude_ad`` (sine dwell).

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.mat`` file; its stem (``prbn``, ``multisine_*``, ``dwell_mode*``) is the kind.

    Returns
    -------
    LabRecord
        The vectors [AD units], the sample rate [Hz] and the kind's scalars in ``meta``.

    Raises
    ------
    DataFileError
        Naming the file and the key that is missing or wrong.
    """
    path = Path(path)
    if not path.is_file():
        raise DataFileError(f"{path}: no such lab data file (run scripts/make_lab_data.py)")
    try:
        mat = scipy.io.loadmat(path, squeeze_me=False)
    except Exception as exc:  # noqa: BLE001 - scipy raises several kinds for a corrupt file
        raise DataFileError(f"{path.name}: not a readable MATLAB .mat file ({exc})") from None
    name = path.stem
    fs = _scalar(path, mat, "fs_hz")
    if fs <= 0:
        raise DataFileError(f"{path.name}: key 'fs_hz' = {fs!r} Hz must be positive")
    vectors = {}
    for key in SIGNAL_KEYS:
        if key not in mat:
            raise DataFileError(f"{path.name}: no key {key!r} (keys: {', '.join(_keys(mat))})")
        arr = np.asarray(mat[key])
        if arr.ndim != 2 or min(arr.shape) != 1 or not np.issubdtype(arr.dtype, np.number):
            raise DataFileError(f"{path.name}: key {key!r} must be a 1 × n numeric vector, got "
                                f"shape {arr.shape} ({arr.dtype})")
        vec = arr.ravel()
        if not np.all(np.isfinite(vec)):
            raise DataFileError(f"{path.name}: key {key!r} holds non-finite values")
        vectors[key] = vec
    lengths = {k: v.size for k, v in vectors.items()}
    if len(set(lengths.values())) != 1:
        raise DataFileError(f"{path.name}: the vectors differ in length: {lengths}")
    meta: dict[str, object] = {}
    kind = _kind(name)
    for key in _EXTRA[kind]:
        meta[key] = _scalar(path, mat, key)
    if kind == "multisine":
        if "lines" not in mat:
            raise DataFileError(f"{path.name}: no key 'lines' (keys: {', '.join(_keys(mat))})")
        meta["lines"] = np.asarray(mat["lines"]).ravel().astype(int)
        meta["period_samples"] = int(meta["period_samples"])
        meta["n_periods"] = int(meta["n_periods"])
        if meta["period_samples"] * meta["n_periods"] != lengths["command"]:
            raise DataFileError(f"{path.name}: period_samples × n_periods = "
                                f"{meta['period_samples']} × {meta['n_periods']} is not the "
                                f"record length {lengths['command']}")
    desc = mat.get("description", "")
    desc = str(np.asarray(desc).ravel()[0]) if np.size(desc) else ""
    return LabRecord(name=name, path=path, sample_rate_hz=fs, description=desc, meta=meta,
                     **vectors)


def load_lab(folder=None) -> LabData:
    """Read every record of :data:`RECORD_FILES` from ``folder`` (default :data:`LAB_DIR`).

    Parameters
    ----------
    folder : str or pathlib.Path, optional
        The folder of the ``.mat`` files; default ``data/lab``.

    Returns
    -------
    LabData
        The PRBN record, the two multisines and the six dwells.
    """
    folder = LAB_DIR if folder is None else Path(folder)
    recs = {name: load_record(folder / f"{name}.mat") for name in RECORD_FILES}
    return LabData(prbn=recs["prbn"], multisine_random=recs["multisine_random"],
                   multisine_crest=recs["multisine_crest"],
                   dwell=tuple(recs[f"dwell_mode{i}"] for i in range(1, 7)))
