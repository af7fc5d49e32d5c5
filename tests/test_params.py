"""Parameter sets: loading, validation, derived quantities and malformed data files."""
from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

import beamlab
from beamlab.params import SCHEMA, TESTBEDS, DataFileError, check_value, load_testbed_file


# --- the shipped parameter sets ------------------------------------------------------------

@pytest.mark.parametrize("name", TESTBEDS)
def test_every_testbed_loads_and_every_value_has_a_source(name):
    """Each shipped TOML file loads, and every value it gives names where it comes from."""
    p = beamlab.testbed(name)
    assert p.name == name
    for field in SCHEMA:
        if getattr(p, field) is not None:
            assert p.source(field).strip(), f"{name}: {field} has no source"
            if p.source(field) == "inferred":
                assert p.inferred.get(field, "").strip(), f"{name}: {field} inferred without how"


def test_derived_quantities_follow_table_a2_formulas(hughes):
    """Area, ρ, I, EI, beam inertia and wave speed are the closed forms of Table A.2/1.1."""
    p = hughes
    area = p.thickness * p.depth
    rho = p.density * area
    inertia = p.depth * p.thickness**3 / 12
    assert p.area == pytest.approx(area, rel=1e-15)
    assert p.mass_per_length == pytest.approx(rho, rel=1e-15)
    assert p.area_moment == pytest.approx(inertia, rel=1e-15)
    assert p.flexural_rigidity == pytest.approx(p.youngs_modulus * inertia, rel=1e-15)
    assert p.beam_inertia == pytest.approx(rho * p.length**3 / 3, rel=1e-15)
    assert p.total_inertia == pytest.approx(p.hub_inertia + rho * p.length**3 / 3, rel=1e-15)
    assert p.wave_speed == pytest.approx(math.sqrt(p.youngs_modulus / p.density), rel=1e-15)


def test_units_are_reported_per_field(hughes):
    """unit() gives the SI unit of the schema ('1' for pure numbers)."""
    assert hughes.unit("length") == "m"
    assert hughes.unit("hub_inertia") == "kg m^2"
    assert hughes.unit("measured_damping_ratio") == "1"


def test_testbed_is_frozen(hughes):
    """A parameter set cannot be changed in place (replace() makes a validated copy)."""
    with pytest.raises(dataclasses.FrozenInstanceError):
        hughes.length = 2.0  # type: ignore[misc]


def test_replace_returns_a_modified_copy(hughes):
    """replace() changes only the given field and leaves the original untouched."""
    q = hughes.replace(hub_inertia=0.0)
    assert q.hub_inertia == 0.0
    assert hughes.hub_inertia > 0
    assert q.length == hughes.length and q.measured_freq_hz == hughes.measured_freq_hz


def test_unknown_testbed_name():
    """testbed() with an unknown name raises ValueError listing the known ones."""
    with pytest.raises(ValueError, match="hughes1992"):
        beamlab.testbed("nonexistent_beam")


# --- bad values through replace() -----------------------------------------------------------

def _names_unit(message: str, unit: str) -> bool:
    return re.search(rf"(?<![\w^/]){re.escape(unit)}(?![\w^/])", message) is not None


BAD_VALUES = [
    ("length", -1.0), ("length", 0.0), ("length", math.nan), ("length", math.inf),
    ("length", "1.0"), ("length", [1.0]), ("length", True),
    ("thickness", -1.5e-3), ("depth", 0.0), ("density", -math.inf),
    ("youngs_modulus", math.nan), ("hub_inertia", -1e-3), ("hub_inertia", math.inf),
    ("sample_rate_hz", 0.0), ("pot_gain_v_per_rad", "high"),
]


@pytest.mark.parametrize("field, value", BAD_VALUES, ids=[f"{f}={v!r}" for f, v in BAD_VALUES])
def test_replace_rejects_bad_value_naming_field_value_and_unit(hughes, field, value):
    """An invalid value raises ValueError whose message names the field, the value and unit."""
    with pytest.raises(ValueError) as info:
        hughes.replace(**{field: value})
    msg = str(info.value)
    unit = SCHEMA[field].unit
    assert field in msg
    assert repr(value) in msg
    assert _names_unit(msg, unit), f"unit {unit!r} not named in {msg!r}"


def test_replace_rejects_bad_list_items(hughes):
    """A damping ratio ≥ 1 or a non-integer bit count is rejected, naming the item."""
    with pytest.raises(ValueError, match=r"measured_damping_ratio\[1\] = 1\.5"):
        hughes.replace(measured_damping_ratio=(0.02, 1.5, 0.01, 0.01, 0.01, 0.01))
    with pytest.raises(ValueError, match=r"ad_bits = 12\.5"):
        hughes.replace(ad_bits=12.5)
    with pytest.raises(ValueError, match="measured_freq_hz"):
        hughes.replace(measured_freq_hz=())


def test_replace_rejects_inconsistent_measured_lists(hughes):
    """Measured frequencies and damping ratios must describe the same number of modes."""
    with pytest.raises(ValueError, match="same modes"):
        hughes.replace(measured_freq_hz=(2.83, 7.15))


def test_replace_rejects_gauge_off_the_beam(hughes):
    """A gauge beyond the tip or before the hub is rejected, naming the gauge and length."""
    with pytest.raises(ValueError, match=r"gauge_positions\[0\] = 2\.0 m.*beyond"):
        hughes.replace(gauge_positions=(2.0,))
    with pytest.raises(ValueError, match=r"gauge_positions\[0\] = -0\.1 m"):
        hughes.replace(gauge_positions=(-0.1,))


def test_replace_unknown_field_is_type_error(hughes):
    """A misspelt field name in replace() raises TypeError naming it."""
    with pytest.raises(TypeError, match="hub_inertial"):
        hughes.replace(hub_inertial=1.0)


# --- malformed data files -------------------------------------------------------------------

MINIMAL = """\
[testbed]
name = "tiny"

[beam]
length = { value = 1.0, unit = "m", source = "test" }
thickness = { value = 2e-3, unit = "m", source = "test" }
depth = { value = 5e-2, unit = "m", source = "test" }
density = { value = 2700.0, unit = "kg/m^3", source = "test" }
youngs_modulus = { value = 7e10, unit = "Pa", source = "test" }

[hub]
hub_inertia = { value = 0.01, unit = "kg m^2", source = "test" }
"""

LENGTH = 'length = { value = 1.0, unit = "m", source = "test" }'


def _write(tmp_path, text, name="bad_bed.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_minimal_file_loads(tmp_path):
    """The minimal file used by the malformed-file tests is itself valid."""
    p = load_testbed_file(_write(tmp_path, MINIMAL, "tiny.toml"))
    assert p.name == "tiny" and p.length == 1.0 and p.measured_freq_hz is None
    assert p.source("length") == "test"


MALFORMED = {
    "not_toml": ("[beam\nlength = = 1", ()),
    "missing_required_key": (MINIMAL.replace(
        'depth = { value = 5e-2, unit = "m", source = "test" }\n', ""), ("depth",)),
    "wrong_unit": (MINIMAL.replace(LENGTH, 'length = { value = 1.0, unit = "mm", source = "t" }'),
                   ("length", "mm")),
    "unknown_key": (MINIMAL + 'colour = { value = 1.0, unit = "1", source = "test" }\n',
                    ("colour",)),
    "unknown_section": (MINIMAL + '[beem]\nx = { value = 1.0, unit = "m", source = "t" }\n',
                        ("beem",)),
    "non_numeric_value": (MINIMAL.replace(
        LENGTH, 'length = { value = "long", unit = "m", source = "test" }'), ("length", "long")),
    "negative_value": (MINIMAL.replace(
        LENGTH, 'length = { value = -1.0, unit = "m", source = "test" }'), ("length", "-1.0")),
    "missing_source": (MINIMAL.replace(LENGTH, 'length = { value = 1.0, unit = "m" }'),
                       ("length", "source")),
    "empty_source": (MINIMAL.replace(LENGTH, 'length = { value = 1.0, unit = "m", source = " " }'),
                     ("length", "source")),
    "inferred_without_how": (MINIMAL.replace(
        LENGTH, 'length = { value = 1.0, unit = "m", source = "inferred" }'),
        ("length", "inferred")),
    "bare_number": (MINIMAL.replace(LENGTH, "length = 1.0"), ("length",)),
    "extra_entry": (MINIMAL.replace(
        LENGTH, 'length = { value = 1.0, unit = "m", source = "t", note = "x" }'),
        ("length", "note")),
    "section_not_a_table": (MINIMAL + "other = 3\n", ("other",)),
    "missing_name": (MINIMAL.replace('name = "tiny"\n', 'title = "x"\n'), ("name",)),
    "bad_list_item": (MINIMAL + '[measured]\ndamping_ratio = { value = [0.01, 1.5], unit = "1", '
                      'source = "t" }\n', ("damping_ratio",)),
    "gauge_beyond_tip": (MINIMAL + '[sensors]\ngauge_positions = { value = [3.0], unit = "m", '
                         'source = "t" }\n', ("gauge_positions",)),
    # [testbed] must be a table too; a plain value there is a malformed file like any other.
    "testbed_not_a_table": ("testbed = 1\n" + MINIMAL.split("\n", 2)[2], ("testbed",)),
}


@pytest.mark.parametrize("case", list(MALFORMED))
def test_malformed_data_file_raises_data_file_error(tmp_path, case):
    """Every malformed file raises DataFileError naming the file and the offending key."""
    text, words = MALFORMED[case]
    path = _write(tmp_path, text)
    with pytest.raises(DataFileError) as info:
        load_testbed_file(path)
    msg = str(info.value)
    assert path.name in msg
    for word in words:
        assert word in msg, f"{word!r} not in {msg!r}"


def test_data_file_that_is_not_utf8_text(tmp_path):
    """A file that is not UTF-8 text (so not TOML) is a DataFileError naming the file."""
    path = tmp_path / "latin1_bed.toml"
    path.write_bytes(MINIMAL.replace('"tiny"', '"caf\xe9"').encode("latin-1"))
    with pytest.raises(DataFileError, match="latin1_bed.toml"):
        load_testbed_file(path)


def test_missing_data_file(tmp_path):
    """A missing file is a DataFileError (also a ValueError), naming the path."""
    path = tmp_path / "absent.toml"
    with pytest.raises(DataFileError, match="absent.toml"):
        load_testbed_file(path)
    assert issubclass(DataFileError, ValueError)


def test_check_count_names_the_parameter_its_value_and_rule():
    from beamlab.params import check_count
    assert check_count("n", np.int64(3), minimum=1) == 3 and type(check_count("n", 3)) is int
    with pytest.raises(ValueError, match=r"^n = True flexible modes: must be a whole number ≥ 1$"):
        check_count("n", True, minimum=1, unit="flexible modes")
    with pytest.raises(ValueError, match=r"^k = 2\.0: must be a whole number ≥ 0$"):
        check_count("k", 2.0)
    with pytest.raises(ValueError, match=r"^k2 = 5: must be a whole number from 0 to 4$"):
        check_count("k2", 5, minimum=0, maximum=4)
    with pytest.raises(ValueError, match=r"^order = -2: even$"):
        check_count("order", -2, rule="even")


def test_core_count_checks_keep_their_messages():
    """The core modules' count checks (now params.check_count) name the parameter, the value,
    what it counts and the rule as before; numpy integers pass."""
    from beamlab import beam, drivetrain, pzt
    p = beamlab.testbed()
    with pytest.raises(ValueError, match=r"^n = 0 flexible modes: must be a whole number ≥ 1$"):
        beam.modes(p, 0)
    assert beam.modes(p, np.int64(2)).n_flex == 2
    with pytest.raises(ValueError, match=r"^n = 1 gear ratios: must be a whole number ≥ 2$"):
        drivetrain.gear_ratio_scan(beamlab.testbed("rpi_pzt1994"), 1)
    with pytest.raises(ValueError, match=r"^n = False modes: must be a whole number ≥ 1$"):
        pzt.clamped_free_roots(False)


def test_check_value_accepts_numpy_scalars():
    assert check_value("x", np.float32(0.5), "positive", "m") == pytest.approx(0.5)
    assert check_value("x", np.int64(2), "real", "m") == 2.0
    with pytest.raises(ValueError, match=r"^x = -1\.0 m: must be positive$"):
        check_value("x", -1.0, "positive", "m")
