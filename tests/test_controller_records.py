"""The contract of a named controller's record (control/controllers.py), walked alike for every record:
it builds, its label and colour are its own, every gain set fits the tuning space, it flies; and adding
a named controller from existing pieces is one record, from which every table derives."""

import dataclasses
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import quadtrack
from quadtrack.config import Config
from quadtrack.control import controllers as C
from quadtrack.control import presets
from quadtrack.control.geometric import ATTITUDE_NAMES
from quadtrack.control.ranges import LOOPS
from quadtrack.reports import figures, labels
from quadtrack.studies.paper import scenario_config

RECORDS = tuple(C.CONTROLLERS.values())
NAMES = tuple(C.CONTROLLERS)
FLIGHT = 2.0
"""Duration (s) of each record's short run: the realistic gain sets, tuned for lagging rotors, close the z error
more slowly (their mean |e_z| over 1 s is 0.37-0.39 m, over 2 s 0.12-0.28 m)."""


def _variants(r: C.Named) -> list:
    """The presets a record yields besides its base."""
    return [f"{r.name}-{s}" for s in r.gain_sets if s != C.ROBUST] + [f"{r.name}-{i}" for i in r.ablations]


@pytest.mark.parametrize("r", RECORDS, ids=NAMES)
def test_a_record_builds_its_base_and_every_variant(r):
    """Every gain set builds a design of the record's attitude errors; every preset of it is in PRESETS
    and says what it is on top of the record's description."""
    assert r.attitude in ATTITUDE_NAMES and r.description and r.reference
    for gains in r.gain_sets.values():
        d = presets.build(r, gains)
        assert (d.name, d.attitude, d.description) == (r.name, r.attitude, r.description)
    assert presets.design(r.name).outer == presets.build(r, r.gain_sets[C.ROBUST]).outer
    for name in _variants(r):
        d = presets.design(name)
        assert d.name == name and d.description.startswith(f"{r.description}; ")


@pytest.mark.parametrize("r", RECORDS, ids=NAMES)
def test_a_record_has_its_own_label_and_a_valid_colour(r):
    others = [o for o in RECORDS if o is not r]
    assert r.label and r.label not in {o.label for o in others}
    assert re.fullmatch(r"#[0-9A-F]{6}", r.colour), r.colour
    taken = {o.colour for o in others} | set(figures.VARIANT_COLOURS.values()) | set(figures._SPARE)
    assert r.colour not in taken
    assert labels.label(r.name) == r.label and figures.style(r.name) == {"color": r.colour, "linestyle": "-"}


@pytest.mark.parametrize("r", RECORDS, ids=NAMES)
def test_every_gain_set_fits_the_tuning_space(r):
    """The default set is there, every set is a known one, and per loop its gains are the space's, each
    inside its closed range. (Four paper-tuned gains sit on a range's edge: eerl's inner c = 200 and
    alpha = 100, ifpprl's outer L = 300 and inner k1 = 0.05; the search was bounded there.)"""
    assert C.ROBUST in r.gain_sets and set(r.gain_sets) <= set(C.GAIN_SETS)
    assert tuple(r.space) == LOOPS
    for gain_set, gains in r.gain_sets.items():
        assert tuple(gains) == LOOPS
        for loop in LOOPS:
            assert list(gains[loop]) == list(r.space[loop]), (gain_set, loop)
            outside = {g: v for g, v in gains[loop].items() if v not in r.space[loop][g]}
            assert not outside, (gain_set, loop, outside)


def test_the_records_on_a_range_edge_are_those_named():
    edges = {
        (n, s, lp, g)
        for n, r in C.CONTROLLERS.items()
        for s, gains in r.gain_sets.items()
        for lp in LOOPS
        for g, v in gains[lp].items()
        if v in (r.space[lp][g].lo, r.space[lp][g].hi)
    }
    assert edges == {
        ("eerl", "papertuned", "inner", "c"),
        ("eerl", "papertuned", "inner", "alpha"),
        ("ifpprl", "papertuned", "outer", "L"),
        ("ifpprl", "papertuned", "inner", "k1"),
    }


@pytest.mark.parametrize("r", RECORDS, ids=NAMES)
def test_a_record_offers_known_ablations_and_the_observer_one(r):
    """A cascade controller offers its flight without the observer; a controller of its own module (the
    LQR) has no cascade ingredient to drop."""
    cascade = presets.design(r.name).module == "cascade"
    assert ("observer" in r.ablations) == cascade and set(r.ablations) <= set(presets.ABLATIONS)
    assert len(set(r.ablations)) == len(r.ablations)


@pytest.fixture(scope="module")
def short_runs():
    """Every record with every gain set, FLIGHT s of the paper's normal scenario on the budget's rotors
    (the robust sets were tuned there), one batch."""
    base = Config(plant={"rotor_min": presets.ROTOR_BUDGET[0], "rotor_max": presets.ROTOR_BUDGET[1]})
    names = [r.name if s == C.ROBUST else f"{r.name}-{s}" for r in RECORDS for s in r.gain_sets]
    configs = []
    for name in names:
        data = scenario_config("normal", name, base).model_dump()
        data["simulation"]["duration"] = FLIGHT
        configs.append(data)
    return dict(zip(names, quadtrack.simulate_many(configs)))


@pytest.mark.parametrize("r", RECORDS, ids=NAMES)
def test_every_gain_set_of_a_record_flies_a_short_run(r, short_runs):
    for s in r.gain_sets:
        run = short_runs[r.name if s == C.ROBUST else f"{r.name}-{s}"]
        assert run.status == "ok", (s, run.status)
        assert run.metrics["mean_abs_error"]["z"] < 0.3  # from 0.5 m off at the start: it closes in


def test_a_name_given_twice_is_refused():
    with pytest.raises(ValueError, match="controller name 'pid' is given twice"):
        C.table(C.PID, C.SE3, C.PID)


def test_a_gain_set_named_like_an_ablation_is_refused():
    clash = C.Named("x", "X", "#000000", "x", C.PID.loop, C.PID.space, {C.ROBUST: C.PID.gain_sets[C.ROBUST]})
    clash = dataclasses.replace(clash, gain_sets={**clash.gain_sets, "observer": clash.gain_sets[C.ROBUST]})
    with pytest.raises(ValueError, match="preset 'x-observer' is made twice"):
        presets.presets(C.table(clash))


# --- a named controller from existing pieces: one record, nothing else ------------------------------
ADDED = """
import json, sys
from dataclasses import replace
from quadtrack.control import controllers as C

# the PD with feed-forward of se3's outer loop, on per-channel Euler errors in the inner loop too
pd = replace(C.SE3, name="pd", label="PD", colour="#000000", description="PD with feed-forward, observer",
             attitude="euler", gain_sets={C.ROBUST: C.SE3.gain_sets[C.ROBUST]}, reference="a test")
C.CONTROLLERS = C.table(*C.CONTROLLERS.values(), pd)

import quadtrack
from quadtrack.studies import tuning
from quadtrack.cli import reproduce
from quadtrack.config import Config
from quadtrack.control import presets
from quadtrack.reports import figures, labels

run = quadtrack.simulate(Config(controller={"name": "pd"}, simulation={"duration": 0.5}), record=False)
json.dump({
    "presets": [n for n in presets.PRESETS if n.startswith("pd")],
    "attitude": presets.design("pd").attitude,
    "labels": {n: labels.LABELS[n] for n in ("pd", "pd-observer")},
    "styles": {n: figures.style(n) for n in ("pd", "pd-observer")},
    "space": {lp: list(sp) for lp, sp in tuning.SPACES["pd"].items()},
    "dimension": tuning.dimension("pd"),
    "start": tuning.START["pd"],
    "bases": list(reproduce.CONTROLLERS[:8]),
    "reproduced": [n for n in reproduce.CONTROLLERS if n.startswith("pd")],
    "last": list(reproduce.CONTROLLERS[-2:]),
    "status": run.status,
}, sys.stdout)
"""


def test_one_record_added_to_the_table_is_a_named_controller():
    """A record added to the table (and no other edit) is a preset with its ablations, a label, a colour,
    a tuning space, a row of ``quadtrack reproduce``, and flies."""
    src = str(Path(quadtrack.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run([sys.executable, "-c", ADDED], capture_output=True, text=True, env=env, check=True)
    got = json.loads(out.stdout)
    assert got["presets"] == ["pd", "pd-observer"] and got["attitude"] == "euler"
    assert got["labels"] == {"pd": "PD", "pd-observer": "PD \u2212 observer"}
    assert got["styles"] == {
        "pd": {"color": "#000000", "linestyle": "-"},
        "pd-observer": {"color": "#000000", "linestyle": [0, [5, 2]]},
    }
    assert got["space"] == {"outer": ["c", "L", "k"], "inner": ["c", "L", "k"]} and got["dimension"] == 6
    assert got["start"] == C.SE3.gain_sets[C.ROBUST]  # no paper-tuned set: the search starts at its defaults
    assert got["bases"] == ["eerl", "ifpprl", "ppstsmc", "pd", "pid", "ppstsmc-lag", "ppstsmc-lag-indi", "se3"]
    assert got["reproduced"] == ["pd", "pd-observer"] and got["last"] == ["se3-indi-observer", "sta-observer"]
    assert got["status"] == "ok"


@pytest.mark.parametrize("name", presets.PRESETS)
def test_a_preset_without_overrides_is_its_design_as_the_merge_rebuilds_it(name):
    """``ControllerConfig.design`` skips the merge when nothing overrides the preset's loops: the merge of no
    override rebuilds the same design, value for value."""
    from quadtrack.config.schema import merged

    base = presets.design(name)
    assert merged(base, {}, {}) == base
    assert Config.model_validate({"controller": {"name": name}}).controller.design() == base
