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
    :param lengths: each episode's steps (a terminating env's may end before its limit)
    :param step_infos: the numbers of each episode's first and last step ``info`` (e.g. Hopper's ``"x_position"``,
        Pusher's ``"reward_dist"``): how far it went, whether the object moved, which a return does not tell
    """

    traces: np.ndarray
    successes: np.ndarray
    first_success_steps: np.ndarray
    start_infos: list[dict] = field(default_factory=list)
    lengths: np.ndarray | None = None
    step_infos: list[tuple[dict, dict]] = field(default_factory=list)

    @property
    def costs(self) -> np.ndarray:
        """Episode costs (n_episodes,): the summed per-step costs."""
        return self.traces.sum(axis=1)

    def fields(self, prefix: str = "") -> dict[str, list]:
        """Per-episode lists, as result files keep them: successes, costs, first-success steps (-1: never) and the
        starts' boolean reset flags (BallInCupSparse's ``ball_below_rim`` as ``start_ball_below_rim``), each key
        prefixed ``prefix`` (``"test_"``)."""
        flags = {key for info in self.start_infos for key, value in info.items() if isinstance(value, bool)}
        return {
            f"{prefix}episode_successes": self.successes.tolist(),
            f"{prefix}episode_costs": self.costs.tolist(),
            f"{prefix}first_success_steps": self.first_success_steps.tolist(),
            **{
                f"{prefix}start_{key}": [bool(info.get(key, False)) for info in self.start_infos]
                for key in sorted(flags - {"is_success"})
            },
            **({} if self.lengths is None else {f"{prefix}episode_lengths": self.lengths.tolist()}),
            **{
                f"{prefix}{when}_step_{key}": [infos[index].get(key, float("nan")) for infos in self.step_infos]
                for index, when in enumerate(("first", "last"))
                for key in sorted({key for infos in self.step_infos for key in infos[index]})
            },
        }

    def to_dict(self) -> dict[str, list]:
        """A JSON-safe copy: :meth:`fields` and the per-step traces (:meth:`from_dict` reads it back)."""
        return self.fields() | {"traces": self.traces.tolist()}

    @classmethod
    def from_dict(cls, saved: dict[str, list]) -> EpisodeRecords:
        flags = {key.removeprefix("start_"): values for key, values in saved.items() if key.startswith("start_")}
        start_infos = [dict(zip(flags, values, strict=True)) for values in zip(*flags.values(), strict=True)]
        traces = np.array(saved["traces"], dtype=float).reshape(len(saved["episode_successes"]), -1)
        successes, first = np.array(saved["episode_successes"], dtype=bool), np.array(saved["first_success_steps"])
        lengths = np.array(saved["episode_lengths"]) if "episode_lengths" in saved else None  # some archived files lack them
        return cls(traces, successes, first, start_infos or [{} for _ in successes], lengths)


def evaluate_records(
    agent: Any, env: gym.Env, seeds: Sequence[int], progress: bool = False, deterministic: bool = True
) -> EpisodeRecords:
    """Play one episode of ``agent`` per ``env.reset(seed=seed)`` and record it (:class:`EpisodeRecords`).

    ``agent`` is anything with SB3's ``predict(obs, state=None, episode_start=None, deterministic=...)``; its
    returned ``state`` is passed back, as ``evaluate_policy`` does. ``deterministic`` as there: SAC's mean action,
    not a sample of its exploring policy (the planners plan the same either way).
    """
    traces, start_infos, step_infos = [], [], []
    successes, first_success = np.zeros(len(seeds), dtype=bool), np.full(len(seeds), -1)
    for episode, seed in enumerate(tqdm(seeds, desc="evaluating", disable=not progress, leave=False)):
        obs, start_info = env.reset(seed=int(seed))
        start_infos.append(start_info)
        state, episode_start, done, costs = None, np.array([True]), False, []
        while not done:
            action, state = agent.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
            obs, reward, terminated, truncated, info = env.step(action)
            costs.append(-float(reward))
            if len(costs) == 1:
                first_info = numbers_of(info)
            if first_success[episode] < 0 and info.get("is_success", False):
                first_success[episode] = len(costs)
            episode_start, done = np.array([False]), terminated or truncated
        traces.append(costs)
        step_infos.append((first_info, numbers_of(info)))
        successes[episode] = bool(info.get("is_success", False))
    padded = np.zeros((len(traces), max((len(t) for t in traces), default=0)))
    for episode, costs in enumerate(traces):
        padded[episode, : len(costs)] = costs
    lengths = np.array([len(costs) for costs in traces], dtype=int)
    return EpisodeRecords(padded, successes, first_success, start_infos, lengths, step_infos)


def numbers_of(info: dict) -> dict[str, float]:
    """The real numbers of a step's ``info`` (flags and arrays left out)."""
    return {key: float(value) for key, value in info.items()
            if isinstance(value, (int, float, np.number)) and not isinstance(value, (bool, np.bool_))}  # fmt: skip


def discounted_costs(traces: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted episode costs sum_t gamma^t c_t (n_episodes,) of per-step costs (n_episodes, T): the objective the
    planner and the Q-function optimize, where the episode cost is the undiscounted sum."""
    return traces @ gamma ** np.arange(traces.shape[1])


def paired_gain(a: np.ndarray, b: np.ndarray) -> tuple[float, float, int]:
    """How much ``a`` beats ``b`` on the same episodes (the same seeds and starts, any shape, e.g. (seeds, starts)):
    the mean of ``a - b``, its standard error and the number of pairs. Pairing by start removes what the starts
    share, so it resolves smaller differences than comparing the two pooled rates."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape or a.size < 2:
        raise ValueError(f"paired_gain needs two results of the same episodes, at least 2; got shapes {a.shape}, {b.shape}")
    gain = (a - b).ravel()
    return float(gain.mean()), float(gain.std(ddof=1) / np.sqrt(gain.size)), gain.size
