"""The BallInCupSparse control-step study as a table: per control step and agent, success on the 40 validation starts
(seeds 1000-1039, never the test starts) at each evaluation, and the swing-up metrics of the last one.

    .venv/bin/python docs/results/bic_timescale/summarize.py docs/results/bic_timescale/dt*/results.json
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "examples"))
from paper_experiments import catch_report  # noqa: E402


def main() -> None:
    print(
        "| control step | agent | success at episodes 0 / 25 / 50 / 75 / 100 | last: wins | first catch after 0.5 s | "
        "success, ball below the rim | above the rim |"
    )
    print("|---|---|---|---|---|---|---|")
    for path in sys.argv[1:]:
        results = json.loads(Path(path).read_text())
        for run in results["runs"]:
            dt = run["dt"]
            label = f"{run['agent'].upper()} H = {run['horizon']}"
            if run["curve"]:
                curve = " / ".join(f"{point[1]:.2f}" for point in run["curve"])
                last = {key: value for key, value in run["evaluations"][-1].items() if key != "episode"}
            else:  # MPPI: its test on the same starts
                curve = f"{run['test_success']:.2f} (no learning)"
                last = {key[len("test_") :]: value for key, value in run.items() if key.startswith("test_")}
            report = catch_report(last, dt)
            print(
                f"| {dt} s | {label} | {curve} | {report['wins']} / 40 | {report['late_catch_wins']} | "
                f"{report['success_below_rim']:.2f} ({report['n_below_rim']} starts) | {report['success_above_rim']:.2f} |"
            )


if __name__ == "__main__":
    main()
