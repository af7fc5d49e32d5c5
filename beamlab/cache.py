"""A persistent cache for the computations that are the same every time a chapter runs.

Chapter 7 evaluates some 400 observers, chapter 10 runs a dozen 20-second slews, chapter 8
simulates every setting of its explorer: each gives the same result on every run, because the
functions are pure and the parameter sets are frozen. :func:`persistent` stores such a result on
disk the first time it is computed and reads it back after that, so that a chapter opened a
second time (a student coming back, a lecture rehearsed, the next student on the same hub
node) starts in a few seconds instead of recomputing.

A stored result is used only when everything it could depend on is the same:

* the key of a call is a SHA-256 of the function's module and name and of its arguments,
  walked field by field (:func:`fingerprint`: dataclasses, mappings, sequences, NumPy arrays
  by dtype, shape and bytes, floats by their exact ``repr``);
* the results live in a folder named after a digest of every source file of the package and
  of the parameter files (:data:`beamlab.params.DATA_DIR`), and of the versions of Python,
  NumPy, SciPy and python-control: a change to any of them starts an empty folder (the
  oldest folders beyond :data:`KEEP_FOLDERS` are removed).

Where: ``$BEAMLAB_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/beamlab`` or
``~/.cache/beamlab``. ``BEAMLAB_CACHE_DIR=off`` turns the cache off (every call computes). A
folder that cannot be written also turns it off, silently: the cache only saves time, it never
changes a result. The test suite points it at a fresh temporary folder, so tests compute.

The files are Python pickles, read back only from the user's own cache folder (as joblib's
``Memory`` does). joblib itself is not used: its argument hash pickles the arguments, and a
parameter set holds read-only mappings (``types.MappingProxyType``), which do not pickle.
"""
from __future__ import annotations

import copyreg
import dataclasses
import functools
import hashlib
import inspect
import logging
import os
import pickle
import shutil
import sys
import tempfile
from pathlib import Path
from types import MappingProxyType

import control as ct
import numpy as np

__all__ = ["KEEP_FOLDERS", "cache_folder", "clear", "fingerprint", "persistent",
           "write_atomic"]

_LOG = logging.getLogger(__name__)

#: How many folders of older package versions are kept beside the current one's.
KEEP_FOLDERS = 3

_ENV = "BEAMLAB_CACHE_DIR"
_OFF = {"off", "0", "no", "false", "none"}
_PACKAGE_DIR = Path(__file__).resolve().parent
_state: dict = {}


def _source_digest() -> str:
    """SHA-256 of the package's sources, its parameter files and the numerical libraries."""
    import control
    import scipy

    from .params import DATA_DIR
    h = hashlib.sha256()
    h.update(f"{sys.version_info[:3]} numpy {np.__version__} scipy {scipy.__version__} "
             f"control {control.__version__}".encode())
    files = sorted(_PACKAGE_DIR.rglob("*.py"))
    if Path(DATA_DIR).is_dir():
        files += sorted(p for p in Path(DATA_DIR).rglob("*") if p.is_file())
    for path in files:
        h.update(str(path.name).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def cache_folder() -> Path | None:
    """The folder this package version's results are stored in, or ``None`` if the cache is off.

    Returns
    -------
    pathlib.Path or None
        Created on first use; ``None`` when ``$BEAMLAB_CACHE_DIR`` is ``off`` or the folder
        cannot be created.
    """
    setting = os.environ.get(_ENV)
    if setting is not None and setting.strip().lower() in _OFF | {""}:
        return None
    if setting:
        base = Path(setting).expanduser()
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "beamlab"
    if _state.get("base") == base:
        return _state["folder"]
    folder = base / _source_digest()[:20]
    try:
        fresh = not folder.is_dir()
        folder.mkdir(parents=True, exist_ok=True)
        if fresh:
            _prune(base, keep=folder)
    except OSError as err:
        _LOG.info("beamlab cache off: %s", err)
        folder = None
    _state.update(base=base, folder=folder)
    return folder


def _prune(base: Path, *, keep: Path) -> None:
    """Remove all but the :data:`KEEP_FOLDERS` most recent older folders under ``base``."""
    others = sorted((p for p in base.iterdir() if p.is_dir() and p != keep),
                    key=lambda p: p.stat().st_mtime, reverse=True)
    for old in others[KEEP_FOLDERS:]:
        shutil.rmtree(old, ignore_errors=True)


def clear() -> None:
    """Remove every stored result of the current package version.

    Returns
    -------
    None
    """
    folder = cache_folder()
    if folder is not None:
        shutil.rmtree(folder, ignore_errors=True)
    _state.clear()


def _walk(obj, h) -> None:
    """Feed ``obj`` to the hash ``h`` unambiguously (a type tag before every value)."""
    if obj is None or isinstance(obj, (bool, int, str, bytes)):
        h.update(f"{type(obj).__name__}:{obj!r};".encode())
    elif isinstance(obj, float):
        h.update(f"float:{obj!r};".encode())
    elif isinstance(obj, complex):
        h.update(f"complex:{obj!r};".encode())
    elif isinstance(obj, np.generic):
        _walk(obj.item(), h)
    elif isinstance(obj, np.ndarray):
        if obj.dtype == object:
            h.update(f"objarray{obj.shape};".encode())
            for item in obj.ravel():
                _walk(item, h)
        else:
            a = np.ascontiguousarray(obj)
            h.update(f"array:{a.dtype.str}{a.shape};".encode())
            h.update(a.tobytes())
    elif isinstance(obj, ct.StateSpace):
        h.update(b"statespace(")
        for part in (obj.A, obj.B, obj.C, obj.D, obj.dt, tuple(obj.input_labels),
                     tuple(obj.output_labels), tuple(obj.state_labels)):
            _walk(np.asarray(part) if not isinstance(part, tuple) else part, h)
        h.update(b")")
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        h.update(f"dc:{type(obj).__module__}.{type(obj).__qualname__}(".encode())
        for f in dataclasses.fields(obj):
            h.update(f"{f.name}=".encode())
            _walk(getattr(obj, f.name), h)
        h.update(b")")
    elif isinstance(obj, (dict, MappingProxyType)):
        h.update(f"map{len(obj)}{{".encode())
        for key in sorted(obj, key=repr):
            _walk(key, h)
            _walk(obj[key], h)
        h.update(b"}")
    elif isinstance(obj, (tuple, list)):
        h.update(f"{type(obj).__name__}{len(obj)}[".encode())
        for item in obj:
            _walk(item, h)
        h.update(b"]")
    elif isinstance(obj, (set, frozenset)):
        _walk(sorted(obj, key=repr), h)
    else:
        raise TypeError(f"cannot fingerprint a {type(obj).__qualname__}")


def fingerprint(obj) -> str:
    """A SHA-256, stable across processes and machines, of a (nested) argument value.

    Parameters
    ----------
    obj : object
        ``None``, bool, int, float, complex, str, bytes, NumPy scalars and arrays, dataclass
        instances (field by field), dicts and read-only mappings, tuples, lists and sets of
        these, and ``control.StateSpace`` systems (matrices, sample time, signal names).

    Returns
    -------
    str
        64 hexadecimal digits. Equal values give equal digests (``0.1`` and ``0.1 + 1e-17``
        are the same float; ``1`` and ``1.0`` are not the same value).

    Raises
    ------
    TypeError
        For a value of another type (the caller then computes without the cache).
    """
    h = hashlib.sha256()
    _walk(obj, h)
    return h.hexdigest()


def persistent(func=None, *, ignore: tuple[str, ...] = ()):
    """Decorate a pure function so that its results are stored on disk and read back.

    Parameters
    ----------
    func : callable
        A function whose result depends only on its arguments (and on the package's source
        and parameter files, which the folder's name covers). Its result must pickle.
    ignore : tuple of str, keyword-only
        Arguments that do not change the result (e.g. ``progress``): left out of the key.

    Returns
    -------
    callable
        The function, with the same signature and docstring; ``.uncached`` is the original.
        A call whose arguments cannot be fingerprinted, or any failure to read or write the
        cache, simply computes.
    """
    if func is None:
        return functools.partial(persistent, ignore=ignore)
    signature = inspect.signature(func)
    name = f"{func.__module__}.{func.__qualname__}"

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        folder = cache_folder()
        if folder is None:
            return func(*args, **kwargs)
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        key_args = {k: v for k, v in bound.arguments.items() if k not in ignore}
        try:
            key = fingerprint((name, key_args))
        except TypeError:
            return func(*args, **kwargs)
        path = folder / name / f"{key[:40]}.pkl"
        try:
            with open(path, "rb") as fh:
                return pickle.load(fh)
        except FileNotFoundError:
            pass
        except Exception as err:  # noqa: BLE001 - a damaged file is recomputed
            _LOG.info("beamlab cache: recomputing %s (%s)", path, err)
        result = func(*args, **kwargs)
        _store(path, result)
        return result

    wrapper.uncached = func
    return wrapper


def _mappingproxy(items: dict) -> MappingProxyType:
    """Rebuild a read-only mapping when a stored result is read back."""
    return MappingProxyType(items)


def _array(dtype: str, shape: tuple, data: bytes, writeable: bool) -> np.ndarray:
    """Rebuild an array when a stored result is read back, read-only if it was."""
    a = np.frombuffer(data, dtype=np.dtype(dtype)).reshape(shape)
    return a.copy() if writeable else a


def _reduce_array(a: np.ndarray):
    if a.dtype.hasobject:
        return a.__reduce__()
    return _array, (a.dtype.str, a.shape, np.ascontiguousarray(a).tobytes(),
                    bool(a.flags.writeable))


class _Pickler(pickle.Pickler):
    """A pickler for results: read-only mappings pickle, and arrays keep their read-only flag
    (the package's frozen results stay frozen when read back)."""

    dispatch_table = copyreg.dispatch_table.copy()
    dispatch_table[MappingProxyType] = lambda m: (_mappingproxy, (dict(m),))
    dispatch_table[np.ndarray] = _reduce_array


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (a temporary file, then a rename); on failure
    nothing is written (an unwritable cache only costs time).

    Parameters
    ----------
    path : pathlib.Path
        The file, in the cache folder; its folder is created if needed.
    data : bytes
        The content.

    Returns
    -------
    None
    """
    _write(path, lambda fh: fh.write(data))


def _store(path: Path, result) -> None:
    """Pickle ``result`` to ``path`` atomically."""
    _write(path, lambda fh: _Pickler(fh, protocol=pickle.HIGHEST_PROTOCOL).dump(result))


def _write(path: Path, write) -> None:
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    except Exception as err:  # noqa: BLE001 - an unwritable cache only costs time
        _LOG.info("beamlab cache: not stored %s (%s)", path, err)
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
