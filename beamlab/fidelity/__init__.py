"""Ledger rows by topic: each module has ``rows() -> list[beamlab.reproduce.Row]``.

:func:`beamlab.reproduce.ledger` collects them all, in file-name order.
"""
