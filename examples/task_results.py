"""A short BallInCupSparse (or ``--env`` FetchPushBlock) run for docs/RESULTS.md: MPQ (the paper's short H, biased
model) against MPPI with the same H and model.

For every seed, MPQ is trained on the real system (true parameters) for ``--episodes`` episodes, planning on the
biased model (the task's parameters drawn from the paper's Table 1 distribution for every rollout), with the
paper's Algorithm 1 schedule: after every episode, ``--minibatches`` gradient steps on minibatches of
``--batch-size``. It is evaluated every ``--eval-every`` episodes on the same seeded start states (seeds 1000, ...)
of the real system: success rate (``info["is_success"]`` at the episode's end) and mean episode cost. MPPI with the
same H on the biased model is evaluated on the same start states. Writes ``results.json`` and ``results.png``.

    python examples/task_results.py --seeds 0 1 --episodes 30 --out runs/ball_in_cup_results

The paper trains for 350 episodes (Table 2); this run is a much shorter check of the same comparison. For
FetchPushBlock (H = 10, 100-step episodes) a planning step rolls out 7,200 physics steps, so on a small machine use
small target batches, e.g. ``--env MPQ/FetchPushBlock-v0 --minibatches 4 --batch-size 8 --n-target-iters 1``.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402

import mpq_envs  # noqa: E402, F401
from sb3_mpq import MPPI, MPQ  # noqa: E402
from sb3_mpq.evaluation import evaluate_episodes  # noqa: E402


class EpisodeEvalCallback(BaseCallback):
    """Evaluates at the start and every ``eval_every`` episodes: (episodes, success rate, mean cost, wall-clock)."""

    def __init__(self, env_id: str, eval_seeds, eval_every: int):
        super().__init__()
        self.eval_env, self.eval_seeds, self.eval_every = gym.make(env_id), list(eval_seeds), eval_every
        self.episode_steps = self.eval_env.spec.max_episode_steps
        self.curve: list[tuple[int, float, float, float]] = []
        self.start = time.perf_counter()

    def evaluate(self) -> None:
        costs, successes = evaluate_episodes(self.model, self.eval_env, self.eval_seeds)
        episodes = self.num_timesteps // self.episode_steps
        self.curve.append((episodes, float(successes.mean()), float(costs.mean()), time.perf_counter() - self.start))
        print(f"  episode {episodes}: success {successes.mean():.2f}, cost {costs.mean():.1f}", flush=True)

    def _on_training_start(self) -> None:
        self.start = time.perf_counter()
        self.evaluate()

    def _on_step(self) -> bool:
        if self.num_timesteps % (self.eval_every * self.episode_steps) == 0:
            self.evaluate()
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="MPQ/BallInCupSparse-v0")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--n-target-iters", type=int, default=None, help="default: the paper's for the env")
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--minibatches", type=int, default=20, help="gradient steps after every episode (M)")
    parser.add_argument("--batch-size", type=int, default=64, help="minibatch size (K)")
    parser.add_argument("--eval-every", type=int, default=5)
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--out", type=Path, default=None, help="default: runs/<task>_results")
    args = parser.parse_args()
    args.out = args.out or Path("runs") / (args.env.split("/")[-1].split("-")[0] + "_results")
    args.out.mkdir(parents=True, exist_ok=True)
    eval_seeds = range(1000, 1000 + args.eval_episodes)
    episode_steps = gym.spec(args.env).max_episode_steps
    target_iters = {} if args.n_target_iters is None else {"n_target_iters": args.n_target_iters}

    runs: dict[str, dict] = {"mpq": {}, "mppi_h4_biased": {}}
    for seed in args.seeds:
        callback = EpisodeEvalCallback(args.env, eval_seeds, args.eval_every)
        start = time.perf_counter()
        model = MPQ(
            "MlpPolicy",
            args.env,
            seed=seed,
            train_freq=(1, "episode"),
            gradient_steps=args.minibatches,
            batch_size=args.batch_size,
            learning_starts=episode_steps,
            **target_iters,
        )
        horizon = model.horizon
        print(f"seed {seed}: MPQ H={horizon}, biased model", flush=True)
        model.learn(args.episodes * episode_steps, callback=callback, progress_bar=True)
        runs["mpq"][seed] = {"curve": callback.curve, "wall_s": time.perf_counter() - start}
        costs, successes = evaluate_episodes(MPPI("MlpPolicy", args.env, seed=seed), gym.make(args.env), eval_seeds)
        runs["mppi_h4_biased"][seed] = {"success": float(successes.mean()), "cost": float(costs.mean())}
        print(f"  MPPI H={horizon} biased: success {successes.mean():.2f}, cost {costs.mean():.1f}", flush=True)

    mpq_success = np.array([runs["mpq"][s]["curve"][-1][1] for s in args.seeds])
    mppi_success = np.array([runs["mppi_h4_biased"][s]["success"] for s in args.seeds])
    summary = {
        "env": args.env,
        "horizon": horizon,
        "machine": f"{platform.machine()}, {platform.python_version()}",
        "episodes": args.episodes,
        "eval_episodes": args.eval_episodes,
        "mpq_final_success_mean": float(mpq_success.mean()),
        "mppi_h4_biased_success_mean": float(mppi_success.mean()),
        "mpq_train_wall_s": [runs["mpq"][s]["wall_s"] for s in args.seeds],
    }
    (args.out / "results.json").write_text(json.dumps({"summary": summary, "runs": runs}, indent=2))
    print(f"\nSuccess over {args.eval_episodes} seeded start states, seeds {args.seeds}:")
    print(f"  MPQ H={horizon} after {args.episodes} episodes: {mpq_success.mean():.2f} (per seed {mpq_success.tolist()})")
    print(f"  MPPI H={horizon}:                      {mppi_success.mean():.2f} (per seed {mppi_success.tolist()})")

    fig, (ax_success, ax_cost) = plt.subplots(1, 2, figsize=(11, 4))
    for seed in args.seeds:
        curve = np.array(runs["mpq"][seed]["curve"])
        ax_success.plot(curve[:, 0], curve[:, 1], marker="o", label=f"MPQ H={horizon}, seed {seed}")
        ax_cost.plot(curve[:, 0], curve[:, 2], marker="o", label=f"MPQ H={horizon}, seed {seed}")
    ax_success.axhline(mppi_success.mean(), color="tab:red", ls="--", label=f"MPPI H={horizon} (mean over seeds)")
    ax_cost.axhline(np.mean([runs["mppi_h4_biased"][s]["cost"] for s in args.seeds]), color="tab:red", ls="--")
    ax_success.set_ylabel(f"success rate, {args.eval_episodes} fixed starts")
    ax_cost.set_ylabel("mean episode cost")
    for ax in (ax_success, ax_cost):
        ax.set_xlabel("training episodes on the real system")
        ax.legend(fontsize=8)
    fig.suptitle(f"{args.env}, biased model (Table 1 ranges)")
    fig.tight_layout()
    fig.savefig(args.out / "results.png", dpi=120)
    print(f"Wrote {args.out / 'results.json'} and {args.out / 'results.png'}")


if __name__ == "__main__":
    main()
