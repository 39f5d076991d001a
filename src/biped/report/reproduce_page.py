"""The reproduction report as one self-contained HTML page, as Markdown and as JSON.

The HTML embeds every figure as a base64 PNG, so the page is one file; the Markdown links
the same PNGs, written beside it in ``figures/``. Both open with the count of each status,
then one table per thesis, then each row's explanation and figures, then every numbered
figure and table of the theses with the rows that answer it (or why none does), then the
errata.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from dataclasses import dataclass

from biped.report.reproduce import Coverage, Erratum, Row, Status, status_counts
from biped.report.reproduce_run import RunIdentity

__all__ = ["ReproduceReport", "as_json", "html_page", "markdown_page", "summary_markdown"]

_STATUS_CLASS = {
    Status.REPRODUCED: "ok",
    Status.MODEL: "model",
    Status.MISPRINT: "misprint",
    Status.EXPLAINED: "explained",
    Status.UNEXPLAINED: "unexplained",
    Status.MISSING: "missing",
    Status.OURS: "ours",
}


@dataclass(frozen=True)
class ReproduceReport:
    """A finished report.

    Attributes:
        title: The page's title.
        command: The command that made it.
        version: The package version that computed it.
        theses: Each thesis' label, in order (rows name theirs).
        rows: Every row, in the order of the theses and their tables.
        errata: Every erratum.
        wall_s: How long the report took in [s].
        coverage: Every numbered figure and table of the theses, with the rows that answer
            it or why none does.
        cached_rows: Rows read from the output folder's cache, computed by an earlier run
            of the same package with the same options.
        cold_s: The rows' computing times in [s], summed, each measured when the row was
            computed (kept in the cache with it): what the report costs from cold.
        run: Which run made it (commit, sources, versions, date, CPU); None when unknown.
    """

    title: str
    command: str
    version: str
    theses: tuple[str, ...]
    rows: tuple[Row, ...]
    errata: tuple[Erratum, ...]
    wall_s: float
    coverage: tuple[Coverage, ...] = ()
    cached_rows: int = 0
    cold_s: float = 0.0
    run: RunIdentity | None = None


def _cached(report: ReproduceReport) -> str:
    cold = f"; computed from cold in {report.cold_s:.0f} s (the rows' times, summed)"
    if not report.cached_rows:
        return cold
    return (
        f" ({report.cached_rows} of {len(report.rows)} rows read from the folder's cache, "
        f"computed by an earlier run of this same code and data){cold}"
    )


def _made_by(report: ReproduceReport) -> str:
    run = f" Run: {report.run.line()}." if report.run is not None else ""
    return (
        f"Made by `{report.command}` (biped {report.version}) in {report.wall_s:.0f} s"
        f"{_cached(report)}.{run}"
    )


def summary_markdown(report: ReproduceReport) -> str:
    """The summary table: rows per thesis and status."""
    lines = [
        "| thesis | " + " | ".join(s.value for s in Status) + " | rows |",
        "|---|" + "---|" * (len(Status) + 1),
    ]
    for thesis in report.theses:
        counts = status_counts([r for r in report.rows if r.thesis == thesis])
        lines.append(
            f"| {thesis} | "
            + " | ".join(str(counts[s]) for s in Status)
            + f" | {sum(counts.values())} |"
        )
    total = status_counts(report.rows)
    lines.append(
        "| all | " + " | ".join(str(total[s]) for s in Status) + f" | {len(report.rows)} |"
    )
    return "\n".join(lines) + "\n"


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_page(report: ReproduceReport, figure_folder: str = "figures") -> str:
    """The report as Markdown; figures are linked as ``figure_folder/<name>.png``.

    Args:
        report: The report.
        figure_folder: Folder of the PNGs, relative to the page.
    """
    out = [
        f"# {report.title}",
        "",
        f"{_made_by(report)} Every value of the column *ours* is computed by the library when "
        "the report runs; the thesis' values come from `src/biped/robots/data/theses.toml`.",
        "",
        summary_markdown(report),
    ]
    for thesis in report.theses:
        rows = [r for r in report.rows if r.thesis == thesis]
        out += [f"## {thesis}", ""]
        out += [
            "| id | thesis | what | thesis' value | ours | difference | status |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            cells = (r.id, r.ref, r.title, r.thesis_value, r.ours, r.difference, r.status.value)
            out.append("| " + " | ".join(_md_cell(c) for c in cells) + " |")
        out.append("")
        for r in rows:
            out += [f"### {r.id}: {r.ref}", "", f"**{r.status.value}** (tolerance: {r.tolerance})."]
            if r.explanation:
                out += ["", r.explanation]
            out += ["", f"Computed by: `{r.evidence}`", ""]
            for f in r.figures:
                out += [f"![{f.caption}]({figure_folder}/{f.name}.png)", "", f"*{f.caption}*", ""]
    out += _coverage_md(report.coverage)
    out += ["## Errata", ""]
    out += _errata_md(report.errata)
    return "\n".join(out) + "\n"


_COVERAGE_INTRO = (
    "Every numbered figure and table of both theses (their Lists of Figures and Tables), "
    "with the rows that answer it, or why none does."
)


def _coverage_md(coverage: Sequence[Coverage]) -> list[str]:
    if not coverage:
        return []
    lines = [
        "## Every numbered figure and table",
        "",
        _COVERAGE_INTRO,
        "",
        "| thesis | figures, tables | what | rows | why no row |",
        "|---|---|---|---|---|",
    ]
    for c in coverage:
        cells = (c.thesis, c.items, c.what, ", ".join(c.rows) or "—", c.reason or "—")
        lines.append("| " + " | ".join(_md_cell(x) for x in cells) + " |")
    return [*lines, ""]


def _coverage_html(report: ReproduceReport) -> list[str]:
    if not report.coverage:
        return []
    parts = [
        f"<h2>Every numbered figure and table</h2><p>{_e(_COVERAGE_INTRO)}</p><table><tr>",
        "".join(f"<th>{h}</th>" for h in ("thesis", "figures, tables", "what", "rows"))
        + "<th>why no row</th></tr>",
    ]
    for c in report.coverage:
        ids = [r.id for r in report.rows if c.covers(r.id)]
        links = ", ".join(f'<a href="#{_e(i)}">{_e(i)}</a>' for i in ids) or "—"
        parts.append(
            f"<tr><td>{_e(c.thesis)}</td><td>{_e(c.items)}</td><td>{_e(c.what)}</td>"
            f"<td>{links}</td><td>{_e(c.reason) or '—'}</td></tr>"
        )
    parts.append("</table>")
    return parts


def _errata_md(errata: Sequence[Erratum]) -> list[str]:
    lines = [
        "| thesis | where | printed | consistent | how we know | our reading |",
        "|---|---|---|---|---|---|",
    ]
    for e in errata:
        cells = (e.thesis, e.where, e.printed, e.consistent, e.how, e.reading)
        lines.append("| " + " | ".join(_md_cell(c) for c in cells) + " |")
    return [*lines, ""]


_STYLE = """
body { font-family: sans-serif; max-width: 78em; margin: 1em auto; padding: 0 1em; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; vertical-align: top; text-align: left; }
th { background: #eee; }
.ok { background: #dff3df; } .explained { background: #fff3cd; } .missing { background: #f3dede; }
.ours { background: #dde8f6; } .unexplained { background: #f3b8b8; }
.model { background: #e6f0d0; } .misprint { background: #efe0f5; }
figure { display: inline-block; margin: 0.5em; max-width: 46em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def _e(text: str) -> str:
    return html.escape(text, quote=True)


def html_page(report: ReproduceReport) -> str:
    """The report as one self-contained HTML page (figures embedded as base64 PNG)."""
    total = status_counts(report.rows)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{_e(report.title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{_e(report.title)}</h1>",
        f"<p>{_e(_made_by(report))} Every value in the column <em>ours</em> "
        "is computed by the "
        "library when the report runs; the thesis' values come from "
        "<code>src/biped/robots/data/theses.toml</code>.</p>",
        "<h2>Summary</h2><table><tr><th>thesis</th>"
        + "".join(f'<th class="{_STATUS_CLASS[s]}">{_e(s.value)}</th>' for s in Status)
        + "<th>rows</th></tr>",
    ]
    for thesis in report.theses:
        counts = status_counts([r for r in report.rows if r.thesis == thesis])
        parts.append(
            f"<tr><td>{_e(thesis)}</td>"
            + "".join(f"<td>{counts[s]}</td>" for s in Status)
            + f"<td>{sum(counts.values())}</td></tr>"
        )
    parts.append(
        "<tr><th>all</th>"
        + "".join(f"<th>{total[s]}</th>" for s in Status)
        + f"<th>{len(report.rows)}</th></tr></table>"
    )
    for thesis in report.theses:
        rows = [r for r in report.rows if r.thesis == thesis]
        parts.append(f"<h2>{_e(thesis)}</h2><table><tr>")
        parts.append(
            "".join(
                f"<th>{h}</th>"
                for h in ("id", "thesis", "what", "thesis' value", "ours", "difference", "status")
            )
            + "</tr>"
        )
        for r in rows:
            cells = (r.thesis_value, r.ours, r.difference)
            parts.append(
                f'<tr><td><a href="#{_e(r.id)}">{_e(r.id)}</a></td><td>{_e(r.ref)}</td>'
                f"<td>{_e(r.title)}</td>"
                + "".join(f"<td>{_e(c)}</td>" for c in cells)
                + f'<td class="{_STATUS_CLASS[r.status]}">{_e(r.status.value)}</td></tr>'
            )
        parts.append("</table>")
        for r in rows:
            parts.append(f'<h3 id="{_e(r.id)}">{_e(r.id)}: {_e(r.ref)} — {_e(r.title)}</h3>')
            parts.append(
                f'<p><span class="{_STATUS_CLASS[r.status]}">{_e(r.status.value)}</span> '
                f"(tolerance: {_e(r.tolerance)}).</p>"
            )
            if r.explanation:
                parts.append(f"<p>{_e(r.explanation)}</p>")
            parts.append(f"<p>Computed by: <code>{_e(r.evidence)}</code></p>")
            for f in r.figures:
                data = base64.b64encode(f.png).decode("ascii")
                parts.append(
                    f'<figure><img alt="{_e(f.caption)}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{_e(f.caption)}</figcaption></figure>"
                )
    parts += _coverage_html(report)
    parts.append("<h2>Errata</h2><table><tr>")
    parts.append(
        "".join(
            f"<th>{h}</th>"
            for h in ("thesis", "where", "printed", "consistent", "how we know", "our reading")
        )
        + "</tr>"
    )
    for e in report.errata:
        texts = (e.thesis, e.where, e.printed, e.consistent, e.how, e.reading)
        parts.append("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in texts) + "</tr>")
    parts.append("</table></body></html>")
    return "\n".join(parts) + "\n"


def as_json(report: ReproduceReport) -> dict[str, object]:
    """The report as a JSON-ready mapping (no figures): every row's status and values."""
    return {
        "title": report.title,
        "command": report.command,
        "version": report.version,
        "wall_s": report.wall_s,
        "cached_rows": report.cached_rows,
        "cold_s": report.cold_s,
        "run": None if report.run is None else report.run.as_dict(),
        "summary": {s.value: n for s, n in status_counts(report.rows).items()},
        "rows": [
            {
                "id": r.id,
                "thesis": r.thesis,
                "ref": r.ref,
                "title": r.title,
                "thesis_value": r.thesis_value,
                "ours": r.ours,
                "difference": r.difference,
                "status": r.status.value,
                "tolerance": r.tolerance,
                "explanation": r.explanation,
                "evidence": r.evidence,
                "values": dict(r.values),
                "figures": [f.name for f in r.figures],
            }
            for r in report.rows
        ],
        "errata": [e.__dict__ for e in report.errata],
        "coverage": [
            {"thesis": c.thesis, "items": c.items, "rows": list(c.rows), "reason": c.reason}
            for c in report.coverage
        ],
    }
