"""Settings per env id: the paper's Table 3 (N, Sigma, lambda, alpha, gamma), case-study horizons, and the training
schedule of its Algorithm 1 for the MuJoCo tasks."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

PLANNER_ARGS = ("horizon", "n_samples", "noise_cov", "temperature", "step_size", "gamma", "n_iters", "n_target_iters")

PAPER_PLANNER_DEFAULTS: dict[str, dict[str, Any]] = {
    # The paper gives no pendulum horizon; 8 (0.4 s) is too short for MPPI alone to swing up. Two MPPI iterations per
    # env step came within 10 % of MPPI at H = 32 on the true dynamics on held-out seeds on average, but 2 of the 6
    # three-seed groups measured had a seed that fails to swing up in some episodes (the demo's seed 2: 1552 and 1417),
    # so the default stays the paper's one (docs/RESULTS.md, "Two MPPI iterations per step").
    "MPQ/PendulumSwingup-v0": dict(
        horizon=8, n_samples=24, noise_cov=4.0, temperature=0.15, step_size=0.5, gamma=0.9, n_iters=1, n_target_iters=3
    ),
    # Unclipped samples (the authors' MPPI: only the actuator clips) took MPQ at H = 4 from 0.50 to 0.97 on 40
    # validation starts after 75 episodes, and MPPI alone from 0.20 to 0.28 (docs/RESULTS.md, "The authors' MPPI
    # details"). The other tasks keep the paper's equations until measured.
    "MPQ/BallInCupSparse-v0": dict(
        horizon=4,
        n_samples=36,
        noise_cov=4.0,
        temperature=0.15,
        step_size=0.55,
        gamma=0.9,
        n_iters=1,
        n_target_iters=3,
        planner_kwargs={"clip_samples": False},
    ),
    "MPQ/FetchPushBlock-v0": dict(
        horizon=10, n_samples=36, noise_cov=3.0, temperature=0.01, step_size=0.5, gamma=0.9, n_iters=1, n_target_iters=3
    ),
    "MPQ/FrankaDrawerOpen-v0": dict(
        horizon=10, n_samples=36, noise_cov=4.0, temperature=0.05, step_size=0.55, gamma=0.9, n_iters=1, n_target_iters=1
    ),
}

# For env ids the paper does not cover; noise_cov None means a std of a quarter of each action's range.
GENERIC_PLANNER_DEFAULTS: dict[str, Any] = dict(
    horizon=10, n_samples=32, noise_cov=None, temperature=0.1, step_size=0.5, gamma=0.99, n_iters=1, n_target_iters=3
)


# Algorithm 1: M minibatches of K after every episode (the paper gives no M and K; zoo_hyperparams/ uses these). On
# MuJoCo a Q target is an MPPI run on the model, so a minibatch costs about as much as acting for a whole episode:
# SB3's default of one gradient step per env step would make a MuJoCo task's training 10 to 100 times slower. The
# pendulum's numpy model is cheap enough for a step per env step (the demo's and the zoo's schedule).
MUJOCO_TASK_SCHEDULE: dict[str, Any] = dict(train_freq=(1, "episode"), gradient_steps=20, batch_size=64)
# Any stock Gymnasium MuJoCo env (MPQ/GymMujoco-v0) too: its clone-and-step model makes a per-step target batch cost
# seconds (12 s an env step on Hopper-v5).
TRAINING_DEFAULTS: dict[str, dict[str, Any]] = {
    env_id: MUJOCO_TASK_SCHEDULE
    for env_id in ("MPQ/BallInCupSparse-v0", "MPQ/FetchPushBlock-v0", "MPQ/FrankaDrawerOpen-v0", "MPQ/GymMujoco-v0")
}
GENERIC_TRAINING_DEFAULTS: dict[str, Any] = dict(train_freq=1, gradient_steps=1, batch_size=128)


def training_defaults(env_id: str | None) -> dict[str, Any]:
    """``train_freq``, ``gradient_steps`` and ``batch_size`` for ``env_id``: Algorithm 1's per-episode schedule for the
    MuJoCo tasks (the paper's and ``MPQ/GymMujoco-v0``), SB3's per-step one (with minibatches of 128) otherwise."""
    return dict(TRAINING_DEFAULTS.get(env_id or "", GENERIC_TRAINING_DEFAULTS))


def planner_defaults(env_id: str | None) -> dict[str, Any]:
    """The paper's planner settings for ``env_id``, or generic ones (``noise_cov`` None: see :func:`default_noise_cov`),
    with the planner's options (``planner_kwargs``, empty: the paper's equations)."""
    return {"planner_kwargs": {}} | dict(PAPER_PLANNER_DEFAULTS.get(env_id or "", GENERIC_PLANNER_DEFAULTS))


def default_noise_cov(action_space: spaces.Box) -> np.ndarray:
    """Sigma's diagonal for an unknown env: a noise std of a quarter of each action's range."""
    return ((action_space.high - action_space.low).astype(np.float64) / 4) ** 2
