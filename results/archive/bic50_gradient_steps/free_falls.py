"""Catches and free falls of 50-episode BallInCupSparse runs: which wins needed the agent.

On some start states the ball falls into the cup by itself: zero actions win them. SB3 seeds the training env once
(reset(seed=seed)) and resets it unseeded after each episode, so the training starts depend on the seed only; the
test starts are reset(seed=2000 + i). This replays both with zero actions, then counts, for every run of the given
paper_experiments result files, its wins on the other starts (catches) and the free falls it lost.

    .venv/bin/python docs/results/bic50_gradient_steps/free_falls.py docs/results/fig2_bic50/results.json ...

With ``--plot PATH`` it also draws each learner's catches so far against training episodes (mean over its seeds).
"""

import argparse
import json
from collections import defaultdict

import gymnasium as gym
import numpy as np

import mpq_envs  # noqa: F401

TEST_SEED = 2000


def zero_action_wins(env: gym.Env, reset_seeds: list[int | None]) -> set[int]:
    """Indices of the episodes, one per reset seed (None: unseeded), whose zero-action rollout ends in the cup."""
    wins = set()
    for index, seed in enumerate(reset_seeds):
        env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, dtype=env.action_space.dtype))
        if info["is_success"]:
            wins.add(index)
    return wins


parser = argparse.ArgumentParser()
parser.add_argument("results", nargs="+", help="paper_experiments results.json files")
parser.add_argument("--plot", default=None, help="PNG of the catches so far, per learner")
args = parser.parse_args()
env = gym.make("MPQ/BallInCupSparse-v0")
runs = [run | {"file": path.split("/")[-2]} for path in args.results for run in json.loads(open(path).read())["runs"]]
episodes = max(len(run["train_success"]) for run in runs)
tests = max(run["test_episodes"] for run in runs)
test_falls = zero_action_wins(env, [TEST_SEED + i for i in range(tests)])
train_falls = {seed: zero_action_wins(env, [seed] + [None] * (episodes - 1)) for seed in sorted({r["seed"] for r in runs})}
print(f"free falls: training { ({seed: sorted(f) for seed, f in train_falls.items()}) }, test {sorted(test_falls)}")
print(f"{'result folder':14} {'agent':16} seed  gradient steps  train: won catches lost-falls   test: won catches lost-falls")
for run in runs:
    won = {i for i, success in enumerate(run["train_success"]) if success}
    test_won = {i for i, success in enumerate(run["test_episode_successes"]) if success}
    falls = train_falls[run["seed"]]
    training = f"{len(won):3} {len(won - falls):3} {len(falls - won):3}" if run["train_success"] else "  -   -   -"
    print(
        f"{run['file']:14} {run['agent']:16} {run['seed']:4} {run['gradient_steps']:15}   {training:34}"
        f"{len(test_won):3} {len(test_won - test_falls):3} {len(test_falls - test_won):3}"
    )

if args.plot:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = defaultdict(list)  # (folder, agent, gradient steps) -> per seed, catches so far after each episode
    for run in runs:
        if run["train_success"]:
            falls = train_falls[run["seed"]]
            caught = [bool(success) and i not in falls for i, success in enumerate(run["train_success"])]
            curves[(run["file"], run["agent"], run["gradient_steps"])].append(np.cumsum(caught))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (folder, agent, steps), per_seed in curves.items():
        mean = np.mean(per_seed, axis=0)
        ax.plot(np.arange(1, len(mean) + 1), mean, label=f"{agent}, {steps} gradient steps ({folder}, {len(per_seed)} seeds)")
    ax.set_xlabel("training episode")
    ax.set_ylabel("catches so far (mean over seeds)")
    ax.set_title("BallInCupSparse: training wins that were not free falls")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f"Wrote {args.plot}")
