"""The report's inventory of numbered figures and tables is the theses' own: every figure and
table of their Lists of Figures and Tables (``tests/data/thesis_lists``, the lists as the OCR
text of each thesis prints them) is named by exactly one item of ``[[meta.inventory]]``, and
the inventory names nothing else."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

from biped.report.reproduce import Coverage
from biped.robots.theses import inventory

LISTS = Path(__file__).parents[1] / "data" / "thesis_lists"

# An inventory token: "Fig. 3.4", "Figs. 6.2-6.49", "Table 3.1", "Tables 6.1-6.2" ("§6.3" and
# "§3.5.2's gains" name sections, not numbered items).
_TOKEN = re.compile(r"^(Figs?\.|Tables?) ([0-9A-Z]+)\.(\d+)(?:-([0-9A-Z]+)\.(\d+))?$")

# Seed 001's OCR lost the labels of two list entries: the line after "Fig. 3.10" and the one
# after "Fig. 3.13" carry a caption and no number (checked below).
_LOST_LABELS = (("3", 11), ("3", 14))


def _expand(items: str) -> list[tuple[str, str, int]]:
    found: list[tuple[str, str, int]] = []
    for token in (t.strip() for t in items.split(",")):
        match = _TOKEN.match(token)
        if match is None:
            assert token.startswith("§"), token
            continue
        kind = "fig" if match.group(1).startswith("Fig") else "table"
        chapter, first = match.group(2), int(match.group(3))
        last = first
        if match.group(4) is not None:
            assert match.group(4) == chapter, token  # a range stays in one chapter
            last = int(match.group(5))
        assert last >= first, token
        found += [(kind, chapter, n) for n in range(first, last + 1)]
    return found


def _seed_000() -> set[tuple[str, str, int]]:
    text = (LISTS / "seed_000.txt").read_text(encoding="utf-8")
    figures = {("fig", c, int(n)) for c, n in re.findall(r"^(\d+)\.(\d+)\.?\s", text, re.M)}
    tables = {("table", c, int(n)) for c, n in re.findall(r"^Table (\d+)\.(\d+) ", text, re.M)}
    return figures | tables


def _seed_001() -> set[tuple[str, str, int]]:
    text = (LISTS / "seed_001.txt").read_text(encoding="utf-8")
    lines = text.splitlines()
    figures = {("fig", c, int(n)) for c, n in re.findall(r"Fig\. ?([0-9A])\.(\d+)", text)}
    tables = {("table", c, int(n)) for c, n in re.findall(r"Table (\d+)\.(\d+)", text)}
    for chapter, number in _LOST_LABELS:
        # The lost label sits on the one line between its neighbours, and that line's
        # caption is one a labelled figure of the list prints (Fig. 3.17's, 3.20's ...).
        before = next(
            i for i, s in enumerate(lines) if s.startswith(f"Fig. {chapter}.{number - 1}\t")
        )
        after = next(
            i for i, s in enumerate(lines) if s.startswith(f"Fig. {chapter}.{number + 1}\t")
        )
        assert after - before == 2, (chapter, number)
        caption = lines[before + 1].strip()
        assert caption and "Fig." not in caption
        assert any(s.startswith("Fig. ") and caption in s for s in lines), caption
        figures.add(("fig", chapter, number))
    return figures | tables


@pytest.mark.parametrize(
    ("thesis", "parse", "figures", "tables"),
    [("seed 000", _seed_000, 80, 4), ("seed 001", _seed_001, 130, 5)],
)
def test_the_inventory_is_the_theses_lists_of_figures_and_tables(
    thesis: str, parse: object, figures: int, tables: int
) -> None:
    assert callable(parse)
    listed: set[tuple[str, str, int]] = parse()
    # The parse itself: the lists' sizes as counted by hand (seed 000: 6 + 3 + 22 + 49
    # figures; seed 001: 8 + 5 + 62 + 26 + 28 + 1).
    assert sum(k == "fig" for k, _, _ in listed) == figures
    assert sum(k == "table" for k, _, _ in listed) == tables
    named = Counter(n for item in inventory() if item.thesis == thesis for n in _expand(item.items))
    assert [n for n, count in named.items() if count > 1] == []  # each in one item only
    assert sorted(listed - set(named)) == []  # every listed figure and table has an item
    assert sorted(set(named) - listed) == []  # and the inventory invents none


def test_an_inventory_item_expands_to_the_numbers_it_names() -> None:
    assert _expand("Fig. 3.32, §3.5.2's gains, Figs. 3.33-3.35, Table 3.3") == [
        ("fig", "3", 32),
        ("fig", "3", 33),
        ("fig", "3", 34),
        ("fig", "3", 35),
        ("table", "3", 3),
    ]
    assert _expand("Fig. A.1") == [("fig", "A", 1)]
    # A dropped item is caught: the inventory without Figs. 4.19-4.22 misses four figures.
    short = [c for c in inventory() if c.items != "Figs. 4.19-4.22"]
    named = {n for item in short if item.thesis == "seed 000" for n in _expand(item.items)}
    assert sorted(_seed_000() - named) == [("fig", "4", n) for n in range(19, 23)]
    assert isinstance(short[0], Coverage)
