"""The ledger rows, by topic, and what a row is.

Each module of this package has ``rows() -> list[Row]``; :func:`beamlab.reproduce.ledger`
collects them all, in file-name order, after its own rows (Tables 1.1, 3.1, A.2 and the
thesis's text numbers). :class:`Row`, :data:`KINDS` and :data:`INFERRED_FROM` live here so that
the row modules never import :mod:`beamlab.reproduce` (which imports them): the ledger is one
of the three consumers of the core and of the published designs (``beamlab.thesis``), beside
``beamlab.interactive`` and ``beamlab.exercises``, and imports neither.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

__all__ = ["Row", "KINDS", "INFERRED_FROM"]

#: The kinds of ledger row, in the order the counts are printed.
KINDS = ("prediction", "fitted", "self_test", "reading", "undetermined", "not_reproducible")

#: Every parameter inferred from a published number (``data/README.md``, "Every inferred
#: value"), as ``"<testbed>.<field>"``, with the ids of the ledger rows holding the numbers it
#: was inferred from. Those rows are ``fitted`` (a test checks it), as is any row that
#: depends on the parameter in the same way; a rule without a published number (e.g.
#: ``vt_fiber1989.fibre_loop_gain``, maximise mode 1's damping) fits no row and is not listed.
INFERRED_FROM: dict[str, tuple[str, ...]] = {
    "hughes1992.amp_motor_gain_nm_per_v": (),
    "hughes1992.spr_alpha0": ("hughes1992.table4_2.zeta_spr.2.inferred",),
    # solved together from both numbers; each row names the gain it chiefly fixes
    "vt_fiber1989.position_gain": ("vt_fiber1989.sec4_1.first_pole_rad_s.inferred",
                                   "vt_fiber1989.sec4_1.required_phase_deg.2.inferred"),
    "vt_fiber1989.velocity_gain": ("vt_fiber1989.sec4_1.first_pole_rad_s.inferred",
                                   "vt_fiber1989.sec4_1.required_phase_deg.2.inferred"),
}


@dataclass(frozen=True)
class Row:
    """One ledger row. ``tolerance`` is absolute (in ``unit``) or relative per ``tolerance_kind``.

    ``tolerance_kind="below"`` is for a claim the text makes without a number ("less residual
    oscillation than PD"): ``published`` is then the bound the claim implies (a ratio of 1) and
    the row holds when ``computed ≤ published − tolerance``, the tolerance being the margin
    that makes the difference clear rather than noise.

    ``kind`` is one of :data:`KINDS`. An ``undetermined`` row carries ``range_computed``,
    ``(low, high)`` over the unprinted choices scanned (``computed``, the stated choice, lies
    in it); it holds when the published value lies in the range widened by the tolerance. A
    ``fitted`` row names in ``fitted_to`` the parameter of :data:`INFERRED_FROM` it was fitted
    by.

    Raises
    ------
    ValueError
        For an unknown ``kind``, ``tolerance_kind`` or ``expected``, an ``undetermined`` row
        without a range (or whose computed value lies outside it), a ``fitted`` row without
        ``fitted_to``, or a ``not_reproducible`` row declared ``"match"``.
    """

    id: str
    source: str
    quantity: str
    unit: str
    published: float
    computed: float
    tolerance: float
    tolerance_kind: str = "abs"      # "abs", "rel" or "below"
    expected: str = "match"          # "match" or "mismatch"
    note: str = ""
    kind: str = "prediction"         # one of KINDS
    range_computed: tuple[float, float] | None = None   # undetermined rows: over the choices
    fitted_to: str = ""              # fitted rows: a key of INFERRED_FROM

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"{self.id}: kind = {self.kind!r}; must be one of {KINDS}")
        if self.tolerance_kind not in ("abs", "rel", "below"):
            raise ValueError(f"{self.id}: tolerance_kind = {self.tolerance_kind!r}")
        if self.expected not in ("match", "mismatch"):
            raise ValueError(f"{self.id}: expected = {self.expected!r}")
        if self.kind == "undetermined":
            if self.range_computed is None:
                raise ValueError(f"{self.id}: an undetermined row needs range_computed")
            lo, hi = (float(v) for v in self.range_computed)
            if not lo <= hi:
                raise ValueError(f"{self.id}: range_computed = {self.range_computed!r}")
            object.__setattr__(self, "range_computed", (lo, hi))
            if not lo - 1e-12 * max(1.0, abs(lo)) <= self.computed <= hi + 1e-12 * max(1.0, abs(hi)):
                raise ValueError(f"{self.id}: computed = {self.computed!r} {self.unit} lies "
                                 f"outside range_computed = {self.range_computed!r}")
        elif self.range_computed is not None:
            raise ValueError(f"{self.id}: range_computed is for undetermined rows only")
        if self.kind == "fitted" and not self.fitted_to:
            raise ValueError(f"{self.id}: a fitted row must name fitted_to")
        if self.kind != "fitted" and self.fitted_to:
            raise ValueError(f"{self.id}: fitted_to = {self.fitted_to!r} on a {self.kind} row")
        if self.kind == "not_reproducible" and self.expected != "mismatch":
            raise ValueError(f"{self.id}: a not_reproducible row is expected to mismatch")

    @property
    def deviation(self) -> float:
        return self.computed - self.published

    @property
    def relative_deviation(self) -> float:
        return self.deviation / self.published if self.published else math.inf

    @property
    def ok(self) -> bool:
        """Whether the published value follows: within tolerance of ``computed``, or, for an
        ``undetermined`` row, within the range over the choices (widened by the tolerance)."""
        if self.kind == "undetermined":
            lo, hi = self.range_computed
            if self.tolerance_kind == "below":
                return bool(lo <= self.published - self.tolerance)
            tol = self.tolerance * (abs(self.published) if self.tolerance_kind == "rel" else 1)
            return bool(lo - tol <= self.published <= hi + tol)
        if self.tolerance_kind == "below":
            return bool(self.computed <= self.published - self.tolerance)
        dev = abs(self.deviation) if self.tolerance_kind == "abs" else abs(self.relative_deviation)
        return bool(dev <= self.tolerance)

    @property
    def as_expected(self) -> bool:
        return self.ok == (self.expected == "match")

    def tolerance_text(self) -> str:
        """The tolerance as the printed ledger shows it.

        Returns
        -------
        str
            ``±x %`` (relative), ``≤ v unit`` (an upper bound) or ``±x unit`` (absolute).
        """
        if self.tolerance_kind == "rel":
            return f"±{self.tolerance:.2%}"
        if self.tolerance_kind == "below":
            return f"≤ {self.published - self.tolerance:.3g} {self.unit}".rstrip()
        return f"±{self.tolerance:.3g} {self.unit}".rstrip()

    @property
    def verdict(self) -> str:
        """``ok`` / ``MISMATCH``, or for an undetermined row ``in range`` / ``OUT OF RANGE``,
        with ``(unexpected!)`` where the verdict is not the declared one."""
        if self.kind == "undetermined":
            text = "in range" if self.ok else "OUT OF RANGE"
        else:
            text = "ok" if self.ok else "MISMATCH"
        return text + ("" if self.as_expected else " (unexpected!)")

    def to_dict(self) -> dict:
        """The row as JSON-ready data (``python -m beamlab.reproduce --json``).

        Returns
        -------
        dict
            Every field, plus ``deviation`` and ``ok``; ``range_computed`` a list or None.
        """
        d = asdict(self)
        d.update(deviation=self.deviation, ok=self.ok)
        if d["range_computed"] is not None:
            d["range_computed"] = list(d["range_computed"])
        return d
