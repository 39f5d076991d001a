"""The reproduction report's records: one row per table or figure of a thesis, and its errata.

A robot's package says what of its thesis it reproduces (:class:`RowSpec`: an id, the
thesis' table or figure, and a function that computes the :class:`Row` from the library);
``biped reproduce`` (:mod:`biped.jobs.reproduce`) runs them and
:mod:`biped.report.reproduce_page` writes the page. Nothing here computes a result: a row
holds the thesis' value as printed (read from the thesis data file), ours as computed, the
difference, and one of seven statuses (:class:`Status`), computed from the value and its
tolerance every time the row runs (:func:`status_of`, :func:`misprint_status`,
:func:`model_status`).
"""

from __future__ import annotations

import base64
import enum
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from biped.errors import ValidationError

if TYPE_CHECKING:
    from biped.report.run_cache import RunCache

__all__ = [
    "Coverage",
    "Erratum",
    "Figure",
    "ReproduceContext",
    "Reproduction",
    "Row",
    "RowSpec",
    "Status",
    "misprint_status",
    "model_status",
    "status_counts",
    "status_of",
]


class Status(enum.StrEnum):
    """How a row of the report stands against the thesis."""

    REPRODUCED = "reproduced"
    """Ours equals the thesis' value within the row's stated tolerance, computed from what
    the thesis prints (its equations, plant and weights)."""
    MODEL = "agrees, by a model with assumed parameters"
    """Ours is within the tolerance, but computed by a model whose parameters the thesis
    does not print (masses, friction, contact ...): agreement, not reproduction; the row
    states how many parameters are assumed."""
    MISPRINT = "differs (misprint)"
    """One printed value contradicts the thesis' own equations while every other value
    computed the same way agrees: the printed one is a misprint; the row gives the
    recomputed value."""
    EXPLAINED = "differs, explained"
    """Ours differs beyond the tolerance, within the band its explanation accounts for; the
    row says why, with the evidence."""
    UNEXPLAINED = "differs, unexplained"
    """Ours differs beyond the tolerance and has left the band its explanation accounts for:
    the explanation no longer holds (a regression, or a row to explain anew)."""
    MISSING = "not reproducible from what the thesis prints"
    """The thesis does not print what the result needs; the row says what is missing."""
    OURS = "ours only (the thesis has no such result)"
    """The project's own result beside a thesis' section that has none (a physics check, a
    suggestion the thesis did not try); the row says what it shows and why it is kept."""


def status_of(reproduced: bool, explained: bool) -> Status:
    """A compared row's status from its value: within the thesis' tolerance, else within
    the band its explanation accounts for, else neither.

    Args:
        reproduced: Ours is within the row's tolerance of the thesis' value.
        explained: Ours is within the band the row's explanation accounts for.
    """
    if reproduced:
        return Status.REPRODUCED
    return Status.EXPLAINED if explained else Status.UNEXPLAINED


def misprint_status(within: Sequence[bool], explained: bool = False) -> Status:
    """The one misprint rule, for every row that computes several printed values at once.

    When at least three values come out of one computation on the thesis' own inputs and
    all but one agree within the tolerance, the inputs are confirmed and the one that
    does not is a misprint (:attr:`Status.MISPRINT`); with every value within, the row is
    reproduced; otherwise :func:`status_of` decides.

    Args:
        within: Per printed value, whether ours is within the row's tolerance of it.
        explained: Ours is within the band the row's explanation accounts for.
    """
    outside = sum(not w for w in within)
    if outside == 0:
        return Status.REPRODUCED
    if outside == 1 and len(within) >= 3:
        return Status.MISPRINT
    return status_of(False, explained)


def model_status(within: bool) -> Status:
    """A row computed by a model with assumed parameters: agreement within the tolerance,
    else unexplained (a model with free parameters explains no difference by itself).

    Args:
        within: Ours is within the row's tolerance of the thesis' value.
    """
    return Status.MODEL if within else Status.UNEXPLAINED


@dataclass(frozen=True)
class Figure:
    """One of our figures, drawn in the layout of the thesis' figure it answers.

    Attributes:
        name: File stem, unique in the report (``"fig_4_10"``).
        caption: What it shows and which thesis figure it is held beside.
        png: The PNG image.
    """

    name: str
    caption: str
    png: bytes = field(repr=False)


@dataclass(frozen=True)
class Row:
    """One table or figure of a thesis, the thesis' value beside ours.

    Attributes:
        id: Unique id (``"s001.table_3_2"``), the ``--only`` name.
        thesis: Which thesis (``"seed 001"``).
        ref: Table, figure, section and page of the thesis (``"Table 3.2, §3.5.1, p. 53"``).
        title: What the row compares.
        thesis_value: The thesis' value as printed (text; numbers from the data file).
        ours: Our value as computed (text).
        difference: Ours against the thesis' (text).
        status: How they stand.
        tolerance: The tolerance within which a value counts as reproduced.
        explanation: Why ours differs, or what the thesis does not print ("" when
            reproduced without remark).
        evidence: The command or library call that computes ours.
        values: Our headline numbers by name, in the units their names say (recorded by the
            regression test).
        figures: Our figures in the thesis' layout.
    """

    id: str
    thesis: str
    ref: str
    title: str
    thesis_value: str
    ours: str
    difference: str
    status: Status
    tolerance: str
    explanation: str
    evidence: str
    values: Mapping[str, float] = field(default_factory=dict)
    figures: tuple[Figure, ...] = ()

    def __post_init__(self) -> None:
        if self.status is not Status.REPRODUCED and not self.explanation:
            raise ValidationError(self.id, self.status.value, "a row with an explanation")

    def without_figures(self) -> Row:
        """The row with no figures (a fast run's)."""
        return replace(self, figures=())

    def as_document(self) -> dict[str, object]:
        """The row as a JSON-able mapping, figures as base64 PNG (for the run's cache)."""
        document: dict[str, object] = {name: getattr(self, name) for name in _TEXT_FIELDS}
        document["status"] = self.status.value
        document["values"] = {k: float(v) for k, v in self.values.items()}
        document["figures"] = [
            {"name": f.name, "caption": f.caption, "png": base64.b64encode(f.png).decode("ascii")}
            for f in self.figures
        ]
        return document

    @classmethod
    def from_document(cls, document: Mapping[str, object]) -> Row:
        """The row :meth:`as_document` wrote.

        Args:
            document: The mapping.

        Raises:
            ValidationError: The mapping is not a row's (a damaged cache entry).
        """
        try:
            figures = document["figures"]
            values = document["values"]
            if not isinstance(figures, list) or not isinstance(values, dict):
                raise TypeError("figures and values")
            return cls(
                **{name: str(document[name]) for name in _TEXT_FIELDS},
                status=Status(str(document["status"])),
                values={str(k): float(v) for k, v in values.items()},
                figures=tuple(
                    Figure(str(f["name"]), str(f["caption"]), base64.b64decode(f["png"]))
                    for f in figures
                ),
            )
        except (KeyError, TypeError, ValueError) as error:
            raise ValidationError("cache entry", repr(error), "a row's document") from error


_TEXT_FIELDS = (
    "id",
    "thesis",
    "ref",
    "title",
    "thesis_value",
    "ours",
    "difference",
    "tolerance",
    "explanation",
    "evidence",
)


@dataclass(frozen=True)
class Erratum:
    """A misprint, inconsistency or missing value of a thesis, and the reading we use.

    Attributes:
        thesis: Which thesis.
        where: Equation, table or section, and page.
        printed: What the thesis prints.
        consistent: What is consistent (or that the value is missing).
        how: How we know (the computation, with its numbers).
        reading: The reading the project uses.
    """

    thesis: str
    where: str
    printed: str
    consistent: str
    how: str
    reading: str


@dataclass(frozen=True)
class Coverage:
    """Numbered figures or tables of a thesis and the rows that answer them, or why none does.

    Attributes:
        thesis: Which thesis.
        items: The figures and tables, by number (``"Figs. 6.2-6.49"``).
        what: What they show.
        rows: Row ids, or prefixes of them (``"s000.table_6_1"`` names its rows; a name
            ending in ``_`` every id it starts), that answer them; empty when none does.
        reason: Why no row answers them ("" when rows do).
    """

    thesis: str
    items: str
    what: str
    rows: tuple[str, ...]
    reason: str

    def __post_init__(self) -> None:
        if not self.rows and not self.reason:
            raise ValidationError(self.items, "no rows", "rows, or the reason there are none")

    def covers(self, row_id: str) -> bool:
        """Whether ``row_id`` is one of :attr:`rows` or under one of them.

        Args:
            row_id: A row's id.
        """
        return any(
            row_id == name
            or row_id.startswith(name + ".")
            or (name.endswith("_") and row_id.startswith(name))
            for name in self.rows
        )


@dataclass
class ReproduceContext:
    """What every row's computation gets: the options of the run and its shared results.

    Attributes:
        figures: Draw the figures (a fast run leaves them out).
        cache: The run's cache of expensive results (walks), in the output folder.
    """

    figures: bool
    cache: RunCache

    def __post_init__(self) -> None:
        self._memo: dict[str, object] = {}

    def shared(self, key: str, compute: Callable[[], object]) -> object:
        """One in-process result for every row that needs it (computed on first use).

        Args:
            key: Names the result (``"s001.zmp_study"``).
            compute: Computes it.
        """
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]


@dataclass(frozen=True)
class RowSpec:
    """A row a robot's package can compute.

    Attributes:
        id: The row's id.
        ref: The thesis' table or figure.
        compute: Computes the row.
        weight: Relative cost for the progress bar (1 for a fraction of a second).
        separate: Compute it in a worker process, started with the report, while the other
            rows compute here (for a long row that shares nothing with the others); only
            when the run has a cache folder, through which the row comes back.
    """

    id: str
    ref: str
    compute: Callable[[ReproduceContext], Row]
    weight: float = 1.0
    separate: bool = False


@dataclass(frozen=True)
class Reproduction:
    """What a robot's package reproduces of its thesis.

    Attributes:
        thesis: Which thesis (``"seed 000"``) and its title.
        rows: Its rows, in the thesis' order.
        errata: Computes the errata (some carry numbers computed when the report runs).
    """

    thesis: str
    rows: tuple[RowSpec, ...]
    errata: Callable[[], tuple[Erratum, ...]]


def status_counts(rows: tuple[Row, ...] | list[Row]) -> dict[Status, int]:
    """How many rows have each status, every status listed."""
    return {status: sum(row.status is status for row in rows) for status in Status}
