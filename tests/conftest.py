"""Shared fixtures for the beamlab test suite.

The textbook limits of the characteristic equation (3.7) are computed here, independently of
beamlab, by ``scipy.optimize.brentq`` on the closed-form equations:

* clamped-free beam (hub inertia → ∞): 1 + cos kL cosh kL = 0, roots near (i − ½)π;
* pinned-free beam (hub inertia = 0): tan kL = tanh kL, roots near (i + ¼)π.

Both are divided by cosh kL so that they stay bounded for high modes.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import beamlab
from beamlab import published

ROOT = Path(__file__).resolve().parent.parent


def _clamped_free(x: float) -> float:
    return math.cos(x) + 1.0 / math.cosh(x)          # (1 + cos x cosh x) / cosh x


def _pinned_free(x: float) -> float:
    return math.sin(x) - math.cos(x) * math.tanh(x)  # (sin x cosh x − cos x sinh x) / cosh x


def _roots(f, centre, n: int) -> np.ndarray:
    return np.array([brentq(f, centre(i) - 0.4, centre(i) + 0.4, xtol=1e-15, rtol=1e-15)
                     for i in range(1, n + 1)])


@pytest.fixture(scope="session")
def root_dir() -> Path:
    """The repository root (where ``beamlab/`` and ``data/`` live)."""
    return ROOT


@pytest.fixture(scope="session")
def hughes() -> beamlab.Testbed:
    """The thesis testbed's validated parameter set."""
    return beamlab.testbed("hughes1992")


@pytest.fixture(scope="session")
def clamped_free_kl() -> np.ndarray:
    """First 50 roots kL of 1 + cos kL cosh kL = 0 (brentq)."""
    return _roots(_clamped_free, lambda i: (i - 0.5) * math.pi, 50)


@pytest.fixture(scope="session")
def pinned_free_kl() -> np.ndarray:
    """First 50 positive roots kL of tan kL = tanh kL (brentq)."""
    return _roots(_pinned_free, lambda i: (i + 0.25) * math.pi, 50)


@pytest.fixture
def published_dir(tmp_path, monkeypatch):
    """Point beamlab.published at an empty temporary folder (and clear its cache around)."""
    monkeypatch.setattr(published, "PUBLISHED_DIR", tmp_path)
    published.load.cache_clear()
    yield tmp_path
    published.load.cache_clear()
