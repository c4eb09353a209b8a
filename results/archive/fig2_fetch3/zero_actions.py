"""FetchPushBlock with zero actions on the test and evaluation starts of paper_experiments.py: which starts a gripper
that does nothing wins, and its summed costs (the "zero actions" row of docs/RESULTS.md's FetchPushBlock tables).

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/fig2_fetch3/zero_actions.py
"""

import gymnasium as gym
import numpy as np

import mpq_envs  # noqa: F401  (registers MPQ/FetchPushBlock-v0)
from sb3_mpq.evaluation import evaluate_records


class ZeroActions:
    """An agent for :func:`~sb3_mpq.evaluation.evaluate_records` that always does nothing."""

    def __init__(self, action_space: gym.spaces.Box):
        self.action = np.zeros(action_space.shape, dtype=action_space.dtype)

    def predict(self, obs, state=None, episode_start=None):
        return self.action, state


if __name__ == "__main__":
    env = gym.make("MPQ/FetchPushBlock-v0")
    for name, seeds in (("test", range(2000, 2020)), ("evaluation", range(1000, 1005))):
        records = evaluate_records(ZeroActions(env.action_space), env, seeds)
        episode_costs, successes = records.costs, records.successes
        costs = [round(float(cost), 2) for cost in episode_costs]
        won = [seed for seed, success in zip(seeds, successes, strict=True) if success]
        print(f"{name} starts {seeds.start}-{seeds.stop - 1}: won {won}; costs {costs}")
        means = ", ".join(f"first {n}: {np.mean(costs[:n]):.2f}" for n in (5, 10, 20) if n <= len(costs))
        print(f"  mean cost of the {means}")
