"""Small, dependency-free tables that show as HTML in JupyterLab and as stable text elsewhere.

The text form has fixed formats, so nbval can compare it across runs and machines.
"""
from __future__ import annotations

import html
from dataclasses import dataclass
from typing import Any, Sequence

from . import published

__all__ = ["Table"]


def _fmt(value: Any, spec: str) -> str:
    if value is None or (isinstance(value, float) and value != value):
        return "—"
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "yes" if value else "NO"
    return format(value, spec)


@dataclass(frozen=True)
class Table:
    """A captioned table: ``columns`` headers, ``rows`` of values, one format spec per column."""

    columns: Sequence[str]
    rows: Sequence[Sequence[Any]]
    formats: Sequence[str] | None = None
    caption: str = ""

    def _cells(self) -> list[list[str]]:
        formats = self.formats or ["g"] * len(self.columns)
        return [[_fmt(v, f) for v, f in zip(row, formats)] for row in self.rows]

    def __str__(self) -> str:
        cells = self._cells()
        widths = [max([len(c)] + [len(r[j]) for r in cells]) for j, c in enumerate(self.columns)]
        left = [f == "s" for f in (self.formats or ["g"] * len(self.columns))]

        def line(items):   # text left-aligned, numbers right-aligned
            return "  ".join(s.ljust(w) if lf else s.rjust(w)
                             for s, w, lf in zip(items, widths, left)).rstrip()
        out = [self.caption] if self.caption else []
        out += [line(self.columns), line(["-" * w for w in widths])]
        out += [line(r) for r in cells]
        return "\n".join(out)

    __repr__ = __str__

    def _repr_html_(self) -> str:
        head = "".join(f"<th>{html.escape(c)}</th>" for c in self.columns)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                       for r in self._cells())
        cap = f"<caption>{html.escape(self.caption)}</caption>" if self.caption else ""
        return (f'<table class="beamlab-table">{cap}<thead><tr>{head}</tr></thead>'
                f"<tbody>{body}</tbody></table>")


def parameter_table(params, fields: Sequence[str] | None = None, caption: str = "") -> Table:
    """The parameter set as a table: field, value, unit, source (and how, if inferred).

    Parameters
    ----------
    params : beamlab.Testbed
        The parameter set.
    fields : sequence of str, optional
        Field names to show, in order; default every field the testbed's file gives.
    caption : str
        The caption; default "Parameters of <name>".

    Returns
    -------
    Table
        Columns field, value (SI), unit, source.

    Raises
    ------
    ValueError
        For a name in ``fields`` that is not a testbed field.
    """
    from .params import SCHEMA

    names = list(fields) if fields is not None else [n for n in SCHEMA
                                                     if getattr(params, n) is not None]
    rows = []
    for name in names:
        if name not in SCHEMA:
            raise ValueError(f"{name!r} is not a testbed field; known: {', '.join(SCHEMA)}")
        value = getattr(params, name)
        text = ", ".join(f"{v:.6g}" for v in value) if isinstance(value, tuple) else (
            "—" if value is None else f"{value:.6g}")
        unit = SCHEMA[name].unit
        source = published.cite(params.source(name), short=True)
        if name in params.inferred:
            source = "inferred: " + params.inferred[name]
        rows.append((name, text, "" if unit == "1" else unit, source))
    return Table(("field", "value", "unit", "source"), rows, ("s", "s", "s", "s"),
                 caption or f"Parameters of {params.name}")


def mode_table(m, published_name: str | None = "hughes1992_table3_1") -> Table:
    """Table 3.1 recomputed: calculated frequency and b_i beside the printed ones.

    Parameters
    ----------
    m : beamlab.Modes
        Computed modes (unit modal mass, as Table 3.1).
    published_name : str or None
        The published table to set beside (``data/published/<name>.csv``), or None.

    Returns
    -------
    Table
        Per mode: the calculated and measured frequency [Hz] and b_i (eq. 3.14), with the
        printed values beside them when a table is given.
    """
    from . import published

    t = published.load(published_name) if published_name else None
    measured = m.params.measured_freq_hz or ()
    rows = []
    for i in range(m.n_flex + 1):
        f_meas = 0.0 if i == 0 else (measured[i - 1] if i <= len(measured) else None)
        row = [i, float(m.freq_hz[i])]
        if t is not None:
            row.append(t.value("mode", i, "f_calc_hz"))
        row += [f_meas, float(m.input_gain[i])]
        if t is not None:
            row.append(t.value("mode", i, "b"))
        rows.append(row)
    if t is None:
        cols, fmts = ("mode", "f calc (Hz)", "f meas (Hz)", "b_i"), ("d", ".2f", ".2f", ".4g")
    else:
        cols = ("mode", "f calc (Hz)", "thesis f calc", "f meas (Hz)", "b_i", "thesis b_i")
        fmts = ("d", ".2f", ".2f", ".2f", ".4g", ".4g")
    return Table(cols, rows, fmts, caption=f"Normal modes of {m.params.name} (cf. thesis "
                 "Table 3.1; b_i in the a_i = 1 normalisation)")
