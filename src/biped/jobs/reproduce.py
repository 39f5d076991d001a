"""``biped reproduce``: every table and figure of the theses beside ours, as one report.

Each registered robot says what it reproduces of its source
(:meth:`biped.robots.robot.Robot.reproduction`); this job runs every row (or those asked
for), each computed by the library when it runs, and writes the page
(:mod:`biped.report.reproduce_page`): ``reproduce.html`` (self-contained),
``reproduce.md`` with its figures in ``figures/``, and ``reproduce.json`` (every row's
status and headline values). Every row, with its figures, is kept in ``cache/`` of the
output folder (:class:`biped.report.run_cache.RunCache`), keyed by its id, the options and
the package's code and data (:func:`biped.report.run_cache.source_hash`), and so are the
walks inside a row; a second run into the same folder reads them back and takes seconds.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import time
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from biped import __version__
from biped.errors import ValidationError
from biped.jobs.reproduce_bands import within_band
from biped.report.files import atomic_write, write_json
from biped.report.reproduce import Erratum, ReproduceContext, Reproduction, Row, RowSpec
from biped.report.reproduce_page import ReproduceReport, as_json, html_page, markdown_page
from biped.report.reproduce_run import this_run
from biped.report.run_cache import RunCache, cache_key
from biped.robots import registry
from biped.robots.theses import inventory

__all__ = [
    "CACHE_FOLDER",
    "REPORT_FILES",
    "ReproduceOptions",
    "all_row_ids",
    "run_reproduce",
    "write_reproduce",
]

CACHE_FOLDER = "cache"
"""The folder of the output folder that keeps the expensive results."""

REPORT_FILES = ("reproduce.html", "reproduce.md", "reproduce.json")
"""The report's files in the output folder."""


@dataclass(frozen=True)
class ReproduceOptions:
    """What to reproduce.

    Attributes:
        only: Row ids to compute (a prefix picks every row under it, ``s001.table_3_2``);
            every row when empty.
        figures: Draw the figures (off in a fast run).
    """

    only: tuple[str, ...] = ()
    figures: bool = True


def _specs() -> list[tuple[str, RowSpec]]:
    found: list[tuple[str, RowSpec]] = []
    for name in registry.names():
        reproduction = registry.get(name).reproduction()
        if reproduction is not None:
            found.extend((reproduction.thesis, spec) for spec in reproduction.rows)
    return found


def all_row_ids() -> tuple[str, ...]:
    """Every row id the registered robots give, in report order."""
    return tuple(spec.id for _, spec in _specs())


def _chosen(only: tuple[str, ...]) -> list[tuple[str, RowSpec]]:
    specs = _specs()
    if not only:
        return specs
    ids = [spec.id for _, spec in specs]
    for wanted in only:
        if not any(i == wanted or i.startswith(wanted + ".") for i in ids):
            raise ValidationError("--only", wanted, f"a row id or its prefix: one of {ids}")
    return [
        (thesis, spec)
        for thesis, spec in specs
        if any(spec.id == w or spec.id.startswith(w + ".") for w in only)
    ]


def run_reproduce(
    options: ReproduceOptions,
    cache: RunCache | None = None,
    progress: Callable[[float, str], None] | None = None,
    command: str = "biped reproduce",
) -> ReproduceReport:
    """Compute every row asked for.

    Args:
        options: Which rows, with figures or not.
        cache: Where expensive results are kept; in memory only when None.
        progress: Told the share of the work done, in [0, 1], and the row it starts.
        command: The command line to name in the report.

    Returns:
        The report.

    Raises:
        ValidationError: An ``only`` id names no row (the message lists the valid ids).
    """
    chosen = _chosen(options.only)
    context = ReproduceContext(figures=options.figures, cache=cache or RunCache(None))
    total = sum(spec.weight for _, spec in chosen) or 1.0
    done = 0.0
    start = time.perf_counter()
    rows: list[Row] = []
    cached = 0
    cold_s = 0.0
    with _Workers([spec for _, spec in chosen], context) as workers:
        for _, spec in chosen:
            if progress is not None:
                progress(done / total, spec.id)
            worked = workers.wait(spec.id)
            row, from_cache, compute_s = _row(spec, context)
            rows.append(row)
            cached += from_cache and not worked
            cold_s += compute_s
            done += spec.weight
    if progress is not None:
        progress(1.0, "errata")
    theses: list[str] = []
    errata: list[Erratum] = []
    for name in registry.names():
        reproduction = registry.get(name).reproduction()
        if reproduction is None:
            continue
        theses.append(reproduction.thesis)
        errata.extend(_errata(reproduction, context.cache))
    return ReproduceReport(
        title="biped against its two theses: every table and figure, with the errata",
        command=command,
        version=__version__,
        theses=tuple(theses),
        rows=tuple(rows),
        errata=tuple(errata),
        wall_s=time.perf_counter() - start,
        coverage=inventory(),
        cached_rows=cached,
        cold_s=cold_s,
        run=this_run(),
    )


class _Workers:
    """The rows marked ``separate``, computed in one worker process into the cache folder.

    Each enters the cache there as it would here; :meth:`wait` blocks until a row's worker
    is done, and the row is then read from the cache. A worker that fails is ignored: the
    row is computed here, and raises here if it must.
    """

    def __init__(self, specs: list[RowSpec], context: ReproduceContext) -> None:
        self._futures: dict[str, Future[None]] = {}
        self._pool: ProcessPoolExecutor | None = None
        cache = context.cache
        if cache.folder is None:
            return
        todo = [
            s.id
            for s in specs
            if s.separate and not cache.has({"row": s.id, "figures": context.figures})
        ]
        if not todo:
            return
        self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
        for row_id in todo:
            self._futures[row_id] = self._pool.submit(
                _compute_separately, row_id, context.figures, cache.folder, cache.earlier
            )

    def __enter__(self) -> _Workers:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)

    def wait(self, row_id: str) -> bool:
        """Wait for the worker of ``row_id``; whether it left the row in the cache.

        Args:
            row_id: A row's id.
        """
        future = self._futures.get(row_id)
        if future is None:
            return False
        try:
            future.result()
        except Exception:
            return False
        return True


def _compute_separately(row_id: str, figures: bool, folder: Path, earlier: Path | None) -> None:
    """A worker process's job: compute one row into the cache folder."""
    spec = next(spec for _, spec in _specs() if spec.id == row_id)
    _row(spec, ReproduceContext(figures=figures, cache=RunCache(folder, earlier)))


def _errata(reproduction: Reproduction, cache: RunCache) -> list[Erratum]:
    """A thesis' errata (some computed): from the cache when this package made them before."""

    def compute() -> dict[str, object]:
        return {"errata": [dataclasses.asdict(e) for e in reproduction.errata()]}

    found = cache.document({"errata": reproduction.thesis}, compute)["errata"]
    if not isinstance(found, list):
        raise ValidationError("cache entry", type(found).__name__, "a list of errata")
    return [Erratum(**{k: str(v) for k, v in e.items()}) for e in found]


def _row(spec: RowSpec, context: ReproduceContext) -> tuple[Row, bool, float]:
    """One row, whether it came from the cache (this package made it before with these
    options), and how long it took to compute in [s] when it was computed (kept with it)."""
    inputs = {"row": spec.id, "figures": context.figures}

    def compute() -> dict[str, object]:
        start = time.perf_counter()
        document = spec.compute(context).as_document()
        document["compute_s"] = time.perf_counter() - start
        return document

    document = context.cache.document(inputs, compute)
    # Checked after the cache: a row read back is held to the bands recorded now.
    row = within_band(Row.from_document(document))
    compute_s = document.get("compute_s", 0.0)
    return (
        row,
        cache_key(inputs) in context.cache.hits,
        float(compute_s) if isinstance(compute_s, int | float) else 0.0,
    )


def write_reproduce(report: ReproduceReport, folder: Path) -> list[Path]:
    """Write the report's files and figures into ``folder`` (atomically, file by file).

    Args:
        report: The report.
        folder: The output folder (the run folder being written).

    Returns:
        The files written.
    """
    written = []
    for row in report.rows:
        for figure in row.figures:
            path = folder / "figures" / f"{figure.name}.png"
            written.append(atomic_write(path, _bytes(figure.png)))
    html, md = html_page(report), markdown_page(report)
    written.append(atomic_write(folder / REPORT_FILES[0], _bytes(html.encode("utf-8"))))
    written.append(atomic_write(folder / REPORT_FILES[1], _bytes(md.encode("utf-8"))))
    written.append(write_json(folder / REPORT_FILES[2], as_json(report)))
    return written


def _bytes(data: bytes) -> Callable[..., None]:
    def write(stream: object) -> None:
        stream.write(data)  # type: ignore[attr-defined]

    return write
