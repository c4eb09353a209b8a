"""The 30-start FetchPushBlock test read start by start (the numbers in RESULTS' Fetch Fig. 2 words): MPQ at H = 10
against MPPI at H = 64 on the biased model, paired by seed and start, and the starts every agent wins at its first
step (the block starts at the goal), with the comparison left without them.

    .venv/bin/python docs/results/fig2_fetch30starts/paired_by_start.py
"""

import json
from pathlib import Path

import numpy as np

from sb3_mpq.evaluation import paired_gain

RUNS = json.loads((Path(__file__).parent / "results.json").read_text())["runs"]


def successes(agent: str, horizon: int) -> np.ndarray:
    """(seeds, starts) wins, seeds in order."""
    runs = sorted((r for r in RUNS if r["agent"] == agent and r["horizon"] == horizon), key=lambda r: r["seed"])
    return np.array([r["test_episode_successes"] for r in runs], dtype=float)


def paired(a: np.ndarray, b: np.ndarray) -> str:
    gain, error, n = paired_gain(a, b)
    return f"{gain:+.2f} +- {error:.2f} ({n} episodes)"


mpq, mppi_long = successes("mpq", 10), successes("mppi_long", 64)
won_at_once = np.all([np.array(r["test_first_success_steps"]) == 1 for r in RUNS], axis=0)
print(
    f"MPQ {int(mpq.sum())}/{mpq.size}, MPPI H = 64 {int(mppi_long.sum())}/{mppi_long.size}, "
    f"paired by start {paired(mpq, mppi_long)}"
)
print(
    f"starts every agent wins at step 1: {np.flatnonzero(won_at_once).tolist()} (of the first 10: "
    f"{int(won_at_once[:10].sum())})"
)
rest = ~won_at_once
print(
    f"without them: MPQ {int(mpq[:, rest].sum())}/{mpq[:, rest].size}, MPPI H = 64 "
    f"{int(mppi_long[:, rest].sum())}/{mppi_long[:, rest].size}, paired {paired(mpq[:, rest], mppi_long[:, rest])}"
)
