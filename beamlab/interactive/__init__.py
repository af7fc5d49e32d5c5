"""Interactive explorations, one module per chapter: :mod:`.testbed` (chapter 1),
:mod:`.modes` (chapter 2), …

Each explorer separates three parts: a pure ``*_data`` function computes what a control
position shows; the constructor builds a :class:`beamlab.live.LiveFigure` once, with the
static parts of the figure; ``update(...)`` turns the data into the figure's changing series.
The figure is drawn in the browser, so a control's move costs the kernel only the computing
(see :mod:`beamlab.live`). Tests call ``explorer.widget.set_value(...)`` and read
``explorer.widget.series``, since nbval cannot see into widget outputs.
"""
