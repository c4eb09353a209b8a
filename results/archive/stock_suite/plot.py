"""The stock suite's figure (docs/stock_suite.png): each env's training-episode return against real steps, MPQ and
SAC (the mean over seeds of each bin's mean, min-max shaded), their final models' test returns as dots at the end,
and MPPI's test return dashed (it does not learn). From the gathered result files of run.sh.

    .venv/bin/python docs/results/stock_suite/plot.py
"""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mpq_envs.stock_tasks import STOCK_TASKS  # noqa: E402

HERE = Path(__file__).parent
ENVS = ["InvertedPendulum", "Reacher", "Pusher", "Hopper", "HalfCheetah"]
AGENTS = {"mpq": ("MPQ", "C0"), "sac": ("SAC", "C1"), "mppi": ("MPPI", "C2")}
BINS = 20


def binned(train_returns: list, budget: int) -> np.ndarray:
    """The mean return of the training episodes ending in each of BINS equal spans of real steps (carried forward
    over a span where none ended: a long episode)."""
    edges = np.linspace(0, budget, BINS + 1)
    steps, returns = np.array([row[0] for row in train_returns]), np.array([row[1] for row in train_returns])
    means = np.full(BINS, np.nan)
    for index in range(BINS):
        inside = (steps > edges[index]) & (steps <= edges[index + 1])
        if inside.any():
            means[index] = returns[inside].mean()
        elif index:
            means[index] = means[index - 1]
    return means


def main() -> None:
    fig, axes = plt.subplots(1, len(ENVS), figsize=(4 * len(ENVS), 3.4))
    for ax, env in zip(axes, ENVS, strict=True):
        results = json.loads((HERE / env / "results.json").read_text())
        budget = STOCK_TASKS[f"{env}-v5"].steps
        centres = (np.arange(BINS) + 0.5) * budget / BINS
        for agent, (name, color) in AGENTS.items():
            runs = [r for r in results["runs"] if r["agent"] == agent]
            tests = [-r["test_cost"] for r in runs]
            if agent == "mppi":
                ax.axhline(np.mean(tests), color=color, ls="--", label=f"{name} (H = 10, test)")
                continue
            curves = np.array([binned(r["train_returns"], budget) for r in runs])
            ax.plot(centres, np.nanmean(curves, 0), color=color, label=f"{name}, training episodes")
            ax.fill_between(centres, np.nanmin(curves, 0), np.nanmax(curves, 0), color=color, alpha=0.2)
            ax.errorbar([budget * 1.02], [np.mean(tests)], yerr=[[np.mean(tests) - min(tests)], [max(tests) - np.mean(tests)]],
                        color=color, marker="o", capsize=3)  # fmt: skip
        ax.set_title(f"{env}-v5, {len(runs)} seeds", fontsize=10)
        ax.set_xlabel("real steps")
    axes[0].set_ylabel("episode return (dots: test, 10 starts)")
    axes[0].legend(fontsize=7)
    fig.suptitle("The stock suite: MPQ on a biased model (35 % either way) against SAC and MPPI", fontsize=10)
    fig.tight_layout()
    out = HERE.parent.parent / "stock_suite.png"
    fig.savefig(out, dpi=110)
    print(f"Wrote {out}")


if __name__ == "__main__":
    main()
