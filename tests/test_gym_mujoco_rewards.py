"""Gymnasium's MuJoCo v5 rewards vectorized: their model through ``mujoco.rollout`` gives the costs, terminations and
observations of the env's own ``step`` (through the clone-and-step model, which runs that code), biased or not."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mpq_envs  # noqa: F401
from mpq_envs.gym_mujoco import EnvStepModel, GymMujocoModel


def rollouts_of_both(env_id: str, env_kwargs=None, horizon: int = 40, n_starts: int = 4, **wrapper_kwargs):
    """The vectorized model's and the env's own rollouts (costs, features) of random actions from seeded starts."""
    env = gym.make("MPQ/GymMujoco-v0", env_id=env_id, env_kwargs=env_kwargs, **wrapper_kwargs)
    model = env.get_wrapper_attr("make_model")(seed=0)
    assert isinstance(model, GymMujocoModel)
    clone = EnvStepModel(env_id, env_kwargs, 1, model.parameters, model.dynamics)
    rng = np.random.default_rng(0)
    starts = np.array([env.reset(seed=seed)[0]["state"] for seed in range(n_starts)])
    space = env.action_space
    actions = rng.uniform(space.low, space.high, (n_starts, horizon, *space.shape))
    return model.rollout(starts, actions), clone.rollout(starts, actions)


@pytest.mark.parametrize(
    "env_id, env_kwargs",
    [
        ("InvertedPendulum-v5", None),
        ("Hopper-v5", None),
        ("Hopper-v5", {"forward_reward_weight": 2.0, "exclude_current_positions_from_observation": False}),
        ("Hopper-v5", {"healthy_state_range": (-0.5, 0.5)}),  # the state range ends episodes, not the height
        ("Walker2d-v5", None),
        ("HalfCheetah-v5", {"ctrl_cost_weight": 0.5}),
        ("Swimmer-v5", None),
        ("Pusher-v5", {"reward_near_weight": 1.0}),  # body positions: frame sensors on the planner's MJCF
    ],
)
def test_the_vectorized_model_gives_the_envs_own_costs_and_observations(env_id, env_kwargs):
    (costs, features), (env_costs, env_features) = rollouts_of_both(env_id, env_kwargs)
    np.testing.assert_allclose(costs, env_costs, rtol=0, atol=1e-9)
    np.testing.assert_allclose(features, env_features, rtol=0, atol=1e-9)
    if env_id in ("InvertedPendulum-v5", "Hopper-v5", "Walker2d-v5"):  # the random actions end some episodes early
        ended = env_costs[:, -1] == 0
        assert ended.any()


def test_a_biased_stock_env_draws_per_rollout_through_mujoco_rollout():
    uncertain = {
        "torso_mass": {"field": "body_mass", "name": "torso", "range": [0.5, 2.0], "scale": True},
        "foot_friction": {"field": "geom_friction", "name": "foot_geom", "range": [0.5, 1.5], "column": 0},
    }
    env = gym.make("MPQ/GymMujoco-v0", env_id="Hopper-v5", uncertain=uncertain, dynamics="biased")
    start = env.reset(seed=0)[0]["state"]
    model = env.get_wrapper_attr("make_model")(seed=0)
    _, features = model.rollout(np.repeat(start[None], 5, axis=0), np.full((5, 10, 3), 0.3))
    assert len(np.unique(features[:, 0])) == 5  # the same start and actions, another torso and foot each
    (costs, features), (env_costs, env_features) = rollouts_of_both(
        "Hopper-v5", uncertain=uncertain, dynamics={"torso_mass": 1.5, "foot_friction": 0.6}
    )
    np.testing.assert_allclose(costs, env_costs, rtol=0, atol=1e-9)  # explicit values: the env's own steps again
    np.testing.assert_allclose(features, env_features, rtol=0, atol=1e-9)


@pytest.mark.parametrize("env_id", ["InvertedDoublePendulum-v5", "Reacher-v5"])  # constraint forces, RK4's last stage
def test_envs_without_a_vectorized_reward_keep_the_clone_and_step_model(env_id):
    env = gym.make("MPQ/GymMujoco-v0", env_id=env_id)
    assert isinstance(env.get_wrapper_attr("make_model")(), EnvStepModel)
