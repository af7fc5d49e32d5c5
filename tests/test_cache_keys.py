"""Parameter sets that differ in any value never share a cache entry (issue 10).

``Testbed`` once left ``other`` out of its equality and hash, so a cached design
(``functools.lru_cache`` keys on both) was served for a changed rotor inertia. These tests
check the key itself for every value of every testbed, and then every cached function of the
package that takes a parameter set: each must miss its cache for a set changed in ``[other]``.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil

import numpy as np
import pytest

import beamlab
import beamlab.drivetrain
import beamlab.pzt_paper
from beamlab.cache import fingerprint
from beamlab.params import SCHEMA

TESTBEDS = ("hughes1992", "vt_fiber1989", "rpi_pzt1994")


def _bumped(value):
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if isinstance(value, float):
        return value * 1.01 if value else 1e-3
    if isinstance(value, (list, tuple)):
        return type(value)(_bumped(v) for v in value)
    return str(value) + "x"


@pytest.mark.parametrize("name", TESTBEDS)
def test_every_other_value_changes_equality_and_hash(name):
    """Changing any single ``[other]`` value gives an unequal set with another hash and another
    persistent-cache key (:func:`beamlab.cache.fingerprint`)."""
    p = beamlab.testbed(name)
    key = fingerprint(p)
    assert key == fingerprint(beamlab.testbed(name))
    assert p == beamlab.testbed(name) and hash(p) == hash(beamlab.testbed(name))
    for key, q in p.other.items():
        changed = p.with_other(**{key: _bumped(q.value)})
        assert changed != p, key
        assert hash(changed) != hash(p), key
        assert fingerprint(changed) != key, key
        assert changed.other[key].unit == q.unit


@pytest.mark.parametrize("name", TESTBEDS)
def test_every_schema_value_changes_equality_and_hash(name):
    p = beamlab.testbed(name)
    for field in SCHEMA:
        value = getattr(p, field)
        if value is None:
            continue
        changed = dataclasses.replace(p, **{field: _bumped(value)})
        assert changed != p and hash(changed) != hash(p), field
        assert fingerprint(changed) != fingerprint(p), field


def test_with_other_rejects_an_unknown_key():
    with pytest.raises(KeyError, match="rotor_inertia_typo"):
        beamlab.testbed("vt_fiber1989").with_other(rotor_inertia_typo=1.0)


def _cached_functions():
    """Every lru_cache'd function of the package whose first parameter is a parameter set."""
    found = {}
    for info in pkgutil.walk_packages(beamlab.__path__, beamlab.__name__ + "."):
        mod = importlib.import_module(info.name)
        for attr, obj in vars(mod).items():
            if hasattr(obj, "cache_info") and getattr(obj, "__module__", "") == mod.__name__:
                params = list(inspect.signature(obj).parameters)
                if params and params[0] == "params":
                    found[f"{mod.__name__}.{attr}"] = obj
    return found


#: Arguments after the parameter set for each cached function, and the testbed to call it on.
#: A new cached function taking a parameter set must be added here (the test below fails).
CALLS = {
    "beamlab.fibre_report.report_design": ("vt_fiber1989", ()),
    "beamlab.fibre_report.report_damping_scan": ("vt_fiber1989", ()),
    "beamlab.fibre_report.velocity_gain_scan": ("vt_fiber1989", ()),
    "beamlab.pzt.clamped_free_modes": ("rpi_pzt1994", (3,)),
    "beamlab.pzt.pzt_model": ("rpi_pzt1994", (3,)),
    "beamlab.pzt_paper.lqr_design": ("rpi_pzt1994", ()),
    "beamlab.pzt_paper.disturbance_response": ("rpi_pzt1994", ()),
    "beamlab.fibre.clamped_modes": ("vt_fiber1989", (3,)),
    "beamlab.thesis._thesis_pd_system": ("hughes1992", (5,)),
    "beamlab.interactive.modes._limit_shapes": ("hughes1992", (3, 50)),
    "beamlab.interactive.pd._plant": ("hughes1992", (5,)),
    "beamlab.interactive.sensors.gauge_model": ("hughes1992", (5,)),
    "beamlab.thesis._observer_problem": ("hughes1992", (2, "coupled")),
    "beamlab.thesis.step_gains": ("hughes1992", ("pd+spr",)),
    "beamlab.capstone._design_model": ("hughes1992", ()),
    "beamlab.capstone._pd_law": ("hughes1992", (0.6, 0.8)),
    "beamlab.capstone._pd_modes": ("hughes1992", (1.0, 0.5, 5)),
    "beamlab.capstone._true_loop_parts": ("hughes1992", (5, 500.0)),
    "beamlab.capstone._cached_sensor_plant": ("hughes1992", (5, ("hub_angle", "gauge0"))),
    "beamlab.simulate._ad_plant": ("hughes1992", (5, ("hub_angle", "hub_rate", "gauge0",
                                                      "tip"))),
    "beamlab.drivetrain.simulate": ("rpi_pzt1994", (beamlab.drivetrain.DriveTrainOptions(
        n_modes=2, duration_s=0.1),)),
}
#: Cached functions whose call is costly; their cache key is the same (params, ...) tuple, so
#: the key tests above cover them, and here they are only required to be listed.
LISTED_ONLY = {
    "beamlab.interactive.pd._design_locus",
    "beamlab.interactive.pd._locus_series", "beamlab.thesis.precompute_runs",
    "beamlab.thesis.step_run",
    "beamlab.thesis._placed",
    "beamlab.thesis.ledger_scan", "beamlab.thesis._ideal_on_grid",
    "beamlab.thesis.stated_designs",
    "beamlab.fibre_report.slew_grid",
    "beamlab.pzt_paper.gear_scan",
    "beamlab.capstone._cached_observer", "beamlab.capstone._cached_preview",
    "beamlab.capstone._spr_row", "beamlab.thesis._evaluate_design_cached",
}


def test_every_cached_function_is_listed():
    assert set(_cached_functions()) == set(CALLS) | LISTED_ONLY


@pytest.mark.parametrize("qualname", sorted(CALLS))
def test_cached_function_misses_for_a_changed_parameter_set(qualname):
    """A set changed only in ``[other]`` is a new cache key, not the old entry."""
    fn = _cached_functions()[qualname]
    name, args = CALLS[qualname]
    p = beamlab.testbed(name)
    key = sorted(p.other)[0]
    changed = p.with_other(**{key: _bumped(p.other[key].value)})
    fn.cache_clear()          # other tests may have called it with the same changed set
    fn(p, *args)
    before = fn.cache_info()
    fn(p, *args)
    assert fn.cache_info().hits == before.hits + 1
    fn(changed, *args)
    assert fn.cache_info().misses == before.misses + 1


def test_rotor_inertia_times_ten_changes_the_drivetrain_design():
    """The case found in review: ten times the motor's rotor inertia is a different model."""
    p = beamlab.testbed("rpi_pzt1994")
    heavy = p.with_other(motor_inertia=10 * p.other["motor_inertia"].value)
    a = beamlab.pzt_paper.model(p)
    b = beamlab.pzt_paper.model(heavy)
    assert a is not b
    assert b.J[0, 0] - a.J[0, 0] == pytest.approx(9 * p.other["motor_inertia"].value, rel=1e-9)
