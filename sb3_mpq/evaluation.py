"""Evaluation on a fixed list of seeded start states, so that agents are compared on the same episodes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm


def evaluate_episodes(agent: Any, env: gym.Env, seeds: Sequence[int], progress: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Episode costs (minus the summed rewards) and successes (``info["is_success"]`` at the last step, False when
    the env does not say) of ``agent`` on ``env``, one episode per ``env.reset(seed=seed)``.

    ``agent`` is anything with SB3's ``predict(obs, state=None, episode_start=None)``; its returned ``state`` is
    passed back, as ``evaluate_policy`` does.
    """
    costs, successes = np.zeros(len(seeds)), np.zeros(len(seeds), dtype=bool)
    for episode, seed in enumerate(tqdm(seeds, desc="evaluating", disable=not progress, leave=False)):
        obs, _ = env.reset(seed=int(seed))
        state, episode_start, done = None, np.array([True]), False
        while not done:
            action, state = agent.predict(obs, state=state, episode_start=episode_start)
            obs, reward, terminated, truncated, info = env.step(action)
            costs[episode] -= float(reward)
            episode_start, done = np.array([False]), terminated or truncated
        successes[episode] = bool(info.get("is_success", False))
    return costs, successes


def evaluate_on_seeds(agent: Any, env: gym.Env, seeds: Sequence[int], progress: bool = False) -> np.ndarray:
    """Episode costs of :func:`evaluate_episodes`."""
    return evaluate_episodes(agent, env, seeds, progress)[0]
