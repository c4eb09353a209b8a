"""docs/fetch_fig2.png: FetchPushBlock's Fig. 2 on its 10 test starts, MPQ at H = 10 with one pass over each update's
minibatches (docs/results/fig2_fetch_paper) and with four (``n_epochs = 4``, the chosen setting: ep4_10starts), beside
the MPPI agents of the first run; the same seeds, starts and evaluation schedule.

    .venv/bin/python docs/results/fetch_minibatches_probe/plot_fig2.py
"""

import argparse
import json
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT / "examples"))
import paper_experiments  # noqa: E402

ONE_PASS, FOUR_PASSES = "mpq, 1 pass", "mpq, n_epochs = 4"


def load(folder: Path) -> dict:
    return json.loads((folder / "results.json").read_text())


def relabeled(result: dict, agent: str, new_agent: str) -> tuple[list[dict], dict]:
    """The runs and summary of ``result`` with ``agent`` renamed, so two MPQ variants get a label and a curve each."""
    runs = [dict(run, agent=new_agent) if run["agent"] == agent else run for run in result["runs"]]
    summary = {}
    for label, values in result["summary"].items():
        name, horizon = label.split(" H=")
        summary[f"{new_agent if name == agent else name} H={horizon}"] = values
    return runs, summary


def main() -> Path:
    first, chosen = load(HERE.parent / "fig2_fetch_paper"), load(HERE / "ep4_10starts")
    for key in ("env", "model_env_kwargs", "seeds", "episodes", "eval_every", "eval_episodes", "test_seed"):
        assert first["args"][key] == chosen["args"][key], key  # the same runs but for n_epochs
    runs, summary = relabeled(first, "mpq", ONE_PASS)
    chosen_runs, chosen_summary = relabeled(chosen, "mpq", FOUR_PASSES)
    summary = {FOUR_PASSES + " H=10": chosen_summary[FOUR_PASSES + " H=10"], **summary}  # the chosen first
    with tempfile.TemporaryDirectory() as folder:
        args = argparse.Namespace(**dict(first["args"], out=Path(folder)))
        written = paper_experiments.plot(chosen_runs + runs, summary, args, first["reports_success"])
        target = ROOT / "docs" / "fetch_fig2.png"
        target.write_bytes(written.read_bytes())
    return target


if __name__ == "__main__":
    print(f"Wrote {main()}")
