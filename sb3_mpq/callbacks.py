"""SB3 callbacks of the paper's protocol: evaluation on fixed, seeded start states keeping the best model, and
checkpoints that a stopped run resumes from with nothing lost.

    from sb3_mpq.callbacks import FixedStartEvalCallback, ResumableCheckpoint
    env = gym.make("MPQ/BallInCupSparse-v1")
    evaluation = FixedStartEvalCallback(gym.make("MPQ/BallInCupSparse-v1"), seeds=range(1000, 1040), eval_freq=2000,
                                        best_model_save_path="runs/best")
    checkpoint = ResumableCheckpoint(2000, "runs/checkpoints", callbacks=[evaluation])
    model = checkpoint.resume(MPQ, env) or MPQ("MlpPolicy", env)  # the newest checkpoint, if a run stopped
    model.learn(28_000 - model.num_timesteps, callback=[evaluation, checkpoint], reset_num_timesteps=False)

From rl-zoo3 (``python -m sb3_mpq.zoo train``), in a hyperparameters file: each callback gets its run's folder
and an eval env as the agent observes it (the run's ``--eval-env-kwargs`` and ``env_wrapper``), and the evaluation
takes the place of rl-zoo3's own (``evaluations.npz`` and ``best_model.zip`` in the run's folder)::

    callback:
      - sb3_mpq.callbacks.FixedStartEvalCallback: {seeds: 40, eval_freq: 2000}
      - sb3_mpq.callbacks.FixedStartTest: {seeds: 100}
      - sb3_mpq.callbacks.ResumableCheckpoint: {save_freq: 400}
"""

from __future__ import annotations

import json
import os
import pickle
import random
import re
import shutil
import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import cloudpickle
import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback
from stable_baselines3.common.env_util import unwrap_wrapper
from stable_baselines3.common.monitor import Monitor, ResultsWriter
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_mpq.evaluation import EpisodeRecords, evaluate_records
from sb3_mpq.saving import save_replay_buffer

VALIDATION_SEED = 1000  # the first validation start: a run that chooses by its evaluations never sees the test starts
TEST_SEED = 2000  # the first test start: the starts a run is reported on


class ZooRun(NamedTuple):
    """What ``python -m sb3_mpq.zoo train`` hands the callbacks of a hyperparameters file (their ``join_zoo_run``):
    the run's folder (``logs/<algo>/<env>_<id>``), a maker of the env the agent is evaluated on, and the file's other
    callbacks."""

    folder: Path
    make_eval_env: Callable[[], gym.Env]
    callbacks: list[BaseCallback]


class FixedStarts(BaseCallback):
    """What the fixed-start evaluation and test share: the env to play on and the seeds of its start states.

    :param eval_env: the env to play on (the real system); None: made from ``env_id``, or in an rl-zoo3 run the run's
        eval env
    :param seeds: the start states' seeds, or how many from :attr:`first_seed` on
    :param log_path: folder of the callback's file (in an rl-zoo3 run, the run's folder)
    :param env_id: with ``eval_env`` None, the registered id to make it from
    :param env_kwargs: its keyword arguments
    :param verbose: 1 prints a line per evaluation
    """

    first_seed = VALIDATION_SEED

    def __init__(
        self,
        eval_env: gym.Env | None = None,
        seeds: Iterable[int] | int = 10,
        log_path: str | os.PathLike | None = None,
        env_id: str | None = None,
        env_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
    ):
        super().__init__(verbose)
        if eval_env is not None and env_id is not None:
            raise ValueError("Give the env to evaluate on (eval_env=...) or its registered id (env_id=...), not both")
        self.eval_env = gym.make(env_id, **(env_kwargs or {})) if env_id is not None else eval_env
        first = self.first_seed
        self.seeds = list(range(first, first + seeds)) if isinstance(seeds, int) else list(seeds)
        if not self.seeds:
            raise ValueError("seeds must name at least one start state")
        self.log_path = log_path

    def join_zoo_run(self, run: ZooRun) -> None:
        """In an rl-zoo3 run: its eval env where none was given, and its folder for the files."""
        if self.eval_env is None:
            self.eval_env = run.make_eval_env()
        if self.log_path is None:
            self.log_path = run.folder

    def play(self) -> EpisodeRecords:
        return evaluate_records(self.model, self.eval_env, self.seeds)

    def _init_callback(self) -> None:
        if self.eval_env is None:
            raise ValueError(
                f"{type(self).__name__} has no env to evaluate on: give eval_env or env_id (in an rl-zoo3 "
                "hyperparameters file run by python -m sb3_mpq.zoo train, the run's eval env is used)"
            )


class FixedStartEvalCallback(FixedStarts):
    """Every ``eval_freq`` env steps (and before training), play one episode from each of the same seeded starts,
    log ``eval/success_rate``, ``eval/mean_cost`` and ``eval/first_success_step`` (the median, among episodes that
    succeeded), and save the model whenever it is the best so far (highest success rate, then lowest mean cost), as
    the paper's Algorithm 1 returns "the best theta on validation".

    Evaluations fall where the model's ``num_timesteps`` reaches a multiple of ``eval_freq`` (per env), so a run
    resumed with ``reset_num_timesteps=False`` keeps its schedule. :meth:`state_dict` / :meth:`load_state_dict` carry
    the evaluations and the best so far across a resume (:class:`ResumableCheckpoint` does it).

    :param eval_env: the env to evaluate on (the real system); None: made from ``env_id``, or in an rl-zoo3 run the
        run's eval env
    :param seeds: the start states' seeds, or how many from :data:`VALIDATION_SEED` on
    :param eval_freq: env steps between evaluations (per env of a VecEnv, as SB3's ``EvalCallback``)
    :param best_model_save_path: folder of ``best_model.zip`` (None: not saved; in an rl-zoo3 run, its folder)
    :param log_path: folder of ``evaluations.npz`` (timesteps, costs, successes, first success steps, and SB3's
        ``results`` and ``ep_lengths``; None: none; in an rl-zoo3 run, its folder)
    :param env_id: with ``eval_env`` None, the registered id to make it from
    :param env_kwargs: its keyword arguments
    :param verbose: 1 prints a line per evaluation
    """

    def __init__(
        self,
        eval_env: gym.Env | None = None,
        seeds: Iterable[int] | int = 10,
        eval_freq: int = 1000,
        best_model_save_path: str | os.PathLike | None = None,
        log_path: str | os.PathLike | None = None,
        env_id: str | None = None,
        env_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
    ):
        super().__init__(eval_env, seeds, log_path, env_id, env_kwargs, verbose)
        if isinstance(eval_freq, bool) or not isinstance(eval_freq, int) or eval_freq < 1:
            raise ValueError(f"eval_freq (env steps between evaluations) must be an integer >= 1, got {eval_freq!r}")
        self.eval_freq = eval_freq
        self.best_model_save_path = best_model_save_path
        self.best: tuple[int, float, float] | None = None  # (timesteps, success rate, mean cost)
        self.history: list[tuple[int, EpisodeRecords]] = []

    def join_zoo_run(self, run: ZooRun) -> None:
        super().join_zoo_run(run)
        if self.best_model_save_path is None:
            self.best_model_save_path = run.folder

    @property
    def best_model_path(self) -> Path | None:
        return None if self.best_model_save_path is None else Path(self.best_model_save_path) / "best_model.zip"

    def evaluate(self) -> EpisodeRecords:
        """One evaluation now: log it, keep the model if it is the best so far, and return its records."""
        records = self.play()
        success, cost = float(records.successes.mean()), float(records.costs.mean())
        self.history.append((self.num_timesteps, records))
        self.logger.record("eval/success_rate", success)
        self.logger.record("eval/mean_cost", cost)
        first = records.first_success_steps[records.first_success_steps > 0]
        if len(first):
            self.logger.record("eval/first_success_step", float(np.median(first)))
        if self.best is None or (success, -cost) > (self.best[1], -self.best[2]):
            self.best = (self.num_timesteps, success, cost)
            if self.best_model_path is not None:
                self.model.save(self.best_model_path)
        if self.log_path is not None:
            self._write_log()
        if self.verbose:
            print(f"Eval at {self.num_timesteps} steps: success {success:.2f}, cost {cost:.2f}")
        return records

    def _write_log(self) -> None:
        os.makedirs(self.log_path, exist_ok=True)
        costs = np.stack([records.costs for _, records in self.history])
        np.savez(
            os.path.join(self.log_path, "evaluations.npz"),
            timesteps=np.array([timesteps for timesteps, _ in self.history]),
            seeds=np.array(self.seeds),
            costs=costs,
            results=-costs,  # SB3's EvalCallback's keys, which rl-zoo3's plot scripts read
            ep_lengths=np.stack([records.lengths for _, records in self.history]),
            successes=np.stack([records.successes for _, records in self.history]),
            first_success_steps=np.stack([records.first_success_steps for _, records in self.history]),
        )

    def state_dict(self) -> dict[str, Any]:
        """The evaluations so far and the best (JSON-safe); the best model's file travels beside it
        (:meth:`state_files`)."""
        history = [{"timesteps": timesteps, **records.to_dict()} for timesteps, records in self.history]
        return {"seeds": self.seeds, "best": self.best, "history": history}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state["seeds"] != self.seeds:
            raise ValueError(f"The saved evaluations are on seeds {state['seeds']}, this callback's on {self.seeds}")
        self.best = None if state["best"] is None else tuple(state["best"])
        self.history = [(saved["timesteps"], EpisodeRecords.from_dict(saved)) for saved in state["history"]]

    def state_files(self) -> list[Path]:
        """The files a checkpoint keeps with :meth:`state_dict`: the best model, as it was at the checkpoint."""
        path = self.best_model_path
        return [path] if path is not None and path.is_file() else []

    def _init_callback(self) -> None:
        super()._init_callback()
        if self.best_model_save_path is not None:
            os.makedirs(self.best_model_save_path, exist_ok=True)

    def _on_training_start(self) -> None:
        if not self.history:  # a resumed run's checkpoint may fall between evaluations: its schedule stays
            self.evaluate()

    def _on_step(self) -> bool:
        if self.num_timesteps % (self.eval_freq * self.training_env.num_envs) == 0:
            self.evaluate()
        return True


class FixedStartTest(FixedStarts):
    """At the end of training, play one episode from each of the test starts (seeds from :data:`TEST_SEED` on, never
    those a run chooses by) and write each episode's record to ``test.json`` in ``log_path``: the final model's test,
    per start, in the order of the seeds (:meth:`EpisodeRecords.to_dict`, with the env steps trained).

    :param eval_env: the env to test on (the real system); None: made from ``env_id``, or in an rl-zoo3 run the run's
        eval env
    :param seeds: the start states' seeds, or how many from :data:`TEST_SEED` on
    :param log_path: folder of ``test.json`` (None: not written; in an rl-zoo3 run, its folder)
    :param env_id: with ``eval_env`` None, the registered id to make it from
    :param env_kwargs: its keyword arguments
    :param verbose: 1 prints the test's line
    """

    first_seed = TEST_SEED
    file_name = "test.json"
    records: EpisodeRecords | None = None  # the test's, once played

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        self.records = self.play()
        if self.log_path is not None:
            os.makedirs(self.log_path, exist_ok=True)
            saved = {"timesteps": self.num_timesteps, "seeds": self.seeds, **self.records.to_dict()}
            (Path(self.log_path) / self.file_name).write_text(json.dumps(saved))
        if self.verbose:
            print(f"Test at {self.num_timesteps} steps: success {self.records.successes.mean():.2f}, "
                  f"cost {self.records.costs.mean():.2f}")  # fmt: skip


class CalibratedPlannerTest(FixedStartTest):
    """The test of what model calibration gives a planner alone: at the end of training, MPPI at the trained MPQ's
    planning arguments and seed on its model as calibrated (``calibrate_model=True``: its ``calibrated_ranges``), no
    Q-function, played from the test starts as :class:`FixedStartTest` plays the MPQ; ``test_calibrated_mppi.json``.
    """

    file_name = "test_calibrated_mppi.json"

    def play(self) -> EpisodeRecords:
        from sb3_mpq.mppi import MPPI
        from sb3_mpq.mpq.policies import PLANNING_ARGUMENTS

        settings = {name: getattr(self.model, name) for name in PLANNING_ARGUMENTS}
        mppi = MPPI("MlpPolicy", self.eval_env, seed=self.model.seed, **settings)
        if getattr(self.model, "calibrated_ranges", None) is not None:
            mppi.planner.model.set_parameter_ranges(self.model.calibrated_ranges)
        return evaluate_records(mppi, self.eval_env, self.seeds)


class ResumableCheckpoint(CheckpointCallback):
    """SB3's ``CheckpointCallback`` for a run that stops and resumes with nothing lost: every ``save_freq`` env steps
    of the model's ``num_timesteps`` it saves the model, its replay buffer, and the state of ``callbacks`` (those with
    ``state_dict`` / ``load_state_dict`` / ``state_files``, e.g. :class:`FixedStartEvalCallback`'s evaluations and
    best model), and removes the checkpoint before. :meth:`resume` loads the newest. The replay buffer of any
    off-policy model (SAC's too) is saved at the size of the transitions it holds (:mod:`sb3_mpq.saving`).

    A resumed run is the run straight through, bit for bit (``tests/test_reliability.py``): the checkpoint keeps
    every generator the run draws from (torch's, numpy's, Python's, the action space's, and in the model file MPQ's
    planner, model-draw and calibration generators and its warm start) and the training env whole, mid-episode, when
    it is a ``DummyVecEnv`` of envs that pickle (:func:`run_state`). The resumed model then acts on that copy of the
    env, not on the ``env`` given to :meth:`resume`.

    It saves when the next rollout starts, not at the step that reaches ``save_freq``: after the gradient steps that
    step triggers, so a resumed run takes as many gradient steps as one run straight through (SB3 trains after each
    rollout, and a model loaded before that training would skip it).

    In an rl-zoo3 run (``python -m sb3_mpq.zoo train``), the checkpoints go to the run's folder under rl-zoo3's own
    names (``rl_model_<steps>_steps.zip``, which ``enjoy --load-checkpoint`` reads), with the state of the file's
    other callbacks that have one; ``--resume`` continues the run from the newest.

    :param save_freq: env steps between checkpoints (of all envs together; at the first rollout end past each multiple)
    :param save_path: the checkpoints' folder (in an rl-zoo3 run, None: the run's folder)
    :param name_prefix: their file names' prefix
    :param callbacks: callbacks whose state the checkpoint keeps
    :param verbose: 2 prints each checkpoint's path
    """

    def __init__(
        self,
        save_freq: int,
        save_path: str | os.PathLike | None = None,
        name_prefix: str = "rl_model",
        callbacks: Sequence[BaseCallback] = (),
        verbose: int = 0,
    ):
        if isinstance(save_freq, bool) or not isinstance(save_freq, int) or save_freq < 1:
            raise ValueError(f"save_freq (env steps between checkpoints) must be an integer >= 1, got {save_freq!r}")
        # SB3's own saving runs on every call of its _on_step, which this class calls only when a checkpoint is due; the
        # replay buffer is left to save(), which writes the rows held only.
        super().__init__(1, str(save_path), name_prefix, save_replay_buffer=False, verbose=verbose)
        self.save_path = None if save_path is None else str(save_path)
        self.every, self.stateful = save_freq, list(callbacks)
        self.saved_at = -1

    def join_zoo_run(self, run: ZooRun) -> None:
        """In an rl-zoo3 run: its folder, where none was given, and the state of the file's other callbacks."""
        if self.save_path is None:
            self.save_path = str(run.folder)
        if not self.stateful:
            self.stateful = [callback for callback in run.callbacks if hasattr(callback, "state_dict")]

    def _init_callback(self) -> None:
        if self.save_path is None:
            raise ValueError("ResumableCheckpoint needs save_path (in an rl-zoo3 run, the run's folder is used)")
        super()._init_callback()

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        # Due once num_timesteps has passed a multiple of save_freq since the last checkpoint: rollouts of several
        # steps (an episode, several envs) need not end on one.
        if self.num_timesteps // self.every > max(self.saved_at, 0) // self.every:
            self.save()

    def _on_training_end(self) -> None:
        if self.num_timesteps != self.saved_at:
            self.save()  # the trained model, from which a longer run continues

    def save(self) -> Path:
        """Checkpoint now; returns the state file's path."""
        older = self._files()
        super()._on_step()
        if getattr(self.model, "replay_buffer", None) is not None:
            save_replay_buffer(self.model, self._path("replay_buffer_", self.num_timesteps, "pkl"))
        self._path("run_", self.num_timesteps, "pkl").write_bytes(cloudpickle.dumps(run_state(self.model)))
        state_path = self._path("state_", self.num_timesteps, "json")
        files_dir = state_path.with_suffix("")
        files_dir.mkdir(parents=True, exist_ok=True)
        states = []
        for callback in self.stateful:
            files = []
            for path in callback.state_files():
                files.append([str(files_dir / f"{len(states)}_{path.name}"), str(path)])  # [the copy, the original]
                shutil.copy(*reversed(files[-1]))
            states.append({"state": callback.state_dict(), "files": files})
        state_path.write_text(json.dumps({"num_timesteps": self.num_timesteps, "callbacks": states}))
        kept = set(self._files(self.num_timesteps))
        for path in older:  # after the new one is whole: a run stopped while saving keeps the one before
            if path not in kept:
                shutil.rmtree(path) if path.is_dir() else path.unlink()
        self.saved_at = self.num_timesteps
        return state_path

    def _files(self, steps: int | None = None) -> list[Path]:
        """This prefix's checkpoint files (those of ``steps`` env steps only, if given)."""
        folder = Path(self.save_path)
        number = r"\d+" if steps is None else str(steps)
        pattern = re.compile(rf"{re.escape(self.name_prefix)}_(replay_buffer_|run_|state_)?{number}_steps(\.\w+)?")
        return sorted(p for p in folder.iterdir() if pattern.fullmatch(p.name)) if folder.is_dir() else []

    def latest(self) -> int | None:
        """The env steps of the newest whole checkpoint (its state file written last), None for none."""
        states = [p for p in self._files() if p.name.startswith(f"{self.name_prefix}_state_") and p.suffix == ".json"]
        return max((json.loads(p.read_text())["num_timesteps"] for p in states), default=None)

    def model_path(self, steps: int) -> Path:
        """The model file of the checkpoint at ``steps`` env steps."""
        return self._path("", steps, "zip")

    def _path(self, kind: str, steps: int, extension: str) -> Path:
        """SB3's checkpoint file names (``CheckpointCallback._checkpoint_path``) at any ``steps``."""
        return Path(self.save_path) / f"{self.name_prefix}_{kind}{steps}_steps.{extension}"

    def resume(self, algo_class: type[BaseAlgorithm], env: Any, **load_kwargs: Any) -> BaseAlgorithm | None:
        """The newest checkpoint's model (loaded with ``algo_class.load(path, env=env, **load_kwargs)``), its replay
        buffer and the callbacks' states restored (their files put back where they were); None without one."""
        steps = self.latest()
        if steps is None:
            return None
        saved = json.loads(self._path("state_", steps, "json").read_text())
        if len(saved["callbacks"]) != len(self.stateful):
            raise ValueError(
                f"The checkpoint keeps the state of {len(saved['callbacks'])} callbacks, not {len(self.stateful)}"
            )
        run = pickle.loads(self._path("run_", steps, "pkl").read_bytes())
        if run["env"] is not None:  # the env's episode in progress and its generators, as saved
            # Loaded without it, then given it: load would seed the env's next resets from the model's seed
            model = algo_class.load(self.model_path(steps), **load_kwargs)
            model.set_env(pickle.loads(run["env"]), force_reset=False)
        else:
            model = algo_class.load(self.model_path(steps), env=env, **load_kwargs)
        buffer = self._path("replay_buffer_", steps, "pkl")
        if buffer.is_file():
            model.load_replay_buffer(buffer)
        restore_run_state(model, run)
        for callback, kept in zip(self.stateful, saved["callbacks"], strict=True):
            callback.load_state_dict(kept["state"])
            for copy, original in kept["files"]:
                Path(original).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy(copy, original)
        self.saved_at = steps
        return model


def run_state(model: BaseAlgorithm) -> dict[str, Any]:
    """What a run draws from outside its model file: the process's generators (torch, numpy's, Python's; SB3 samples
    minibatches with numpy's), the action space's (random warm-up actions) and the training env, pickled whole (its
    episode in progress, its ``np_random``, its spaces' generators, its wrappers' counters; a ``Monitor``'s log file
    as its path, reopened to append on resume); the env is None where it cannot be (a ``SubprocVecEnv``'s envs live
    in other processes; an env that does not pickle), and the resumed run then starts new episodes, as SB3's
    ``load`` does."""
    env, env_bytes = model.get_env(), None
    monitor_files: list[str | None] = []
    if isinstance(env, DummyVecEnv):
        monitors = monitors_of(env)
        writers = [monitor.results_writer for monitor in monitors]
        monitor_files = [None if writer is None else writer.file_handler.name for writer in writers]
        try:
            for monitor in monitors:
                monitor.results_writer = None  # an open file does not pickle
            env_bytes = cloudpickle.dumps(env)
        except Exception as error:  # noqa: BLE001 - any env's own objects may refuse
            warnings.warn(f"The training env does not pickle ({error!r}): a resumed run starts new episodes", stacklevel=3)
        finally:
            for monitor, writer in zip(monitors, writers, strict=True):
                monitor.results_writer = writer
    elif env is not None:  # VecNormalize pickles without its envs; a SubprocVecEnv's live in other processes
        warnings.warn(f"A {type(env).__name__} is not checkpointed: a resumed run starts new episodes", stacklevel=3)
    return {
        "torch": th.get_rng_state(),
        "cuda": th.cuda.get_rng_state_all() if th.cuda.is_available() else None,
        "numpy": np.random.get_state(),
        "random": random.getstate(),
        "action_space": model.action_space.np_random.bit_generator.state,
        "env": env_bytes,
        "monitor_files": monitor_files,
    }


def restore_run_state(model: BaseAlgorithm, run: dict[str, Any]) -> None:
    """Put back what :func:`run_state` kept, after ``load`` re-seeded it all from the model's ``seed``; the monitor
    files lose the episodes logged after the checkpoint (the resumed run logs them again) and are appended to."""
    th.set_rng_state(run["torch"])
    if run["cuda"] is not None and th.cuda.is_available():
        th.cuda.set_rng_state_all(run["cuda"])
    np.random.set_state(run["numpy"])
    random.setstate(run["random"])
    model.action_space.np_random.bit_generator.state = run["action_space"]
    env = model.get_env()
    if run["env"] is not None and isinstance(env, DummyVecEnv):
        steps_per_env = model.num_timesteps // env.num_envs
        for monitor, path in zip(monitors_of(env), run["monitor_files"], strict=True):
            if path is None:
                continue
            cut_monitor_file(path, steps_per_env)
            extra_keys = (*monitor.reset_keywords, *monitor.info_keywords)
            monitor.results_writer = ResultsWriter(path, extra_keys=extra_keys, override_existing=False)


def monitors_of(env: DummyVecEnv) -> list[Monitor]:
    """The ``Monitor`` wrappers of ``env``'s envs, in order."""
    return [monitor for monitor in (unwrap_wrapper(wrapped, Monitor) for wrapped in env.envs) if monitor is not None]


def cut_monitor_file(path: str | os.PathLike, steps: int) -> None:
    """Keep a monitor file's episodes that ended within its env's first ``steps`` steps."""
    header, columns, *rows = Path(path).read_text().splitlines(keepends=True)
    length = columns.strip().split(",").index("l")
    kept, total = [], 0
    for row in rows:
        total += int(row.split(",")[length])
        if total > steps:
            break
        kept.append(row)
    Path(path).write_text("".join([header, columns, *kept]))
