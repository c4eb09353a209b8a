"""PendulumSwingup: the env, its parameters, and the batched model against stepping the env."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mpq_envs  # noqa: F401
from mpq_envs.pendulum import BIASED_RANGES, PendulumModel, PendulumSwingupEnv, pendulum_cost

ENV_ID = "MPQ/PendulumSwingup-v0"


def step_env(env, actions):
    """Rewards and observations of stepping ``env`` through ``actions`` (H, 1)."""
    rewards, observations = [], []
    for action in actions:
        obs, reward, *_ = env.step(action)
        rewards.append(reward)
        observations.append(obs)
    return np.array(rewards), observations


@pytest.mark.parametrize("dynamics", ["true", {"m": 1.3, "l": 0.95}])
def test_model_reproduces_the_env_exactly(dynamics):
    env = gym.make(ENV_ID, dynamics=dynamics)
    model = PendulumModel(dynamics)
    rng = np.random.default_rng(0)
    for episode in range(5):
        obs, _ = env.reset(seed=episode)
        actions = rng.uniform(-3, 3, size=(40, 1))  # beyond the torque limit too: both clip
        costs, features, _ = model.rollout(obs["state"][None], actions[None])
        rewards, observations = step_env(env, actions)
        np.testing.assert_array_equal(costs[0], -rewards)
        # features are those of s_{H-1}: the state after H-1 steps
        np.testing.assert_array_equal(features[0].astype(np.float32), observations[-2]["observation"])


def test_batched_rollout_matches_one_at_a_time():
    model = PendulumModel("true")
    rng = np.random.default_rng(1)
    states = rng.uniform(-3, 3, size=(16, 2))
    actions = rng.uniform(-2, 2, size=(16, 12, 1))
    costs, features, _ = model.rollout(states, actions)
    assert costs.shape == (16, 12) and features.shape == (16, 3)
    for i in range(16):
        single_costs, single_features, _ = model.rollout(states[i : i + 1], actions[i : i + 1])
        np.testing.assert_array_equal(single_costs[0], costs[i])
        np.testing.assert_array_equal(single_features[0], features[i])


def test_biased_model_draws_new_parameters_per_rollout():
    model = PendulumModel("biased", seed=0)
    states = np.tile([[0.5, 0.0]], (64, 1))
    actions = np.zeros((64, 10, 1))
    costs, _, _ = model.rollout(states, actions)
    assert len(np.unique(costs[:, -1])) == 64  # every rollout has its own m, l
    true_costs, _, _ = PendulumModel("true").rollout(states[:1], actions[:1])
    assert not np.allclose(costs[:, -1], true_costs[0, -1])
    again, _, _ = model.rollout(states, actions)
    assert not np.array_equal(costs, again)  # fresh draws at every call


def test_biased_parameters_lie_in_the_papers_ranges():
    env = gym.make(ENV_ID, dynamics="biased")
    draws = []
    for seed in range(50):
        env.reset(seed=seed)
        draws.append([env.unwrapped.params["m"], env.unwrapped.params["l"]])
    draws = np.array(draws)
    for column, name in enumerate(["m", "l"]):
        low, high = BIASED_RANGES[name]
        assert draws[:, column].min() >= low and draws[:, column].max() <= high
        assert draws[:, column].max() - draws[:, column].min() > 0.3  # spread, not a constant
    assert gym.make(ENV_ID).unwrapped.dynamics == "true"  # the real env defaults to the true system


def test_heavier_pendulum_falls_differently():
    states = np.array([[0.3, 0.0]])
    actions = np.full((1, 20, 1), 1.0)
    light = PendulumModel({"m": 1.0}).rollout(states, actions)[0]
    heavy = PendulumModel({"m": 1.5}).rollout(states, actions)[0]
    assert not np.allclose(light, heavy)


def test_env_api_and_observations():
    env = gym.make(ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"observation", "state"}
    theta, theta_dot = obs["state"]
    np.testing.assert_allclose(obs["observation"], [np.cos(theta), np.sin(theta), theta_dot], rtol=1e-6)
    starts = [env.reset(seed=s)[0]["state"] for s in range(20)]
    assert np.ptp(np.array(starts)[:, 0]) > 1.0  # random initial state every episode
    n_steps, truncated = 0, False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert not terminated and reward == -info["cost"]
        n_steps += 1
    assert n_steps == 200  # 10 s at dt = 0.05


def test_cost_is_the_papers():
    assert pendulum_cost(np.array([0.0]), np.array([0.0]))[0] == 0.0
    np.testing.assert_allclose(pendulum_cost(np.array([np.pi / 2]), np.array([2.0])), (np.pi / 2) ** 2 + 0.4)
    np.testing.assert_allclose(pendulum_cost(np.array([2 * np.pi + 0.1]), np.array([0.0])), 0.01)  # wrapped angle


def test_reset_to_a_given_state_and_render():
    env = PendulumSwingupEnv(render_mode="rgb_array")
    obs, _ = env.reset(options={"state": [np.pi, 0.0]})
    np.testing.assert_array_equal(obs["state"], [np.pi, 0.0])
    assert env.render().shape == (200, 200, 3)


@pytest.mark.parametrize("dynamics", ["fake", {"mass": 1.0}, {"m": -1.0}])
def test_bad_dynamics_are_rejected(dynamics):
    with pytest.raises(ValueError):
        PendulumSwingupEnv(dynamics=dynamics)


@pytest.mark.parametrize("resample, n_distinct", [("reset", 1), ("step", 5)])
def test_domain_randomization_draws_parameters_every_step(resample, n_distinct):
    env = PendulumSwingupEnv(dynamics="biased", resample=resample)
    env.reset(seed=0)
    masses = []
    for _ in range(5):
        env.step(np.zeros(1))
        masses.append(env.params["m"])
    assert len(set(masses)) == n_distinct and all(0.9 <= m <= 1.5 for m in masses)
