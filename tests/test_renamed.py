"""The older spellings of the configuration ("seed" for the paper's plant, vehicle, reference and
disturbance, ``<base>-seedtuned``) still read, as the current ones, with a FutureWarning that names the
new spelling."""

import pytest

from quadtrack.config import Config, preset_name
from quadtrack.control.presets import PRESETS

OLD = {
    "plant": {"kind": "seed"},
    "reference": {"kind": "seed"},
    "disturbance": {"kind": "seed"},
    "controller": {"name": "pid-seedtuned"},
}
NEW = {
    "plant": {"kind": "paper"},
    "reference": {"kind": "paper"},
    "disturbance": {"kind": "paper"},
    "controller": {"name": "pid-papertuned"},
}


def test_an_old_configuration_is_the_new_one_with_a_warning_per_spelling():
    with pytest.warns(FutureWarning) as caught:
        old = Config.model_validate(OLD)
    assert old == Config.model_validate(NEW)
    said = sorted(str(w.message) for w in caught)
    assert said == sorted(
        [
            "controller 'pid-seedtuned' is now 'pid-papertuned'",
            'disturbance.kind = "seed" is now "paper"',
            'plant.kind = "seed" is now "paper"',
            'reference.kind = "seed" is now "paper"',
        ]
    )


def test_the_old_vehicle_name_is_the_papers_vehicle():
    with pytest.warns(FutureWarning, match='plant.vehicle = "seed" is now "paper"'):
        old = Config.model_validate({"plant": {"kind": "rigid_body", "vehicle": "seed"}})
    assert old == Config.model_validate({"plant": {"kind": "rigid_body", "vehicle": "paper"}})


@pytest.mark.parametrize("name", [n for n in PRESETS if n.endswith("-papertuned")])
def test_every_paper_tuned_preset_answers_to_its_old_name(name):
    with pytest.warns(FutureWarning):
        assert preset_name(name.replace("-papertuned", "-seedtuned")) == name


def test_a_current_name_passes_without_a_warning(recwarn):
    Config.model_validate(NEW)
    assert preset_name("ppstsmc") == "ppstsmc" and not [w for w in recwarn if w.category is FutureWarning]
