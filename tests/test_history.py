"""The product's text describes the product as it is. README.md, the documentation site (docs/), the
examples and the benchmarks' text hold no history: no issue or item numbers, revision hashes, merges,
branches or earlier versions. That goes in CHANGELOG.md."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

HISTORY = {
    "an issue or item number": r"\b(?:issue|item)s?\s+#?\d+",
    "a revision hash": r"(?<![\w.+/#-])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}(?![\w.+-])",
    "a revision named by a word": r"\b(?:commit|revision|rev)\s+[0-9a-f]{7,40}\b",
    "a merge": r"\bmerg(?:e|es|ing)\b|\b(?:was|were|been|be|got|is|are)\s+merged\b",
    "a branch": r"\b(?:on|from|of|in) the [\w-]+ branch\b|\bbranch(?:es)?\b",
    "an earlier version": r"\bprevious (?:version|revision|release|table)s?\b|\bthe defaults then\b|"
    r"\bbefore (?:they|it) became\b|\bwhen this was measured\b|\bin this version\b|\bbefore the merge\b",
}
PATTERN = re.compile("|".join(f"(?:{p})" for p in HISTORY.values()), re.IGNORECASE)


def product_files() -> list:
    """The text a user reads: the README, the site's pages and sources, the examples, the benchmarks."""
    files = [ROOT / "README.md", ROOT / "mkdocs.yml", ROOT / "CITATION.cff"]
    files += sorted(p for p in (ROOT / "docs").rglob("*") if p.suffix in (".md", ".py"))
    for folder, suffixes in (("examples", (".py", ".toml", ".md")), ("benchmarks", (".py",))):
        files += sorted(p for p in (ROOT / folder).rglob("*") if p.suffix in suffixes)
    return files


def history_in(text: str) -> list:
    """(line number, match) of every history pattern in ``text``."""
    return [(i, m.group(0)) for i, line in enumerate(text.splitlines(), 1) for m in PATTERN.finditer(line)]


@pytest.mark.parametrize(
    "sentence",
    [
        "Robust prescribed performance (issue 11)",
        "issue 11's floor is met",
        "the robust tuning (item 9)",
        "measured against 15f6591 in one invocation",
        "at ba92d50 the run took 21.7 ms",
        "the same run before the merge",
        "the proposed controller, after merging",
        "once the robust funnel was merged",
        "measured on the robust-funnel branch",
        "a branch of the project",
        "the previous version's table",
        "with the paper-tuned gains (the defaults then)",
        "measured before they became the defaults",
    ],
)
def test_the_pattern_finds_history(sentence):
    assert history_in(sentence), sentence


@pytest.mark.parametrize(
    "sentence",
    [
        "c1 = 6.890059812871998e-06",
        "color:#222",
        "1224.7 rad/s, 20 000 control steps",
        "this version reads format 2",
        "`--baseline REV` runs another revision's kernel",
        "see [the guide](../envs.md#the-observation-and-the-action)",
        "overrides replace key by key",
    ],
)
def test_the_pattern_spares_the_product(sentence):
    assert not history_in(sentence), sentence


def test_the_product_text_holds_no_history():
    found = [
        f"{path.relative_to(ROOT)}:{line}: {match!r}"
        for path in product_files()
        for line, match in history_in(path.read_text(encoding="utf-8"))
    ]
    assert len(product_files()) > 40
    assert not found, "history belongs in CHANGELOG.md:\n" + "\n".join(found)
