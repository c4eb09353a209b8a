"""Optuna samplers for rl-zoo3's ``--optimize`` with mpq, mppi and softq (registered by :mod:`sb3_mpq.zoo`).

    python -m sb3_mpq.zoo train --algo mpq --env MPQ/PendulumSwingup-v0 --optimize --n-trials 20 \\
        --storage sqlite:///mpq_study.db --study-name mpq-pendulum

Several machines share a study through Optuna's RDB storage, as rl-zoo3 documents: the same ``--storage`` URL (a
database every machine reaches, e.g. ``postgresql://...``) and ``--study-name`` on each. Each sampler returns the
constructor arguments themselves, so a study's best parameters need no conversion (``HYPERPARAMS_CONVERTER``).
"""

from __future__ import annotations

from typing import Any

import optuna


def sample_planner_params(trial: optuna.Trial, horizon_range: tuple[int, int] | None) -> dict[str, Any]:
    """The planner's search space: H (None: not searched), lambda, Sigma's diagonal, alpha and MPPI iterations."""
    params: dict[str, Any] = {
        "temperature": trial.suggest_float("temperature", 1e-3, 1.0, log=True),
        "noise_cov": trial.suggest_float("noise_cov", 0.01, 10.0, log=True),
        "step_size": trial.suggest_float("step_size", 0.1, 1.0),
        "n_iters": trial.suggest_int("n_iters", 1, 3),
    }
    if horizon_range is not None:
        params["horizon"] = trial.suggest_int("horizon", *horizon_range, log=True)
    return params


def sample_mpq_params(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """MPQ: the planner's settings with H from 1 to 32, and the Q-network's learning rate."""
    learning_rate = trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True)
    return {**sample_planner_params(trial, (1, 32)), "learning_rate": learning_rate}


def sample_mppi_params(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """MPPI: the planner's settings with H from 2 to 64 (nothing is learned)."""
    return sample_planner_params(trial, (2, 64))


def sample_softq_params(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """SoftQ: H is 1 by definition; the sampling settings and the learning rate."""
    learning_rate = trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True)
    return {**sample_planner_params(trial, None), "learning_rate": learning_rate}


SAMPLERS = {"mpq": sample_mpq_params, "mppi": sample_mppi_params, "softq": sample_softq_params}


def identity(params: dict[str, Any]) -> dict[str, Any]:
    return dict(params)
