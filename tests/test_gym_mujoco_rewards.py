"""Gymnasium's MuJoCo v5 rewards vectorized: their model through ``mujoco.rollout`` gives the costs, terminations and
observations of the env's own ``step`` (through the clone-and-step model, which runs that code), biased or not."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mpq_envs  # noqa: F401
from mpq_envs.gym_mujoco import EnvStepModel, GymMujocoModel
from mpq_envs.mujoco_model import set_state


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
    (costs, features, terminated), (env_costs, env_features, env_terminated) = rollouts_of_both(env_id, env_kwargs)
    np.testing.assert_allclose(costs, env_costs, rtol=0, atol=1e-9)
    np.testing.assert_allclose(features, env_features, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(terminated, env_terminated)
    if env_id in ("InvertedPendulum-v5", "Hopper-v5", "Walker2d-v5"):  # the random actions end some episodes early
        assert terminated.any() and (env_costs[terminated.cumsum(axis=1) - terminated > 0] == 0).all()
    else:
        assert not terminated.any()


def random_states(env, n_states: int, rng: np.random.Generator) -> np.ndarray:
    """Full physics states around the env's initial pose, spread wide enough that many next steps end their episode
    and many do not: every joint and velocity perturbed, a tenth of them far out (past Hopper's state range)."""
    mujoco_env = env.unwrapped
    qpos = mujoco_env.init_qpos + rng.uniform(-0.4, 0.4, (n_states, mujoco_env.model.nq))
    qvel = rng.normal(0.0, 2.0, (n_states, mujoco_env.model.nv))
    far = rng.random(n_states) < 0.1
    qvel[far] *= 80.0
    states = np.repeat(env.reset(seed=0)[0]["state"][None], n_states, axis=0)
    states[:, 1 : 1 + mujoco_env.model.nq] = qpos
    states[:, 1 + mujoco_env.model.nq : 1 + mujoco_env.model.nq + mujoco_env.model.nv] = qvel
    return states


@pytest.mark.parametrize("env_id", ["InvertedPendulum-v5", "Hopper-v5", "Walker2d-v5"])
def test_the_vectorized_termination_is_the_envs_own_on_10000_random_states(env_id):
    env = gym.make("MPQ/GymMujoco-v0", env_id=env_id)
    model = env.get_wrapper_attr("make_model")(seed=0)
    rng = np.random.default_rng(1)
    states = random_states(env, 10_000, rng)
    space = env.action_space
    actions = rng.uniform(space.low, space.high, (len(states), 1, *space.shape))
    _, _, terminated = model.rollout(states, actions)
    mujoco_env = env.unwrapped
    env_terminated = np.empty(len(states), dtype=bool)
    for i, (state, action) in enumerate(zip(states, actions[:, 0], strict=True)):
        set_state(mujoco_env.model, mujoco_env.data, state)
        env_terminated[i] = mujoco_env.step(action)[2]
    np.testing.assert_array_equal(terminated[:, 0], env_terminated)
    assert 0.05 < env_terminated.mean() < 0.95  # both outcomes, hundreds of times


def test_a_biased_stock_env_draws_per_rollout_through_mujoco_rollout():
    uncertain = {
        "torso_mass": {"field": "body_mass", "name": "torso", "range": [0.5, 2.0], "scale": True},
        "foot_friction": {"field": "geom_friction", "name": "foot_geom", "range": [0.5, 1.5], "column": 0},
    }
    env = gym.make("MPQ/GymMujoco-v0", env_id="Hopper-v5", uncertain=uncertain, dynamics="biased")
    start = env.reset(seed=0)[0]["state"]
    model = env.get_wrapper_attr("make_model")(seed=0)
    _, features, _ = model.rollout(np.repeat(start[None], 5, axis=0), np.full((5, 10, 3), 0.3))
    assert len(np.unique(features[:, 0])) == 5  # the same start and actions, another torso and foot each
    (costs, features, _), (env_costs, env_features, _) = rollouts_of_both(
        "Hopper-v5", uncertain=uncertain, dynamics={"torso_mass": 1.5, "foot_friction": 0.6}
    )
    np.testing.assert_allclose(costs, env_costs, rtol=0, atol=1e-9)  # explicit values: the env's own steps again
    np.testing.assert_allclose(features, env_features, rtol=0, atol=1e-9)


@pytest.mark.parametrize("env_id", ["InvertedDoublePendulum-v5", "Reacher-v5"])  # constraint forces, RK4's last stage
def test_envs_without_a_vectorized_reward_keep_the_clone_and_step_model(env_id):
    env = gym.make("MPQ/GymMujoco-v0", env_id=env_id)
    assert isinstance(env.get_wrapper_attr("make_model")(), EnvStepModel)
