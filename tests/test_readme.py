"""The README's results are this code's results: its tables are regenerated from a run and compared."""

import os
import re
from pathlib import Path

from quadtrack import output
from quadtrack.cli.reproduce import CONTROLLERS, realistic, reproduced
from quadtrack.metrics import DEFINITIONS
from quadtrack.reports.tables import markdown_claims, markdown_table, study_claims
from quadtrack.study import run_study

README = Path(__file__).resolve().parents[1] / "README.md"


def _block(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- {name}:start[^>]*-->\n)(.*?)(<!-- {name}:end -->)", re.S)


BLOCK, REALISTIC_BLOCK = _block("results"), _block("realistic")


def _results_block() -> str:
    study = run_study(reproduced(), record=False)
    results = study.results()
    parts = [f"**{s}** (ours, the seed's figure in brackets):\n\n{markdown_table(s, r)}" for s, r in results.items()]
    parts.append(
        "**The seed's claim**, ratio baseline / proposed per column (> 1: the proposed controller "
        f"is better):\n\n{markdown_claims(study_claims(results))}"
    )
    parts.append("Definitions: " + "; ".join(f"*{k}*: {v}" for k, v in DEFINITIONS.items()) + ".")
    return "\n\n".join(parts) + "\n"


def _realistic_block() -> str:
    results = run_study(realistic(), record=False).results()
    return "\n\n".join(f"**{s}**:\n\n{markdown_table(s, r)}" for s, r in results.items()) + "\n"


def _check(pattern: re.Pattern, block: str) -> None:
    """README's block of ``pattern`` is ``block`` (written there with QUADTRACK_WRITE_DOCS=1)."""
    text = README.read_text(encoding="utf-8")
    match = pattern.search(text)
    assert match, f"README.md has no {pattern.pattern} block"
    if os.environ.get("QUADTRACK_WRITE_DOCS") == "1":
        output.write_text(README, text[: match.start(2)] + block + text[match.end(2) :], force=True)
        text = README.read_text(encoding="utf-8")
    assert pattern.search(text).group(2) == block, (
        "README.md's results are out of date: regenerate them with QUADTRACK_WRITE_DOCS=1 pytest tests/test_readme.py"
    )


def test_readme_results_are_those_of_quadtrack_reproduce():
    _check(BLOCK, _results_block())


def test_readme_realistic_results_are_those_of_quadtrack_reproduce():
    _check(REALISTIC_BLOCK, _realistic_block())


def test_reproduce_flies_every_preset():
    from quadtrack.control.presets import PRESETS

    assert sorted(CONTROLLERS) == sorted(PRESETS), "a new preset must get a row in quadtrack reproduce"


def test_the_spelled_out_example_is_the_seed_scenario():
    from quadtrack import config

    example = config.load(README.parent / "examples" / "seed_disturbed.toml")
    assert example.model_dump() == reproduced()["disturbed"]["ppstsmc"].model_dump()


def test_the_readmes_python_block_runs_and_prints_what_it_says(capsys):
    text = README.read_text(encoding="utf-8")
    code = re.search(r"## From Python\n\n```python\n(.*?)```", text, re.S).group(1)
    scope = {}
    exec(code, scope)
    printed = capsys.readouterr().out.split()
    claimed = re.search(r"# (ok \d\.\d+)\.\.\.", code).group(1).split()
    assert printed[0] == claimed[0] and printed[1].startswith(claimed[1])
    assert scope["plant"].t == 1.0 and scope["controller"].status_name == "ok"
