"""MPQ's settings where an argument is left as None: generic constants, overridden by what the model env's task
declares next to itself, the class attribute ``mpq_settings`` of its env (the paper's Table 3, horizons and
Algorithm 1's schedule for the paper's tasks, in ``mpq_envs``). A user's own env may declare its own the same way.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec, load_env_creator

# For envs that declare nothing; noise_cov None means a std of a sixteenth of each action's range (default_noise_cov).
# SB3's per-step schedule, with minibatches of 128.
GENERIC_SETTINGS: dict[str, Any] = dict(
    horizon=10,
    n_samples=32,
    noise_cov=None,
    temperature=0.1,
    step_size=0.5,
    gamma=0.99,
    n_iters=1,
    n_target_iters=3,
    q_targets="replay",  # results/archive/q_targets: as good as the paper's re-planning on validation starts, 9x cheaper
    planner_kwargs={},
    train_freq=1,
    gradient_steps=1,
    batch_size=128,
    learning_starts=100,
)


def env_class(env_id: str | EnvSpec | None) -> Any:
    """The class (or creator) behind a registered id or spec, or None where there is none to find."""
    try:
        spec = gym.spec(env_id) if isinstance(env_id, str) else env_id
    except gym.error.Error:
        return None  # the algorithm reports an unknown id with what to do when it builds the model env
    if spec is None:
        return None
    return spec.entry_point if callable(spec.entry_point) else load_env_creator(spec.entry_point)


def task_settings(env_id: str | EnvSpec | None) -> dict[str, Any]:
    """The settings for a model env: :data:`GENERIC_SETTINGS`, updated with its env class's ``mpq_settings``."""
    declared = getattr(env_class(env_id), "mpq_settings", {})
    unknown = set(declared) - set(GENERIC_SETTINGS)
    if unknown:
        raise ValueError(f"mpq_settings of {env_id} has unknown entries {sorted(unknown)}; known: {list(GENERIC_SETTINGS)}")
    return {**GENERIC_SETTINGS, **declared}


def default_noise_cov(action_space: spaces.Box) -> np.ndarray:
    """Sigma's diagonal for an unknown env: a noise std of a sixteenth of each action's range. Measured on two stock
    envs (results/archive/generic_noise, pusher_noise): MPPI did better there at a sixteenth than at a quarter or
    an eighth, on validation starts, and MPQ beat MPPI at it on the test starts."""
    return ((action_space.high - action_space.low).astype(np.float64) / 16) ** 2
