"""What the tests by behaviour share: every registered env, tiny settings for it, and the checks of the MuJoCo tasks."""

import gymnasium as gym
import numpy as np

import mpq_envs  # noqa: F401
from sb3_mpq import MPPI, MPQ, SoftQ

# Every registered env id, with the arguments it needs (GymMujoco wraps a stock MuJoCo env, true dynamics only).
ENVS = {
    "MPQ/PendulumSwingup-v0": ({}, {"dynamics": "biased"}),
    "MPQ/BallInCupSparse-v1": ({}, {"dynamics": "biased"}),
    "MPQ/FetchPushBlock-v0": ({}, {"dynamics": "biased"}),
    "MPQ/FrankaDrawerOpen-v1": ({}, {"dynamics": "biased"}),
    "MPQ/GymMujoco-v0": ({"env_id": "InvertedPendulum-v5"}, {"dynamics": "true"}),
}
# A few steps of per-step training with tiny plans: seconds on every task.
TINY = dict(horizon=2, n_samples=4, learning_starts=6, batch_size=4, n_target_iters=1, train_freq=1, gradient_steps=1)
SETTINGS = ("horizon", "n_samples", "noise_cov", "temperature", "step_size", "gamma", "n_iters", "n_target_iters",
            "planner_kwargs", "model_env", "model_env_kwargs")  # fmt: skip


def build(model_class, env_id: str):
    env_kwargs, model_env_kwargs = ENVS[env_id]
    kwargs = dict(TINY, model_env_kwargs=model_env_kwargs)
    if model_class is MPPI:
        kwargs = {name: kwargs[name] for name in ("horizon", "n_samples", "model_env_kwargs")}
    if model_class is SoftQ:
        kwargs.pop("horizon")
    return model_class("MlpPolicy", gym.make(env_id, **env_kwargs), seed=0, **kwargs)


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
