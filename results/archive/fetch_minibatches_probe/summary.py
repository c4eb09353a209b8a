"""The FetchPushBlock probe read start by start: MPQ at Fig. 2's 8 minibatches an episode against 4 passes over them
(``n_epochs = 4``), paired by seed and start, on the validation starts (seeds 1000-1019, then 1020-1059) that choose,
and on Fig. 2's 30 test starts beside MPPI at H = 64 (docs/results/fig2_fetch30starts). Seeds 0-2 were tested on the
validation starts in two runs (20, then 40 more starts), seeds 3-4 in one (``val60_*``); the rule declared before
seeds 3-4 ran (run.log): n_epochs = 4 is chosen if its pooled paired gain is at least 2 s.e.

    .venv/bin/python docs/results/fetch_minibatches_probe/summary.py
"""

import json
from pathlib import Path

import numpy as np

from sb3_mpq.evaluation import paired_gain

HERE = Path(__file__).parent


def successes(folder: Path, agent: str = "mpq") -> np.ndarray:
    """(seeds, starts) wins of the final models, seeds in order."""
    runs = json.loads((folder / "results.json").read_text())["runs"]
    runs = sorted((r for r in runs if r["agent"] == agent), key=lambda r: r["seed"])
    return np.array([r["test_episode_successes"] for r in runs], dtype=float)


def paired(a: np.ndarray, b: np.ndarray) -> str:
    gain, error, n = paired_gain(a, b)
    return f"{gain:+.2f} +- {error:.2f} ({gain / error:+.1f} s.e., {n} episodes)"


def won(a: np.ndarray) -> str:
    return f"{int(a.sum())}/{a.size}"


first_seeds = {
    name: np.concatenate([successes(HERE / name), successes(HERE / f"val40_{name}")], axis=1) for name in ("m8", "ep4")
}
more_seeds = {name: successes(HERE / f"val60_{name}") for name in ("m8", "ep4")}
for label, runs in (("seeds 0-2", first_seeds), ("seeds 3-4", more_seeds)):
    print(
        f"validation, {label}, 60 starts a seed: 8 minibatches {won(runs['m8'])}, n_epochs = 4 {won(runs['ep4'])}, "
        f"paired {paired(runs['ep4'], runs['m8'])}"
    )
validation = {name: np.concatenate([first_seeds[name], more_seeds[name]]) for name in ("m8", "ep4")}
print(
    f"validation, seeds 0-4 pooled: 8 minibatches {won(validation['m8'])}, n_epochs = 4 {won(validation['ep4'])}, "
    f"paired {paired(validation['ep4'], validation['m8'])}"
)
fig2 = HERE.parent / "fig2_fetch30starts"
test = {"m8": successes(fig2), "ep4": successes(HERE / "ep4_test"), "mppi_long": successes(fig2, "mppi_long")}
print(
    f"test, 30 starts a seed: 8 minibatches {won(test['m8'])}, n_epochs = 4 {won(test['ep4'])}, MPPI H = 64 "
    f"{won(test['mppi_long'])}; n_epochs = 4 against 8 minibatches {paired(test['ep4'], test['m8'])}, against "
    f"MPPI H = 64 {paired(test['ep4'], test['mppi_long'])}"
)
