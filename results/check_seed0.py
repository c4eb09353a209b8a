"""Compare the zoo runs kept in results/<experiment>/seed0/ with the committed result files of the earlier runner
(examples/paper_experiments.py) start by start, and write results/CHECK.md.

    .venv/bin/python results/check_seed0.py

Each row: an agent of a zoo run, the committed run it re-runs, and whether every test start has the same outcome and
the same cost; where the committed file is older than the code, the same run of the earlier runner made at the zoo
run's commit (seed0/<experiment>/paper_experiments/) is compared too.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from sb3_mpq.zoo_plot import agents, run_args  # noqa: E402

TRUE = "model_env_kwargs={'dynamics': 'true'}"
FETCH_TRUE = "model_env_kwargs={'dynamics': 'true', 'model_substeps': 5}"
# experiment: (env id, committed results file, {zoo agent: committed run name without its seed})
CHECKS = {
    "fig2": [
        (
            "MPQ/PendulumSwingup-v0",
            "docs/results/fig2_pendulum3/results.json",
            {
                "mpq": "mpq_h8",
                "mppi": "mppi_h8",
                f"mppi {TRUE}": "mppi_true_h8",
                "mppi horizon=64": "mppi_long_h64",
                f"mppi horizon=64 {TRUE}": "mppi_long_true_h64",
                "softq": "softq_h1",
                "sac": "sac_hNone",
            },
        ),
        (
            "MPQ/FetchPushBlock-v0",
            "docs/results/fig2_fetch_paper/results.json",
            {
                "mpq q_targets=replan": "mpq_h10",
                "mppi": "mppi_h10",
                f"mppi {FETCH_TRUE}": "mppi_true_h10",
                "mppi horizon=64": "mppi_long_h64",
                f"mppi horizon=64 {FETCH_TRUE}": "mppi_long_true_h64",
            },
        ),
    ],
    "table2": [("MPQ/BallInCupSparse-v0", "docs/results/q_targets/t2_bic/results.json", {"mpq": "mpq_h4"})],
    "fig3": [
        (
            "MPQ/BallInCupSparse-v0",
            "docs/results/fig3_bic100/results.json",
            {"mpq horizon=4 q_targets=replan": "mpq_h4", "mppi horizon=4": "mppi_h4"},
        )
    ],
    "calibration": [
        (
            "MPQ/PendulumSwingup-v0",
            "docs/results/cal_pendulum/results.json",
            {"mpq": "mpq_cal_h8", "mpq calibrate_model=False": "mpq_h8", "mppi": "mppi_h8", f"mppi {TRUE}": "mppi_true_h8"},
        )
    ],
    "stock_suite": [
        (
            "MPQ/InvertedPendulum-v5",
            "docs/results/stock_suite/InvertedPendulum/results.json",
            {"mpq": "mpq_h10", "mppi": "mppi_h10", "sac": "sac_hNone"},
        )
    ],
}


def runs_by_name(path: Path) -> dict[str, dict]:
    return {f"{r['agent']}_h{r['horizon']}_seed{r['seed']}": r for r in json.loads(path.read_text())["runs"]}


def compare(test: dict, committed: dict | None, prefix: str = "test_") -> str:
    if committed is None:
        return "-"
    new_s, old_s = np.array(test["episode_successes"]), np.array(committed[f"{prefix}episode_successes"])
    new_c, old_c = np.array(test["episode_costs"]), np.array(committed[f"{prefix}episode_costs"])
    same = int((np.isclose(new_c, old_c, rtol=1e-9, atol=0) & (new_s == old_s)).sum())
    return f"{same}/{len(new_c)} ({new_c.mean():.2f} vs {old_c.mean():.2f})"


def main() -> None:
    lines = ["# One seed of each experiment through the zoo", "",
             "Seed 0 of each experiment, run through `python -m sb3_mpq.zoo train` with its shipped yml (logs: ",
             "`<experiment>/seed0/`), against the committed run of the earlier runner: the test starts with the same",
             "outcome and cost (and the mean test costs, zoo vs committed). Where the committed file is older than",
             "the code, the earlier runner was run again beside the zoo run (`<experiment>/seed0/paper_experiments/`):",
             "the last column. Written by `results/check_seed0.py`.", "",
             "| experiment | env | zoo agent | committed run | same starts | same starts, earlier runner now |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for experiment, checks in CHECKS.items():
        folder = ROOT / "results" / experiment / "seed0"
        for env_id, committed_file, names in checks:
            committed = runs_by_name(ROOT / committed_file)
            now_file = folder / "paper_experiments" / Path(committed_file).parent.name / "results.json"
            now = runs_by_name(now_file) if now_file.is_file() else {}
            for agent, runs in agents(folder, env_id, ["mpq", "mppi", "softq", "sac"], "test.json").items():
                for run in runs:
                    name = f"{names[agent]}_seed{run_args(run)['seed']}"
                    test = json.loads((run / "test.json").read_text())
                    row = [experiment, env_id, agent, f"{Path(committed_file).parent.name}/{name}",
                           compare(test, committed.get(name)), compare(test, now.get(name))]  # fmt: skip
                    lines.append("| " + " | ".join(row) + " |")
                    calibrated = run / "test_calibrated_mppi.json"
                    if calibrated.is_file() and "calibration" in committed.get(name, {}):
                        test = json.loads(calibrated.read_text())
                        row = [
                            experiment,
                            env_id,
                            f"{agent}: MPPI on its calibrated model",
                            f"{name} (calibration)",
                            compare(test, committed[name]["calibration"], "mppi_test_"),
                            compare(test, now[name]["calibration"], "mppi_test_") if name in now else "-",
                        ]
                        lines.append("| " + " | ".join(row) + " |")
    out = ROOT / "results" / "CHECK.md"
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    main()
