"""The persistent cache (beamlab.cache): keys that are stable and exact, results read back equal
and as frozen as they were stored, and a cache that can only save time, never change a result.
"""
from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest

import beamlab
from beamlab import cache

ROOT = Path(__file__).resolve().parent.parent
CALLS: list = []


@cache.persistent(ignore=("progress",))
def _square_sum(x, *, scale=1.0, progress=None):
    CALLS.append((x, scale))
    return {"total": float(np.sum(np.square(x))) * scale,
            "frozen": MappingProxyType({"a": np.arange(3.0)}),
            "readonly": np.frombuffer(np.arange(4.0).tobytes())}


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", str(tmp_path / "cache"))
    CALLS.clear()
    yield cache.cache_folder()
    monkeypatch.undo()
    cache.cache_folder()          # back to the session's folder


def test_fingerprint_is_exact():
    assert cache.fingerprint(1) != cache.fingerprint(1.0)
    assert cache.fingerprint(0.1) == cache.fingerprint(0.1 + 1e-18)
    assert cache.fingerprint(0.1) != cache.fingerprint(np.nextafter(0.1, 1.0))
    a = np.arange(6.0)
    assert cache.fingerprint(a) == cache.fingerprint(a.copy())
    assert cache.fingerprint(a) != cache.fingerprint(a.reshape(2, 3))
    assert cache.fingerprint(a) != cache.fingerprint(a.astype(np.float32))
    assert cache.fingerprint({"a": 1, "b": 2}) == cache.fingerprint({"b": 2, "a": 1})
    assert cache.fingerprint((1, 2)) != cache.fingerprint([1, 2])
    assert cache.fingerprint("1") != cache.fingerprint(1)
    with pytest.raises(TypeError, match="cannot fingerprint"):
        cache.fingerprint(object())


def test_the_key_is_the_same_in_another_process(folder):
    # str hashes are salted per process; the key must not be
    code = ("from beamlab import cache, testbed; "
            "print(cache.fingerprint(('x', testbed('hughes1992'), {'a': 1.5})))")
    keys = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True, cwd=ROOT,
                           env={**os.environ, "PYTHONHASHSEED": seed}).stdout.strip()
            for seed in ("1", "2")}
    assert len(keys) == 1
    assert keys == {cache.fingerprint(("x", beamlab.testbed("hughes1992"), {"a": 1.5}))}


def test_a_result_is_computed_once_and_read_back(folder):
    x = np.array([1.0, 2.0])
    first = _square_sum(x, scale=2.0)
    again = _square_sum(x, scale=2.0, progress=True)       # ignored argument: same entry
    assert len(CALLS) == 1
    assert again["total"] == first["total"] == 10.0
    assert isinstance(again["frozen"], MappingProxyType)
    np.testing.assert_array_equal(again["frozen"]["a"], np.arange(3.0))
    assert not again["readonly"].flags.writeable
    _square_sum(x, scale=3.0)                               # another argument: computed
    _square_sum(np.array([1.0, 2.5]), scale=2.0)
    assert len(CALLS) == 3
    assert len(list(folder.rglob("*.pkl"))) == 3


def test_a_damaged_file_is_recomputed(folder):
    _square_sum(np.ones(2))
    (path,) = folder.rglob("*.pkl")
    path.write_bytes(b"not a pickle")
    assert _square_sum(np.ones(2))["total"] == 2.0
    assert len(CALLS) == 2
    assert pickle.loads(path.read_bytes())["total"] == 2.0


def test_off_and_unwritable_compute(tmp_path, monkeypatch):
    CALLS.clear()
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", "off")
    assert cache.cache_folder() is None
    _square_sum(np.ones(2))
    _square_sum(np.ones(2))
    assert len(CALLS) == 2
    blocker = tmp_path / "file"
    blocker.write_text("a file where the folder would go")
    monkeypatch.setenv("BEAMLAB_CACHE_DIR", str(blocker / "cache"))
    assert cache.cache_folder() is None
    assert _square_sum(np.ones(2))["total"] == 2.0
    assert len(CALLS) == 3
    monkeypatch.undo()
    cache.cache_folder()


def test_old_folders_are_pruned(folder):
    base = folder.parent
    for i in range(cache.KEEP_FOLDERS + 2):
        (base / f"0.0.{i}-old").mkdir()
    cache.clear()                     # the current folder goes; the next call makes it anew
    assert not folder.exists()
    assert cache.cache_folder() == folder
    assert len([p for p in base.iterdir() if p != folder]) == cache.KEEP_FOLDERS


def test_a_stored_slew_equals_the_computed_one(folder):
    """A package function read back from disk gives exactly what it computes (chapter 10)."""
    from beamlab import pzt_paper
    p = beamlab.testbed("rpi_pzt1994")
    computed = pzt_paper.slew.uncached(p, "backlash", use_pzt=True)
    first = pzt_paper.slew(p, "backlash", use_pzt=True)
    stored = pzt_paper.slew(p, "backlash", use_pzt=True)
    assert len(list(folder.rglob("*.pkl"))) == 1
    assert stored is not first
    for run in (first, stored):
        np.testing.assert_array_equal(run.t_s, computed.t_s)
        assert run.signals.keys() == computed.signals.keys()
        for name in computed.signals:
            np.testing.assert_array_equal(run.signals[name], computed.signals[name])
            assert run.signals[name].flags.writeable == computed.signals[name].flags.writeable


def test_a_state_space_is_keyed_on_its_matrices_sample_time_and_signal_names():
    import control as ct
    a = ct.ss([[0.0, 1.0], [-4.0, -0.4]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]],
              inputs=["u"], outputs=["y"], states=["q", "qdot"])
    key = cache.fingerprint(a)
    assert key == cache.fingerprint(ct.ss(a.A, a.B, a.C, a.D, inputs=["u"], outputs=["y"],
                                          states=["q", "qdot"]))
    bumped = np.array(a.A)
    bumped[1, 1] *= 1 + 1e-15 * 8
    assert cache.fingerprint(ct.ss(bumped, a.B, a.C, a.D, inputs=["u"], outputs=["y"],
                                   states=["q", "qdot"])) != key
    assert cache.fingerprint(ct.ss(a.A, a.B, a.C, a.D, inputs=["u"], outputs=["z"],
                                   states=["q", "qdot"])) != key
    assert cache.fingerprint(ct.ss(a.A, a.B, a.C, a.D, 0.002, inputs=["u"], outputs=["y"],
                                   states=["q", "qdot"])) != key
