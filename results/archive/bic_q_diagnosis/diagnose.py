"""What the Q-function of a BallInCupSparse MPQ run has learned, at each kept checkpoint: its values against their
free-energy targets and against the discounted cost-to-go the real episodes actually had (Monte Carlo), on every
transition of the replay buffer, split by how soon the real episode caught the ball.

    .venv/bin/python docs/results/bic_q_diagnosis/diagnose.py runs/study/kept --control-step 0.05

Each checkpoint folder holds ``model.zip`` and ``replay_buffer.pkl`` (paper_experiments' checkpoint).
"""

import argparse
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch as th

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ

GAMMA = 0.9


def discounted_cost_to_go(costs: np.ndarray, episode_steps: int) -> np.ndarray:
    """Per transition, sum_k gamma^k c_{t+k} to the end of its episode (a lower bound where the episode was cut)."""
    episodes = costs.reshape(-1, episode_steps)
    out = np.zeros_like(episodes)
    running = np.zeros(len(episodes))
    for t in range(episode_steps - 1, -1, -1):
        running = episodes[:, t] + GAMMA * running
        out[:, t] = running
    return out.reshape(-1)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("folder", type=Path)
    parser.add_argument("--control-step", type=float, default=0.05)
    parser.add_argument("--targets", type=int, default=512, help="transitions whose free-energy target is computed")
    args = parser.parse_args()
    env = gym.make("MPQ/BallInCupSparse-v0", control_step=args.control_step)
    steps = env.unwrapped.episode_steps
    print(
        f"{'checkpoint':<10} {'episodes':>8} {'Q mean':>7} {'target':>7} {'MC':>6} {'Q-MC, caught within 20 steps':>29} "
        f"{'Q-MC, later':>12} {'Q-MC, never':>12} {'corr(Q, MC)':>12} {'|Q - y|':>8}"
    )
    for folder in sorted(args.folder.iterdir(), key=lambda p: int(p.name[2:])):
        model = MPQ.load(folder / "model.zip", env=env)
        with open(folder / "replay_buffer.pkl", "rb") as file:
            buffer = pickle.load(file)
        n = buffer.pos - buffer.pos % steps
        costs = -buffer.rewards[:n, 0]
        mc = discounted_cost_to_go(costs, steps)
        features = th.as_tensor(buffer.observations["observation"][:n, 0], dtype=th.float32)
        actions = th.as_tensor(buffer.actions[:n, 0], dtype=th.float32)
        with th.no_grad():
            q = model.policy.q_net(features, actions).squeeze(-1).numpy()
        # Steps until the next catch in the real episode (inf: none before the episode's end).
        in_cup = (costs == 0).reshape(-1, steps)
        until = np.full(in_cup.shape, np.inf)
        following = np.full(len(in_cup), np.inf)
        for t in range(steps - 1, -1, -1):
            following = np.where(in_cup[:, t], 0.0, following + 1)
            until[:, t] = following
        until = until.reshape(-1)
        rng = np.random.default_rng(0)
        picked = rng.choice(n, size=min(args.targets, n), replace=False)
        next_states = buffer.next_observations["state"][picked, 0]
        result = model.planner.plan(next_states, None, model._terminal_cost(), model.n_target_iters, for_value=True)
        targets = costs[picked] + GAMMA * result.free_energy
        soon, later, never = until <= 20, (until > 20) & np.isfinite(until), ~np.isfinite(until)
        gap = q - mc

        def mean(mask, gap=gap):
            return f"{gap[mask].mean():+.2f} ({mask.sum()})" if mask.any() else "-"

        print(
            f"{folder.name:<10} {n // steps:>8} {q.mean():>7.2f} {targets.mean():>7.2f} {mc.mean():>6.2f} "
            f"{mean(soon):>29} {mean(later):>12} {mean(never):>12} {np.corrcoef(q, mc)[0, 1]:>12.2f} "
            f"{np.abs(q[picked] - targets).mean():>8.2f}"
        )


if __name__ == "__main__":
    main()
