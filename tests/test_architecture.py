"""The worked examples of docs/architecture.md compile and do what the document says: a reaching law is one
function and one record, a plant one module and one record, and the dispatch follows the records."""

import re
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from quadtrack.config import plant as plant_config
from quadtrack.config.kinds import choose
from quadtrack.control import reaching
from quadtrack.control.cascade_slots import G_R0, N_GAIN
from quadtrack.control.reaching import LAWS
from quadtrack.core.layout import N_PLANT, P_ARM, P_FMAX, P_FMIN, P_KYAW
from quadtrack.core.piece import Table, dispatcher
from quadtrack.model import plants
from quadtrack.model.plants import N_PLANT_STATE

ARCHITECTURE = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"


def blocks(heading: str) -> list:
    """The Python code blocks of the section under ``heading``."""
    text = ARCHITECTURE.read_text(encoding="utf-8")
    section = text[text.index(heading) + len(heading) :]
    section = section[: section.index("\n#")]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_a_reaching_law_is_one_function_and_one_record():
    function, record = blocks("### A reaching law: one function and one record")
    scope = dict(vars(reaching))  # written in control/reaching.py: its names
    exec(function, scope)
    piece = eval(record, scope)
    table = Table(LAWS.kind, LAWS.pieces + (piece,), LAWS.unknown)
    assert table.names[-1] == "boundary_layer" and piece.code == len(LAWS.pieces)
    g = np.zeros(N_GAIN)
    g[G_R0], g[G_R0 + 1] = 2.0, 0.5
    assert table.dispatch(piece.code, 0.1, 0.0, g, 0.0) == pytest.approx((-0.4, 0.0, True))  # -k s / phi
    assert table.dispatch(piece.code, -3.0, 0.0, g, 0.0)[0] == 2.0  # saturated at k
    assert table.dispatch(0, 0.1, 0.0, g, 0.0) == LAWS.dispatch(0, 0.1, 0.0, g, 0.0)  # the others unchanged


def test_a_plant_is_one_module_and_one_record(monkeypatch):
    module, record, section = blocks("### A plant: one module and one record")
    weak_rotor = types.ModuleType("quadtrack.model.weak_rotor")
    weak_rotor.__package__ = "quadtrack.model"
    monkeypatch.setitem(sys.modules, weak_rotor.__name__, weak_rotor)
    exec(module, vars(weak_rotor))
    piece = eval(record, {**vars(plants), "weak_rotor": weak_rotor})
    pieces = plants.PLANTS.pieces + (piece,)
    actuate = dispatcher({p.code: p.module.actuate for p in pieces}, plants._unknown_actuate)
    p = np.zeros(N_PLANT)
    p[[P_ARM, P_KYAW, P_FMIN, P_FMAX]] = 0.2, 0.2, 0.0, 15.0
    f, u, ps = np.zeros(4), np.zeros(4), np.zeros(N_PLANT_STATE)
    assert not actuate(piece.code, ps, p, np.full(4, 5.0), f, u)
    assert f.tolist() == [4.0, 5.0, 5.0, 5.0] and u[0] == 19.0
    actuate(0, ps, p, np.full(4, 5.0), f, u)
    assert f.tolist() == [5.0] * 4  # the paper's plant unchanged
    for name in ("reset", "advance", "measure_state", "measurement_of"):
        assert getattr(weak_rotor, name) is getattr(plants.paper_plant, name)
    scope = dict(vars(plant_config))
    exec(section, scope)
    sections = {**plant_config.PLANT_SECTIONS, "weak_rotor": scope["WeakRotorPlantConfig"]}
    chosen = choose(sections, "paper", {"kind": "weak_rotor", "rotor_max": 15.0})
    assert chosen.kind == "weak_rotor" and chosen.array()[[P_FMIN, P_FMAX, P_KYAW]].tolist() == [0.0, 15.0, 0.2]


def test_the_kernels_cache_key_reads_every_layer_with_compiled_code():
    """docs/architecture.md: an edited piece recompiles the kernel. The key's digest reads the pieces of
    every layer (a digest of core/ alone let a cached kernel fly a stale cascade), and no module without
    compiled code."""
    from quadtrack.core.jit import compiled_sources

    names = set(compiled_sources())
    pieces = {"control/cascade.py", "control/indi.py", "model/rigid_body.py", "scenario/references.py"}
    assert pieces | {"core/layout.py", "core/piece.py", "simulation/kernel.py"} <= names
    assert "config/schema.py" not in names and "api.py" not in names
