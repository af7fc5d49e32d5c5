"""beamlab: modelling and control of a slewing flexible beam, after three early-1990s testbeds.

Entry points used by the notebooks and tests:

* :func:`testbed` — a validated parameter set (``"hughes1992"``, ``"vt_fiber1989"``,
  ``"rpi_pzt1994"``) read from ``data/``;
* :func:`modes` — the rigid-body and flexible modes with hub inertia (thesis eqs 3.3–3.11),
  :func:`hub_inertia_sweep` for the frequencies over a range of hub inertias;
* :func:`plant` — the modal state-space plant with its sensors (eqs 3.13–3.15, 3.67–3.74),
  :func:`gain_chain` for its D/A and A/D gains, :func:`split_modes` for the
  modelled/unmodelled partition (eq. 4.44);
* ``python -m beamlab.reproduce`` — the reproduction ledger;
* ``python -m beamlab.student`` — the student edition of the notebooks.

The package has layers: each imports only from the layers listed before it, never from
one after it (``tests/test_layers.py`` checks this, and that nothing imports another
module's private names):

Core models and algorithms
    Pure functions of the parameters; none holds a published design's gains or sizes.

    * :mod:`~beamlab.params` — testbed parameter sets: loading, validation, derived values;
    * :mod:`~beamlab.published` — the documents' printed results (``data/published``) and
      the seed file of each testbed;
    * :mod:`~beamlab.materials` — the choice of material and thickness (§1.2, Table 1.1,
      eq. 1.1);
    * :mod:`~beamlab.beam` — Euler–Bernoulli modes with the hub inertia (§3.1);
    * :mod:`~beamlab.plant` — the modal state-space plant and its gain chain (§§3.3–3.6);
    * :mod:`~beamlab.sensors` — strain gauges: curvature, strain, voltage, sign patterns
      (§§3.4, 3.7);
    * :mod:`~beamlab.passivity` — positive realness and the passivity theorem (§§4.2–4.3);
    * :mod:`~beamlab.pd` — hub PD control designed on the rigid-body mode (§4.4);
    * :mod:`~beamlab.spr` — the synthesized SPR second loop with Lyapunov weights (§4.5);
    * :mod:`~beamlab.observers` — state observers and the distortion unmodelled modes cause
      (§4.6);
    * :mod:`~beamlab.simulate` — the sampled and continuous closed loops with the hardware
      effects (quantisation, friction);
    * :mod:`~beamlab.identification` and :mod:`~beamlab.labdata` — identifying the beam from
      records (§3.8) and the synthetic lab records of ``data/lab``;
    * :mod:`~beamlab.fibre` and :mod:`~beamlab.phase_compensation` — the fibre-optic
      report's sensor and beam, and departure-angle phase compensation;
    * :mod:`~beamlab.pzt` and :mod:`~beamlab.drivetrain` — the drive-train paper's PZT beam
      and its drive-train non-linearities;
    * :mod:`~beamlab.animation` — the slew's deflected shape as an HTML animation;
    * :mod:`~beamlab.tables`, :mod:`~beamlab.progress` — HTML/text tables, a progress bar;
    * :mod:`~beamlab.cache` — the persistent store of the results that are the same every
      run (``@persistent``), keyed on the arguments and on a digest of the package's sources.

Shared numerics
    :mod:`~beamlab.linsys` (zero-order hold, modal responses, pole classification, branch
    tracking) and :mod:`~beamlab.responses` (:class:`~beamlab.responses.TimeResponse`, the
    one result type of every time simulation), used by the core models.

Plotting
    At the core's level (they draw what they are given and import no design):
    :mod:`~beamlab.figures` (the common style and colours), :mod:`beamlab.plotting` (the
    chapters' static figures, ``*_plot(data, ax=None, ...)`` returning the artists, one
    module per topic), :mod:`~beamlab.figure_cache` (the PNG of such a figure stored and
    served again while it is unchanged) and :mod:`beamlab.live` (browser-drawn interactive
    figures, with :mod:`beamlab.live.static` for a matplotlib snapshot).

Published designs
    One module per testbed's document, built on the core, holding what the document chose
    (sizes, gains, weights, runs): :mod:`~beamlab.thesis` (Hughes 1992),
    ``beamlab.fibre_report`` (the fibre-optic report) and ``beamlab.pzt_paper`` (the
    drive-train paper); and ``beamlab.capstone``, the capstone's design problem on the
    thesis's testbed (the student's PD + SPR + observer law, judged on the truth model with the
    hardware effects against a stated specification).

Consumers
    Three packages on the core and the designs, which never import each other:
    :mod:`beamlab.interactive` (one explorer per chapter), :mod:`beamlab.exercises` (the
    self-checks, one module per chapter) and :mod:`beamlab.ledger` (the ledger's rows by
    topic, and :class:`~beamlab.ledger.Row`).

Tools
    On top of everything, imported by nothing below: :mod:`~beamlab.reproduce` (the ledger
    program), :mod:`~beamlab.student` (the student edition), :mod:`~beamlab.labserver` (the
    JupyterLab websocket setting ``workbook.py open`` uses), :mod:`~beamlab.warmup` (every
    chapter run once in the background to fill the cache) and this package's own exports.
"""
from .beam import Modes, hub_inertia_sweep, modes
from .params import DataFileError, Testbed, testbed
from .plant import gain_chain, plant, split_modes

__all__ = ["DataFileError", "Modes", "Testbed", "gain_chain", "hub_inertia_sweep", "modes",
           "plant", "split_modes", "testbed"]
__version__ = "0.1.0"
