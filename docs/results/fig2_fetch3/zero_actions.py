"""FetchPushBlock with zero actions on the test and evaluation starts of paper_experiments.py: which starts a gripper
that does nothing wins, and its summed costs (the "zero actions" row of docs/RESULTS.md's FetchPushBlock tables).

    OMP_NUM_THREADS=1 .venv/bin/python docs/results/fig2_fetch3/zero_actions.py
"""

import gymnasium as gym
import numpy as np

import mpq_envs  # noqa: F401  (registers MPQ/FetchPushBlock-v0)


def zero_action_episode(env: gym.Env, seed: int) -> tuple[float, bool]:
    env.reset(seed=seed)
    cost, info, done = 0.0, {}, False
    while not done:
        _, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, dtype=env.action_space.dtype))
        cost -= float(reward)
        done = terminated or truncated
    return cost, bool(info["is_success"])


if __name__ == "__main__":
    env = gym.make("MPQ/FetchPushBlock-v0")
    for name, seeds in (("test", range(2000, 2020)), ("evaluation", range(1000, 1005))):
        results = [zero_action_episode(env, seed) for seed in seeds]
        costs = [round(cost, 2) for cost, _ in results]
        won = [seed for seed, (_, success) in zip(seeds, results, strict=True) if success]
        print(f"{name} starts {seeds.start}-{seeds.stop - 1}: won {won}; costs {costs}")
        means = ", ".join(f"first {n}: {np.mean(costs[:n]):.2f}" for n in (5, 10, 20) if n <= len(costs))
        print(f"  mean cost of the {means}")
