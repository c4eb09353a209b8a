"""Copy a finished ``paper_experiments.py`` run's final model into rl-zoo3's layout, so that anyone can test it
without training:

    python examples/export_trained_agent.py runs/t2_bic_dt05 mpq_h4_seed0 -f trained_agents
    python -m sb3_mpq.zoo enjoy --algo mpq --env MPQ/BallInCupSparse-v0 -f trained_agents --no-render -n 800

Writes ``<folder>/<algo>/<env>_<n>/<env>.zip`` (the model the run was tested with), ``<env>/config.yml`` (its planner
and training settings, and the env arguments it was trained with, as rl-zoo3's own config does) and ``args.yml``
(the env arguments ``enjoy`` builds the env with: the real system's), plus ``result.json``: the run's test numbers,
its command's arguments and where it came from. ``n`` is the next free experiment id, as rl-zoo3 numbers its runs.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import gymnasium as gym
import yaml

import mpq_envs  # noqa: F401  (the MPQ/... ids the model's planner is rebuilt from)
from sb3_mpq import MPQ
from sb3_mpq.callbacks import ResumableCheckpoint

ZOO_ALGO = {"mpq": "mpq", "mpq_dr": "mpq", "softq": "softq", "sac": "sac"}
SETTINGS = ("horizon", "n_samples", "noise_cov", "temperature", "step_size", "gamma", "n_iters", "n_target_iters",
            "noise_smoothing", "planner_kwargs", "batch_size", "gradient_steps", "n_epochs", "learning_starts",
            "model_env", "model_env_kwargs")  # fmt: skip


def plain(value):
    """YAML-safe values: tuples and numpy scalars as lists and Python numbers."""
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    return value.item() if hasattr(value, "item") else value


def export(out: Path, run_name: str, folder: Path) -> Path:
    """Export run ``run_name`` of the experiment folder ``out``; returns the new experiment folder."""
    results = json.loads((out / "results.json").read_text())
    run = json.loads((out / "runs" / f"{run_name}.json").read_text())
    args = results["args"]
    checkpoints = ResumableCheckpoint(1, out / "checkpoints" / run_name, "model")
    steps = checkpoints.latest()  # the final model: the run's last checkpoint
    if steps is None:
        raise SystemExit(f"{checkpoints.save_path} has no checkpoint: only learning runs with theirs can be exported")
    model_path = checkpoints.model_path(steps)
    env_id, algo = args["env"], ZOO_ALGO[run["agent"]]
    env_name = env_id.replace("/", "-")
    model = MPQ.load(model_path, device="cpu") if algo != "sac" else None  # loads before anything is written
    base = folder / algo
    base.mkdir(parents=True, exist_ok=True)
    ids = [int(p.name.rsplit("_", 1)[1]) for p in base.glob(f"{env_name}_*") if p.name.rsplit("_", 1)[1].isdigit()]
    target = base / f"{env_name}_{max(ids, default=0) + 1}"
    (target / env_name).mkdir(parents=True)
    shutil.copy(model_path, target / f"{env_name}.zip")
    env = gym.make(env_id, **args["env_kwargs"])
    episode_steps = env.spec.max_episode_steps or env.unwrapped.episode_steps
    config = {"policy": "MlpPolicy", "n_timesteps": len(run["train_success"]) * episode_steps}
    if model is not None:
        config |= {name: plain(getattr(model, name)) for name in SETTINGS if hasattr(model, name)}
        config["train_freq"] = plain([model.train_freq.frequency, model.train_freq.unit.value])
    env_kwargs = dict(args["env_kwargs"])
    if hasattr(env.unwrapped, "control_step"):  # written out, so that a later change of the env's default cannot change it
        env_kwargs.setdefault("control_step", env.unwrapped.control_step)
    if run["agent"] == "mpq_dr":  # trained on the randomized env, tested (and enjoyed) on the real system
        config["training_env_kwargs"] = env_kwargs | {"dynamics": "biased", "resample": "step"}
    config["env_kwargs"] = env_kwargs
    (target / env_name / "config.yml").write_text(yaml.safe_dump(config, sort_keys=True))
    (target / env_name / "args.yml").write_text(yaml.safe_dump({"algo": algo, "env": env_id, "env_kwargs": env_kwargs}))
    summary = {key: run[key] for key in ("agent", "horizon", "seed", "test_success", "test_cost", "test_episodes")}
    summary |= {"source": f"{out}/runs/{run_name}.json", "command_args": args}
    (target / "result.json").write_text(json.dumps(summary, indent=2))
    return target


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", type=Path, help="the experiment's --out folder")
    parser.add_argument("run", help="the run's name, e.g. mpq_h4_seed0")
    parser.add_argument("-f", "--folder", type=Path, default=Path("trained_agents"))
    args = parser.parse_args(argv)
    print(f"Wrote {export(args.out, args.run, args.folder)}")


if __name__ == "__main__":
    main()
