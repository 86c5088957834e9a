"""The package's folders are layers: a module imports only from its own folder or from a layer below
it, and the modules' imports have no cycle (docs/architecture.md draws the layers)."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "quadtrack"

LAYERS = (
    "_version",
    "core",
    "scenario",
    "model",
    "control",
    "simulation",
    "config",
    "results",
    "montecarlo",
    "studies",
    "reports",
    "objects",
    "envs",
    "adapters",
    "api",
    "cli",
    "__main__",
    "__init__",
)
"""The package's rooms, lowest first: a folder or one of the few top-level modules."""


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(name: str) -> set:
    """The package's modules that module ``name`` imports, anywhere in it (a function's import too),
    but for the type checker's (``if TYPE_CHECKING:``), which never run."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text())
    typing_only = {
        id(n)
        for block in ast.walk(tree)
        if isinstance(block, ast.If) and getattr(block.test, "id", "") == "TYPE_CHECKING"
        for n in ast.walk(block)
    }
    found = set()
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            found |= {a.name.removeprefix("quadtrack.") for a in node.names if a.name.startswith("quadtrack.")}
        elif isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("quadtrack")):
            if node.level:
                base = package.split(".") if package else []
                base = base[: len(base) - node.level + 1] if node.level > 1 else base
                target = ".".join([*base, *([node.module] if node.module else [])])
            else:
                target = node.module.removeprefix("quadtrack").lstrip(".")
            for alias in node.names:
                sub = f"{target}.{alias.name}".lstrip(".")
                found.add(sub if sub in MODULES else target)
    return found - {name}


def _room(name: str) -> str:
    return name.split(".")[0] if name else "__init__"


GRAPH = {name: _imports(name) for name in MODULES}


def test_every_room_has_a_layer():
    assert {_room(n) for n in MODULES} == set(LAYERS)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_a_module_imports_nothing_from_a_layer_above_its_own(name):
    rank = LAYERS.index(_room(name))
    above = sorted(t for t in GRAPH[name] if LAYERS.index(_room(t)) > rank)
    assert not above, f"{name} ({_room(name)}) imports from above: {above}"


def test_the_imports_have_no_cycle():
    state: dict = {}

    def visit(name, path):
        state[name] = "open"
        for target in sorted(GRAPH[name]):
            assert state.get(target) != "open", "import cycle: " + " -> ".join([*path, name, target])
            if target not in state:
                visit(target, [*path, name])
        state[name] = "done"

    for name in sorted(GRAPH):
        if name not in state:
            visit(name, [])


def test_the_rule_sees_a_climbing_import(tmp_path, monkeypatch):
    """The rule can fail: a line importing the Python API from the core is a climb it names."""
    core = MODULES["core.jit"]
    text = core.read_text() + "\nfrom ..api import simulate\n"
    fake = tmp_path / "quadtrack" / "core" / "jit.py"
    fake.parent.mkdir(parents=True)
    fake.write_text(text)
    monkeypatch.setitem(MODULES, "core.jit", fake)
    assert "api" in _imports("core.jit")


LONGEST = 60
"""Lines of the longest function the package may hold (docstring included): short enough to read at once."""


def test_no_function_is_longer_than_a_screen():
    long = [
        f"{name}.{node.name} ({node.end_lineno - node.lineno + 1} lines)"
        for name, path in MODULES.items()
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno + 1 > LONGEST
    ]
    assert not long, long
