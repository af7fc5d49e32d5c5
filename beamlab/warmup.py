"""Fill the persistent cache (:mod:`beamlab.cache`) before a student opens the chapters.

A chapter's slow computations (chapter 7's observer scans, chapter 8's step runs, chapter 10's
slews) are stored the first time they run, so only the first opening of each chapter pays for
them. ``workbook.py open`` therefore starts this program in the background, at the lowest
priority, when the cache of this package version has not been filled yet: it runs every
chapter once, headless (nbclient, nothing is saved to the notebooks), and the chapters the
student opens afterwards find their results stored.

    python -m beamlab.warmup [--if-cold] NOTEBOOK...

``--if-cold`` does nothing when the cache folder says it is filled (:data:`MARKER`) or when
another warm-up is running (:data:`LOCK`, whose process still exists, younger than
:data:`STALE_LOCK_S`; a killed warm-up's lock is taken over). The cache
only saves time: a chapter opened while the warm-up still runs simply computes what is not
stored yet. A notebook that fails is logged and skipped; the marker is written only when all
ran.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from .cache import cache_folder

__all__ = ["LOCK", "MARKER", "STALE_LOCK_S", "is_warm", "main", "warm"]

#: The file in the cache folder that says every chapter ran once with this package version.
MARKER = "warmed"
#: The file in the cache folder that a running warm-up holds.
LOCK = "warming.lock"
#: A lock older than this is left over from a warm-up that died [s].
STALE_LOCK_S = 3600.0


def is_warm() -> bool:
    """Whether the cache of this package version has been filled by a complete warm-up.

    Returns
    -------
    bool
        False as well when the cache is off.
    """
    folder = cache_folder()
    return folder is not None and (folder / MARKER).exists()


def _holder_gone(lock: Path) -> bool:
    """Whether the process that wrote ``lock`` has ended (or the lock is too old to trust)."""
    try:
        if time.time() - lock.stat().st_mtime > STALE_LOCK_S:
            return True
        pid = int(lock.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return False
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except OSError:                  # it exists, owned by someone else
        return False
    return False


def _take_lock(folder: Path) -> bool:
    lock = folder / LOCK
    try:
        if lock.exists() and _holder_gone(lock):     # a warm-up that was killed
            lock.unlink(missing_ok=True)
        fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return False
    with os.fdopen(fd, "w") as fh:
        fh.write(f"{os.getpid()}\n")
    return True


def warm(notebooks, *, timeout_s: float = 600.0, kernel_name: str = "python3",
         log=None) -> dict:
    """Execute each notebook once, headless, so that its persistent results are stored.

    Parameters
    ----------
    notebooks : sequence of path
        The chapters (``.ipynb``), run in this order, each in its own folder.
    timeout_s : float, keyword-only
        Per cell [s].
    kernel_name : str, keyword-only
        The Jupyter kernel to run them with.
    log : file-like, optional, keyword-only
        Where one line per notebook goes (its time, or its error).

    Returns
    -------
    dict
        ``{path: seconds}`` for the notebooks that ran, ``{path: "error: ..."}`` for the others.

    Raises
    ------
    FileNotFoundError
        For a notebook that does not exist.
    """
    import nbformat
    from nbclient import NotebookClient

    paths = [Path(p) for p in notebooks]
    for path in paths:
        if not path.is_file():
            raise FileNotFoundError(f"notebook = {str(path)!r}: no such file")
    out = {}
    for path in paths:
        t0 = time.monotonic()
        try:
            nb = nbformat.read(path, as_version=4)
            NotebookClient(nb, timeout=timeout_s, kernel_name=kernel_name,
                           resources={"metadata": {"path": str(path.parent)}}).execute()
            out[str(path)] = round(time.monotonic() - t0, 1)
        except Exception as err:  # noqa: BLE001 - one chapter's failure must not stop the rest
            lines = [ln for ln in str(err).splitlines() if ln.strip()] or [""]
            out[str(path)] = f"error: {type(err).__name__}: {lines[-1][:200]}"   # the cause
        if log is not None:
            print(f"{path.name}: {out[str(path)]}", file=log, flush=True)
    return out


def main(argv=None) -> int:
    """``python -m beamlab.warmup [--if-cold] NOTEBOOK...``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: the command line's).

    Returns
    -------
    int
        0 when every notebook ran (or nothing was to do), 1 when one failed, 2 when the cache
        is off.
    """
    parser = argparse.ArgumentParser(prog="python -m beamlab.warmup",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("notebooks", nargs="+", help="the chapters to run once")
    parser.add_argument("--if-cold", action="store_true",
                        help="do nothing if the cache is filled or a warm-up is running")
    args = parser.parse_args(argv)
    folder = cache_folder()
    if folder is None:
        print("beamlab.warmup: the cache is off (BEAMLAB_CACHE_DIR), nothing to fill",
              file=sys.stderr)
        return 2
    if args.if_cold and is_warm():
        return 0
    if not _take_lock(folder):
        if args.if_cold:
            return 0
        print(f"beamlab.warmup: another warm-up holds {folder / LOCK}", file=sys.stderr)
        return 1
    try:
        with open(folder / "warmup.log", "a", encoding="utf-8") as log:
            print(f"--- {time.strftime('%Y-%m-%d %H:%M:%S')} warming {len(args.notebooks)} "
                  "notebooks", file=log, flush=True)
            result = warm(args.notebooks, log=log)
        ok = all(not isinstance(v, str) for v in result.values())
        if ok:
            (folder / MARKER).write_text("\n".join(f"{k}: {v}" for k, v in result.items())
                                         + "\n", encoding="utf-8")
        return 0 if ok else 1
    finally:
        (folder / LOCK).unlink(missing_ok=True)


if __name__ == "__main__":
    sys.exit(main())
