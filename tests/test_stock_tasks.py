"""The stock-task suite's envs (``MPQ/Hopper-v5``, ...): every named parameter exists in its MJCF, moves the physics,
and its biased draws lie within 35 % of the truth."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mpq_envs  # noqa: F401
from mpq_envs.stock_tasks import STOCK_TASKS


@pytest.mark.parametrize("env_id", list(STOCK_TASKS))
def test_each_stock_task_names_two_or_three_parameters_that_change_its_dynamics(env_id):
    task = STOCK_TASKS[env_id]
    assert 2 <= len(task.uncertain) <= 3 and task.steps >= 5_000
    env = gym.make(f"MPQ/{env_id}")  # registered with its uncertain parameters and the stock env's time limit
    assert env.spec.max_episode_steps == gym.spec(env_id).max_episode_steps
    generic = gym.make("MPQ/GymMujoco-v0", env_id=env_id, uncertain=task.uncertain)
    np.testing.assert_array_equal(env.reset(seed=0)[0]["state"], generic.reset(seed=0)[0]["state"])
    parameters = env.get_wrapper_attr("parameters")
    assert all(p.true == 1.0 and p.biased_range == (0.65, 1.35) for p in parameters)  # 35 % around the truth
    start = env.reset(seed=0)[0]["state"]
    nq, nv = env.unwrapped.model.nq, env.unwrapped.model.nv
    start[1 + nq : 1 + nq + nv] += 0.5  # every joint moving: a damping shows even where nothing is pushed yet
    actions = np.full((1, 10, *env.action_space.shape), 0.5 * env.action_space.high)
    true_next = None
    for p in parameters:  # each one alone, at its range's end, moves where the same actions lead
        values = {q.name: (1.35 if q is p else 1.0) for q in parameters}
        moved = gym.make(f"MPQ/{env_id}", dynamics=values)
        model = moved.get_wrapper_attr("make_model")()
        _, features, _ = model.rollout(start[None], actions)
        if true_next is None:
            truth = gym.make(f"MPQ/{env_id}").get_wrapper_attr("make_model")()
            true_next = truth.rollout(start[None], actions)[1]
        assert not np.allclose(features, true_next, atol=1e-6), p.name
