r"""Choosing the beam's material and thickness (thesis §1.2, Table 1.1, eq. 1.1).

For the two textbook limits of the hub — pinned-free (:math:`I_h = 0`) and clamped-free
(:math:`I_h\to\infty`) — the natural frequencies of a uniform Euler–Bernoulli beam of length
:math:`L` and thickness :math:`w` in the bending direction are (thesis eq. 1.1, the OCR of
which is garbled; this is eq. 3.8 with :math:`I/A = w^2/12`)

.. math:: f_n = \frac{(k_nL)^2}{2\pi L^2}\,\frac{w}{\sqrt{12}}\,\sqrt{\frac{E}{\rho}},

with :math:`k_nL` the roots of :math:`\tan kL = \tanh kL` (pinned-free) or
:math:`1 + \cos kL\cosh kL = 0` (clamped-free). The material enters only through
:math:`\sqrt{E/\rho}` (Table 1.1's last column), the geometry through :math:`w/L^2`; the depth
does not enter at all. Any real hub inertia puts :math:`f_n` between the two limits.

The roots come from :func:`beamlab.beam.hub_inertia_sweep` (the limits of eq. 3.7), the
frequencies with the thesis's hub from the same function; nothing here re-derives them.

Everything is SI: lengths in m, density in kg/m³, Young's modulus in Pa, frequencies in Hz.
Invalid input raises ``ValueError`` naming the parameter, its value and its unit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import published
from .beam import frequency_scale_hz, hub_inertia_sweep
from .params import Testbed, check_count, check_value, testbed

__all__ = [
    "STANDARD_GRAVITY",
    "MATERIAL_NAMES",
    "Material",
    "FrequencyBand",
    "table_1_1",
    "material",
    "material_keys",
    "wave_speed_m_s",
    "limit_kl",
    "eq_1_1_freq_hz",
    "frequency_band_hz",
    "beam_testbed",
    "hub_frequencies_hz",
    "beam_mass_kg",
    "self_weight_sag_m",
    "thickness_for_frequency_m",
    "mass_for_frequency_kg",
]

#: Standard gravity [m/s²] (for the sag proxy :func:`self_weight_sag_m`).
STANDARD_GRAVITY = 9.80665

#: Display names of the rows of Table 1.1, as the thesis labels them (keys as in
#: ``data/published/hughes1992_table1_1.csv``).
MATERIAL_NAMES = {
    "aluminium_6061": "Aluminium, alloy 6061",
    "steel_302": "Steel, type 302",
    "brass_ca230": "Brass, CA 230",
    "plexiglas": "Plexiglas (typical values)",
}

_LIMITS = ("pinned", "clamped")


def _positive(name: str, value, unit: str) -> float:
    """``value`` as a float, or ``ValueError`` naming the parameter, its value and unit."""
    return check_value(name, value, "positive", unit)


def _mode_count(n_modes) -> int:
    return check_value("n_modes", int(n_modes) if isinstance(n_modes, np.integer) else n_modes,
                       "int", "1")


@dataclass(frozen=True)
class Material:
    """One candidate beam material of thesis Table 1.1.

    Attributes
    ----------
    key : str
        Row key of ``data/published/hughes1992_table1_1.csv`` (e.g. ``"aluminium_6061"``).
    name : str
        Display name.
    density : float
        Density [kg/m³] (Table 1.1).
    youngs_modulus : float
        Young's modulus E [Pa] (Table 1.1, printed with the unit "Kg/m²", a slip for Pa).
    printed_wave_speed_m_s : float
        :math:`\\sqrt{E/\\rho}` [m/s] as Table 1.1 prints it (rounded to four figures).
    """

    key: str
    name: str
    density: float
    youngs_modulus: float
    printed_wave_speed_m_s: float

    def __post_init__(self) -> None:
        _positive("density", self.density, "kg/m^3")
        _positive("youngs_modulus", self.youngs_modulus, "Pa")

    @property
    def wave_speed_m_s(self) -> float:
        """:math:`\\sqrt{E/\\rho}` computed from E and the density [m/s] (Table 1.1)."""
        return wave_speed_m_s(self.youngs_modulus, self.density)


@lru_cache(maxsize=1)
def table_1_1() -> tuple[Material, ...]:
    """The four materials of thesis Table 1.1, read from ``data/published``.

    Returns
    -------
    tuple of Material
        Aluminium 6061, steel 302, brass CA 230 and Plexiglas, in the thesis's order.
    """
    t = published.load("hughes1992_table1_1")
    return tuple(Material(key=r["material"], name=MATERIAL_NAMES.get(r["material"],
                                                                     r["material"]),
                          density=float(r["density"]),
                          youngs_modulus=float(r["youngs_modulus"]),
                          printed_wave_speed_m_s=float(r["sqrt_e_over_rho"]))
                 for r in t.rows)


def material_keys() -> tuple[str, ...]:
    """The keys of Table 1.1's rows, in the thesis's order.

    Returns
    -------
    tuple of str
        ``("aluminium_6061", "steel_302", "brass_ca230", "plexiglas")`` as the data file
        has them.
    """
    return tuple(m.key for m in table_1_1())


def material(key) -> Material:
    """One row of Table 1.1 by key; a :class:`Material` is passed through unchanged.

    Parameters
    ----------
    key : str or Material
        A key of :func:`material_keys`, or a material.

    Returns
    -------
    Material
        That row (density [kg/m³], E [Pa]).

    Raises
    ------
    ValueError
        For an unknown key, listing the known ones.
    """
    if isinstance(key, Material):
        return key
    for m in table_1_1():
        if m.key == key:
            return m
    raise ValueError(f"material = {key!r}: not in Table 1.1; choose one of "
                     + ", ".join(material_keys()))


def wave_speed_m_s(youngs_modulus: float, density: float) -> float:
    """:math:`\\sqrt{E/\\rho}` [m/s], the material figure of thesis Table 1.1.

    Parameters
    ----------
    youngs_modulus : float
        E [Pa].
    density : float
        Density [kg/m³].

    Returns
    -------
    float
        The wave speed [m/s].
    """
    return math.sqrt(_positive("youngs_modulus", youngs_modulus, "Pa")
                     / _positive("density", density, "kg/m^3"))


@lru_cache(maxsize=32)
def _limit_kl(n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    # The limits of eq. 3.7 do not depend on the beam; any testbed gives the same k_n L.
    ref = testbed("hughes1992")
    sweep = hub_inertia_sweep(ref, [0.0], n=n_modes)
    scale = frequency_scale_hz(ref)
    pinned, clamped = np.sqrt(sweep.pinned_hz / scale), np.sqrt(sweep.clamped_hz / scale)
    for arr in (pinned, clamped):
        arr.setflags(write=False)
    return pinned, clamped


def limit_kl(n_modes: int = 4) -> tuple[np.ndarray, np.ndarray]:
    r"""The dimensionless roots :math:`k_nL`, n = 1 … ``n_modes``, of eq. 3.7's two limits.

    Parameters
    ----------
    n_modes : int
        Number of flexible modes.

    Returns
    -------
    pinned, clamped : ndarray
        Roots of :math:`\tan kL = \tanh kL` (pinned-free, :math:`I_h = 0`; 3.9266, 7.0686, …)
        and of :math:`1 + \cos kL\cosh kL = 0` (clamped-free, :math:`I_h\to\infty`; 1.8751,
        4.6941, …), from :func:`beamlab.beam.hub_inertia_sweep`.
    """
    return _limit_kl(_mode_count(n_modes))


def eq_1_1_freq_hz(kl, length_m: float, thickness_m: float, wave_speed: float) -> np.ndarray:
    r"""Thesis eq. 1.1: :math:`f_n = \frac{(k_nL)^2}{2\pi L^2}\frac{w}{\sqrt{12}}\sqrt{E/\rho}`.

    Parameters
    ----------
    kl : array_like
        Dimensionless roots :math:`k_nL` (see :func:`limit_kl`).
    length_m : float
        Beam length L [m].
    thickness_m : float
        Thickness w in the bending direction [m] (the thesis's "width").
    wave_speed : float
        :math:`\sqrt{E/\rho}` [m/s].

    Returns
    -------
    ndarray
        Frequencies [Hz].
    """
    length_m = _positive("length_m", length_m, "m")
    thickness_m = _positive("thickness_m", thickness_m, "m")
    wave_speed = _positive("wave_speed", wave_speed, "m/s")
    kl = np.asarray(kl, dtype=float)
    return kl**2 / (2 * np.pi * length_m**2) * thickness_m / math.sqrt(12.0) * wave_speed


@dataclass(frozen=True)
class FrequencyBand:
    """The pinned-free and clamped-free frequencies of modes 1 … n (eq. 1.1) [Hz].

    Every hub inertia puts mode n's frequency in ``clamped_hz[n-1] ≤ f_n ≤ pinned_hz[n-1]``.
    """

    pinned_hz: np.ndarray
    clamped_hz: np.ndarray

    @property
    def n_modes(self) -> int:
        return len(self.pinned_hz)


def frequency_band_hz(material_key, thickness_m: float, length_m: float, *,
                      n_modes: int = 4) -> FrequencyBand:
    """The eq. 1.1 limits of modes 1 … ``n_modes`` for a beam of one material.

    Parameters
    ----------
    material_key : str or Material
        A row of Table 1.1 (``"aluminium_6061"``, ``"steel_302"``, ``"brass_ca230"``,
        ``"plexiglas"``).
    thickness_m : float
        Thickness in the bending direction [m].
    length_m : float
        Length [m].
    n_modes : int
        Number of flexible modes.

    Returns
    -------
    FrequencyBand
        The pinned-free and clamped-free frequencies of modes 1 … n_modes [Hz].
    """
    mat = material(material_key)
    pinned, clamped = limit_kl(n_modes)
    c = mat.wave_speed_m_s
    return FrequencyBand(pinned_hz=eq_1_1_freq_hz(pinned, length_m, thickness_m, c),
                         clamped_hz=eq_1_1_freq_hz(clamped, length_m, thickness_m, c))


def beam_testbed(material_key, thickness_m: float, length_m: float,
                 base: Testbed | None = None) -> Testbed:
    """A copy of ``base`` (default the thesis testbed) with another material, thickness, length.

    The depth and the hub inertia stay those of ``base`` (103 mm and 0.025 kg m² for the
    thesis); gauges beyond the new tip are dropped.

    Parameters
    ----------
    material_key : str or Material
        A row of Table 1.1.
    thickness_m : float
        Thickness in the bending direction [m].
    length_m : float
        Length [m].
    base : Testbed, optional
        The testbed copied; default ``testbed("hughes1992")``.

    Returns
    -------
    Testbed
        The new parameter set.
    """
    mat = material(material_key)
    base = testbed("hughes1992") if base is None else base
    length_m = _positive("length_m", length_m, "m")
    gauges = base.gauge_positions
    if gauges is not None and max(gauges) > length_m:
        gauges = None                      # a shorter beam loses gauges beyond its tip
    return base.replace(density=mat.density, youngs_modulus=mat.youngs_modulus,
                        thickness=_positive("thickness_m", thickness_m, "m"),
                        length=length_m, gauge_positions=gauges)


def hub_frequencies_hz(material_key, thickness_m: float, length_m: float, *,
                       hub_inertia: float | None = None, base: Testbed | None = None,
                       n_modes: int = 4) -> np.ndarray:
    """Frequencies [Hz] of modes 1 … ``n_modes`` with a real hub (eqs 3.7–3.8).

    Parameters
    ----------
    material_key : str or Material
        A row of Table 1.1.
    thickness_m : float
        Thickness in the bending direction [m].
    length_m : float
        Length [m].
    hub_inertia : float, optional
        I_h [kg m²]; default the one of ``base`` (the thesis's 0.025 kg m²).
    base : Testbed, optional
        The testbed whose depth and hub are kept (default the thesis's).
    n_modes : int
        Number of flexible modes.

    Returns
    -------
    numpy.ndarray, shape (n_modes,)
        The frequencies [Hz].
    """
    p = beam_testbed(material_key, thickness_m, length_m, base)
    ih = p.hub_inertia if hub_inertia is None else hub_inertia
    ih = check_value("hub_inertia", ih, "nonnegative", "kg m^2")
    return hub_inertia_sweep(p, [ih], n=_mode_count(n_modes)).freq_hz[0]


def beam_mass_kg(material_key, thickness_m: float, length_m: float, depth_m: float) -> float:
    """The beam's mass, density · w · h · L [kg].

    Parameters
    ----------
    material_key : str or Material
        A row of Table 1.1.
    thickness_m : float
        Thickness w in the bending direction [m].
    length_m : float
        Length L [m].
    depth_m : float
        Depth h [m].

    Returns
    -------
    float
        The mass [kg].
    """
    mat = material(material_key)
    return (mat.density * _positive("thickness_m", thickness_m, "m")
            * _positive("depth_m", depth_m, "m") * _positive("length_m", length_m, "m"))


def self_weight_sag_m(material_key, length_m: float, depth_m: float, *,
                      gravity: float = STANDARD_GRAVITY) -> float:
    r"""A proxy for gravity sag: the tip deflection of the beam under its own weight [m].

    The beam is a horizontal cantilever that gravity bends about its *stiff* axis (across the
    depth h): with load :math:`q = \rho_m g w h` per metre and :math:`I_z = w h^3/12`,
    :math:`\delta = qL^4/(8EI_z) = \tfrac32\, g L^4 / (h^2\,E/\rho_m)`. This is the standard
    cantilever formula, not a number of the thesis; it shows the thesis's §1.2 argument in
    one line — sag falls with :math:`E/\rho` and rises as :math:`h/L` falls — and that it
    does not depend on the thickness w at all.

    Parameters
    ----------
    material_key : str or Material
        A row of Table 1.1.
    length_m : float
        Length L [m].
    depth_m : float
        Depth h [m] (the stiff direction).
    gravity : float
        g [m/s²].

    Returns
    -------
    float
        The tip deflection δ [m].
    """
    mat = material(material_key)
    length_m = _positive("length_m", length_m, "m")
    depth_m = _positive("depth_m", depth_m, "m")
    gravity = _positive("gravity", gravity, "m/s^2")
    return 1.5 * gravity * length_m**4 / (depth_m**2 * mat.wave_speed_m_s**2)


def _limit_index(limit: str, mode: int) -> tuple[int, int]:
    if limit not in _LIMITS:
        raise ValueError(f"limit = {limit!r}: choose 'pinned' or 'clamped'")
    return _LIMITS.index(limit), check_count("mode", mode, minimum=1,
                                             rule="must be a flexible mode number ≥ 1")


def thickness_for_frequency_m(material_key, length_m: float, mode: int, freq_hz: float,
                              limit: str = "clamped") -> float:
    """The thickness [m] that puts ``mode`` at ``freq_hz`` in one limit of eq. 1.1.

    Eq. 1.1 is linear in the thickness, so this is its inverse:
    :math:`w = 2\\pi L^2 \\sqrt{12}\\, f_n / ((k_nL)^2 \\sqrt{E/\\rho})`.

    Parameters
    ----------
    material_key : str or Material
        A row of Table 1.1.
    length_m : float
        Length L [m].
    mode : int
        The flexible mode n (≥ 1).
    freq_hz : float
        Its wanted frequency f_n [Hz].
    limit : {"clamped", "pinned"}
        Which limit of the hub (clamped-free or pinned-free).

    Returns
    -------
    float
        The thickness w [m].
    """
    which, mode = _limit_index(limit, mode)
    freq_hz = _positive("freq_hz", freq_hz, "Hz")
    length_m = _positive("length_m", length_m, "m")
    kl = limit_kl(mode)[which][mode - 1]
    return (2 * math.pi * length_m**2 * math.sqrt(12.0) * freq_hz
            / (kl**2 * material(material_key).wave_speed_m_s))


def mass_for_frequency_kg(material_key, length_m: float, depth_m: float, mode: int,
                          freq_hz: float, limit: str = "clamped") -> float:
    """The mass [kg] of the beam whose thickness puts ``mode`` at ``freq_hz`` (eq. 1.1).

    For given frequencies the thickness scales as :math:`1/\\sqrt{E/\\rho}`, so the mass
    scales as :math:`\\rho/\\sqrt{E/\\rho}`: the figure of merit behind the thesis's choice of
    aluminium.

    Parameters
    ----------
    material_key : str or Material
        A row of Table 1.1.
    length_m : float
        Length L [m].
    depth_m : float
        Depth h [m].
    mode : int
        The flexible mode n (≥ 1).
    freq_hz : float
        Its wanted frequency f_n [Hz].
    limit : {"clamped", "pinned"}
        Which limit of the hub.

    Returns
    -------
    float
        The mass [kg].
    """
    w = thickness_for_frequency_m(material_key, length_m, mode, freq_hz, limit)
    return beam_mass_kg(material_key, w, length_m, depth_m)
