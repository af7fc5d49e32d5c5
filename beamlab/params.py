"""Testbed parameter sets: loading, validation and derived quantities.

Each testbed is a plain TOML file in ``data/`` (``data/<name>.toml``) in which every quantity
is a table ``{value, unit, source}`` (and, where the documents do not print it, an
``inferred`` string saying from what and how it was derived). :func:`testbed` reads one into
a frozen, validated :class:`Testbed`. All fields are SI.

The schema (section, key, field name, unit) is :data:`SCHEMA`; a file with an unknown key, a
missing required key, a wrong unit or a bad value raises :class:`DataFileError` naming the
file, the key and what is wrong.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import tomllib
import types
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

__all__ = [
    "DATA_DIR",
    "DataFileError",
    "Quantity",
    "SCHEMA",
    "check_value",
    "Testbed",
    "TESTBEDS",
    "load_testbed_file",
    "testbed",
]

#: Folder of the parameter sets and published results.
DATA_DIR = Path(__file__).resolve().parent.parent / "data"

#: The testbeds the workbook knows, by the name :func:`testbed` takes.
TESTBEDS = ("hughes1992", "vt_fiber1989", "rpi_pzt1994")


class DataFileError(ValueError):
    """A data file is malformed or incomplete (names the file, the key and the problem)."""


@dataclass(frozen=True)
class Quantity:
    """One value of a data file with its unit and provenance."""

    value: Any
    unit: str
    source: str
    inferred: str | None = None


@dataclass(frozen=True)
class _Spec:
    section: str
    key: str
    unit: str
    required: bool = False
    kind: str = "positive"  # positive | nonnegative | real | int | positive_list | fraction_list | position_list


#: field name -> where it lives in the TOML file, its unit, and its validation rule.
SCHEMA: dict[str, _Spec] = {
    "length": _Spec("beam", "length", "m", True),
    "thickness": _Spec("beam", "thickness", "m", True),
    "depth": _Spec("beam", "depth", "m", True),
    "density": _Spec("beam", "density", "kg/m^3", True),
    "youngs_modulus": _Spec("beam", "youngs_modulus", "Pa", True),
    "hub_inertia": _Spec("hub", "hub_inertia", "kg m^2", True, "nonnegative"),
    "measured_freq_hz": _Spec("measured", "freq_hz", "Hz", kind="positive_list"),
    "measured_damping_ratio": _Spec("measured", "damping_ratio", "1", kind="fraction_list"),
    "rigid_time_constant_s": _Spec("measured", "rigid_time_constant", "s"),
    "pot_gain_v_per_rad": _Spec("sensors", "pot_gain", "V/rad"),
    "ad_gain_per_v": _Spec("sensors", "ad_gain", "1/V"),
    "da_gain_v": _Spec("sensors", "da_gain", "V"),
    "ad_bits": _Spec("sensors", "ad_bits", "1", kind="int"),
    "strain_gauge_gain_v_m": _Spec("sensors", "strain_gauge_gain", "V m", kind="real"),
    "gauge_half_depth": _Spec("sensors", "gauge_half_depth", "m"),
    "conditioner_gain": _Spec("sensors", "conditioner_gain", "1"),
    "conditioner_freq_hz": _Spec("sensors", "conditioner_freq", "Hz"),
    "conditioner_damping": _Spec("sensors", "conditioner_damping", "1"),
    "gauge_positions": _Spec("sensors", "gauge_positions", "m", kind="position_list"),
    "amp_motor_gain_nm_per_v": _Spec("actuator", "amp_motor_gain", "N m/V"),
    "electrical_time_constant_s": _Spec("actuator", "electrical_time_constant", "s"),
    "sample_rate_hz": _Spec("control", "sample_rate", "Hz"),
}
_UNITS = {name: spec.unit for name, spec in SCHEMA.items()}
_SECTIONS = {"testbed", "beam", "hub", "measured", "sensors", "actuator", "control", "other"}


def check_value(name: str, value: Any, kind: str, unit: str, where: str = "") -> Any:
    """Validate one value; return it normalised (floats, tuples) or raise ValueError naming
    ``name``, the value and ``unit``. ``kind``: positive, nonnegative, real, fraction, int,
    or a ``*_list`` of those (see :data:`SCHEMA`). Used for every parameter in the package.

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    value : object
        The value given.
    kind : str
        ``"positive"``, ``"nonnegative"``, ``"real"``, ``"fraction"`` (a damping ratio in
        [0, 1)), ``"int"`` (a whole number ≥ 1), or ``"positive_list"``,
        ``"fraction_list"``, ``"position_list"`` (non-empty lists of those, positions ≥ 0).
    unit : str
        The unit, for the message (``"1"`` or ``""`` for a pure number).
    where : str
        Prefix of the message (e.g. the file and section).

    Returns
    -------
    float or int or tuple of float
        The value as a float (an int for ``"int"``, a tuple for a list).

    Raises
    ------
    ValueError
        If the value is not a finite real number (a bool is not one) of the kind asked, or
        a list is empty or not a list.
    """
    u = "" if unit in ("1", "") else f" {unit}"
    prefix = f"{where}{name} = {value!r}{u}"
    if kind == "int":
        return check_count(name, value, minimum=1, unit=unit, where=where,
                           rule="must be a positive whole number")
    if kind.endswith("_list"):
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            raise ValueError(f"{prefix}: must be a list of numbers")
        items = tuple(value)
        if not items:
            raise ValueError(f"{prefix}: must not be empty")
        out = []
        for i, item in enumerate(items):
            item_kind = {"positive_list": "positive", "fraction_list": "fraction",
                         "position_list": "nonnegative"}[kind]
            out.append(check_value(f"{name}[{i}]", item, item_kind, unit, where))
        return tuple(out)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{prefix}: must be a number, not {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{prefix}: must be finite")
    if kind == "positive" and value <= 0:
        raise ValueError(f"{prefix}: must be positive")
    if kind == "nonnegative" and value < 0:
        raise ValueError(f"{prefix}: must not be negative")
    if kind == "fraction" and not 0 <= value < 1:
        raise ValueError(f"{prefix}: a damping ratio must lie in [0, 1)")
    return value


def check_count(name: str, value: Any, *, minimum: float = 0, maximum: float | None = None,
                unit: str = "", rule: str = "", where: str = "") -> int:
    """Validate a whole number (a count, an order, an index) and return it as an ``int``.

    Python and numpy integers are accepted, ``bool`` is not.

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    value
        The value to check.
    minimum, maximum : float, optional
        The allowed range, inclusive (no upper limit by default).
    unit : str
        What the number counts (e.g. ``"flexible modes"``), printed after the value.
    rule : str
        The message's rule; by default "must be a whole number ≥ minimum" (or "from minimum
        to maximum").
    where : str
        A prefix for the message (e.g. the data file).

    Returns
    -------
    int

    Raises
    ------
    ValueError
        Naming ``name``, the value, ``unit`` and the rule, if ``value`` is not a whole number
        in the range.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum \
            or (maximum is not None and value > maximum):
        if not rule:
            rule = (f"must be a whole number ≥ {minimum:g}" if maximum is None
                    else f"must be a whole number from {minimum:g} to {maximum:g}")
        u = "" if unit in ("1", "") else f" {unit}"
        raise ValueError(f"{where}{name} = {value!r}{u}: {rule}")
    return int(value)


@dataclass(frozen=True, eq=False)
class Testbed:
    """A validated testbed parameter set (SI units).

    The beam fields are those of thesis Table A.1 (length, bending-direction thickness, depth,
    density, Young's modulus) and the hub inertia the model uses (App. A); ``mass_per_length``
    and ``area_moment`` are derived (Table A.2). Optional fields are ``None`` where a testbed's
    document does not give them. Use :meth:`replace` for a validated modified copy.
    """

    name: str
    length: float
    thickness: float
    depth: float
    density: float
    youngs_modulus: float
    hub_inertia: float
    title: str = ""
    measured_freq_hz: tuple[float, ...] | None = None
    measured_damping_ratio: tuple[float, ...] | None = None
    rigid_time_constant_s: float | None = None
    pot_gain_v_per_rad: float | None = None
    ad_gain_per_v: float | None = None
    da_gain_v: float | None = None
    ad_bits: int | None = None
    strain_gauge_gain_v_m: float | None = None
    gauge_half_depth: float | None = None
    conditioner_gain: float | None = None
    conditioner_freq_hz: float | None = None
    conditioner_damping: float | None = None
    gauge_positions: tuple[float, ...] | None = None
    amp_motor_gain_nm_per_v: float | None = None
    electrical_time_constant_s: float | None = None
    sample_rate_hz: float | None = None
    sources: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)
    inferred: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)
    other: Mapping[str, Quantity] = field(default_factory=dict, compare=False, repr=False)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._identity() == other._identity()

    def __hash__(self) -> int:
        return hash(self._identity())

    def _identity(self) -> tuple:
        """Every field, the mappings included, as a hashable tuple.

        Equality and hash cover *all* values, ``other`` and the provenance too, because
        cached functions (``functools.lru_cache``) key on the parameter set: two sets that
        differ in any value must never share a cache entry. The set is frozen, so the tuple
        is built once (every cached call hashes it; building it costs about 0.3 ms).
        """
        cached = self.__dict__.get("_identity_tuple")
        if cached is None:
            cached = tuple(_frozen(getattr(self, f.name)) for f in dataclasses.fields(self))
            object.__setattr__(self, "_identity_tuple", cached)
        return cached

    def __post_init__(self) -> None:
        for name, spec in SCHEMA.items():
            value = getattr(self, name)
            if value is None:
                if spec.required:
                    raise ValueError(f"{name} = None {spec.unit}: a value is required")
                continue
            object.__setattr__(self, name, check_value(name, value, spec.kind, spec.unit))
        if self.measured_freq_hz is not None and self.measured_damping_ratio is not None:
            if len(self.measured_freq_hz) != len(self.measured_damping_ratio):
                raise ValueError(
                    f"measured_freq_hz has {len(self.measured_freq_hz)} modes but "
                    f"measured_damping_ratio has {len(self.measured_damping_ratio)}: "
                    "they must describe the same modes")
        if self.gauge_positions is not None:
            for i, x in enumerate(self.gauge_positions):
                if x > self.length:
                    raise ValueError(
                        f"gauge_positions[{i}] = {x!r} m lies beyond the beam's length "
                        f"{self.length!r} m")
        for attr in ("sources", "inferred", "other"):
            object.__setattr__(self, attr, types.MappingProxyType(dict(getattr(self, attr))))

    # --- derived quantities (thesis Table A.2) -----------------------------------------
    @property
    def area(self) -> float:
        """Cross-sectional area A = thickness·depth [m²]."""
        return self.thickness * self.depth

    @property
    def mass_per_length(self) -> float:
        """ρ = density·A [kg/m] (Table A.2; its printed 0.44327 is 0.1 % below the product)."""
        return self.density * self.area

    @property
    def area_moment(self) -> float:
        """I = depth·thickness³/12 about the bending axis [m⁴] (Table A.2)."""
        return self.depth * self.thickness**3 / 12.0

    @property
    def flexural_rigidity(self) -> float:
        """EI [N·m²]."""
        return self.youngs_modulus * self.area_moment

    @property
    def beam_inertia(self) -> float:
        """Beam's moment of inertia about the hub axis, ρL³/3 [kg·m²] (Table A.2)."""
        return self.mass_per_length * self.length**3 / 3.0

    @property
    def total_inertia(self) -> float:
        """Hub plus beam inertia about the hub axis [kg·m²]."""
        return self.hub_inertia + self.beam_inertia

    @property
    def wave_speed(self) -> float:
        """√(E/density) [m/s], the material figure of thesis Table 1.1."""
        return math.sqrt(self.youngs_modulus / self.density)

    def replace(self, **changes: Any) -> "Testbed":
        """Return a validated copy with some fields changed (SI units).

        Parameters
        ----------
        **changes
            ``field=value`` for fields of :class:`Testbed`, in SI units (e.g.
            ``hub_inertia=0.05`` [kg·m²]).

        Returns
        -------
        Testbed
            The validated copy.

        Raises
        ------
        TypeError
            For an unknown field.
        ValueError
            Naming the field, its value and unit, for an invalid value.
        """
        known = {f.name for f in dataclasses.fields(self)}
        for key in changes:
            if key not in known:
                raise TypeError(f"Testbed has no field {key!r}; known fields: "
                                + ", ".join(sorted(SCHEMA)))
        return dataclasses.replace(self, **changes)

    def with_other(self, **values: Any) -> "Testbed":
        """Return a copy with some ``[other]`` values changed (SI, each keeping its unit).

        Parameters
        ----------
        **values
            ``key=value`` for keys the set's ``[other]`` section already has, e.g.
            ``with_other(motor_inertia=10 * p.other["motor_inertia"].value)``.

        Returns
        -------
        Testbed
            The modified copy; its ``source`` for each changed key says it was changed by hand.

        Raises
        ------
        KeyError
            For a key the ``[other]`` section does not have (the message lists the keys).
        """
        other = dict(self.other)
        for key, value in values.items():
            if key not in other:
                raise KeyError(f"{self.name} has no [other] value {key!r}; known: "
                               + ", ".join(sorted(other)))
            other[key] = dataclasses.replace(other[key], value=value,
                                             source=f"changed from {other[key].value!r}")
        return dataclasses.replace(self, other=other)

    def unit(self, field_name: str) -> str:
        """The SI unit of a field (``'1'`` for a pure number).

        Parameters
        ----------
        field_name : str
            A field of :class:`Testbed` (e.g. ``"hub_inertia"``).

        Returns
        -------
        str
            Its unit (e.g. ``"kg m^2"``).
        """
        return _UNITS[field_name]

    def source(self, field_name: str) -> str:
        """Where a field's value comes from (seed file and table/equation).

        Parameters
        ----------
        field_name : str
            A field of :class:`Testbed`.

        Returns
        -------
        str
            The source as the data file states it; ``""`` if it states none.
        """
        return self.sources.get(field_name, "")


def _frozen(value: Any) -> Any:
    """A hashable stand-in for a field value: mappings and lists become sorted tuples."""
    if isinstance(value, Mapping):
        return tuple(sorted((k, _frozen(v)) for k, v in value.items()))
    if isinstance(value, Quantity):
        return (_frozen(value.value), value.unit, value.source, value.inferred)
    if isinstance(value, (list, tuple)):
        return tuple(_frozen(v) for v in value)
    return value


def _quantity(path: Path, section: str, key: str, raw: Any) -> Quantity:
    where = f"{path.name}: [{section}] {key}"
    if not isinstance(raw, dict):
        raise DataFileError(f"{where}: must be a table {{value, unit, source}}, got {raw!r}")
    missing = [k for k in ("value", "unit", "source") if k not in raw]
    if missing:
        raise DataFileError(f"{where}: missing {', '.join(missing)}")
    extra = set(raw) - {"value", "unit", "source", "inferred"}
    if extra:
        raise DataFileError(f"{where}: unknown entries {sorted(extra)}")
    if not isinstance(raw["source"], str) or not raw["source"].strip():
        raise DataFileError(f"{where}: source must be a non-empty string")
    if raw["source"] == "inferred" and not raw.get("inferred"):
        raise DataFileError(f"{where}: an inferred value must say how in 'inferred'")
    return Quantity(raw["value"], str(raw["unit"]), raw["source"], raw.get("inferred"))


def load_testbed_file(path: str | Path) -> Testbed:
    """Read and validate one testbed TOML file.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.toml`` file (format: ``data/README.md``).

    Returns
    -------
    Testbed
        The parameter set, SI, with each value's source.

    Raises
    ------
    DataFileError
        If the file is missing, is not TOML, or a key is unknown, missing, in the wrong unit
        or has a bad value; the message names the file and the key.
    """
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFileError(f"{path}: no such data file") from None
    except UnicodeDecodeError as exc:
        raise DataFileError(f"{path.name}: not UTF-8 text, as TOML must be ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(f"{path.name}: not valid TOML ({exc})") from None
    unknown = set(doc) - _SECTIONS
    if unknown:
        raise DataFileError(f"{path.name}: unknown sections {sorted(unknown)}; "
                            f"expected some of {sorted(_SECTIONS)}")
    meta = doc.get("testbed", {})
    if not isinstance(meta, dict):
        raise DataFileError(f"{path.name}: testbed must be a table [testbed] with a name, "
                            f"got {meta!r}")
    if "name" not in meta:
        raise DataFileError(f"{path.name}: [testbed] name is missing")
    by_place = {(s.section, s.key): name for name, s in SCHEMA.items()}
    values: dict[str, Any] = {}
    sources: dict[str, str] = {}
    inferred: dict[str, str] = {}
    other: dict[str, Quantity] = {}
    for section, entries in doc.items():
        if section == "testbed":
            continue
        if not isinstance(entries, dict):
            raise DataFileError(f"{path.name}: [{section}] must be a table")
        for key, raw in entries.items():
            q = _quantity(path, section, key, raw)
            if section == "other":
                other[key] = q
                continue
            name = by_place.get((section, key))
            if name is None:
                raise DataFileError(f"{path.name}: [{section}] {key}: unknown key (known in "
                                    f"[{section}]: "
                                    + ", ".join(k for s, k in by_place if s == section) + ")")
            spec = SCHEMA[name]
            if q.unit != spec.unit:
                raise DataFileError(f"{path.name}: [{section}] {key}: unit {q.unit!r}, "
                                    f"expected {spec.unit!r}")
            try:
                values[name] = check_value(key, q.value, spec.kind, spec.unit,
                                            f"{path.name}: [{section}] ")
            except ValueError as exc:
                raise DataFileError(str(exc)) from None
            sources[name] = q.source
            if q.inferred:
                inferred[name] = q.inferred
    for name, spec in SCHEMA.items():
        if spec.required and name not in values:
            raise DataFileError(f"{path.name}: [{spec.section}] {spec.key} ({spec.unit}) "
                                "is required but missing")
    try:
        return Testbed(name=str(meta["name"]), title=str(meta.get("title", "")), sources=sources,
                       inferred=inferred, other=other, **values)
    except ValueError as exc:
        raise DataFileError(f"{path.name}: {exc}") from None


def testbed(name: str = "hughes1992") -> Testbed:
    """The validated parameter set of one testbed, read from ``data/<name>.toml``.

    Parameters
    ----------
    name : {"hughes1992", "vt_fiber1989", "rpi_pzt1994"}
        The thesis testbed (seed 000), the fibre-optic report's steel beam (seed 001) or the
        drive-train paper's aluminium beam with PZTs (seed 002).

    Returns
    -------
    Testbed
        The parameter set, SI.

    Raises
    ------
    ValueError
        For an unknown name (a :class:`DataFileError`, also a ValueError, for a bad file).
    """
    if name not in TESTBEDS:
        raise ValueError(f"unknown testbed {name!r}; choose one of {', '.join(TESTBEDS)}")
    path = DATA_DIR / f"{name}.toml"
    try:
        stat = path.stat()
    except OSError:
        return load_testbed_file(path)               # says what is missing
    # Read once per version of the file (its size and modification time): a set is frozen,
    # so the designs that ask for it hundreds of times share one; an edited file is read anew.
    return _testbed_of_file(str(path), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=16)
def _testbed_of_file(path: str, mtime_ns: int, size: int) -> Testbed:
    return load_testbed_file(Path(path))
