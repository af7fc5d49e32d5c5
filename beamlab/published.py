"""Published results as the documents print them (``data/published/*.csv``).

Each file starts with ``#`` lines that give its source (seed file, table or equation), then a
CSV header and rows. The first column is the row key and a ``note`` column may hold text, as
may the columns a caller names in ``text_columns`` (a factor's kind, a quoted statement);
every other cell is a number or blank (not printed). Values are kept as the printed strings
as well as floats, so a check can derive its tolerance from the printed precision
(:func:`half_unit`).
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from functools import lru_cache

from .params import DATA_DIR, DataFileError

__all__ = ["SOURCES", "CITATIONS", "SHORT_CITATIONS", "source", "cite", "PublishedTable", "load",
           "half_unit"]

#: The file names of the three documents' OCR copies (kept outside this repository), by the
#: testbed key of ``data/params``: the name every ledger row's ``source`` starts with, and
#: the data files' sources. For a reader, :func:`cite` turns it into :data:`CITATIONS`.
SOURCES: dict[str, str] = {
    "hughes1992": "000_53b84f25f8cb6385.txt",      # the thesis (slewing beam, SPR, observers)
    "vt_fiber1989": "001_be06fe2759450d1f.txt",    # the fibre report (COFS-I, phase compensation)
    "rpi_pzt1994": "002_eccb25d21cd0a600.txt",     # the drive-train paper (PZT, LQR, friction)
}


#: How a reader sees each document: author, year and title (:func:`cite`).
CITATIONS: dict[str, str] = {
    "hughes1992": "Hughes 1992, Single Link Flexible Beam Testbed Project (CIRSSE Report #120)",
    "vt_fiber1989": ("Virginia Tech 1989, Optical Fiber Sensors and Signal Processing for "
                     "Intelligent Structure Monitoring (NASA grant NAG-1-895)"),
    "rpi_pzt1994": ("de Marchi, Ma and Craig, Experimental Degradation of Flexible Beam Control "
                    "in the Presence of Drive-Train Non-Linearities (RPI)"),
}

#: The short form of :data:`CITATIONS`, for a table's source column.
SHORT_CITATIONS: dict[str, str] = {
    "hughes1992": "Hughes 1992",
    "vt_fiber1989": "VT fibre report 1989",
    "rpi_pzt1994": "de Marchi, Ma and Craig",
}

_FILE_NAME = re.compile(r"(?:\bseed\s+)?(" + "|".join(re.escape(n) for n in SOURCES.values()) + ")")


def cite(text: str, *, short: bool = False) -> str:
    """``text`` with every document file name (and a "seed" before it) replaced by its
    citation (:data:`CITATIONS`).

    Parameters
    ----------
    text : str
        A source as the data files and ledger rows give it, e.g.
        ``"000_53b84f25f8cb6385.txt Table A.1 (l)"``.
    short : bool
        Use :data:`SHORT_CITATIONS` (author and year only), e.g. for a table column.

    Returns
    -------
    str
        The same text for a reader, e.g. ``"Hughes 1992, Single Link Flexible Beam Testbed
        Project (CIRSSE Report #120), Table A.1 (l)"``; text naming no document is returned
        unchanged.

    Examples
    --------
    >>> cite("000_53b84f25f8cb6385.txt eq. 3.24 (20 V / 2 pi rad)", short=True)
    'Hughes 1992, eq. 3.24 (20 V / 2 pi rad)'
    """
    names = SHORT_CITATIONS if short else CITATIONS
    by_file = {file: names[key] for key, file in SOURCES.items()}

    def _one(match: re.Match) -> str:
        rest = text[match.end():match.end() + 1]
        return by_file[match.group(1)] + ("," if rest.isspace() and rest else "")

    return _FILE_NAME.sub(_one, text)


def source(testbed: str) -> str:
    """The seed file name of ``testbed``'s document (:data:`SOURCES`; for a reader,
    :func:`cite` it).

    Parameters
    ----------
    testbed : str
        A key of :data:`SOURCES`.

    Returns
    -------
    str

    Raises
    ------
    KeyError
        For an unknown testbed, naming the known ones.
    """
    try:
        return SOURCES[testbed]
    except KeyError:
        raise KeyError(f"testbed = {testbed!r}: no seed document; known: "
                       f"{', '.join(SOURCES)}") from None

PUBLISHED_DIR = DATA_DIR / "published"


@dataclass(frozen=True)
class PublishedTable:
    """One published table: its provenance comment, header and rows of printed strings."""

    name: str
    comment: str
    columns: tuple[str, ...]
    rows: tuple[dict[str, str], ...]

    def row(self, key_column: str, key: str) -> dict[str, str]:
        """The row whose ``key_column`` is ``key``.

        Parameters
        ----------
        key_column : str
            The column that identifies the rows (e.g. ``"mode"``).
        key : str or int
            Its value, compared as printed text.

        Returns
        -------
        dict of str to str
            Column name → printed cell.

        Raises
        ------
        KeyError
            If no row has that key.
        """
        for r in self.rows:
            if r[key_column] == str(key):
                return r
        raise KeyError(f"{self.name}: no row with {key_column} = {key!r}")

    def value(self, key_column: str, key, column: str) -> float | None:
        """The float in ``column`` of the row whose ``key_column`` is ``key`` (None if blank).

        Parameters
        ----------
        key_column : str
            The column that identifies the rows.
        key : str or int
            Its value, compared as printed text.
        column : str
            The column read.

        Returns
        -------
        float or None
            The printed number (in the table's unit for that column), None for a blank cell.
        """
        text = self.text(key_column, key, column)
        return None if text == "" else float(text)

    def text(self, key_column: str, key, column: str) -> str:
        """The printed cell in ``column`` of the row whose ``key_column`` is ``key``.

        Parameters
        ----------
        key_column : str
            The column that identifies the rows.
        key : str or int
            Its value, compared as printed text.
        column : str
            The column read.

        Returns
        -------
        str
            The cell, stripped (``""`` if blank).

        Raises
        ------
        KeyError
            If the table has no such column (or, from :meth:`row`, no such row).
        """
        if column not in self.columns:
            raise KeyError(f"{self.name}: no column {column!r} (columns: {self.columns})")
        return self.row(key_column, key)[column].strip()


def half_unit(printed: str) -> float:
    """Half a unit in the last printed digit: the rounding uncertainty of a printed number.

    Parameters
    ----------
    printed : str
        The number as printed (``"2.83"``, ``"5.041e3"``).

    Returns
    -------
    float
        Half a unit of its last digit, in the number's own unit.

    Examples
    --------
    >>> half_unit("2.83"), half_unit("0.0097"), half_unit("5.041e3")
    (0.005, 5e-05, 0.5)
    """
    text = printed.strip().lower()
    mantissa, _, exponent = text.partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (-decimals + (int(exponent) if exponent else 0))


@lru_cache(maxsize=None)
def load(name: str, text_columns: tuple[str, ...] = ()) -> PublishedTable:
    """Read ``data/published/<name>.csv``; :class:`DataFileError` names the file and problem.

    ``text_columns``: columns besides the key and ``note`` whose cells are text, not numbers.
    """
    path = PUBLISHED_DIR / f"{name}.csv"
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise DataFileError(f"{path}: no such published-results file") from None
    except UnicodeDecodeError as exc:
        raise DataFileError(f"{path.name}: not UTF-8 text ({exc})") from None
    comment = "\n".join(l[1:].strip() for l in lines if l.startswith("#"))
    if "seed" not in comment and ".txt" not in comment:
        raise DataFileError(f"{path.name}: its '#' header must name the source (seed file, "
                            "table/equation)")
    body = [l for l in lines if l.strip() and not l.startswith("#")]
    if not body:
        raise DataFileError(f"{path.name}: no header row")
    reader = csv.reader(body)
    columns = tuple(c.strip() for c in next(reader))
    unknown = [c for c in text_columns if c not in columns]
    if unknown:
        raise DataFileError(f"{path.name}: no column {unknown[0]!r} (columns: {columns})")
    rows = []
    for lineno, cells in enumerate(reader, 2):
        if len(cells) != len(columns):
            raise DataFileError(f"{path.name}: data row {lineno - 1} has {len(cells)} fields, "
                                f"the header has {len(columns)}")
        for col, cell in zip(columns, cells):
            cell = cell.strip()
            if cell and col != columns[0] and col != "note" and col not in text_columns:
                try:
                    if not math.isfinite(float(cell)):
                        raise ValueError
                except ValueError:
                    raise DataFileError(f"{path.name}: data row {lineno - 1}, column {col!r}: "
                                        f"{cell!r} is not a number") from None
        rows.append({c: v.strip() for c, v in zip(columns, cells)})
    return PublishedTable(name=name, comment=comment, columns=columns, rows=tuple(rows))
