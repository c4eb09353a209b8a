"""rl-zoo3 with MPQ, MPPI and SoftQ registered beside the stock algorithms, without a fork of rl-zoo3.

    python -m sb3_mpq.zoo train --algo mpq --env MPQ/PendulumSwingup-v0 -f logs --eval-freq 800 --save-freq 1000
    python -m sb3_mpq.zoo enjoy --algo mpq --env MPQ/PendulumSwingup-v0 -f logs --no-render
    MUJOCO_GL=egl python -m sb3_mpq.zoo record_video --algo mpq --env MPQ/BallInCupSparse-v0 -f trained_agents -n 80
    python -m sb3_mpq.zoo plot -f logs --env MPQ/PendulumSwingup-v0 --algos mpq mppi

The first word is rl-zoo3's script (train, enjoy or record_video) with rl-zoo3's own flags (``--optimize``:
:mod:`sb3_mpq.zoo_optimize`), or ``plot`` (:mod:`sb3_mpq.zoo_plot`). Where a flag is not given (after rl-zoo3's
parser has read every spelling), ``-conf`` is this project's ``zoo_hyperparams/<algo>.yml`` (``sb3_mpq.hyperparams``
in a wheel) and ``--gym-packages`` is ``mpq_envs``, which registers the ``MPQ/...`` ids.

Callbacks of the hyperparameters file that have a ``join_zoo_run`` method (those of :mod:`sb3_mpq.callbacks`) get
the run's folder and eval env; a declared :class:`~sb3_mpq.callbacks.FixedStartEvalCallback` takes the place of
rl-zoo3's own evaluation. ``train --resume`` (this project's flag) continues the newest run of the same command
(``-n`` may grow) from its newest :class:`~sb3_mpq.callbacks.ResumableCheckpoint`, refuses one whose hyperparameters
file has changed since, and leaves a finished run as it is (without a checkpoint: one that saved its model); without
such a run it starts one::

    python -m sb3_mpq.zoo train --algo mpq --env MPQ/BallInCupSparse-v1 --seed 3 -conf paper.yml --resume
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.resources
import importlib.util
import runpy
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml
from rl_zoo3.exp_manager import ExperimentManager
from rl_zoo3.utils import ALGOS
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import ProgressBarCallback
from stable_baselines3.common.vec_env import VecEnv

from sb3_mpq import MPPI, MPQ, SoftQ
from sb3_mpq.callbacks import FixedStartEvalCallback, ResumableCheckpoint, ZooRun, cut_monitor_file

ZOO_ALGOS = {"mpq": MPQ, "mppi": MPPI, "softq": SoftQ}
DEFAULT_GYM_PACKAGE = "mpq_envs"
ZOO_SCRIPTS = {"train": "rl_zoo3.train", "enjoy": "rl_zoo3.enjoy", "record_video": "rl_zoo3.record_video"}
FLAGS_A_RESUME_MAY_CHANGE = {"n_timesteps", "progress", "verbose", "log_interval", "device"}
# zoo_hyperparams/ of the source tree, mapped to this name by pyproject.toml: a folder in editable and wheel installs.
HYPERPARAMS_FOLDER = Path(str(importlib.resources.files("sb3_mpq.hyperparams")))


def register_algorithms() -> None:
    """Add mpq, mppi and softq to rl-zoo3's algorithm table (the dict its CLIs read their choices from) and their
    Optuna samplers to its ``--optimize`` tables (:mod:`sb3_mpq.zoo_optimize`)."""
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER

    from sb3_mpq.zoo_optimize import SAMPLERS, identity

    ALGOS.update(ZOO_ALGOS)
    HYPERPARAMS_SAMPLER.update(SAMPLERS)
    HYPERPARAMS_CONVERTER.update({algo: identity for algo in SAMPLERS})


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "plot":
        from sb3_mpq.zoo_plot import main as plot_main

        plot_main(argv[1:])
        return
    if not argv or argv[0] not in ZOO_SCRIPTS:
        raise SystemExit(f"usage: python -m sb3_mpq.zoo {{{','.join(ZOO_SCRIPTS)},plot}} [flags]\n{__doc__}")
    script, flags = argv[0], argv[1:]
    resume = script == "train" and "--resume" in flags
    flags = [flag for flag in flags if flag != "--resume"]
    register_algorithms()
    # Imported one by one, not through rl_zoo3.cli: its plot scripts need pandas and seaborn, which train does not.
    module = importlib.import_module(ZOO_SCRIPTS[script])
    # rl-zoo3's scripts parse sys.argv; restored so that a caller in this process (a test, a notebook) keeps its own.
    argv_before, sys.argv = sys.argv, [f"rl_zoo3 {script}", *flags]
    manager_before = getattr(module, "ExperimentManager", None)
    if manager_before is not None:
        module.ExperimentManager = ZooExperimentManager
    ZooExperimentManager.resume = resume
    try:
        with our_defaults_after_parsing(script):
            if script == "record_video":  # a __main__ block, whose parser takes no --gym-packages
                importlib.import_module(DEFAULT_GYM_PACKAGE)
            getattr(module, script, lambda: runpy.run_module(ZOO_SCRIPTS[script], run_name="__main__"))()
    finally:
        sys.argv = argv_before
        if manager_before is not None:
            module.ExperimentManager = manager_before


@contextlib.contextmanager
def our_defaults_after_parsing(script: str) -> Iterator[None]:
    """The first command line rl-zoo3's script parses gets this project's defaults where it left a flag unset: its
    own parser has read every spelling, so none is overridden or missed."""
    original = argparse.ArgumentParser.parse_args

    def parse_args(parser, args=None, namespace=None):
        argparse.ArgumentParser.parse_args = original  # rl-zoo3's own command line only, not a later parser's
        parsed = original(parser, args, namespace)
        if getattr(parsed, "gym_packages", None) == [] and importlib.util.find_spec(DEFAULT_GYM_PACKAGE):
            parsed.gym_packages = [DEFAULT_GYM_PACKAGE]
        conf = HYPERPARAMS_FOLDER / f"{getattr(parsed, 'algo', None)}.yml"
        if script == "train" and getattr(parsed, "conf_file", "") is None and conf.is_file():
            parsed.conf_file = str(conf)
        return parsed

    argparse.ArgumentParser.parse_args = parse_args
    try:
        yield
    finally:
        argparse.ArgumentParser.parse_args = original


class ZooExperimentManager(ExperimentManager):
    """rl-zoo3's experiment manager with this project's callbacks joined to the run and ``--resume``."""

    resume = False  # set by main from its --resume flag
    finished = False  # --resume found the run done: nothing to train or save

    def setup_experiment(self) -> tuple[BaseAlgorithm, dict[str, Any]] | None:
        previous = self.previous_run() if self.resume else None
        if previous is None:
            self.resume = False
            return super().setup_experiment()
        self.save_path, self.params_path = str(previous), str(previous / self.env_name)
        # rl-zoo3 rewrites config.yml, args.yml and command.txt: put back if this command is refused
        written_before = {path: path.read_bytes() for path in Path(self.params_path).iterdir() if path.is_file()}
        saved_before = yaml.load(written_before[Path(self.params_path) / "config.yml"], Loader=yaml.UnsafeLoader)
        results = super().setup_experiment()
        assert results is not None, "--resume does not apply to --optimize"
        model, saved = results
        changed = sorted(key for key in {*saved, *saved_before} - {"n_timesteps"} if saved.get(key) != saved_before.get(key))
        if changed:
            for path, text in written_before.items():
                path.write_bytes(text)
            raise SystemExit(
                f"--resume: the run in {previous} was started with other values of {', '.join(changed)}; "
                "leave out --resume to start a new run with these"
            )
        checkpoint = next((c for c in self.callbacks if isinstance(c, ResumableCheckpoint)), None)
        fresh_env = model.get_env()
        resumed = None if checkpoint is None else checkpoint.resume(ALGOS[self.algo], fresh_env, device=self.device)
        if resumed is None:  # nothing to continue from: without checkpoints a saved model is a finished run
            if checkpoint is None and (previous / f"{self.env_name}.zip").is_file():
                print(f"{previous} is finished (its file declares no ResumableCheckpoint to continue from)")
                self.finished = True
            else:  # stopped before a checkpoint: it starts over in its folder
                for monitor_file in previous.glob("*.monitor.csv"):
                    cut_monitor_file(monitor_file, 0)
            return results
        if resumed.get_env() is not fresh_env:
            fresh_env.close()
        print(f"Resuming {previous} at {resumed.num_timesteps} env steps")
        return resumed, saved

    def previous_run(self) -> Path | None:
        """The newest run folder of this command: the same flags but those a resumed run may change (``-n``, output)."""
        wanted = {key: value for key, value in vars(self.args).items() if key not in FLAGS_A_RESUME_MAY_CHANGE}
        runs = []
        for args_file in Path(self.log_path).glob(f"{self.env_name}_*/{self.env_name}/args.yml"):
            run = args_file.parent.parent
            number = run.name.removeprefix(f"{self.env_name}_")
            args = dict(yaml.load(args_file.read_text(), Loader=yaml.UnsafeLoader))
            if number.isdigit() and {key: args.get(key) for key in wanted} == wanted:
                runs.append((int(number), run))
        return max(runs)[1] if runs else None

    def create_callbacks(self) -> None:
        run = ZooRun(Path(self.save_path), self.make_eval_env, list(self.callbacks))
        for callback in run.callbacks:
            if hasattr(callback, "join_zoo_run"):
                callback.join_zoo_run(run)
        if any(isinstance(callback, FixedStartEvalCallback) for callback in run.callbacks):
            self.eval_freq = -1  # the fixed-start evaluation is this run's; rl-zoo3's would only cost time
        super().create_callbacks()

    def save_trained_model(self, model: BaseAlgorithm) -> None:
        if not self.finished:
            super().save_trained_model(model)

    def make_eval_env(self) -> gym.Env:
        """One env as rl-zoo3's evaluation makes it (``--eval-env-kwargs``, the file's ``env_wrapper``), unvectorized
        to be reset to seeded starts."""
        env = gym.spec(self.env_name.gym_id).make(**self.eval_env_kwargs)
        return env if self.env_wrapper is None else self.env_wrapper(env)

    def create_envs(self, n_envs: int, eval_env: bool = False, no_log: bool = False) -> VecEnv:
        if self.resume:  # the monitor files keep the episodes before the checkpoint
            self.monitor_kwargs = {**self.monitor_kwargs, "override_existing": False}
        return super().create_envs(n_envs, eval_env, no_log)

    def learn(self, model: BaseAlgorithm) -> None:
        """rl-zoo3's ``learn`` for the env steps still to go, which ends each callback once: on Ctrl-C only the
        progress bar (rl-zoo3 then saves the model), since a test or checkpoint of an interrupted rollout would be
        read as the run's."""
        if self.finished:
            return
        remaining = self.n_timesteps - model.num_timesteps
        kwargs: dict[str, Any] = {"callback": self.callbacks, "reset_num_timesteps": model.num_timesteps == 0}
        if self.log_interval != -1:
            kwargs["log_interval"] = self.log_interval if self.log_interval > -1 else None
        try:
            if remaining > 0 or model.num_timesteps == 0:  # n_timesteps 0: a planner's test alone, at training end
                model.learn(max(remaining, 0), **kwargs)
        except KeyboardInterrupt:
            for callback in self.callbacks:
                if isinstance(callback, ProgressBarCallback) and hasattr(callback, "pbar"):
                    callback.pbar.close()
        finally:
            model.env.close()


if __name__ == "__main__":
    main()
