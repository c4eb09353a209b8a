"""RULE.md's outcome from the deciding runs' result files (decide.sh): prints decision.log.

    python docs/results/stock_suite/decide.py > docs/results/stock_suite/decision.log

The acting time per step is inferred from each run's own files: a per-episode run's 20 minibatches an episode cost
about 1 % of its acting (docs/results/learn_cost), so its wall time over its planned steps (training, evaluation
and test episodes) is its acting time per step; the per-step run's extra wall time over the same acting cost is its
updates'.
"""

import json
from pathlib import Path

HERE = Path(__file__).parent / "decide"


def run_of(name: str) -> dict:
    return json.loads((HERE / name / "results.json").read_text())["runs"][0]


def planned_steps(run: dict) -> int:
    """Every step planned: training, the evaluation and the test episodes."""
    evaluated = sum(sum(e["episode_lengths"]) for e in run["evaluations"])
    return sum(length for _, _, length in run["train_returns"]) + evaluated + sum(run["test_episode_lengths"])


gains, ratios = {}, {}
for env in ("Hopper", "HalfCheetah"):
    episode, step = run_of(f"{env}_episode"), run_of(f"{env}_step")
    r_episode, r_step = -episode["test_cost"], -step["test_cost"]
    gains[env] = (r_step - r_episode) / abs(r_episode)
    acting_ms = 1000 * episode["wall_s"] / planned_steps(episode)
    training_steps = sum(length for _, _, length in step["train_returns"])
    update_ms = 1000 * (step["wall_s"] - acting_ms / 1000 * planned_steps(step)) / training_steps
    ratios[env] = (acting_ms + update_ms) / acting_ms
    print(f"{env}: validation return per-episode {r_episode:.1f}, per-step {r_step:.1f}: d = {gains[env]:+.3f}; "
          f"acting {acting_ms:.1f} ms/step, per-step updates {update_ms:.1f} ms/step: {ratios[env]:.2f}x acting")
mean_gain = sum(gains.values()) / len(gains)
taken = "step" if mean_gain > 0 and max(ratios.values()) <= 2 else "episode"
print(f"mean d = {mean_gain:+.3f}, largest cost ratio {max(ratios.values()):.2f}x: the schedule taken is {taken!r}")
