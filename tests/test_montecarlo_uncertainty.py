"""Every uncertainty of a Monte-Carlo study lands in exactly the slot it names, by the value drawn, and
nowhere else: a draw changed alone changes exactly its target in the run, and a range set alone
changes exactly its draws. The targets are written here (the oracle), one per draw column."""

import numpy as np
import pytest

from quadtrack import montecarlo as mc
from quadtrack.config import build_spec
from quadtrack.core import layout as L
from quadtrack.scenario.disturbances import PARAMETERS
from quadtrack.simulation.monitor import TILT_LIMIT

A, B, OMEGA, PHASE, OFFSET = (PARAMETERS[0].index(n) for n in ("a", "b", "omega", "phase", "offset"))
DISTURBED = [0, 2, 4]  # x, z, theta: the channels the studies below disturb

# draw column -> (RunSpec field, the slots it names, how the draw acts: "scale", "offset", or "log": its
# logarithm added, for the reference's scales that references.reference reads as logarithms)
TARGETS = {
    "mass_scale": ("plant", [L.P_MASS], "scale"),
    "ix_scale": ("plant", [L.P_IX], "scale"),
    "iy_scale": ("plant", [L.P_IY], "scale"),
    "iz_scale": ("plant", [L.P_IZ], "scale"),
    "disturbance_amplitude_scale": ("dist", [(c, s) for c in DISTURBED for s in (A, B, OFFSET)], "scale"),
    "disturbance_frequency_scale": ("dist", [(c, OMEGA) for c in DISTURBED], "scale"),
    "disturbance_phase": ("dist", [(c, PHASE) for c in DISTURBED], "offset"),
    **{f"d{n}0": ("x0", [getattr(L, n.upper())], "offset") for n in ("x", "y", "z", "phi", "theta", "psi")},
    "rotor_limit_scale": ("plant", [L.P_FMAX], "scale"),
    "reference_amplitude_scale": ("ref", [L.RP_LOG_AMPLITUDE], "log"),
    "reference_speed_scale": ("ref", [L.RP_LOG_SPEED], "log"),
}
NOMINAL_DRAW = {c: 1.0 if c.endswith("_scale") else 0.0 for c in TARGETS}
ACT = {"scale": lambda v, d: v * d, "offset": lambda v, d: v + d, "log": lambda v, d: v + np.log(d)}
# the noise fields and the state slots they name
NOISE = {
    "noise_position": (L.X, L.Y, L.Z),
    "noise_attitude": (L.PHI, L.THETA, L.PSI),
    "noise_velocity": (L.VX, L.VY, L.VZ),
    "noise_rates": (L.DPHI, L.DTHETA, L.DPSI),
}
# two disturbances on the channels DISTURBED: every parameter set; only negative ones (a disturbed row need
# not have a positive entry)
ROWS = {
    "positive": {"a": 0.8, "b": 0.3, "omega": 1.1, "phase": 0.2, "offset": 0.1, "decay": 0.05},
    "negative": {"a": -0.8, "b": -0.3, "phase": -0.2, "offset": -0.1},
}


@pytest.fixture(scope="module", params=list(ROWS))
def nominal_spec(request):
    study = {
        "plant": {"rotor_max": 15.0},
        "disturbance": {"kind": "harmonic", "channels": ["x", "z", "theta"], **ROWS[request.param]},
    }
    return build_spec(mc.StudyConfig.model_validate(study).nominal())


def test_every_draw_column_has_a_target():
    assert set(TARGETS) | {"noise_seed"} == set(mc.DRAW_COLUMNS)


def _perturbed(nominal_spec, **changed):
    draws = {c: np.array([changed.get(c, v)]) for c, v in NOMINAL_DRAW.items()}
    draws["noise_seed"] = np.array([changed.get("noise_seed", 17)])
    return mc.perturbed(nominal_spec, draws, 0, np.zeros(L.N_NOISE))


def test_nominal_draws_give_the_nominal_run(nominal_spec):
    run = _perturbed(nominal_spec)
    for field in ("plant", "model", "dist", "x0", "params", "funnel", "ref"):
        np.testing.assert_array_equal(getattr(run, field), getattr(nominal_spec, field))
    assert run.seed == 17


@pytest.mark.parametrize("column", list(TARGETS))
def test_a_draw_changed_alone_changes_exactly_its_target_by_the_value_drawn(nominal_spec, column):
    field, slots, how = TARGETS[column]
    value = 0.043 if how == "offset" else 1.37
    run, base = _perturbed(nominal_spec, **{column: value}), _perturbed(nominal_spec)
    for name in ("plant", "model", "dist", "x0", "params", "funnel", "ref"):
        got, nominal = getattr(run, name), getattr(base, name)
        expected = nominal.copy()
        if name == field:
            for s in slots:
                expected[s] = ACT[how](nominal[s], value)
        np.testing.assert_array_equal(got, expected, err_msg=f"{column}: {name}")
    assert run.seed == base.seed


def test_the_noise_seed_drawn_is_the_run_s_noise_seed(nominal_spec):
    assert _perturbed(nominal_spec, noise_seed=2**62 + 5).seed == 2**62 + 5


@pytest.mark.parametrize("field", list(NOISE))
def test_every_noise_field_alone_sets_its_three_slots(field):
    sigma = mc.UncertaintyConfig(**{field: 0.02}).sigma()
    np.testing.assert_array_equal(sigma, [0.02 if i in NOISE[field] else 0.0 for i in range(L.N_NOISE)])


def test_the_noise_reaches_the_run_as_given(nominal_spec):
    sigma = np.arange(L.N_NOISE) * 1e-3
    draws = {c: np.array([v]) for c, v in NOMINAL_DRAW.items()}
    draws["noise_seed"] = np.array([3])
    np.testing.assert_array_equal(mc.perturbed(nominal_spec, draws, 0, sigma).noise, sigma)


# the draw columns of each range of the uncertainty
COLUMNS = {name: (cols,) if n == 1 else cols for name, cols, n in mc.DRAWS + mc.LATE_DRAWS}
RANGES = {
    "mass_scale": (0.7, 1.3),
    "inertia_scale": (0.6, 1.4),
    "disturbance_amplitude_scale": (0.5, 1.5),
    "disturbance_frequency_scale": (0.8, 1.2),
    "disturbance_phase": (-0.4, 0.4),
    "initial_position": (-0.05, 0.05),
    "initial_attitude": (-0.03, 0.03),
    "rotor_limit_scale": (0.8, 1.1),
    "reference_amplitude_scale": (0.5, 1.5),
    "reference_speed_scale": (0.7, 1.4),
}


def test_every_range_is_drawn():
    assert set(RANGES) == set(mc.RANGES) == set(COLUMNS)


@pytest.mark.parametrize("name", list(RANGES))
def test_a_range_set_alone_varies_exactly_its_draws_uniformly_over_it(name):
    lo, hi = RANGES[name]
    draws = mc.draw(mc.UncertaintyConfig(**{name: (lo, hi)}), 4, range(400))
    for column in mc.DRAW_COLUMNS[:-1]:
        values = draws[column]
        if column in COLUMNS[name]:
            # 400 uniform draws: inside the range, spread over it, mean and spread of a uniform
            assert np.all((values >= lo) & (values <= hi)) and np.ptp(values) > 0.95 * (hi - lo)
            assert abs(values.mean() - 0.5 * (lo + hi)) < 0.05 * (hi - lo)
            assert abs(values.std() - (hi - lo) / np.sqrt(12)) < 0.05 * (hi - lo)
        else:
            np.testing.assert_array_equal(values, NOMINAL_DRAW[column], err_msg=column)


def test_the_coordinates_of_one_range_are_drawn_independently():
    draws = mc.draw(mc.UncertaintyConfig(inertia_scale=(0.5, 1.5), initial_position=(-0.1, 0.1)), 4, range(400))
    for cols in (("ix_scale", "iy_scale", "iz_scale"), ("dx0", "dy0", "dz0")):
        c = np.corrcoef([draws[k] for k in cols])
        assert np.max(np.abs(c - np.eye(3))) < 0.2  # 4 standard errors of 400 draws


@pytest.mark.parametrize("name", list(RANGES))
def test_every_range_refuses_a_low_end_above_its_high_end_and_takes_a_fixed_value(name):
    lo, hi = RANGES[name]
    with pytest.raises(ValueError, match="low end above high end"):
        mc.UncertaintyConfig(**{name: (hi, lo)})
    fixed = mc.draw(mc.UncertaintyConfig(**{name: (hi, hi)}), 4, range(3))
    for column in COLUMNS[name]:
        np.testing.assert_array_equal(fixed[column], hi)


@pytest.mark.parametrize("name", mc.SCALES)
def test_every_scale_refuses_a_range_reaching_zero(name):
    with pytest.raises(ValueError, match="a scale must be positive"):
        mc.UncertaintyConfig(**{name: (0.0, 1.0)})
    assert mc.UncertaintyConfig(**{name: (1e-9, 1.0)}).model_dump()[name] == (1e-9, 1.0)


def test_an_attitude_offset_that_tips_the_vehicle_over_is_refused():
    with pytest.raises(ValueError, match="tilts the vehicle over"):
        mc.UncertaintyConfig(initial_attitude=(-0.1, TILT_LIMIT))
    with pytest.raises(ValueError, match="tilts the vehicle over"):
        mc.UncertaintyConfig(initial_attitude=(-TILT_LIMIT, 0.1))
    mc.UncertaintyConfig(initial_attitude=(-0.99 * TILT_LIMIT, 0.99 * TILT_LIMIT))


@pytest.mark.parametrize("name", [name for name, _, _ in mc.LATE_DRAWS])
def test_a_range_drawn_after_the_noise_seed_leaves_every_earlier_draw_as_it_was(name):
    """The draws added after the noise seed do not move a study's other draws, whatever their range: a
    study written before them draws what it drew."""
    base = dict(RANGES)
    del base[name]
    before = mc.draw(mc.UncertaintyConfig(**base), 9, range(50))
    after = mc.draw(mc.UncertaintyConfig(**base, **{name: RANGES[name]}), 9, range(50))
    for column in mc.DRAW_COLUMNS:
        if column not in COLUMNS[name]:
            np.testing.assert_array_equal(after[column], before[column], err_msg=column)


def test_the_rotor_limit_scale_needs_a_thrust_ceiling_above_the_floor():
    study = {"uncertainty": {"rotor_limit_scale": (0.9, 1.1)}}
    with pytest.raises(ValueError, match="no thrust limit to scale"):
        mc.StudyConfig.model_validate(study)
    with pytest.raises(ValueError, match="at or below the floor"):
        mc.StudyConfig.model_validate({**study, "plant": {"rotor_min": 14.0, "rotor_max": 15.0}})
    mc.StudyConfig.model_validate({**study, "plant": {"rotor_max": 15.0}})
    mc.StudyConfig.model_validate({**study, "plant": {"kind": "rigid_body"}})


def test_the_rotor_limit_scale_scales_the_rigid_body_s_thrust_as_its_speed_limit_squared():
    """On the rigid body the thrust ceiling is k_eta speed_max^2: a draw s acts as speed_max sqrt(s)."""
    study = mc.StudyConfig.model_validate({"plant": {"kind": "rigid_body"}})
    spec = build_spec(study.nominal())
    draws = {c: np.array([v]) for c, v in NOMINAL_DRAW.items()} | {"noise_seed": np.array([1])}
    draws["rotor_limit_scale"] = np.array([0.81])
    r = study.plant.rotors
    assert mc.perturbed(spec, draws, 0, np.zeros(L.N_NOISE)).plant[L.P_FMAX] == pytest.approx(
        r.k_eta * (0.9 * r.speed_max) ** 2, rel=1e-14
    )


def test_the_hardest_draw_is_the_lowest_rotor_ceiling_and_the_largest_fastest_reference(nominal_spec):
    """``hardest`` takes each range's hardest end (low rotor ceiling, high amplitude, high speed) and the
    nominal value of every other draw: exactly those three slots move, each by its own end."""
    uncertainty = mc.UncertaintyConfig(
        rotor_limit_scale=(0.8, 1.1), reference_amplitude_scale=(0.9, 1.3), reference_speed_scale=(0.7, 1.6)
    )
    got = mc.hardest(nominal_spec, uncertainty)
    expected = {name: getattr(nominal_spec, name).copy() for name in ("plant", "dist", "x0", "ref")}
    expected["plant"][L.P_FMAX] *= 0.8
    expected["ref"][L.RP_LOG_AMPLITUDE] += np.log(1.3)
    expected["ref"][L.RP_LOG_SPEED] += np.log(1.6)
    for name, value in expected.items():
        np.testing.assert_array_equal(getattr(got, name), value, err_msg=name)


def test_the_noise_seeds_spread_over_the_non_negative_int64():
    """A run's noise seed is uniform over [0, 2^63): 64 runs give 64 distinct seeds, none negative, the
    largest in the top half (each run falls below 2^62 with probability 1/2; all 64 do with 2^-64)."""
    seeds = mc.draw(mc.UncertaintyConfig(), 5, range(64))["noise_seed"]
    assert len(set(seeds.tolist())) == 64
    assert seeds.min() >= 0 and seeds.max() >= 2**62
