"""Each plant's configuration section: one per plant record, chosen by ``kind``; a key of another plant's
section refused naming the kinds that use it; an older configuration of the paper's plant carrying the rigid body's
tables still read (checked, then left out with a deprecation warning)."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from quadtrack import config as C
from quadtrack.core import layout as L
from quadtrack.model.plants import PLANTS


def test_every_plant_record_has_one_section_of_its_kind():
    assert list(C.PLANT_SECTIONS) == list(PLANTS.names) == ["paper", "rigid_body"]
    for kind, section in C.PLANT_SECTIONS.items():
        plant = C.Config(plant={"kind": kind}).plant
        assert type(plant) is section and C.build_spec(C.Config(plant={"kind": kind})).structure.plant == (
            PLANTS.by_name(kind).code
        )


def test_each_section_gives_its_own_thrust_limits_and_yaw_row():
    seed = C.Config(plant={"rotor_max": 15.0}).plant
    assert (seed.thrust_limits(), seed.yaw()) == ((0.0, 15.0), 0.2)
    assert C.Config().plant.thrust_limits() == (-math.inf, math.inf)
    body = C.Config(plant={"kind": "rigid_body", "rotors": {"k_eta": 1e-5, "k_m": 3e-6, "speed_max": 1000.0}}).plant
    assert body.thrust_limits() == (0.0, pytest.approx(10.0, rel=1e-15)) and body.yaw() == pytest.approx(0.3, rel=1e-15)
    p = body.array()
    assert p[L.P_KETA] == 1e-5 and p[L.P_FMAX] == pytest.approx(10.0, rel=1e-15) and p[L.P_TAU_M] == 0.015
    assert not C.Config().plant.array()[L.P_KETA : L.P_DELAY].any()  # the paper's plant has no rotor or aero slots


@pytest.mark.parametrize(
    ("plant", "message"),
    [
        (
            {"kind": "rigid_body", "rotor_max": 15.0},
            "plant.rotor_max: is not used by kind = 'rigid_body' (got 15.0; allowed only with kind = 'paper')",
        ),
        (
            {"kind": "rigid_body", "yaw_coefficient": 0.2},
            "plant.yaw_coefficient: is not used by kind = 'rigid_body' (got 0.2; allowed only with kind = 'paper')",
        ),
        ({"rotors": {"tau_m": -0.01}}, "plant.rotors.tau_m: out of range (got -0.01; allowed 0 <= tau_m <= 1)"),
        ({"kind": "rotorpy"}, "plant.kind: unknown choice (got 'rotorpy'; allowed paper, rigid_body)"),
    ],
)
def test_a_key_of_another_plant_is_refused_in_one_line(plant, message):
    with pytest.raises(ValidationError) as exc:
        C.Config(plant=plant)
    assert C.explain(exc.value) == message


def test_a_key_of_another_plant_left_out_as_none_is_accepted():
    data = C.Config(plant={"kind": "rigid_body"}).model_dump()
    data["plant"] |= {"rotor_min": None, "rotor_max": None, "yaw_coefficient": None}  # as an older dump has them
    np.testing.assert_array_equal(C.Config(**data).plant.array(), C.Config(plant={"kind": "rigid_body"}).plant.array())


def test_an_older_seed_configuration_with_the_rigid_body_s_tables_is_read_with_a_warning():
    old = {"kind": "paper", "rotor_max": 15.0, "rotors": {"tau_m": 0.02}, "aero": {"k_d": 0.0}, "wind": {"w20": 3.0}}
    with pytest.warns(DeprecationWarning, match=r"plant.rotors, plant.aero, plant.wind: not used by kind = 'paper'"):
        config = C.Config(plant=old)
    new = C.Config(plant={"kind": "paper", "rotor_max": 15.0})
    np.testing.assert_array_equal(config.plant.array(), new.plant.array())
    assert "rotors" not in config.model_dump()["plant"]
