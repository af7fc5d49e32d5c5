"""Plotting functions in python-control's style: compute and plot apart.

Each module here draws one topic's figures from the data objects the core computes (a mode
set, a frequency response, a root locus, a step response, ...):
``<name>_plot(data, ax=None, **options)`` draws on ``ax`` (a new figure when None), styled by
:mod:`beamlab.figures`, and returns its artists (lines, collections, texts) so that a caller
can restyle them. A plotting function never computes a design: it imports only core modules,
never :mod:`beamlab.thesis` or the consumers, and the chapter cells pass it what they computed.

The modules, one per topic: :mod:`~beamlab.plotting.testbed` (chapter 1), ``mode_shapes`` (2),
``positive_real`` (3), ``identification`` (4), ``hub_pd`` (5), ``spr_weighting`` (6),
``step_runs`` (8), ``fibre`` (9), ``pzt`` and ``drivetrain`` (10). Chapter 7's figures are still
drawn in its cells.
"""
