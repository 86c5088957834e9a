"""Draws of any numeric plant field and of one weak rotor (``montecarlo/plant_draws.py``): each drawable
field of every plant section reaches the truth row as the section builds it, whole-number fields draw
whole numbers with both ends, the study's other draws do not move, and what cannot be drawn is refused."""

import numpy as np
import pytest

from quadtrack import montecarlo as mc
from quadtrack.config import FieldError, build_spec
from quadtrack.config.plant import PLANT_SECTIONS
from quadtrack.core import layout as L
from quadtrack.montecarlo import plant_draws
from quadtrack.montecarlo.draws import draw, perturbed

RIGID = {"plant": {"kind": "rigid_body", "vehicle": "paper"}, "disturbance": {"kind": "paper"}}
SECTION_OF = {kind: mc.StudyConfig.model_validate({"plant": {"kind": kind}}).plant for kind in PLANT_SECTIONS}


def _study(**uncertainty):
    return mc.StudyConfig.model_validate({**RIGID, "uncertainty": uncertainty})


def _cases():
    for kind, plant in SECTION_OF.items():
        for path in plant_draws._drawable(type(plant)):
            yield pytest.param(kind, path, id=f"{kind}:{path}")


def _nominal(plant, path):
    value = plant.model_dump()
    for part in path.split("."):
        value = value[part]
    return value


def _other(value):
    """A value of the field other than ``value`` that every section accepts."""
    if isinstance(value, tuple):
        return tuple(_other(v) for v in value)
    if isinstance(value, int) and not isinstance(value, bool):
        return value + 1
    return value * 0.5 if value > 0 else 0.25


@pytest.mark.parametrize(("kind", "path"), list(_cases()))
def test_every_drawable_field_reaches_the_truth_row_as_its_section_builds_it(kind, path):
    plant = SECTION_OF[kind]
    n, whole = plant_draws.DRAWABLE[path]
    nominal, other = _nominal(plant, path), _other(_nominal(plant, path))
    values = [nominal, other]
    columns = plant_draws.columns([path])
    assert len(columns) == n
    flat = [list(v) if isinstance(v, tuple) else [v] for v in values]
    draws = {c: np.array([f[k] for f in flat], dtype=float) for k, c in enumerate(columns)}
    nominal_run = (plant.array(), plant.sensors.sigma())
    assert all(np.array_equal(a, b) for a, b in zip(plant_draws.truth(plant, draws, 0), nominal_run))
    changed = np.concatenate(plant_draws.truth(plant, draws, 1))
    section = plant_draws.with_values(plant, {path: other})
    assert np.array_equal(changed, np.concatenate((section.array(), section.sensors.sigma())))
    assert not np.array_equal(changed, np.concatenate(nominal_run))
    assert not whole or all(isinstance(v, int) for v in (other if isinstance(other, tuple) else (other,)))


def test_the_other_draws_of_a_study_do_not_move_when_plant_fields_are_drawn():
    base = _study(mass_scale=(0.8, 1.2), initial_position=(-0.1, 0.1), reference_speed_scale=(0.9, 1.1))
    more = _study(
        **base.uncertainty.model_dump(exclude={"plant", "weak_rotor"}),
        weak_rotor=(0.6, 0.9),
        plant={"rotors.tau_m": (0.005, 0.03), "wind.mean": (-2.0, 2.0)},
    )
    a, b = draw(base.uncertainty, 7, range(20)), draw(more.uncertainty, 7, range(20))
    assert list(b)[: len(a)] == list(a) and all(np.array_equal(a[c], b[c]) for c in a)
    assert list(b)[len(a) :] == [
        "weak_rotor",
        "weak_rotor_factor",
        "plant.rotors.tau_m",
        "plant.wind.mean[0]",
        "plant.wind.mean[1]",
        "plant.wind.mean[2]",
    ]
    assert np.all((0.005 <= b["plant.rotors.tau_m"]) & (b["plant.rotors.tau_m"] <= 0.03))


def test_a_whole_number_field_draws_whole_numbers_with_both_ends():
    d = draw(_study(plant={"sensors.delay": (0, 3)}).uncertainty, 0, range(200))["plant.sensors.delay"]
    assert set(d) == {0.0, 1.0, 2.0, 3.0}


def test_the_run_flies_its_drawn_lag_delay_and_weak_rotor_and_the_belief_keeps_the_nominal():
    study = _study(weak_rotor=(0.5, 0.9), plant={"rotors.tau_m": (0.005, 0.03), "sensors.delay": (0, 4)})
    spec = build_spec(study.nominal())
    d = draw(study.uncertainty, 3, range(40))
    assert set(d["weak_rotor"]) == {1.0, 2.0, 3.0, 4.0}
    for j in range(40):
        run = perturbed(spec, d, j, study.uncertainty.sigma(), study.plant)
        assert run.plant[L.P_TAU_M] == d["plant.rotors.tau_m"][j]
        assert run.plant[L.P_DELAY] == d["plant.sensors.delay"][j]
        eff = run.plant[L.P_EFF : L.P_EFF + 4]
        weak = int(d["weak_rotor"][j]) - 1
        assert eff[weak] == d["weak_rotor_factor"][j] and np.all(np.delete(eff, weak) == 1.0)
        assert np.array_equal(run.model, spec.model)
    with pytest.raises(ValueError, match="plant_section"):
        perturbed(spec, d, 0, study.uncertainty.sigma())


def test_a_study_without_plant_draws_keeps_its_columns_and_its_runs():
    study = _study(mass_scale=(0.8, 1.2))
    spec = build_spec(study.nominal())
    d = draw(study.uncertainty, 1, range(3))
    assert tuple(d) == mc.DRAW_COLUMNS
    a = perturbed(spec, d, 2, study.uncertainty.sigma())
    b = perturbed(spec, d, 2, study.uncertainty.sigma(), study.plant)
    assert np.array_equal(a.plant, b.plant)


@pytest.mark.parametrize(
    ("uncertainty", "where", "says"),
    [
        ({"plant": {"rotors.tau_mm": (0.0, 0.01)}}, "uncertainty.plant.rotors.tau_mm", "not a numeric field"),
        ({"plant": {"vehicle": (0.0, 1.0)}}, "uncertainty.plant.vehicle", "not a numeric field"),
        ({"plant": {"rotors.tau_m": (0.0, 2.0)}}, "uncertainty.plant.rotors.tau_m", "an end the plant refuses"),
        ({"plant": {"rotors.tau_m": (0.03, 0.01)}}, "uncertainty.plant.rotors.tau_m", "low end above high end"),
        ({"plant": {"sensors.delay": (0.5, 2)}}, "uncertainty.plant.sensors.delay", "a whole-number field"),
        ({"weak_rotor": (0.5, 1.5)}, "uncertainty.weak_rotor", "not an efficiency factor"),
    ],
)
def test_what_cannot_be_drawn_is_refused_naming_the_field(uncertainty, where, says):
    with pytest.raises(ValueError, match=says) as e:
        _study(**uncertainty)
    assert where.removeprefix("uncertainty.") in str(e.value)  # pydantic places the field below its section


def test_the_paper_plant_has_no_rotor_to_weaken_and_no_rotor_lag_to_draw():
    paper = {"plant": {"kind": "paper"}}
    with pytest.raises(ValueError, match="the plant has no rotors"):
        mc.StudyConfig.model_validate({**paper, "uncertainty": {"weak_rotor": (0.5, 0.9)}})
    with pytest.raises(ValueError, match="not a numeric field of kind = 'paper'"):
        mc.StudyConfig.model_validate({**paper, "uncertainty": {"plant": {"rotors.tau_m": (0.0, 0.01)}}})
    assert issubclass(FieldError, ValueError)


def test_an_environment_refuses_a_drawn_delay():
    from quadtrack.envs.episodes import Scenario

    config = {**RIGID, "uncertainty": {"plant": {"sensors.delay": (0, 2)}}}
    with pytest.raises(ValueError, match="sensors.delay is not drawn in an environment"):
        Scenario(config, 0.1, 0.0, 100.0, "rotors")


def test_a_tuple_field_takes_one_range_for_all_components_or_one_each():
    each = _study(plant={"wind.mean": [(1.0, 3.0), (0.0, 0.0), (-0.5, -0.5)]}).uncertainty
    d = draw(each, 2, range(30))
    assert np.all((1.0 <= d["plant.wind.mean[0]"]) & (d["plant.wind.mean[0]"] <= 3.0))
    assert np.all(d["plant.wind.mean[1]"] == 0.0) and np.all(d["plant.wind.mean[2]"] == -0.5)
    with pytest.raises(ValueError, match="a range for each of 2 components"):
        _study(plant={"wind.mean": [(1.0, 3.0), (0.0, 0.0)]})
