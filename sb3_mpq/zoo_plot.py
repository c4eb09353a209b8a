"""Learning curves and the test table from rl-zoo3 log folders.

    python -m sb3_mpq.zoo plot -f logs --env MPQ/BallInCupSparse-v1 --algos mpq mppi softq sac -o curves.png

Reads rl-zoo3's own files of every run ``<folder>/<algo>/<env>_<n>/``: ``evaluations.npz`` (the evaluation returns
and, when the env reports ``info["is_success"]``, the successes), ``*.monitor.csv`` (the training episodes, their
lengths and end times), which map each evaluation's timestep to the number of training episodes and the wall-clock
before it, ``test.json`` (:class:`~sb3_mpq.callbacks.FixedStartTest`) and ``<env>/args.yml``. Runs are grouped into
agents by their command: the algorithm and its ``-params`` and ``--env-kwargs`` (``mpq horizon=1``); the seeds of an
agent are drawn as their mean with a min-max band, and the table (printed, and with ``--table`` written as markdown)
gives each agent's test per seed.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml


@dataclass
class EvalCurve:
    timesteps: np.ndarray  # (n_evals,)
    episodes: np.ndarray  # (n_evals,) training episodes finished before each evaluation
    wall_s: np.ndarray  # (n_evals,) training wall-clock at each evaluation
    cost: np.ndarray  # (n_evals,) mean evaluation episode cost (minus the return)
    success: np.ndarray | None  # (n_evals,) evaluation success rate, None when the env reports none


def read_run(run: Path) -> EvalCurve:
    """One rl-zoo3 run folder's evaluation curve."""
    evaluations = np.load(run / "evaluations.npz")
    timesteps = evaluations["timesteps"]
    lengths, end_times = [], []
    for monitor in sorted(run.glob("*.monitor.csv")):
        rows = np.loadtxt(monitor, delimiter=",", skiprows=2, ndmin=2)  # columns r, l, t
        if rows.size:
            lengths.append(rows[:, 1])
            end_times.append(rows[:, 2])
    if lengths:
        order = np.argsort(np.concatenate(end_times))
        steps_done = np.cumsum(np.concatenate(lengths)[order])  # training steps at the end of each episode
        times = np.concatenate(end_times)[order]
        episodes = np.searchsorted(steps_done, timesteps, side="right")
        wall_s = np.interp(timesteps, np.concatenate([[0], steps_done]), np.concatenate([[0], times]))
    else:
        episodes, wall_s = np.zeros(len(timesteps), int), np.full(len(timesteps), np.nan)
    successes = evaluations["successes"] if "successes" in evaluations.files else None
    return EvalCurve(
        timesteps=timesteps,
        episodes=episodes,
        wall_s=wall_s,
        cost=-evaluations["results"].mean(axis=1),
        success=None if successes is None or successes.size == 0 else successes.mean(axis=1),
    )


def find_runs(folder: Path, algo: str, env_id: str, file: str = "evaluations.npz") -> list[Path]:
    """rl-zoo3 names runs ``<env id with / and : as ->_<n>``; those that have ``file``."""
    name = env_id.replace("/", "-").replace(":", "-")
    return sorted(p for p in (folder / algo).glob(f"{name}_*") if (p / file).is_file())


def run_args(run: Path) -> dict[str, Any]:
    """The command line rl-zoo3 kept of a run (``<env>/args.yml``)."""
    (args_file,) = run.glob("*/args.yml")
    return dict(yaml.load(args_file.read_text(), Loader=yaml.UnsafeLoader))


def agent_of(run: Path) -> str:
    """A run's agent: its algorithm and the ``-params`` and ``--env-kwargs`` it was given, seeds aside."""
    args = run_args(run)
    given = {**(args.get("hyperparams") or {}), **(args.get("env_kwargs") or {})}
    return " ".join([args["algo"], *(f"{key}={value}" for key, value in sorted(given.items()))])


def agents(folder: Path, env_id: str, algos: list[str], file: str) -> dict[str, list[Path]]:
    """The runs with ``file`` of each agent, in the order of ``algos``, the seeds in order."""
    grouped: dict[str, list[Path]] = {}
    for algo in algos:
        runs = sorted(find_runs(folder, algo, env_id, file), key=lambda run: run_args(run)["seed"])
        for run in runs:
            grouped.setdefault(agent_of(run), []).append(run)
    return grouped


def test_table(folder: Path, env_id: str, algos: list[str]) -> str:
    """Markdown: per agent, the test success rate (or cost) of each seed, their median, and the starts won."""
    lines = ["| agent | seeds | test success per seed | median | starts won | median cost |", "|---|---|---|---|---|---|"]
    for agent, runs in agents(folder, env_id, algos, "test.json").items():
        tests = [json.loads((run / "test.json").read_text()) for run in runs]
        success = [float(np.mean(test["episode_successes"])) for test in tests]
        won = sum(int(np.sum(test["episode_successes"])) for test in tests)
        starts = sum(len(test["episode_successes"]) for test in tests)
        cost = float(np.median([np.mean(test["episode_costs"]) for test in tests]))
        seeds = ", ".join(str(run_args(run)["seed"]) for run in runs)
        per_seed = ", ".join(f"{value:.2f}" for value in success)
        lines.append(f"| {agent} | {seeds} | {per_seed} | {np.median(success):.2f} | {won}/{starts} | {cost:.1f} |")
    return "\n".join(lines) + "\n"


def plot_curves(folder: Path, env_id: str, algos: list[str], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = {
        agent: [read_run(run) for run in runs] for agent, runs in agents(folder, env_id, algos, "evaluations.npz").items()
    }
    if not curves:
        raise FileNotFoundError(f"No rl-zoo3 runs with evaluations.npz for {env_id} under {folder}/{{{','.join(algos)}}}")
    has_success = any(run.success is not None for runs in curves.values() for run in runs)
    rows = [("cost", "mean evaluation episode cost")] + ([("success", "evaluation success rate")] if has_success else [])
    fig, axes = plt.subplots(len(rows), 2, figsize=(11, 3.8 * len(rows)), squeeze=False)
    for algo, runs in curves.items():
        n_evals = min(len(run.timesteps) for run in runs)
        for row, (key, label) in enumerate(rows):
            if any(getattr(run, key) is None for run in runs):
                continue
            values = np.array([getattr(run, key)[:n_evals] for run in runs])  # (n_runs, n_evals)
            for col, x_key in enumerate(("episodes", "wall_s")):
                x = np.mean([getattr(run, x_key)[:n_evals] for run in runs], axis=0)
                ax = axes[row, col]
                (line,) = ax.plot(x, values.mean(axis=0), marker="o", ms=3, label=f"{algo} ({len(runs)} runs)")
                ax.fill_between(x, values.min(axis=0), values.max(axis=0), alpha=0.2, color=line.get_color())
                ax.set_ylabel(label)
                ax.set_xlabel("training episodes" if x_key == "episodes" else "training wall-clock (s)")
    for ax in axes.flat:
        ax.legend(fontsize=8)
    fig.suptitle(f"{env_id}: mean over runs, band min to max")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m sb3_mpq.zoo plot", description=__doc__)
    parser.add_argument("-f", "--folder", type=Path, default=Path("logs"), help="rl-zoo3 log folder")
    parser.add_argument("--env", required=True, help="the env id the runs were trained on (as given to train)")
    parser.add_argument("--algos", nargs="+", default=["mpq", "mppi", "softq", "sac"])
    parser.add_argument("-o", "--out", type=Path, default=None, help="PNG path (default: <folder>/<env>_curves.png)")
    parser.add_argument("--table", type=Path, default=None, help="also write the test table to this markdown file")
    args = parser.parse_args(argv)
    table = test_table(args.folder, args.env, args.algos)
    print(table)
    if args.table is not None:
        args.table.write_text(table)
    if any(agents(args.folder, args.env, args.algos, "evaluations.npz").values()):
        out = args.out or args.folder / f"{args.env.replace('/', '-')}_curves.png"
        print(f"Wrote {plot_curves(args.folder, args.env, args.algos, out)}")
