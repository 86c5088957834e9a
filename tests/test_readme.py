"""The README's results are this code's results: its tables are regenerated from a run and compared."""

import os
import re
from pathlib import Path

from quadtrack import output
from quadtrack.cli.reproduce import CONTROLLERS, reproduced
from quadtrack.metrics import DEFINITIONS
from quadtrack.reports.tables import markdown_claims, markdown_table, study_claims
from quadtrack.scenarios import scenario_config
from quadtrack.study import run_study

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCK = re.compile(r"(<!-- results:start[^>]*-->\n)(.*?)(<!-- results:end -->)", re.S)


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


def test_readme_results_are_those_of_quadtrack_reproduce():
    text = README.read_text(encoding="utf-8")
    match = BLOCK.search(text)
    assert match, "README.md has no <!-- results:start --> ... <!-- results:end --> block"
    block = _results_block()
    if os.environ.get("QUADTRACK_WRITE_DOCS") == "1":
        output.write_text(README, text[: match.start(2)] + block + text[match.end(2) :], force=True)
        text = README.read_text(encoding="utf-8")
    assert BLOCK.search(text).group(2) == block, (
        "README.md's results are out of date: regenerate them with QUADTRACK_WRITE_DOCS=1 pytest tests/test_readme.py"
    )


def test_reproduce_flies_every_preset():
    from quadtrack.control.presets import PRESETS

    assert sorted(CONTROLLERS) == sorted(PRESETS), "a new preset must get a row in quadtrack reproduce"


def test_the_spelled_out_example_is_the_seed_scenario():
    from quadtrack import config

    example = config.load(README.parent / "examples" / "seed_disturbed.toml")
    assert example.model_dump() == scenario_config("disturbed", "ppstsmc").model_dump()


def test_the_readmes_python_block_runs_and_prints_what_it_says(capsys):
    text = README.read_text(encoding="utf-8")
    code = re.search(r"## From Python\n\n```python\n(.*?)```", text, re.S).group(1)
    scope = {}
    exec(code, scope)
    printed = capsys.readouterr().out.split()
    claimed = re.search(r"# (ok \d\.\d+)\.\.\.", code).group(1).split()
    assert printed[0] == claimed[0] and printed[1].startswith(claimed[1])
    assert scope["plant"].t == 1.0 and scope["controller"].status_name == "ok"
