"""MPQ on PendulumSwingup with a biased model, against MPPI at the same and at a long horizon.

Trains MPQ (H = 8, the paper's Table 3 settings) on the real pendulum (m = l = 1) while planning on a biased model
(m, l ~ U[0.9, 1.5] per rollout), then evaluates on the same seeded start states:

- MPQ, H = 8, biased model, the learned Q as terminal cost;
- MPPI, H = 8, biased model (no terminal value);
- MPPI, H = 32, true dynamics (the paper's dashed upper line).

Prints a table (mean and spread of the episode cost, lower is better) and writes a learning-curve PNG.

    python examples/pendulum_demo.py --timesteps 4000 --seeds 0 --out runs/demo
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from stable_baselines3.common.monitor import Monitor  # noqa: E402

import mpq_envs  # noqa: E402, F401  (registers MPQ/PendulumSwingup-v0)
from sb3_mpq import MPPI, MPQ  # noqa: E402
from sb3_mpq.evaluation import evaluate_records  # noqa: E402

ENV_ID = "MPQ/PendulumSwingup-v0"


def evaluate(agent, n_episodes: int) -> np.ndarray:
    """Episode costs on the real pendulum from the start states of seeds 1000, 1001, ..."""
    return evaluate_records(agent, gym.make(ENV_ID), range(1000, 1000 + n_episodes), progress=True).costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=4000, help="MPQ training steps (200 per episode)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="training seeds of MPQ")
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--horizon", type=int, default=8)
    parser.add_argument("--long-horizon", type=int, default=32)
    parser.add_argument("--out", type=Path, default=Path("runs/demo"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    results: dict[str, list[float]] = {}
    curves: dict[int, np.ndarray] = {}
    wall: dict[str, float] = {}
    for seed in args.seeds:
        env = Monitor(gym.make(ENV_ID))
        model = MPQ("MlpPolicy", env, horizon=args.horizon, seed=seed)
        start = time.perf_counter()
        model.learn(args.timesteps, progress_bar=True)
        wall[f"MPQ train seed {seed}"] = time.perf_counter() - start
        curves[seed] = -np.array(env.get_episode_rewards())
        model.save(args.out / f"mpq_pendulum_seed{seed}")
        results.setdefault(f"MPQ H={args.horizon} (biased model)", []).extend(evaluate(model, args.eval_episodes))

    baselines = {
        f"MPPI H={args.horizon} (biased model)": MPPI("MlpPolicy", ENV_ID, horizon=args.horizon, seed=0),
        f"MPPI H={args.long_horizon} (true dynamics)": MPPI(
            "MlpPolicy", ENV_ID, horizon=args.long_horizon, model_env_kwargs={"dynamics": "true"}, seed=0
        ),
    }
    for name, agent in baselines.items():
        start = time.perf_counter()
        results[name] = list(evaluate(agent, args.eval_episodes))
        wall[f"{name} eval"] = time.perf_counter() - start

    print(f"\nEpisode cost on the real pendulum from {args.eval_episodes} seeded start states (lower is better);")
    print(f"MPQ: over its {len(args.seeds)} training seeds, so {len(args.seeds) * args.eval_episodes} episodes")
    print(f"{'agent':<34} {'mean':>9} {'std':>8} {'median':>9}")
    for name, costs in results.items():
        print(f"{name:<34} {np.mean(costs):9.1f} {np.std(costs):8.1f} {np.median(costs):9.1f}")
    (args.out / "results.json").write_text(json.dumps({"episode_costs": results, "wall_s": wall}, indent=2))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for seed, curve in curves.items():
        ax.plot(np.arange(1, len(curve) + 1), curve, marker="o", ms=3, label=f"MPQ H={args.horizon} training, seed {seed}")
    for name, color in zip(baselines, ["tab:red", "tab:gray"], strict=True):
        ax.axhline(np.mean(results[name]), color=color, ls="--", label=f"{name}, eval mean")
    ax.axhline(
        np.mean(results[f"MPQ H={args.horizon} (biased model)"]),
        color="tab:green",
        ls=":",
        label="MPQ after training, eval mean",
    )
    ax.set_xlabel("training episode (200 steps, 10 s)")
    ax.set_ylabel("episode cost (lower is better)")
    ax.set_title("PendulumSwingup: MPQ on a biased model vs MPPI")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "learning_curve.png", dpi=120)
    print(f"\nWrote {args.out / 'learning_curve.png'} and {args.out / 'results.json'}")


if __name__ == "__main__":
    main()
