"""The README: short, its set-up commands the ones CI runs, its examples run and print what they say,
its links land on files, and the version it releases is the changelog's first."""

import re
import tomllib
from pathlib import Path

import quadtrack

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
MAX_LINES = 200


def _text() -> str:
    return README.read_text(encoding="utf-8")


def test_the_readme_is_short():
    lines = _text().count("\n")
    assert 60 < lines <= MAX_LINES, f"README.md has {lines} lines; at most {MAX_LINES}"


def test_the_readmes_set_up_commands_come_first_and_ci_runs_the_test_one():
    text = _text()
    install, test = re.findall(r"```bash\n(.*?)\n```", text, re.S)[:2]
    assert text.index(install) < text.index("## ")
    assert "pip install ." in install and install.endswith("quadtrack reproduce")
    assert test.endswith("python -m pytest")
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert test in ci.splitlines(), "the README's test command is not a line of .ci/run"


def test_the_readmes_python_block_runs_and_prints_what_it_says(capsys):
    code = next(b for b in re.findall(r"```python\n(.*?)```", _text(), re.S) if "quadtrack.simulate(" in b)
    scope: dict = {}
    exec(code, scope)
    printed = capsys.readouterr().out.split()
    claimed = re.search(r"# (ok \d\.\d+)\.\.\.", code).group(1).split()
    assert printed[0] == claimed[0] and printed[1].startswith(claimed[1])
    assert scope["plant"].t == 1.0 and scope["controller"].status_name == "ok"


def test_the_readmes_gymnasium_block_takes_a_step():
    code = next(b for b in re.findall(r"```python\n(.*?)```", _text(), re.S) if "gym.make" in b)
    scope: dict = {}
    exec(code, scope)
    assert scope["obs"].shape == scope["env"].observation_space.shape
    assert scope["reward"] < 0.0 and not scope["terminated"] and scope["info"]["t"] > 0.0


def test_the_readmes_links_and_figure_exist():
    targets = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", _text())
    local = [t for t in targets if not t.startswith("http")]
    assert len(local) > 20
    missing = [t for t in local if not (ROOT / t).exists()]
    assert not missing, f"README.md links to missing files: {missing}"
    assert "docs/img/tracked-funnel.png" in local


def test_the_release_is_the_changelogs_first_version_and_the_citations():
    version = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    assert quadtrack.__version__ == version
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    first = re.search(r"^## \[(\d+\.\d+\.\d+)\] - (\d{4}-\d{2}-\d{2})$", changelog, re.M)
    assert first and first.group(1) == version
    citation = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert f"version: {version}\n" in citation and f'date-released: "{first.group(2)}"' in citation
