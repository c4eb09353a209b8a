"""FetchPushBlock's committed MPQ model (trained_agents: seed 0's final model of docs/results/fig2_fetch_paper) on the
10 test starts that every Fig. 2 seed shares and on 30 more, in 5 passes with fresh planner noise: is one start's
outcome the start's or the noise's, and do those 10 starts rank MPQ against MPPI at H = 64 as more starts do? MPPI
at H = 64 on the biased model runs on the 30 new starts, 3 seeds, through paper_experiments.py (run.log).

    .venv/bin/python docs/results/fetch_more_starts/mpq_more_starts.py > docs/results/fetch_more_starts/mpq.jsonl
    .venv/bin/python docs/results/fetch_more_starts/mpq_more_starts.py --summary
"""

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
MODEL = "trained_agents/mpq/MPQ-FetchPushBlock-v0_1/MPQ-FetchPushBlock-v0.zip"
STARTS = range(2000, 2040)  # test starts (2000 and up): 2000-2009 as in Fig. 2, 2010-2039 used by no run before
NEW = slice(10, None)


def evaluate() -> None:
    import gymnasium as gym

    import mpq_envs  # noqa: F401
    from sb3_mpq import MPQ
    from sb3_mpq.evaluation import evaluate_records

    env = gym.make("MPQ/FetchPushBlock-v0")
    model = MPQ.load(MODEL, env=env)
    for noise_seed in range(5):
        model.set_random_seed(noise_seed)
        records = evaluate_records(model, env, STARTS)
        print(json.dumps({"noise_seed": noise_seed, "starts": list(STARTS), **records.fields("test_")}), flush=True)


def summary() -> None:
    from sb3_mpq.evaluation import paired_gain

    passes = [json.loads(line) for line in (HERE / "mpq.jsonl").read_text().splitlines()]
    mpq = np.array([p["test_episode_successes"] for p in passes], dtype=float)
    mppi = np.array([json.loads(path.read_text())["test_episode_successes"]
                     for path in sorted((HERE / "runs").glob("mppi_long_h64_seed*.json"))], dtype=float)  # fmt: skip
    shared = [json.loads((HERE.parent / "fig2_fetch_paper" / "runs" / f"mppi_long_h64_seed{s}.json").read_text())
              for s in range(3)]  # fmt: skip
    print("MPQ wins per pass, starts 2000-2009:", mpq[:, :10].sum(1).astype(int).tolist(),
          "2010-2039:", mpq[:, NEW].sum(1).astype(int).tolist())  # fmt: skip
    print("MPPI H = 64 wins per seed, starts 2000-2009:", [int(sum(r["test_episode_successes"])) for r in shared],
          "2010-2039:", mppi.sum(1).astype(int).tolist())  # fmt: skip
    won_by_start = mpq[:, NEW].mean(0)
    gain, error, _ = paired_gain(won_by_start, mppi.mean(0))
    print(f"starts 2010-2039: MPQ {won_by_start.mean():.2f}, MPPI H = 64 {mppi.mean():.2f}, paired by start "
          f"{gain:+.2f} +- {error:.2f}")  # fmt: skip
    mixed = ((won_by_start > 0) & (won_by_start < 1)).sum()
    print(f"starts MPQ wins in some passes, not all: {mixed} of {len(won_by_start)}")


if __name__ == "__main__":
    summary() if "--summary" in sys.argv else evaluate()
