"""How the free energy that a replayed target uses compares with the paper's re-planned one, at the same Q.

A trained MPQ acts for ``--episodes`` real episodes; at every ``--every``-th step the state s and the warm-started
mean the agent planned from there are kept. At each such state, with the model's final Q-function:

- replayed: ``--repeats`` acting plans (one warm-started iteration, fresh noise each), each sample set's free energy
  (what ``q_targets="replay"`` reads back; with the same Q it is the acting plan's own);
- re-planned: ``--repeats`` runs of ``n_target_iters`` cold-started iterations (``q_targets="replan"``).

Prints and writes, over the states: the median across states of each estimate's standard deviation over the repeats,
and the median and the quartiles of the per-state difference of their means (replayed minus re-planned; in cost
units, which the targets then multiply by gamma).

    python docs/results/q_targets/variance.py MODEL.zip --env MPQ/BallInCupSparse-v0 --out variance_bic.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("model", type=Path)
    parser.add_argument("--env", required=True)
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--every", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1000, help="first episode's start seed (validation starts)")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    env = gym.make(args.env)
    model = MPQ.load(args.model, env=env)
    planner, q = model.planner, model.policy.terminal_cost()
    planner.seed(0)
    states, means = [], []
    for episode in range(args.episodes):
        obs, _ = env.reset(seed=args.seed + episode)
        mean, done, t = None, False, 0
        while not done:
            state = model.policy.states_of(obs)
            start = planner.initial_mean(1) if mean is None else mean
            if t % args.every == 0:
                states.append(state[0])
                means.append(start[0])
            action, mean, _ = model.policy.plan(state, start)
            obs, _, terminated, truncated, _ = env.step(action[0])
            done, t = terminated or truncated, t + 1
    states, means = np.array(states), np.array(means)
    replayed = np.stack([planner.plan(states, means, q, 1).free_energy for _ in range(args.repeats)])  # (R, S)
    replanned = np.stack([planner.plan(states, None, q, model.n_target_iters).free_energy for _ in range(args.repeats)])
    difference = replayed.mean(axis=0) - replanned.mean(axis=0)
    result = {
        "model": str(args.model),
        "env": args.env,
        "states": len(states),
        "repeats": args.repeats,
        "n_target_iters": model.n_target_iters,
        "replayed_std_median": float(np.median(replayed.std(axis=0, ddof=1))),
        "replanned_std_median": float(np.median(replanned.std(axis=0, ddof=1))),
        "difference_median": float(np.median(difference)),
        "difference_quartiles": [float(np.quantile(difference, 0.25)), float(np.quantile(difference, 0.75))],
        "free_energy_median": float(np.median(replanned.mean(axis=0))),
    }
    print(json.dumps(result, indent=1))
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
