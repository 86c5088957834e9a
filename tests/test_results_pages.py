"""The results pages' tables are this code's results: the blocks of docs/results/paper.md and
docs/results/realistic.md are regenerated from ``quadtrack reproduce``'s study and compared
(``QUADTRACK_WRITE_DOCS=1 pytest tests/test_results_pages.py`` rewrites them)."""

import os
import re
from pathlib import Path

from quadtrack.api import simulate_grid
from quadtrack.cli.reproduce import CONTROLLERS, realistic, reproduced
from quadtrack.reports.tables import markdown_claims, markdown_table, study_claims
from quadtrack.results import output
from quadtrack.simulation.metrics import DEFINITIONS

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


def _block(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- {name}:start[^>]*-->\n)(.*?)(<!-- {name}:end -->)", re.S)


def _results_block() -> str:
    study = simulate_grid(reproduced(), record=False)
    results = study.results()
    parts = [f"**{s}** (ours, the paper's figure in brackets):\n\n{markdown_table(s, r)}" for s, r in results.items()]
    parts.append(
        "**The paper's claim**, ratio baseline / proposed per column (> 1: the proposed controller "
        f"is better):\n\n{markdown_claims(study_claims(results))}"
    )
    parts.append("Definitions: " + "; ".join(f"*{k}*: {v}" for k, v in DEFINITIONS.items()) + ".")
    return "\n\n".join(parts) + "\n"


def _realistic_block() -> str:
    results = simulate_grid(realistic(), record=False).results()
    return "\n\n".join(f"**{s}**:\n\n{markdown_table(s, r)}" for s, r in results.items()) + "\n"


def _check(page: Path, name: str, block: str) -> None:
    """``page``'s block ``name`` is ``block`` (written there with QUADTRACK_WRITE_DOCS=1)."""
    pattern = _block(name)
    text = page.read_text(encoding="utf-8")
    match = pattern.search(text)
    assert match, f"{page.name} has no {name} block"
    if os.environ.get("QUADTRACK_WRITE_DOCS") == "1":
        output.write_text(page, text[: match.start(2)] + block + text[match.end(2) :], force=True)
        text = page.read_text(encoding="utf-8")
    assert pattern.search(text).group(2) == block, (
        f"{page.relative_to(ROOT)} is out of date: regenerate it with "
        "QUADTRACK_WRITE_DOCS=1 pytest tests/test_results_pages.py"
    )


def test_the_seed_tables_are_those_of_quadtrack_reproduce():
    _check(RESULTS / "paper.md", "results", _results_block())


def test_the_realistic_tables_are_those_of_quadtrack_reproduce():
    _check(RESULTS / "realistic.md", "realistic", _realistic_block())


def test_a_results_page_names_the_command_that_regenerates_it():
    """Every results page shows, in a bash block, a command of quadtrack, a benchmark or a tool."""
    pages = sorted(RESULTS.glob("*.md"))
    assert len(pages) >= 6
    for page in pages:
        blocks = re.findall(r"```bash\n(.*?)```", page.read_text(encoding="utf-8"), re.S)
        commands = [line for b in blocks for line in b.splitlines() if re.match(r"(quadtrack|python) ", line)]
        assert commands, f"{page.name} names no command that regenerates it"


def test_reproduce_flies_every_preset_of_the_compared_controllers():
    from quadtrack.control.controllers import CONTROLLERS as NAMED
    from quadtrack.control.controllers import split_name
    from quadtrack.control.presets import PRESETS

    compared = [n for n in PRESETS if NAMED[split_name(n)[0]].compared]
    assert sorted(CONTROLLERS) == sorted(compared), "a new preset must get a row in quadtrack reproduce"
    assert "lqr" in PRESETS and "lqr" not in CONTROLLERS


def test_the_spelled_out_example_is_the_seed_scenario():
    from quadtrack import config

    example = config.load(ROOT / "examples" / "paper_disturbed.toml")
    assert example.model_dump() == reproduced()["disturbed"]["ppstsmc"].model_dump()
