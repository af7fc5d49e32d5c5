"""Small, dependency-free tables that show as HTML in JupyterLab and as stable text elsewhere.

The text form has fixed formats, so nbval can compare it across runs and machines.
"""
from __future__ import annotations

import html
from dataclasses import dataclass
from typing import Any, Sequence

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
        line = lambda items: "  ".join(s.rjust(w) for s, w in zip(items, widths))  # noqa: E731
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
