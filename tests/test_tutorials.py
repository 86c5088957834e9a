"""The tutorials (docs/tutorials/*.py, jupytext percent scripts) run, and their pages on the site
(docs/tutorials/*.md) are the scripts with what each cell prints: executed here, cell by cell, and
compared. ``QUADTRACK_WRITE_DOCS=1 pytest tests/test_tutorials.py`` rewrites the pages."""

import contextlib
import io
import os
import re
from pathlib import Path

import pytest

from quadtrack.results import output

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = ROOT / "docs" / "tutorials"
NAMES = ("reproduce", "own-controller", "montecarlo")
CELL = re.compile(r"^# %%(?: \[(\w+)\])?[^\n]*\n", re.M)
HEADER = re.compile(r"\A# ---\n(?:#.*\n)*?# ---\n")


def cells(script: str) -> list:
    """(kind, text) of each cell of a percent script: "markdown" (its comment marks removed) or "code"."""
    body = HEADER.sub("", script)
    marks = list(CELL.finditer(body))
    out = []
    for mark, end in zip(marks, [*marks[1:], None], strict=True):
        text = body[mark.end() : end.start() if end else len(body)].strip("\n")
        if mark.group(1) == "markdown":
            out.append(("markdown", "\n".join(re.sub(r"^# ?", "", line) for line in text.splitlines())))
        else:
            out.append(("code", text))
    return out


def page(name: str) -> str:
    """The tutorial's page: its markdown cells, its code cells and what each prints, run from the root."""
    script = TUTORIALS / f"{name}.py"
    parts = [
        f"<!-- Generated from docs/tutorials/{name}.py by tests/test_tutorials.py; do not edit by hand.",
        "     Regenerate with QUADTRACK_WRITE_DOCS=1 pytest tests/test_tutorials.py -->",
        "",
    ]
    scope = {"__name__": "__tutorial__"}
    for i, (kind, text) in enumerate(cells(script.read_text(encoding="utf-8"))):
        if kind == "markdown":
            parts += [text, ""]
            if i == 0:
                parts += [
                    f"The script is [`docs/tutorials/{name}.py`]({name}.py): run it from the repository's root",
                    f"with `python docs/tutorials/{name}.py`, or open it as a notebook (`jupytext --to ipynb`).",
                    "",
                ]
            continue
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(text, str(script), "exec"), scope)
        parts += ["```python", text, "```", ""]
        if printed.getvalue():
            parts += ["```text", printed.getvalue().rstrip("\n"), "```", ""]
    return "\n".join(parts).rstrip("\n") + "\n"


def test_cells_split_a_percent_script():
    script = "# ---\n# jupyter:\n# ---\n\n# %% [markdown]\n# # Title\n#\n# text\n\n# %%\nx = 1\n\n# %%\nprint(x)\n"
    assert cells(script) == [("markdown", "# Title\n\ntext"), ("code", "x = 1"), ("code", "print(x)")]


@pytest.mark.parametrize("name", NAMES)
def test_the_tutorial_runs_and_its_page_shows_what_it_prints(name, monkeypatch):
    monkeypatch.chdir(ROOT)
    text = page(name)
    target = TUTORIALS / f"{name}.md"
    if os.environ.get("QUADTRACK_WRITE_DOCS") == "1":
        output.write_text(target, text, force=True)
    assert "```text" in text, f"{name}.py prints nothing"
    assert target.exists() and target.read_text(encoding="utf-8") == text, (
        f"docs/tutorials/{name}.md is out of date: regenerate it with "
        "QUADTRACK_WRITE_DOCS=1 pytest tests/test_tutorials.py"
    )
