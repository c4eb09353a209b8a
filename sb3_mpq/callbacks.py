"""SB3 callbacks of the paper's protocol: evaluation on fixed, seeded start states, keeping the best model.

    from sb3_mpq.callbacks import FixedStartEvalCallback
    callback = FixedStartEvalCallback(gym.make("MPQ/BallInCupSparse-v0"), seeds=range(1000, 1040), eval_freq=2000,
                                      best_model_save_path="runs/best")
    MPQ("MlpPolicy", "MPQ/BallInCupSparse-v0").learn(28_000, callback=callback)

From rl-zoo3, in a hyperparameters file (the eval env is made from its id)::

    callback:
      - sb3_mpq.callbacks.FixedStartEvalCallback:
          env_id: MPQ/BallInCupSparse-v0
          seeds: 40
          eval_freq: 2000
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sb3_mpq.evaluation import EpisodeRecords, evaluate_records

VALIDATION_SEED = 1000  # the first validation start: a run that chooses by its evaluations never sees the test starts


class FixedStartEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps (and before training), play one episode from each of the same seeded starts,
    log ``eval/success_rate``, ``eval/mean_cost`` and ``eval/first_success_step`` (the median, among episodes that
    succeeded), and save the model whenever it is the best so far (highest success rate, then lowest mean cost), as
    the paper's Algorithm 1 returns "the best theta on validation".

    :param eval_env: the env to evaluate on (the real system), or None with ``env_id``
    :param seeds: the start states' seeds, or how many from :data:`VALIDATION_SEED` on
    :param eval_freq: env steps between evaluations (per env of a VecEnv, as SB3's ``EvalCallback``)
    :param best_model_save_path: folder of ``best_model.zip`` (None: not saved)
    :param log_path: folder of ``evaluations.npz`` (timesteps, costs, successes, first success steps; None: none)
    :param env_id: with ``eval_env`` None, the registered id to make it from (for rl-zoo3's hyperparameter files)
    :param env_kwargs: its keyword arguments
    :param verbose: 1 prints a line per evaluation
    """

    def __init__(
        self,
        eval_env: gym.Env | None = None,
        seeds: Iterable[int] | int = 10,
        eval_freq: int = 1000,
        best_model_save_path: str | None = None,
        log_path: str | None = None,
        env_id: str | None = None,
        env_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
    ):
        super().__init__(verbose)
        if (eval_env is None) == (env_id is None):
            raise ValueError("Give the env to evaluate on (eval_env=...) or its registered id (env_id=...), one of them")
        if isinstance(eval_freq, bool) or not isinstance(eval_freq, int) or eval_freq < 1:
            raise ValueError(f"eval_freq (env steps between evaluations) must be an integer >= 1, got {eval_freq!r}")
        self.eval_env = gym.make(env_id, **(env_kwargs or {})) if eval_env is None else eval_env
        self.seeds = list(range(VALIDATION_SEED, VALIDATION_SEED + seeds)) if isinstance(seeds, int) else list(seeds)
        if not self.seeds:
            raise ValueError("seeds must name at least one start state")
        self.eval_freq = eval_freq
        self.best_model_save_path, self.log_path = best_model_save_path, log_path
        self.best: tuple[int, float, float] | None = None  # (timesteps, success rate, mean cost)
        self.history: list[tuple[int, EpisodeRecords]] = []

    def evaluate(self) -> EpisodeRecords:
        """One evaluation now: log it, keep the model if it is the best so far, and return its records."""
        records = evaluate_records(self.model, self.eval_env, self.seeds)
        success, cost = float(records.successes.mean()), float(records.costs.mean())
        self.history.append((self.num_timesteps, records))
        self.logger.record("eval/success_rate", success)
        self.logger.record("eval/mean_cost", cost)
        first = records.first_success_steps[records.first_success_steps > 0]
        if len(first):
            self.logger.record("eval/first_success_step", float(np.median(first)))
        if self.best is None or (success, -cost) > (self.best[1], -self.best[2]):
            self.best = (self.num_timesteps, success, cost)
            if self.best_model_save_path is not None:
                self.model.save(os.path.join(self.best_model_save_path, "best_model"))
        if self.log_path is not None:
            self._write_log()
        if self.verbose:
            print(f"Eval at {self.num_timesteps} steps: success {success:.2f}, cost {cost:.2f}")
        return records

    def _write_log(self) -> None:
        os.makedirs(self.log_path, exist_ok=True)
        np.savez(
            os.path.join(self.log_path, "evaluations.npz"),
            timesteps=np.array([timesteps for timesteps, _ in self.history]),
            seeds=np.array(self.seeds),
            costs=np.stack([records.costs for _, records in self.history]),
            successes=np.stack([records.successes for _, records in self.history]),
            first_success_steps=np.stack([records.first_success_steps for _, records in self.history]),
        )

    def _on_training_start(self) -> None:
        if not self.history or self.history[-1][0] != self.num_timesteps:
            self.evaluate()

    def _on_step(self) -> bool:
        if self.n_calls % self.eval_freq == 0:
            self.evaluate()
        return True
