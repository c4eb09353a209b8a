"""Checks every MuJoCo task's tests share."""

import gymnasium as gym
import numpy as np

from sb3_mpq import MPQ


def assert_load_plans_the_same(model: MPQ, env_id: str, path) -> np.ndarray:
    """Save ``model``, load it in a fresh env, and compare the first planned action from the same reseed; returns it."""
    model.save(path)
    loaded = MPQ.load(path, env=gym.make(env_id))
    obs, _ = gym.make(env_id).reset(seed=0)
    actions = []
    for agent in (model, loaded):
        agent.set_random_seed(1)
        actions.append(agent.predict(obs, episode_start=np.ones(1, dtype=bool))[0])
    np.testing.assert_allclose(actions[0], actions[1], rtol=0, atol=1e-6)
    space = gym.make(env_id).action_space
    assert actions[0].shape == space.shape and space.contains(actions[0].astype(space.dtype))
    return actions[0]
