"""The authors' MPPI details on BallInCupSparse (0.05 s), one row per option and agent: success on the 40
validation starts (seeds 1000-1039) and the swing-up metrics.

    .venv/bin/python docs/results/bic_mppi_options/summarize.py docs/results/bic_mppi_options/*/results.json
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "examples"))
from paper_experiments import catch_report  # noqa: E402


def main() -> None:
    print("| planner option | agent | success, 40 starts | first catch after 0.5 s | success below the rim | above |")
    print("|---|---|---|---|---|---|")
    for path in sys.argv[1:]:
        results = json.loads(Path(path).read_text())
        option = json.dumps(results["args"].get("planner_kwargs") or {}) or "{}"
        for run in results["runs"]:
            episodes = {key[len("test_") :]: value for key, value in run.items() if key.startswith("test_")}
            report = catch_report(episodes, run["dt"])
            curve = "" if not run["curve"] else " (after " + str(run["curve"][-1][0]) + " episodes)"
            print(
                f"| `{option}` | {run['agent'].upper()} H = {run['horizon']}{curve} | {run['test_success']:.2f} | "
                f"{report['late_catch_wins']} of {report['wins']} | {report['success_below_rim']:.2f} | "
                f"{report['success_above_rim']:.2f} |"
            )


if __name__ == "__main__":
    main()
