"""The band an explained row of ``biped reproduce`` must stay in, and the check.

A row that differs from its thesis beyond the tolerance is ``differs, explained`` only while
its headline values (:attr:`biped.report.reproduce.Row.values`) stay near the values its
explanation was written for: ``robots/data/reproduce_bands.toml`` records them, with the
relative band ([band] relative) they may move in. A value outside it, or an explained row
with no recorded values, is ``differs, unexplained``: the row's explanation no longer
speaks of what was computed, and the recorded statuses (``tests/data/reproduce_status.json``)
catch the change. A row whose own computation knows the limits of its explanation checks
them as well (:func:`biped.report.reproduce.status_of`).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping

from biped.params import load_data_file
from biped.report.reproduce import Row, Status

__all__ = ["BANDS_FILE", "explained_values", "relative_band", "within_band"]

BANDS_FILE = "reproduce_bands.toml"
"""The data file of the recorded values (``biped/robots/data``)."""


@functools.cache
def _bands() -> dict[str, dict[str, float]]:
    sections = load_data_file(BANDS_FILE)
    return {
        row_id: {name: quantity.value for name, quantity in entries.items()}
        for row_id, entries in sections.items()
    }


def relative_band() -> float:
    """How far, relative to its recorded value, an explained row's value may move [1]."""
    return _bands()["band"]["relative"]


def explained_values(row_id: str) -> Mapping[str, float] | None:
    """The values an explained row's explanation was written for; None if none recorded.

    Args:
        row_id: The row (``"s000.table_6_1.pd_I"``).
    """
    return _bands().get(row_id) if row_id != "band" else None


def within_band(row: Row) -> Row:
    """``row``, or, when it is explained and a value left its band, the row unexplained.

    Args:
        row: A computed row.

    Returns:
        The row as it was, or with status ``differs, unexplained`` and its explanation
        saying which value left which band.
    """
    if row.status is not Status.EXPLAINED:
        return row
    recorded = explained_values(row.id)
    if recorded is None:
        return _unexplained(row, f"no values are recorded for it in {BANDS_FILE}")
    band = relative_band()
    for name, value in recorded.items():
        ours = row.values.get(name)
        if ours is None or not abs(ours - value) <= band * abs(value):
            return _unexplained(
                row,
                f"{name} = {ours!r} left its band, {value!r} ± {band:.0%} (the value its "
                f"explanation was written for, {BANDS_FILE})",
            )
    return row


def _unexplained(row: Row, why: str) -> Row:
    return dataclasses.replace(
        row,
        status=Status.UNEXPLAINED,
        explanation=f"{row.explanation} Not explained any more: {why}.",
    )
