"""RULE.md applied to the committed deciding runs: each task's candidates by cost, and each one's paired difference
from replan in standard errors (a negative difference is worse).

    python docs/results/q_targets/decide.py
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
# BallInCupSparse's warm runs were stopped once the rule was settled without them: seed 100 had taken 688 s for 90 of
# its 100 episodes (its checkpoint), more than each replay run's whole 100 (docs/results/q_targets/core1.log).
WARM_BIC_SECONDS_AT_LEAST = 688.0


def paired(better: np.ndarray) -> tuple[float, float]:
    """The mean of per-(seed, start) differences, "better" positive, and its standard error."""
    return float(better.mean()), float(better.std(ddof=1) / np.sqrt(len(better)))


def choose(costs: dict[str, float], scores: dict[str, tuple[float, float]]) -> str:
    for scheme in sorted(costs, key=costs.get):
        if scheme == "replan" or scores[scheme][0] > -2 * scores[scheme][1]:
            return scheme
    return "replan"


def pendulum() -> str:
    results = json.loads((HERE / "pendulum" / "results.json").read_text())
    label = 'MPQ H=8 (biased model) {{"q_targets": "{}"}}'
    costs = {s: float(np.mean([v for k, v in results["wall_s"].items() if k.endswith(f'"{s}"}}')])) for s in
             ("replan", "warm", "replay")}  # fmt: skip
    episodes = {s: np.array(results["episode_costs"][label.format(s)]) for s in costs}
    scores = {s: paired(episodes["replan"] - episodes[s]) for s in costs}  # lower cost is better
    return report("PendulumSwingup (cost, seeds 100-102, starts 3000-3009)", costs, scores, episodes)


def ball_in_cup() -> str:
    runs = {s: json.loads((HERE / f"bic_{s}" / "results.json").read_text())["runs"] for s in ("replan", "replay")}
    costs = {s: float(np.mean([r["wall_s"] for r in rs])) for s, rs in runs.items()}
    costs["warm"] = WARM_BIC_SECONDS_AT_LEAST
    shared = [r["seed"] for r in runs["replan"]]
    wins = {s: np.concatenate([np.array(r["test_episode_successes"], float) for r in rs if r["seed"] in shared])
            for s, rs in runs.items()}  # fmt: skip
    scores = {s: paired(wins[s] - wins["replan"]) for s in wins}
    scores["warm"] = (float("nan"), float("nan"))
    all_wins = {s: np.concatenate([r["test_episode_successes"] for r in rs]) for s, rs in runs.items()}
    return report("BallInCupSparse (success, seeds 100-102, starts 1000-1039; replan seed 100)", costs, scores, all_wins)


def report(title: str, costs: dict[str, float], scores: dict[str, tuple[float, float]], values) -> str:
    chosen = choose(costs, scores)
    print(f"{title}: {chosen}")
    for scheme in sorted(costs, key=costs.get):
        mean, se = scores[scheme]
        shown = "" if scheme not in values else f", {np.mean(values[scheme]):.4g} over {len(values[scheme])}"
        paired_text = "" if scheme == "replan" or np.isnan(mean) else f", {mean / se:+.2f} s.e."
        print(f"  {scheme:6s} {costs[scheme]:6.0f} s{shown}{paired_text}")
    return chosen


if __name__ == "__main__":
    chosen = {"PendulumSwingup": pendulum(), "BallInCupSparse": ball_in_cup()}
    generic = chosen["BallInCupSparse"]
    print(f"generic: {generic}" + ("" if len(set(chosen.values())) == 1 else " (the tasks differ: each its own)"))
    v = json.loads((HERE / "variance_bic.json").read_text())  # variance.py on BallInCup replay seed 100's final model
    print(f"BallInCupSparse, one Q, {v['states']} states x {v['repeats']}: F replayed - re-planned, median "
          f"{v['difference_median']:+.2f} of {v['free_energy_median']:.2f}; spread {v['replayed_std_median']:.2f} "
          f"replayed, {v['replanned_std_median']:.2f} re-planned")  # fmt: skip
