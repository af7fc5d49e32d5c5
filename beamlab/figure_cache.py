"""Static figures drawn once: the PNG image of a chapter figure, stored and served again.

A chapter's static figures (:mod:`beamlab.plotting`) show the same data on every run, and
drawing them is most of what is left of a chapter's time once its computations come from
:mod:`beamlab.cache`: matplotlib lays out, ticks and rasterises chapter 7's five multi-panel
figures in about 4.5 s of CPU. This module stores the PNG that the notebook's inline display
makes of such a figure and serves it the next time the same figure is displayed.

How a figure qualifies, and why a stored image is never the wrong one:

* :func:`beamlab.figures.new_figure` gives every figure a :class:`StoredCanvas`; a figure made
  any other way is drawn as usual.
* A plotting function decorated with :func:`stored_figure` that made its own figure (no
  caller's axes) marks it with a key: a SHA-256 of the function's module and name and of its
  arguments (:func:`beamlab.cache.fingerprint`; arguments it cannot fingerprint, such as
  axes, leave the figure unmarked), and sets the figure "not stale".
* Any change to the figure afterwards (a title, a limit, a line added, a restyled artist)
  makes matplotlib mark it stale again: it is then drawn as usual, never served.
* The image is looked up under a digest of that key, of the print options (format, DPI,
  colours, ``bbox_inches``), of every ``rcParams`` value, of the matplotlib and Pillow
  versions and of the fonts matplotlib knows; the cache folder itself changes with the
  package's sources (:func:`beamlab.cache.cache_folder`). Only PNG written to a file object
  (what IPython's inline display does) is stored; every other format or target is drawn.

``BEAMLAB_CACHE_DIR=off`` turns this off with the rest of the cache.
"""
from __future__ import annotations

import functools
import hashlib
import inspect
from collections.abc import Mapping
from io import BytesIO

import matplotlib as mpl
from matplotlib.backend_bases import FigureCanvasBase

from . import cache

__all__ = ["StoredCanvas", "stored_figure", "png_path"]

#: The print options a stored image may depend on; a print with any other option is drawn.
PRINT_OPTIONS = frozenset({"format", "dpi", "facecolor", "edgecolor", "bbox_inches",
                           "pad_inches", "transparent"})
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_SIMPLE = (str, int, float, bool, type(None))
_environment: list[str] = []


def _environment_digest() -> str:
    """matplotlib's and Pillow's versions and the fonts matplotlib finds (once per process)."""
    if not _environment:
        import PIL
        from matplotlib import font_manager
        fonts = sorted(f"{f.name}|{f.fname}|{f.style}|{f.weight}"
                       for f in font_manager.fontManager.ttflist)
        h = hashlib.sha256(f"matplotlib {mpl.__version__} pillow {PIL.__version__}".encode())
        h.update("\n".join(fonts).encode())
        _environment.append(h.hexdigest())
    return _environment[0]


def _rc_digest() -> str:
    """Every ``rcParams`` value but the backend (reading that one would resolve it)."""
    h = hashlib.sha256()
    for key in sorted(mpl.rcParams.keys()):
        if key != "backend":
            h.update(f"{key}={mpl.rcParams[key]!r};".encode())
    return h.hexdigest()


def _simple(value) -> bool:
    if isinstance(value, _SIMPLE):
        return True
    return isinstance(value, tuple) and all(isinstance(v, _SIMPLE) for v in value)


def png_path(figure_key: str, options: Mapping):
    """Where the PNG of a marked figure printed with ``options`` is stored.

    Parameters
    ----------
    figure_key : str
        The key :func:`stored_figure` gave the figure.
    options : mapping
        The keyword arguments of ``print_figure`` (``format`` must be ``"png"``).

    Returns
    -------
    pathlib.Path or None
        ``None`` when the cache is off, or when the print cannot be stored (another format,
        an option outside :data:`PRINT_OPTIONS`, an option value that is not a plain number,
        string or tuple of them).
    """
    if str(options.get("format", "")).lower() != "png":
        return None
    if not set(options) <= PRINT_OPTIONS or not all(_simple(v) for v in options.values()):
        return None
    folder = cache.cache_folder()
    if folder is None:
        return None
    h = hashlib.sha256(figure_key.encode())
    h.update(repr(sorted(options.items())).encode())
    h.update(_rc_digest().encode())
    h.update(_environment_digest().encode())
    return folder / "figures" / f"{h.hexdigest()[:40]}.png"


class StoredCanvas(FigureCanvasBase):
    """A figure's canvas that serves the stored PNG of a marked, unchanged figure.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure; it gets this canvas (as ``FigureCanvasBase(figure)`` would).

    Attributes
    ----------
    key : str or None
        Set by :func:`stored_figure`; ``None`` for a figure that is always drawn.
    served : int
        How many prints were answered from the store (for tests and benchmarks).
    """

    def __init__(self, figure):
        super().__init__(figure)
        self.key = None
        self.served = 0

    def mark(self, key: str) -> None:
        """Mark the figure as drawn by a pure plotting call identified by ``key``.

        Parameters
        ----------
        key : str
            The call's digest.

        Returns
        -------
        None
        """
        self.key = key
        self.figure.stale = False   # any later change sets it again

    def print_figure(self, filename, **kwargs):
        """Draw the figure into ``filename`` (matplotlib's ``print_figure``), or copy the
        stored PNG of this same figure there.

        Parameters
        ----------
        filename : str, path or file-like
            Where to write.
        **kwargs
            ``print_figure``'s options.

        Returns
        -------
        None
        """
        path = None
        if self.key is not None and not self.figure.stale and hasattr(filename, "write"):
            path = png_path(self.key, kwargs)
        if path is None:
            return super().print_figure(filename, **kwargs)
        try:
            data = path.read_bytes()
        except OSError:
            data = b""
        if data.startswith(_PNG_SIGNATURE):
            filename.write(data)
            self.served += 1
            return None
        buf = BytesIO()
        super().print_figure(buf, **kwargs)
        data = buf.getvalue()
        filename.write(data)
        cache.write_atomic(path, data)
        return None


def stored_figure(plot):
    """Decorate a plotting function whose figure depends only on its arguments.

    Parameters
    ----------
    plot : callable
        ``*_plot(data, ax=None, ...)`` returning a dict with ``"figure"`` (or a Figure).

    Returns
    -------
    callable
        The function, unchanged in what it draws and returns; a figure it made itself on a
        :class:`StoredCanvas` is marked so that its PNG is stored and served again.
    """
    name = f"{plot.__module__}.{plot.__qualname__}"
    signature = inspect.signature(plot)

    @functools.wraps(plot)
    def wrapper(*args, **kwargs):
        out = plot(*args, **kwargs)
        fig = out.get("figure") if isinstance(out, Mapping) else out
        canvas = getattr(fig, "canvas", None)
        if isinstance(canvas, StoredCanvas) and canvas.key is None:
            # the arguments bound by name, defaults included (as beamlab.cache.persistent's
            # keys): a call by keyword and the same call by position share their image
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            try:
                key = cache.fingerprint((name, dict(bound.arguments)))
            except TypeError:        # e.g. the caller's axes: not a figure of its own
                return out
            canvas.mark(key)
        return out

    return wrapper
