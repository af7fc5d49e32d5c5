"""A progress bar for long sweeps, in a notebook and in a terminal.

:func:`progress_bar` returns a callable ``report(done, total)``. In a Jupyter kernel it shows
an ``ipywidgets.IntProgress`` with a label that says what is being swept and how far it got;
elsewhere (a script, the tests) it writes one line to stderr at the end only, so logs stay
short. Package functions that sweep take ``progress=None | True | callable``.
"""
from __future__ import annotations

import sys

__all__ = ["progress_bar"]


def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and hasattr(shell, "kernel")


def progress_bar(total: int, what: str = "steps"):
    """A ``report(done, total)`` callable that shows the progress of ``total`` ``what``.

    Parameters
    ----------
    total : int
        Number of steps (≥ 1).
    what : str
        What is counted, shown in the label ("sample rates", "seeds", …).

    Returns
    -------
    callable
        ``report(done, total)``: call it with the steps done so far.

    Raises
    ------
    ValueError
        If ``total`` is not a whole number ≥ 1.
    """
    if isinstance(total, bool) or not isinstance(total, int) or total < 1:
        raise ValueError(f"total = {total!r} steps: must be a whole number ≥ 1")
    if _in_kernel():
        import ipywidgets as widgets
        from IPython.display import display
        bar = widgets.IntProgress(value=0, min=0, max=total, description="")
        label = widgets.Label(f"0 / {total} {what}")
        display(widgets.HBox([bar, label]))

        def report(done: int, _total: int = total) -> None:
            bar.value = done
            label.value = f"{done} / {total} {what}" + (" — done" if done >= total else "")
            if done >= total:
                bar.bar_style = "success"
        return report

    def report(done: int, _total: int = total) -> None:
        if done >= total:
            print(f"{done} / {total} {what} done", file=sys.stderr)
    return report
