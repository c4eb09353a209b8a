"""Planner settings per env id: the paper's Table 3 (N, Sigma, lambda, alpha, gamma) and case-study horizons."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

PLANNER_ARGS = ("horizon", "n_samples", "noise_cov", "temperature", "step_size", "gamma", "n_target_iters")

PAPER_PLANNER_DEFAULTS: dict[str, dict[str, Any]] = {
    # The paper gives no pendulum horizon; 8 (0.4 s) is too short for MPPI alone to swing up.
    "MPQ/PendulumSwingup-v0": dict(
        horizon=8, n_samples=24, noise_cov=4.0, temperature=0.15, step_size=0.5, gamma=0.9, n_target_iters=3
    ),
    "MPQ/BallInCupSparse-v0": dict(
        horizon=4, n_samples=36, noise_cov=4.0, temperature=0.15, step_size=0.55, gamma=0.9, n_target_iters=3
    ),
    "MPQ/FetchPushBlock-v0": dict(
        horizon=10, n_samples=36, noise_cov=3.0, temperature=0.01, step_size=0.5, gamma=0.9, n_target_iters=3
    ),
    "MPQ/FrankaDrawerOpen-v0": dict(
        horizon=10, n_samples=36, noise_cov=4.0, temperature=0.05, step_size=0.55, gamma=0.9, n_target_iters=1
    ),
}

# For env ids the paper does not cover; noise_cov None means a std of a quarter of each action's range.
GENERIC_PLANNER_DEFAULTS: dict[str, Any] = dict(
    horizon=10, n_samples=32, noise_cov=None, temperature=0.1, step_size=0.5, gamma=0.99, n_target_iters=3
)


def planner_defaults(env_id: str | None) -> dict[str, Any]:
    """The paper's planner settings for ``env_id``, or generic ones (``noise_cov`` None: see :func:`default_noise_cov`)."""
    return dict(PAPER_PLANNER_DEFAULTS.get(env_id or "", GENERIC_PLANNER_DEFAULTS))


def default_noise_cov(action_space: spaces.Box) -> np.ndarray:
    """Sigma's diagonal for an unknown env: a noise std of a quarter of each action's range."""
    return ((action_space.high - action_space.low).astype(np.float64) / 4) ** 2
