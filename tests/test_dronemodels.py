"""The identified Crazyflies of drone-models (0.1.0): the shipped presets are a fresh conversion of the
installed package's parameters, and quadtrack's rigid body moves as drone-models' first-principles model
fed the same rotor commands (``adapters.dronemodels.crosscheck``; the table of docs/vehicles.md). The
conversion and the mapping need nothing installed; the rest is skipped without drone-models."""

import importlib.util
import math

import numpy as np
import pytest

from quadtrack.adapters import dronemodels
from quadtrack.model.identified import IDENTIFIED
from quadtrack.model.vehicles import VEHICLES

INSTALLED = importlib.util.find_spec("drone_models") is not None
needs_dronemodels = pytest.mark.skipif(
    not INSTALLED, reason="drone-models not installed: pip install 'quadtrack[dronemodels]'"
)

SOURCE = {
    "mass": 0.04338,
    "L": 0.035355,
    "J": [[25e-6, 0.0, 0.0], [0.0, 28e-6, 0.0], [0.0, 0.0, 49e-6]],
    "gravity_vec": [0.0, 0.0, -9.81],
    "rpm2thrust": [0.0, -3.133427287299859e-7, 4.407354891648379e-10],
    "rpm2torque": [0.0, 1.65886356219615e-9, 2.4693477924534137e-12],
    "rotor_dyn_coef": [13.996001897562685, 0.00011093207920685363, 5.933168530682111, 0.00031951312393561264],
    "drag_matrix": [[-0.02149163, 0.0, 0.0], [0.0, -0.02149163, 0.0], [0.0, 0.0, -0.02359736]],
    "thrust_min": 0.02136263065537499,
    "thrust_max": 0.2,
}
"""drone-models 0.1.0's ``cf21B_500`` (``drone_models/data/params.toml``), for the checks that need no install."""


def test_the_conversion_matches_the_source_at_hover_and_at_its_thrust_limits():
    """cf21B_500: k_eta w_h^2 is m g / 4 at the speed where the source's thrust curve gives m g / 4 (RPM
    to rad/s), the reaction torque there is the source's, the thrust limits are the source's, the lag is
    the inverse mean spin-up and spin-down rate at hover, the rotor drag at hover is the drag matrix, and
    the + frame's inertia is the X frame's about the turned axes (their mean, 26.5e-6)."""
    v = dronemodels.vehicle_record(SOURCE)
    k_eta, k_m = v["rotors"]["k_eta"], v["rotors"]["k_m"]
    f_h = SOURCE["mass"] * 9.81 / 4
    a, b, c = SOURCE["rpm2thrust"]
    r_h = max(np.roots([c, b, a - f_h]))
    w_h = r_h * 2 * math.pi / 60
    assert k_eta * w_h**2 == pytest.approx(f_h, rel=1e-12)
    assert k_m * w_h**2 == pytest.approx(np.polyval(SOURCE["rpm2torque"][::-1], r_h), rel=1e-12)
    assert k_eta * v["rotors"]["speed_max"] ** 2 == pytest.approx(0.2, rel=1e-12)
    assert k_eta * v["rotors"]["speed_min"] ** 2 == pytest.approx(SOURCE["thrust_min"], rel=1e-12)
    up1, up2, down1, down2 = SOURCE["rotor_dyn_coef"]
    assert 1 / v["rotors"]["tau_m"] == pytest.approx((up1 + down1) / 2 + (up2 + down2) * r_h, rel=1e-12)
    assert 4 * w_h * v["aero"]["k_d"] == pytest.approx(0.02149163, rel=1e-12)
    assert 4 * w_h * v["aero"]["k_z"] == pytest.approx(0.02359736, rel=1e-12)
    assert (v["ix"], v["iy"], v["iz"], v["arm"]) == pytest.approx((26.5e-6, 26.5e-6, 49e-6, 0.035355 * math.sqrt(2)))


def test_the_identified_vehicles_are_presets_and_the_others_are_unchanged():
    """The four are vehicle presets beside the paper's, RotorPy's two and the iris, which keep their numbers."""
    assert list(VEHICLES) == ["paper", "hummingbird", "crazyflie", "iris", *dronemodels.NAMES]
    assert all(VEHICLES[n] is IDENTIFIED[n] for n in dronemodels.NAMES)
    assert VEHICLES["crazyflie"]["rotors"]["k_eta"] == 2.3e-8 and VEHICLES["paper"]["arm"] == 0.2


@needs_dronemodels
@pytest.mark.parametrize("name", dronemodels.NAMES)
def test_the_shipped_presets_equal_a_fresh_conversion_of_the_installed_drone_models(name):
    """``tools/dronemodels_vehicles.py`` wrote model/identified.py from the version the adapter maps."""
    assert dronemodels.installed_version() == dronemodels.VERSION
    assert IDENTIFIED[name] == dronemodels.vehicle_record(dronemodels.parameters(name))


TOLERANCE = {
    # case: position (m), rotation matrix entries, the larger of step and random; measured on cf21B_500 (2 s)
    "instant": (1e-11, 1e-11),  # 1.4e-13 m, 4.0e-14
    "lag": (1e-9, 1e-9),  # 5.5e-11 m, 2.0e-11
    "drag": (1.5, 0.7),  # 0.79 m, 0.35: rotor drag damps the rotation (about 1/s), the drag matrix does not
    "identified": (0.6, 0.15),  # 0.30 m, 0.068: the curves' linear terms, the two rotor laws, J's asymmetry
    "identified-drag": (2.0, 0.8),  # 0.96 m, 0.40: both
}
"""The gaps the cross-check holds, about twice those measured where the models differ."""


@needs_dronemodels
@pytest.mark.parametrize("case", dronemodels.CASES)
def test_the_rigid_body_moves_as_drone_models_first_principles_model_fed_the_same_rotor_speeds(case):
    """cf21B_500 (its inertia asymmetric in the X frame, so the frames' turn is checked): with instant
    rotors the two agree to round-off over 2 s of tilts near 0.5 rad (both RK4 at 1 ms, the same held
    commands); with the rotor lag to 1e-9 m (quadtrack puts the lag's exact solution into its RK4 stages,
    drone-models integrates the speeds as states); with drag or with drone-models' own identified model
    they part by the tolerances of ``TOLERANCE``, and the hover (the trim the preset is matched at) agrees
    to round-off in every case."""
    position, angle = TOLERANCE[case]
    gaps = dronemodels.crosscheck("cf21B_500", case)
    assert gaps["hover"]["position"] < 1e-11 and gaps["hover"]["rotation"] < 1e-11
    assert min(g["tilt"] for s, g in gaps.items() if s != "hover") > 0.25
    for sequence in ("step", "random"):
        assert gaps[sequence]["position"] < position and gaps[sequence]["rotation"] < angle
    if case in ("instant", "lag"):
        assert max(g["rates"] for g in gaps.values()) < 10 * angle
