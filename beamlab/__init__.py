"""beamlab: modelling and control of a slewing flexible beam, after three early-1990s testbeds.

Entry points used by the notebooks and tests:

* :func:`testbed` — a validated parameter set (``"hughes1992"``, ``"vt_fiber1989"``,
  ``"rpi_pzt1994"``) read from ``data/``;
* :func:`modes` — the rigid-body and flexible modes with hub inertia (thesis eqs 3.3–3.11);
* :func:`plant` — the modal state-space plant with its sensors (eqs 3.13–3.15, 3.67–3.74),
  :func:`split_modes` for the modelled/unmodelled partition (eq. 4.44);
* ``python -m beamlab.reproduce`` — the reproduction ledger;
* ``python -m beamlab.student`` — the student edition of the notebooks.
"""
from .beam import Modes, hub_inertia_sweep, modes
from .params import DataFileError, Testbed, testbed
from .plant import gain_chain, plant, split_modes

__all__ = ["DataFileError", "Modes", "Testbed", "gain_chain", "hub_inertia_sweep", "modes",
           "plant", "split_modes", "testbed"]
__version__ = "0.1.0"
