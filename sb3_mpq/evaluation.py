"""Evaluation on a fixed list of seeded start states, so that agents are compared on the same episodes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm


def evaluate_cost_traces(
    agent: Any, env: gym.Env, seeds: Sequence[int], progress: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Per-step costs (minus the rewards) and successes (``info["is_success"]`` at the last step, False when the
    env does not say) of ``agent`` on ``env``, one episode per ``env.reset(seed=seed)``.

    Returns ``(costs, successes)``: costs of shape (n_episodes, longest episode), zero after an episode's end.
    ``agent`` is anything with SB3's ``predict(obs, state=None, episode_start=None)``; its returned ``state`` is
    passed back, as ``evaluate_policy`` does.
    """
    traces, successes = [], np.zeros(len(seeds), dtype=bool)
    for episode, seed in enumerate(tqdm(seeds, desc="evaluating", disable=not progress, leave=False)):
        obs, _ = env.reset(seed=int(seed))
        state, episode_start, done, costs = None, np.array([True]), False, []
        while not done:
            action, state = agent.predict(obs, state=state, episode_start=episode_start)
            obs, reward, terminated, truncated, info = env.step(action)
            costs.append(-float(reward))
            episode_start, done = np.array([False]), terminated or truncated
        traces.append(costs)
        successes[episode] = bool(info.get("is_success", False))
    padded = np.zeros((len(traces), max((len(t) for t in traces), default=0)))
    for episode, costs in enumerate(traces):
        padded[episode, : len(costs)] = costs
    return padded, successes


def discounted_costs(traces: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted episode costs sum_t gamma^t c_t (n_episodes,) of per-step costs (n_episodes, T): the objective the
    planner and the Q-function optimize, where the episode cost is the undiscounted sum."""
    return traces @ gamma ** np.arange(traces.shape[1])


def evaluate_episodes(agent: Any, env: gym.Env, seeds: Sequence[int], progress: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Episode costs (the summed costs of :func:`evaluate_cost_traces`) and successes."""
    traces, successes = evaluate_cost_traces(agent, env, seeds, progress)
    return traces.sum(axis=1), successes


def evaluate_on_seeds(agent: Any, env: gym.Env, seeds: Sequence[int], progress: bool = False) -> np.ndarray:
    """Episode costs of :func:`evaluate_episodes`."""
    return evaluate_episodes(agent, env, seeds, progress)[0]
