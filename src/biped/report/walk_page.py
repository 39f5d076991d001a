"""A walk report's page: ``summary.md`` and ``index.html``, the same content in both.

Each robot's report writer says what its page holds (:class:`ReportPage`: the verdict, the
figures in words, its plots and data files); :func:`write_walk_page` adds where the report
comes from (:class:`~biped.report.provenance.Provenance`) and writes both files, atomically.
The page reads top to bottom: the verdict in one sentence, the command that made it, the
versions, every parameter changed from the robot's defaults (old → new), the figures, every
plot, then the video and the data files. The HTML opens in a browser from the folder: its
images are the PNGs beside it, referred to by name, the video a ``<video>`` element when
``walk.mp4`` is there (else the GIF as an image).
"""

from __future__ import annotations

import html
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from biped.report.files import atomic_write
from biped.report.provenance import Provenance
from biped.report.walk_words import CHECK_HEADER, check_rows, check_words, verdict_sentence
from biped.sim.walk_verdict import WalkVerdict

__all__ = [
    "VIDEO_FILES",
    "Plot",
    "ReportPage",
    "Table",
    "html_page",
    "markdown_page",
    "video_file",
    "write_walk_page",
]

VIDEO_FILES = ("walk.mp4", "walk.gif")
"""The video of a report folder, by name: the first of these that is there."""

SUMMARY_MD = "summary.md"
INDEX_HTML = "index.html"

# Files every walk's folder holds besides the robot's own, and what they hold.
_COMMON_DATA = (
    ("parameters.json", "every parameter of the run, with its unit and source"),
    ("summary.json", "the figures of this page as JSON (the same as `biped walk --json`)"),
)


@dataclass(frozen=True)
class Plot:
    """One plot of the page.

    Attributes:
        file: Its PNG's name in the folder.
        title: What it shows, as its heading.
        caption: How to read it, one or two sentences.
    """

    file: str
    title: str
    caption: str = ""


@dataclass(frozen=True)
class Table:
    """A table of the page besides the figures (e.g. the thesis' layout of a comparison).

    Attributes:
        title: Its heading.
        header: The column names, units in brackets.
        rows: The cells, as text.
        caption: A sentence under the heading.
    """

    title: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""

    @classmethod
    def from_markdown(cls, title: str, text: str, caption: str = "") -> Table:
        """A table from Markdown pipe-table text (a header line, a rule, rows).

        Args:
            title: Its heading.
            text: The Markdown table.
            caption: A sentence under the heading.
        """
        lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
        cells = [tuple(c.strip() for c in line.strip("|").split("|")) for line in lines]
        return cls(title, cells[0], tuple(cells[2:]), caption)


@dataclass(frozen=True)
class ReportPage:
    """What a walk's page holds (the robot's report writer fills it).

    Attributes:
        title: The page's title (``"spatial10 walking free on flat ground"``).
        verdict: The walk's verdict; None where the run has none.
        figures: (quantity, value) rows in words, units given.
        plots: The plots, in reading order.
        data: (file, what it holds) of the robot's data files (``log.csv``).
        fall: When and why it fell, for the verdict's sentence; "" when it did not.
        missing_verdict: Why there is no verdict, when ``verdict`` is None.
        notes: Sentences under the figures.
        tables: More tables, after the figures.
        summary_entries: More entries for ``summary.json`` (and ``--json``).
        files: The files the writer wrote.
    """

    title: str
    verdict: WalkVerdict | None
    figures: tuple[tuple[str, str], ...]
    plots: tuple[Plot, ...]
    data: tuple[tuple[str, str], ...] = ()
    fall: str = ""
    missing_verdict: str = ""
    notes: tuple[str, ...] = ()
    tables: tuple[Table, ...] = ()
    summary_entries: Mapping[str, object] = field(default_factory=dict)
    files: tuple[Path, ...] = ()

    @property
    def sentence(self) -> str:
        """The verdict in one sentence (Markdown)."""
        return verdict_sentence(self.verdict, self.fall, self.missing_verdict)

    @property
    def checks(self) -> list[tuple[str, ...]]:
        """The verdict's figures against their limits (columns :data:`CHECK_HEADER`)."""
        return list(check_rows(self.verdict)) if self.verdict is not None else []

    @property
    def rows(self) -> list[tuple[str, str]]:
        """The page's figures, less those the verdict's table gives already."""
        if self.verdict is None:
            return list(self.figures)
        judged = {check_words(c) for c in self.verdict.checks}
        return [row for row in self.figures if row[0] not in judged]


def video_file(folder: Path) -> str | None:
    """The name of the folder's video (:data:`VIDEO_FILES`), or None when it has none.

    Args:
        folder: The report folder.
    """
    return next((name for name in VIDEO_FILES if (folder / name).is_file()), None)


def _number(value: float) -> str:
    return f"{value:g}" if math.isfinite(value) else "-"


def _changes_words(about: Provenance) -> str:
    if not about.changes:
        return f"Parameters: `{about.parameters_file}` as shipped (none overridden)."
    count = len(about.changes)
    return (
        f"Parameters: `{about.parameters_file}` with {count} "
        f"{'entry' if count == 1 else 'entries'} changed from the shipped defaults:"
    )


def _change_rows(about: Provenance) -> list[tuple[str, str, str, str]]:
    return [
        (c.key, f"{_number(c.old)} {c.old_unit}", f"{_number(c.new)} {c.new_unit}", c.source)
        for c in about.changes
    ]


def _versions_words(about: Provenance) -> str:
    return ", ".join(f"{name} {version}" for name, version in about.versions.items())


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_table(header: tuple[str, ...], rows: Sequence[tuple[str, ...]]) -> str:
    lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |"]
    lines.append("|" + "---|" * len(header))
    lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def markdown_page(page: ReportPage, about: Provenance, video: str | None) -> str:
    """The page as Markdown (``summary.md``).

    Args:
        page: What the page holds.
        about: Where it comes from.
        video: The folder's video file name, None when it has none.
    """
    out = [f"# {page.title}", "", page.sentence, ""]
    out += [f"Made by `{about.command}`" + (f" on {about.created}" if about.created else "") + "."]
    out += ["", f"Versions: {_versions_words(about)}.", "", _changes_words(about), ""]
    if about.changes:
        header = ("parameter", "shipped", "this run", "from")
        out += [_md_table(header, list(_change_rows(about)))]
    if page.checks:
        out += ["## Verdict", "", _md_table(CHECK_HEADER, page.checks)]
    out += ["## Figures", "", _md_table(("quantity", "value"), page.rows)]
    out += [f"{note}\n" for note in page.notes]
    for table in page.tables:
        out += [f"### {table.title}", ""] + ([table.caption, ""] if table.caption else [])
        out += [_md_table(table.header, list(table.rows))]
    out += ["## Plots", ""]
    for plot in page.plots:
        out += [f"### {plot.title}", ""] + ([plot.caption, ""] if plot.caption else [])
        out += [f"![{plot.title}]({plot.file})", ""]
    out += ["## Video and data", ""]
    out.append(
        f"- Video: [{video}]({video})" if video is not None else "- Video: none (not written)"
    )
    for name, what in (*page.data, *_COMMON_DATA):
        out.append(f"- [{name}]({name}): {what}")
    return "\n".join(out) + "\n"


_INLINE = re.compile(r"\*\*(.+?)\*\*|`(.+?)`")


def _inline(text: str) -> str:
    """Markdown's **bold** and `code` as HTML, the rest escaped."""
    parts, last = [], 0
    for match in _INLINE.finditer(text):
        parts.append(html.escape(text[last : match.start()]))
        bold, code = match.groups()
        parts.append(
            f"<strong>{html.escape(bold)}</strong>"
            if bold is not None
            else f"<code>{html.escape(code)}</code>"
        )
        last = match.end()
    parts.append(html.escape(text[last:]))
    return "".join(parts)


def _html_table(header: tuple[str, ...], rows: Sequence[tuple[str, ...]]) -> str:
    head = "".join(f"<th>{_inline(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    table = f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
    return f'<div class="wide">{table}</div>'  # scrolls sideways when wider than the page


_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; color: #1d232a;
  max-width: 62rem; margin: 1.5rem auto; padding: 0 1rem; line-height: 1.45; }
h1 { font-size: 1.6rem; margin-bottom: 0.6rem; }
h2 { font-size: 1.25rem; border-bottom: 1px solid #d6dbe0; padding-bottom: 0.2rem;
  margin-top: 2rem; }
h3 { font-size: 1.05rem; margin: 1.4rem 0 0.3rem; }
.verdict { padding: 0.7rem 1rem; border-radius: 6px; font-size: 1.1rem; }
.verdict.ok { background: #e3f4e6; border-left: 6px solid #2e8540; }
.verdict.failed { background: #fbe6e4; border-left: 6px solid #c0392b; }
.verdict.none { background: #eceff2; border-left: 6px solid #7b8794; }
.wide { overflow-x: auto; }
table { border-collapse: collapse; margin: 0.5rem 0 1rem; font-size: 0.92rem; }
th, td { border: 1px solid #d6dbe0; padding: 0.25rem 0.6rem; text-align: left;
  vertical-align: top; }
th { background: #f2f4f6; }
tbody tr:nth-child(even) { background: #fafbfc; }
code { background: #f2f4f6; padding: 0 0.25rem; border-radius: 3px; font-size: 0.88em;
  word-break: break-all; }
figure { margin: 0.4rem 0 1.2rem; }
figure img, video, .video img { max-width: 100%; height: auto; border: 1px solid #e3e7eb; }
figcaption, .caption { color: #4a5561; font-size: 0.92rem; margin-bottom: 0.3rem; }
.meta { color: #37414b; }
"""


def html_page(page: ReportPage, about: Provenance, video: str | None) -> str:
    """The page as one HTML document (``index.html``), images referred to by file name.

    Args:
        page: What the page holds.
        about: Where it comes from.
        video: The folder's video file name, None when it has none.
    """
    kind = "none" if page.verdict is None else ("ok" if page.verdict.status == "ok" else "failed")
    e = html.escape
    out = [
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{e(page.title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{e(page.title)}</h1>",
        f'<p class="verdict {kind}">{_inline(page.sentence)}</p>',
        f'<p class="meta">Made by <code>{e(about.command)}</code>'
        + (f" on {e(about.created)}" if about.created else "")
        + ".</p>",
        f'<p class="meta">Versions: {e(_versions_words(about))}.</p>',
        f'<p class="meta">{_inline(_changes_words(about))}</p>',
    ]
    if about.changes:
        out.append(
            _html_table(("parameter", "shipped", "this run", "from"), list(_change_rows(about)))
        )
    if page.checks:
        out += ["<h2>Verdict</h2>", _html_table(CHECK_HEADER, page.checks)]
    out += ["<h2>Figures</h2>", _html_table(("quantity", "value"), page.rows)]
    out += [f"<p>{_inline(note)}</p>" for note in page.notes]
    for table in page.tables:
        out.append(f"<h3>{e(table.title)}</h3>")
        if table.caption:
            out.append(f'<p class="caption">{_inline(table.caption)}</p>')
        out.append(_html_table(table.header, list(table.rows)))
    out.append("<h2>Plots</h2>")
    for plot in page.plots:
        out.append(f"<h3>{e(plot.title)}</h3><figure>")
        if plot.caption:
            out.append(f"<figcaption>{_inline(plot.caption)}</figcaption>")
        out.append(f'<img src="{e(plot.file)}" alt="{e(plot.title)}"></figure>')
    out.append("<h2>Video and data</h2>")
    if video is not None and video.endswith(".mp4"):
        out.append(f'<video controls preload="metadata" src="{e(video)}"></video>')
    elif video is not None:
        out.append(f'<div class="video"><img src="{e(video)}" alt="the walk"></div>')
    out.append("<ul>")
    out.append(
        f'<li>Video: <a href="{e(video)}">{e(video)}</a></li>'
        if video is not None
        else "<li>Video: none (not written)</li>"
    )
    for name, what in (*page.data, *_COMMON_DATA):
        out.append(f'<li><a href="{e(name)}">{e(name)}</a>: {_inline(what)}</li>')
    out.append("</ul></body></html>")
    return "\n".join(out) + "\n"


def write_walk_page(folder: Path, page: ReportPage, about: Provenance) -> list[Path]:
    """Write ``summary.md`` and ``index.html`` into ``folder``, atomically; returns them.

    The video is looked for in ``folder`` by name (:data:`VIDEO_FILES`), so write it first.

    Args:
        folder: The report folder.
        page: What the page holds.
        about: Where it comes from.
    """
    video = video_file(folder)
    written = []
    for name, text in (
        (SUMMARY_MD, markdown_page(page, about, video)),
        (INDEX_HTML, html_page(page, about, video)),
    ):
        written.append(atomic_write(folder / name, _writer(text)))
    return written


def _writer(text: str) -> Callable[[IO[bytes]], None]:
    encoded = text.encode("utf-8")

    def write(stream: IO[bytes]) -> None:
        stream.write(encoded)

    return write
