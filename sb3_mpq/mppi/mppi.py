from __future__ import annotations

from typing import Any, ClassVar

from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv

from sb3_mpq.mpq.mpq import MPQ
from sb3_mpq.mpq.policies import PLANNING_ARGUMENTS, PlanningPolicy


class MPPI(MPQ):
    """
    Plain MPPI (Williams et al., "Information theoretic MPC for model-based reinforcement learning", ICRA 2017), the
    planner-only baseline of the MPQ paper: the same planner as :class:`~sb3_mpq.MPQ` with no terminal value,
    i.e. it minimizes ``sum_{t=0}^{H-1} gamma^t c(s_t, a_t)`` plus the control cost. Nothing is learned: ``learn()``
    runs episodes on the env and logs them (``rollout/ep_rew_mean``), nothing more.

    The paper's baselines: ``MPPI(..., horizon=8)`` on the biased model (the default), and a long horizon with
    true dynamics, ``MPPI(..., horizon=32, model_env_kwargs={"dynamics": "true"})``.

    :param policy: ``"MlpPolicy"``: :class:`~sb3_mpq.mpq.policies.PlanningPolicy`, the planner alone (no network)
    :param env: the real system: an env, a VecEnv or a registered id
    :param model_env: id of the env whose batched model the planner rolls out (None: the real env's id)
    :param model_env_kwargs: keyword arguments of the model env, on top of ``{"dynamics": "biased"}``
    :param horizon: H, actions per planned sequence
    :param n_samples: N, sampled sequences per state and iteration
    :param noise_cov: diagonal of the sampling covariance Sigma, action units
    :param temperature: lambda
    :param step_size: alpha
    :param gamma: discount factor of the planned costs
    :param n_iters: MPPI iterations per env step (warm-started)
    :param noise_smoothing: AR(1) coefficient of the sampling noise along the horizon (0: white, the paper's)
    :param planner_kwargs: the authors' MPPI details (:class:`~sb3_mpq.planner.MPPIPlanner`); None: the paper's
    :param stats_window_size: episodes averaged in the rollout logs
    :param tensorboard_log: tensorboard log folder (None: no logging)
    :param verbose: 0 no output, 1 info, 2 debug
    :param seed: seed of the planner's noise and the model's parameter draws
    :param device: torch device (nothing runs on it: MPPI has no network)
    :param _init_setup_model: build the planner at creation
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpPolicy": PlanningPolicy, "MultiInputPolicy": PlanningPolicy}

    # The arguments MPPI shares with MPQ: how it plans, and SB3's; the training ones (learning_rate, ...) it does not take.
    ARGUMENTS: ClassVar[tuple[str, ...]] = (
        *PLANNING_ARGUMENTS, "stats_window_size", "tensorboard_log", "verbose", "seed", "device", "_init_setup_model"
    )  # fmt: skip

    def __init__(self, policy: str | type[PlanningPolicy], env: GymEnv | str, n_iters: int = 1, **kwargs: Any):
        unknown = sorted(set(kwargs) - set(self.ARGUMENTS))
        if unknown:
            raise TypeError(f"MPPI learns nothing: it takes no {unknown}; its arguments are {list(self.ARGUMENTS)}")
        super().__init__(
            policy,
            env,
            n_iters=n_iters,
            buffer_size=1,  # transitions are never replayed
            learning_starts=0,
            train_freq=1,  # learn(n) then takes exactly n steps (an episode-based schedule would finish the episode)
            gradient_steps=0,
            q_targets="replan",  # no targets: the acting plans need not be kept
            **kwargs,
        )

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy"], []  # no network, no optimizer

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        """Nothing to learn."""
