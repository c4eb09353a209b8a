"""Evaluation on a fixed list of seeded start states, so that agents are compared on the same episodes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm


@dataclass
class EpisodeRecords:
    """What happened in each evaluation episode, in the order of the seeds.

    :param traces: per-step costs (minus the rewards) (n_episodes, longest episode), zero after an episode's end
    :param successes: ``info["is_success"]`` at each episode's last step (False where the env does not say)
    :param first_success_steps: the first env step (1-based) whose ``info["is_success"]`` was true, -1 for none: when
        the task was first solved, which a success at the end does not tell (a ball nudged into the cup as it falls,
        or caught after a swing)
    :param start_infos: each reset's ``info`` (e.g. BallInCupSparse's ``"ball_below_rim"``)
    """

    traces: np.ndarray
    successes: np.ndarray
    first_success_steps: np.ndarray
    start_infos: list[dict] = field(default_factory=list)

    @property
    def costs(self) -> np.ndarray:
        """Episode costs (n_episodes,): the summed per-step costs."""
        return self.traces.sum(axis=1)


def evaluate_records(agent: Any, env: gym.Env, seeds: Sequence[int], progress: bool = False) -> EpisodeRecords:
    """Play one episode of ``agent`` per ``env.reset(seed=seed)`` and record it (:class:`EpisodeRecords`).

    ``agent`` is anything with SB3's ``predict(obs, state=None, episode_start=None)``; its returned ``state`` is
    passed back, as ``evaluate_policy`` does.
    """
    traces, start_infos = [], []
    successes, first_success = np.zeros(len(seeds), dtype=bool), np.full(len(seeds), -1)
    for episode, seed in enumerate(tqdm(seeds, desc="evaluating", disable=not progress, leave=False)):
        obs, start_info = env.reset(seed=int(seed))
        start_infos.append(start_info)
        state, episode_start, done, costs = None, np.array([True]), False, []
        while not done:
            action, state = agent.predict(obs, state=state, episode_start=episode_start)
            obs, reward, terminated, truncated, info = env.step(action)
            costs.append(-float(reward))
            if first_success[episode] < 0 and info.get("is_success", False):
                first_success[episode] = len(costs)
            episode_start, done = np.array([False]), terminated or truncated
        traces.append(costs)
        successes[episode] = bool(info.get("is_success", False))
    padded = np.zeros((len(traces), max((len(t) for t in traces), default=0)))
    for episode, costs in enumerate(traces):
        padded[episode, : len(costs)] = costs
    return EpisodeRecords(padded, successes, first_success, start_infos)


def discounted_costs(traces: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted episode costs sum_t gamma^t c_t (n_episodes,) of per-step costs (n_episodes, T): the objective the
    planner and the Q-function optimize, where the episode cost is the undiscounted sum."""
    return traces @ gamma ** np.arange(traces.shape[1])
