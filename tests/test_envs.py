"""The Gymnasium environments (quadtrack.envs, docs/envs.md): Gymnasium's checker, the documented spaces,
reward and seeding, a PD policy at hover, termination and truncation, the vector environment against
single ones bit for bit, and a run's notebook view."""

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import quadtrack  # noqa: E402
from quadtrack.core.layout import MS_EULER, MS_OMEGA, MS_POS, MS_R, MS_VEL, N_OBSERVABLE  # noqa: E402
from quadtrack.envs import ENV_ID, PDPolicy, TrackingEnv, TrackingVectorEnv  # noqa: E402
from quadtrack.envs.task import ACTIONS, N_OBS, OB_PREVIEW, OB_R, OB_RATES, OB_VEL, OB_YAW, OBS_BOUND, OBS_NAMES  # noqa: E402
from quadtrack.montecarlo import draw  # noqa: E402

HOVER = {"reference": {"kind": "hover", "params": {"z": 1.0}}, "simulation": {"duration": 3.0}}
UNCERTAIN = {
    "disturbance": {"kind": "paper"},
    "simulation": {"duration": 0.02},
    "uncertainty": {
        "mass_scale": [0.8, 1.2],
        "initial_position": [-0.1, 0.1],
        "noise_position": 0.01,
        "noise_rates": 0.01,
    },
}


@pytest.mark.parametrize("action", ACTIONS)
def test_gymnasium_check_env_passes_without_a_warning(action):
    env = gym.make(ENV_ID, config=UNCERTAIN, action=action)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    assert isinstance(gym.make_vec(ENV_ID, num_envs=2, config=UNCERTAIN, action=action), TrackingVectorEnv)


def test_the_spaces_and_the_observation_are_as_documented():
    env = TrackingEnv({"reference": {"kind": "circle"}})
    assert env.observation_space.shape == (N_OBS,) == (28,) and len(OBS_NAMES) == N_OBS
    assert env.observation_space.dtype == env.action_space.dtype == np.float32
    np.testing.assert_array_equal(env.observation_space.high, OBS_BOUND.astype(np.float32))
    assert env.action_space.shape == (4,) and env.action_space.low.min() == -1 and env.action_space.high.max() == 1
    obs, info = env.reset(seed=0)
    for _ in range(3):
        obs, _, _, _, info = env.step(env.action_space.sample())
    m, r, t = info["measurement"], info["reference"], info["t"]
    assert t == 3 * env.config.simulation.dt
    expected = np.concatenate(
        [
            m[MS_POS : MS_POS + 3] - r[:3, 0],
            [m[MS_EULER + 2] - r[3, 0]],
            m[MS_VEL : MS_VEL + 3] - r[:3, 1],
            m[MS_R : MS_R + 9],
            m[MS_OMEGA : MS_OMEGA + 3],
            *[
                quadtrack.Reference(env.config.nominal())(t + 0.1 * j)[:3, 0] - m[MS_POS : MS_POS + 3]
                for j in (1, 2, 3)
            ],
        ]
    )
    np.testing.assert_allclose(obs, expected.astype(np.float32), rtol=1e-6, atol=1e-7)
    assert (OB_YAW, OB_VEL, OB_R, OB_RATES, OB_PREVIEW) == (3, 4, 7, 16, 19)


def test_actions_map_linearly_onto_the_rotor_range_and_the_reward_is_the_documented_one():
    env = TrackingEnv({**HOVER, "plant": {"rotor_min": 1.0, "rotor_max": 9.0}}, yaw_weight=2.0, effort_weight=0.5)
    np.testing.assert_array_equal(env.action_of([1.0, 5.0, 9.0, 20.0]), [-1.0, 0.0, 1.0, 1.0])
    env.reset(seed=0)
    action = np.array([-1.0, -0.5, 0.5, 3.0], dtype=np.float32)  # beyond 1: clipped to the range
    _, reward, _, _, info = env.step(action)
    thrusts = np.array([1.0, 3.0, 7.0, 9.0])
    m, r = info["measurement"], info["reference"]  # no noise: the measurement is the truth
    position = np.sum((m[MS_POS : MS_POS + 3] - r[:3, 0]) ** 2)
    effort = np.sum(((thrusts - 2.0 * 9.8 / 4) / 8.0) ** 2)
    yaw = m[MS_EULER + 2] - r[3, 0]
    assert reward == pytest.approx(-1e-3 * (position + 2.0 * yaw**2 + 0.5 * effort), rel=1e-12)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))


def test_seeded_resets_are_reproducible_and_draw_the_monte_carlo_runs():
    env = TrackingEnv({**UNCERTAIN, "uncertainty": {"initial_position": [-0.1, 0.1]}})
    first = [env.reset(seed=11)[1]["measurement"]] + [env.reset()[1]["measurement"] for _ in range(2)]
    again = [env.reset(seed=11)[1]["measurement"]] + [env.reset()[1]["measurement"] for _ in range(2)]
    np.testing.assert_array_equal(first, again)
    x0 = np.array(env.config.initial.position)
    draws = draw(env.config.uncertainty, 11, range(3))
    for i, m in enumerate(first):  # episode i of seed 11: run i of the Monte-Carlo study of seed 11
        np.testing.assert_array_equal(m[:3], x0 + [draws[c][i] for c in ("dx0", "dy0", "dz0")])
    assert not np.array_equal(first[0], first[1])
    assert not np.array_equal(env.reset(seed=12)[1]["measurement"], first[0])


def fly(env, policy, seed=0):
    obs, info = env.reset(seed=seed)
    total, errors = 0.0, []
    for _ in range(env.steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        errors.append(np.linalg.norm(obs[:3]))
        if terminated or truncated:
            break
    return total, np.array(errors), terminated, truncated, info


def test_a_pd_policy_holds_hover():
    env = TrackingEnv({**HOVER, "simulation": {"duration": 5.0}})
    total, errors, terminated, truncated, info = fly(env, PDPolicy(env))
    assert truncated and not terminated and info["status"] == "ok" and len(errors) == 5000
    assert errors[0] > 1.0  # it starts 1.04 m off (0.2, -0.2, 0 against 0, 0, 1)
    assert errors[-1000:].max() < 2e-3  # and holds the point within 2 mm over the last second (1.0 mm)
    assert -0.7 < total < -0.5  # -0.593: the return is mostly the first second's approach


def test_an_episode_terminates_on_divergence_with_the_penalty():
    env = TrackingEnv(HOVER, divergence_penalty=50.0)
    env.reset(seed=0)
    roll = np.array([-1.0, -1.0, -1.0, 1.0], dtype=np.float32)  # rotor 4 alone: a roll torque
    for k in range(1, env.steps + 1):  # noqa: B007 - the step it ended at is checked below
        obs, reward, terminated, truncated, info = env.step(roll)
        if terminated:
            break
    assert terminated and not truncated and k < 200 and info["status"] == "state_limit"
    assert reward == -50.0 and obs in env.observation_space


def test_an_episode_is_truncated_at_the_duration():
    env = TrackingEnv({**HOVER, "simulation": {"duration": 0.02}})
    env.reset(seed=0)
    hover = env.action_of(np.full(4, 4.9))
    ends = [env.step(hover)[2:4] for _ in range(20)]
    assert ends == [(False, False)] * 19 + [(False, True)] and env.steps == 20


@pytest.mark.parametrize("action", ACTIONS)
def test_the_vector_env_steps_as_n_single_envs_bit_for_bit(action):
    n = 3
    vector = TrackingVectorEnv(n, UNCERTAIN, action=action)
    singles = [TrackingEnv(UNCERTAIN, action=action) for _ in range(n)]
    obs, info = vector.reset(seed=7)
    for j, env in enumerate(singles):
        o, i = env.reset(seed=7 + j)
        np.testing.assert_array_equal(obs[j], o)
        np.testing.assert_array_equal(info["measurement"][j], i["measurement"])
    rng = np.random.default_rng(0)
    ended = [False] * n
    for _ in range(45):  # 20-step episodes: two next-step autoresets
        actions = (rng.uniform(-0.1, 0.1, (n, 4)) - 0.35).astype(np.float32)
        obs, rewards, terminated, truncated, info = vector.step(actions)
        for j, env in enumerate(singles):
            if ended[j]:
                o, i = env.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, i = env.step(actions[j])
            ended[j] = te or tr
            np.testing.assert_array_equal(obs[j], o)
            assert (rewards[j], terminated[j], truncated[j]) == (r, te, tr)
            np.testing.assert_array_equal(info["measurement"][j], i["measurement"])
            np.testing.assert_array_equal(info["reference"][j], i["reference"])
            assert info["t"][j] == i["t"] and info["status"][j] == i["status"] and info["_t"][j]
    assert truncated.sum() == 0 and vector._k.tolist() == [3] * n


@pytest.mark.parametrize("vector", [False, True])
def test_the_envs_sensors_delay_the_measurement_by_whole_periods(vector):
    """A sensor delay of 3 periods on the rigid body: the same actions fly the same vehicle, and the
    measurement handed out at step k is the undelayed one of step k - 3 (that of step 0 before then): its
    12 observables exactly, the body rates and R derived from them to round-off."""
    plant = {"kind": "rigid_body", "vehicle": "iris"}
    delayed = {**HOVER, "plant": {**plant, "sensors": {"delay": 3}}, "simulation": {"duration": 0.05}}
    prompt = {**HOVER, "plant": plant, "simulation": {"duration": 0.05}}
    if vector:
        envs = [TrackingVectorEnv(2, delayed), TrackingVectorEnv(2, prompt)]
    else:
        envs = [TrackingEnv(delayed), TrackingEnv(prompt)]
    seen = [[env.reset(seed=4)[1]["measurement"]] for env in envs]
    rng = np.random.default_rng(1)
    for _ in range(12):
        actions = rng.uniform(-0.3, -0.1, envs[0].action_space.shape).astype(np.float32)
        for env, out in zip(envs, seen):
            out.append(env.step(actions)[4]["measurement"])
    late, now = np.array(seen[0]), np.array(seen[1])
    expected = np.concatenate([np.broadcast_to(now[:1], (3, *now.shape[1:])), now[:-3]])
    np.testing.assert_array_equal(late[..., :N_OBSERVABLE], expected[..., :N_OBSERVABLE])
    np.testing.assert_allclose(late, expected, rtol=0, atol=1e-12)
    assert not np.array_equal(now[3], now[0])  # the vehicle moved


def test_a_run_shows_its_status_metrics_and_figure_in_a_notebook():
    run = quadtrack.simulate({"simulation": {"duration": 0.5}})
    page = run._repr_html_()
    assert "status <b>ok</b>" in page and "data:image/png;base64," in page
    assert f"{run.metrics['mean_abs_error']['z']:.4f}" in page and f"{run.metrics['peak_tilt']:.3f}" in page
    bare = quadtrack.simulate({"simulation": {"duration": 0.5}}, record=False)._repr_html_()
    assert "<img" not in bare and f"{run.metrics['mean_abs_error']['x']:.4f}" in bare
    # too heavy for its rotors: the paper's funnel (ppstsmc-robust) ends the run at its exit
    heavy = {"simulation": {"duration": 0.5}, "plant": {"mass": 8.0, "rotor_max": 4.0}}
    diverged = quadtrack.simulate({**heavy, "controller": {"name": "ppstsmc-robust"}})
    assert diverged.status != "ok" and f"status <b>{diverged.status} at t = " in diverged._repr_html_()
