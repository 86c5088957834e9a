"""The product's text describes the product as it is: README.md, the documentation site (docs/), the
package's docstrings and comments, the examples and the benchmarks hold no history (issue numbers,
revision hashes, merges, branches, earlier versions; that goes in CHANGELOG.md). The README stays short
and its set-up commands are the ones CI runs; the tutorials run and print what they say."""

import contextlib
import io
import os
import re
from pathlib import Path

import pytest

from quadtrack import output

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
README_MAX_LINES = 200

HISTORY = {
    "an issue or item number": r"\b(?:issue|item)s?\s+#?\d+",
    "a revision hash": r"(?<![\w.+-])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}(?![\w.+-])",
    "a revision named by a word": r"\b(?:commit|revision|rev)\s+[0-9a-f]{7,40}\b",
    "a merge": r"\bmerg(?:e|es|ing)\b|\b(?:was|were|been|be|got|is|are)\s+merged\b",
    "a branch": r"\b(?:on|from|of|in) the [\w-]+ branch\b|\bbranches\b",
    "an earlier version": r"\bprevious (?:version|revision|release|table)s?\b|\bthe defaults then\b|"
    r"\bbefore (?:they|it) became\b|\bwhen this was measured\b|\bin this version\b",
}
PATTERN = re.compile("|".join(f"(?:{p})" for p in HISTORY.values()), re.IGNORECASE)


def product_files() -> list:
    """The text a user reads: README, docs, the package's sources, the examples and the benchmarks."""
    files = [README, *sorted((ROOT / "docs").rglob("*.md")), ROOT / "mkdocs.yml", ROOT / "CITATION.cff"]
    for folder, suffixes in (("src", (".py",)), ("examples", (".py", ".toml", ".md")), ("benchmarks", (".py",))):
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
        "the previous version's table",
        "with the seed-tuned gains (the defaults then)",
        "measured before they became the defaults",
    ],
)
def test_the_pattern_finds_history(sentence):
    assert history_in(sentence), sentence


@pytest.mark.parametrize(
    "sentence",
    [
        "c1 = 6.890059812871998e-06",
        "one branch per record, written out as an if",
        "overrides merged key by key",
        "color:#222",
        "1224.7 rad/s, 20 000 control steps",
        "this version reads format 2",
        "`--baseline REV` runs another revision's kernel",
    ],
)
def test_the_pattern_spares_the_product(sentence):
    assert not history_in(sentence), sentence


def test_the_product_text_holds_no_history():
    found = [
        f"{path.relative_to(ROOT)}:{line}: {match!r}"
        for path in product_files()
        if path.exists()
        for line, match in history_in(path.read_text(encoding="utf-8"))
    ]
    assert not found, "history belongs in CHANGELOG.md:\n" + "\n".join(found)


def test_the_readme_is_short():
    lines = README.read_text(encoding="utf-8").count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines; at most {README_MAX_LINES}"


def test_the_readmes_test_command_is_the_one_ci_runs():
    readme = README.read_text(encoding="utf-8")
    commands = re.findall(r"```bash\n(.*?)\n```", readme, re.S)[:2]
    install, test = commands
    assert install.endswith("quadtrack reproduce") and "pip install ." in install
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert test in ci.splitlines(), "the README's test command is not a line of .ci/run"


def test_the_changelog_starts_with_the_current_version():
    import tomllib

    import quadtrack

    version = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    assert quadtrack.__version__ == version
    first = re.search(r"^## \[(\d+\.\d+\.\d+)\] - \d{4}-\d{2}-\d{2}$", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert first and first.group(1) == version


TUTORIAL = re.compile(r"```python\n(.*?)```\n\nIt prints \(the tests run this block and compare\):\n\n```text\n(.*?)```", re.S)


@pytest.mark.parametrize("name", ["reproduce", "own-controller", "montecarlo"])
def test_the_tutorial_runs_and_prints_what_it_says(name, monkeypatch):
    """Each tutorial's code block runs (from the repository's root) and prints its text block; with
    QUADTRACK_WRITE_DOCS=1 the printed text is written into the page."""
    page = ROOT / "docs" / "tutorials" / f"{name}.md"
    text = page.read_text(encoding="utf-8")
    match = TUTORIAL.search(text)
    assert match, f"{page.name} has no code block followed by its output"
    monkeypatch.chdir(ROOT)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(match.group(1), str(page), "exec"), {"__name__": "__tutorial__"})
    if os.environ.get("QUADTRACK_WRITE_DOCS") == "1":
        output.write_text(page, text[: match.start(2)] + printed.getvalue() + text[match.end(2) :], force=True)
        match = TUTORIAL.search(page.read_text(encoding="utf-8"))
    assert printed.getvalue() == match.group(2), (
        f"{page.name} prints otherwise: regenerate it with QUADTRACK_WRITE_DOCS=1 pytest tests/test_product_text.py"
    )
