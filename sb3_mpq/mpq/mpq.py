from __future__ import annotations

import dataclasses
import inspect
import io
import pathlib
import time
import warnings
from collections.abc import Iterable
from typing import Any, ClassVar, TypeVar

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec
from stable_baselines3.common.base_class import maybe_make_env
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.common.vec_env import VecEnv, VecNormalize
from torch.nn import functional as F

from sb3_mpq.buffers import EpisodeReplayBuffer, PlannedReplayBuffer
from sb3_mpq.calibration import ModelCalibration, Windows, check_calibratable
from sb3_mpq.defaults import task_settings
from sb3_mpq.mpq.policies import PLANNING_ARGUMENTS, MlpPolicy, MPQPolicy, PlannerState, PlanningPolicy
from sb3_mpq.planner import PLANNER_OPTIONS, MPPIPlanner, check_count, check_flag
from sb3_mpq.saving import ctrl_c_after_writing, save_replay_buffer

SelfMPQ = TypeVar("SelfMPQ", bound="MPQ")

# How a Q target's free energy F(s') is estimated (the ``q_targets`` argument).
Q_TARGETS = {
    "replan": "n_target_iters MPPI iterations cold-started at s' (the paper's)",
    "warm": "one MPPI iteration at s' warm-started from the mean planned there when acting",
    "replay": "the samples planned at s' when acting, their free energy recomputed with the current Q (no physics)",
}


def find_env_spec(env: GymEnv | str | None) -> EnvSpec | None:
    """The registered spec behind ``env`` (an id, a Gymnasium env or a VecEnv), or None."""
    if env is None:
        return None
    if isinstance(env, str):
        return gym.spec(env)
    if isinstance(env, VecEnv):
        return env.get_attr("spec", indices=[0])[0]
    return env.spec


def _check_arguments(arguments: dict[str, Any]) -> None:
    """The constructor's arguments that SB3 and the planner do not check, each refused with its name and what is valid
    (the planner's own, such as ``horizon`` and ``temperature``, are checked when it is built, still in the constructor)."""
    for name in ("model_env_kwargs", "planner_kwargs", "replay_buffer_kwargs", "policy_kwargs", "calibration_kwargs"):
        if arguments[name] is not None and not isinstance(arguments[name], dict):
            raise TypeError(f"{name} must be a dict of keyword arguments or None, got {arguments[name]!r}")
    if arguments["model_env"] is not None and not isinstance(arguments["model_env"], str):
        raise TypeError(f"model_env must be a registered env id (a str) or None, got {arguments['model_env']!r}")
    counts = {
        "horizon": "actions per planned sequence; 1 is soft Q-learning",
        "n_samples": "sampled sequences per state",
        "n_iters": "MPPI iterations per env step",
        "n_target_iters": "MPPI iterations per Q target",
        "batch_size": "transitions per minibatch",
        "n_epochs": "passes over each update's minibatches",
        "buffer_size": "replay buffer capacity",
    }
    for name, meaning in counts.items():
        if arguments[name] is not None:
            check_count(arguments[name], name, meaning)
    train_freq = arguments["train_freq"]
    if train_freq is not None:
        pair = tuple(train_freq) if isinstance(train_freq, (tuple, list)) else (train_freq, "step")
        if len(pair) != 2 or pair[1] not in ("step", "episode"):
            raise ValueError(f"train_freq must be a count of steps or (count, 'step' | 'episode'), got {train_freq!r}")
        check_count(pair[0], "train_freq", "update the model every so many steps or episodes")
    if arguments["action_noise"] is not None and not isinstance(arguments["action_noise"], ActionNoise):
        raise TypeError(
            f"action_noise must be an SB3 ActionNoise (e.g. NormalActionNoise(mean, sigma)) or None, got "
            f"{arguments['action_noise']!r}"
        )
    check_flag(arguments["use_target_network"], "use_target_network", "targets from a Polyak-averaged Q-network")
    check_flag(arguments["calibrate_model"], "calibrate_model", "refit the model's parameter ranges every episode")
    if arguments["seed"] is not None and (
        isinstance(arguments["seed"], bool) or not isinstance(arguments["seed"], (int, np.integer))
    ):
        raise TypeError(f"seed must be an integer or None, got {arguments['seed']!r}")
    if arguments["q_targets"] is not None and arguments["q_targets"] not in Q_TARGETS:
        choices = "; ".join(f"{name!r}: {meaning}" for name, meaning in Q_TARGETS.items())
        raise ValueError(f"q_targets must be one of {list(Q_TARGETS)} ({choices}), got {arguments['q_targets']!r}")
    if arguments["learning_starts"] is not None:
        check_count(arguments["learning_starts"], "learning_starts", "env steps before the first gradient step", minimum=0)
    if arguments["gradient_steps"] not in (None, -1):
        meaning = "gradient steps after each rollout; or -1: as many as the env steps collected"
        check_count(arguments["gradient_steps"], "gradient_steps", meaning, minimum=0)
    if not (isinstance(arguments["tau"], (int, float)) and 0 <= arguments["tau"] <= 1):
        raise ValueError(f"tau (the target network's Polyak coefficient) must be in [0, 1], got {arguments['tau']!r}")
    learning_rate = arguments["learning_rate"]
    if not (callable(learning_rate) or (isinstance(learning_rate, (int, float)) and 0 < learning_rate < np.inf)):
        raise ValueError(f"learning_rate must be a finite number > 0 or a schedule (a callable), got {learning_rate!r}")


def _check_action_bounds(action_space: spaces.Space | None, name: str) -> None:
    if isinstance(action_space, spaces.Box) and not (
        np.all(np.isfinite(action_space.low)) and np.all(np.isfinite(action_space.high))
    ):
        raise ValueError(
            f"{name} clips planned actions to the action bounds, which must be finite: low={action_space.low}, "
            f"high={action_space.high}. Give the env's action space the actuator limits."
        )


class MPQ(OffPolicyAlgorithm):
    """
    Model Predictive Q-Learning (MPQ): infinite-horizon MPPI on a biased model, with a soft Q-function learned
    from real transitions as its terminal cost.

    Paper: Bhardwaj, Handa, Fox, Boots, "Information Theoretic Model Predictive Q-Learning", L4DC 2020,
    https://arxiv.org/abs/2001.02153

    Actions come from :class:`~sb3_mpq.planner.MPPIPlanner` rolling out a separate model env (the biased
    simulator); the Q targets are free energies ``y = c + gamma * (1 - done) * F(s')`` from ``n_target_iters``
    cold-started MPPI iterations at ``s'``. The env must return Dict observations with ``"observation"`` (the
    Q-function input) and ``"state"`` (what the model is reset to). Costs are minus the env's rewards.
    Settings left as None are those the model env's task declares (its env class's ``mpq_settings``: for the paper's
    tasks their Table 3, horizons and Algorithm 1's schedule of M minibatches of K after every episode), or generic
    constants with SB3's per-step schedule for an env that declares none (see :mod:`sb3_mpq.defaults`).

    :param policy: the policy that plans and holds the Q-network (``"MlpPolicy"``: :class:`~sb3_mpq.mpq.policies.MPQPolicy`)
    :param env: the real system: an env, a VecEnv or a registered id
    :param model_env: id of the env whose batched model the planner rolls out (None: the real env's id)
    :param model_env_kwargs: keyword arguments of the model env, on top of ``{"dynamics": "biased"}``
    :param horizon: H, actions per planned sequence; 1 is soft Q-learning with sampled actions
    :param n_samples: N, sampled sequences per state and iteration
    :param noise_cov: diagonal of the sampling covariance Sigma (a scalar or one value per action), action units
    :param temperature: lambda, the temperature of the exponential weights and the free energy
    :param step_size: alpha, the step of the mean update
    :param gamma: discount factor, used by the planner and the Q targets
    :param noise_smoothing: AR(1) coefficient beta in [0, 1) of the sampling noise along the horizon; 0 is the
        paper's white noise (see :class:`~sb3_mpq.planner.MPPIPlanner`)
    :param planner_kwargs: the planner's options beyond Table 3, the paper's authors' MPPI details
        (``clip_samples``, ``noise_filter``, ``discount_control_cost``, ``fresh_free_energy``: see
        :class:`~sb3_mpq.planner.MPPIPlanner`), added to the task's own (BallInCupSparse: ``clip_samples=False``);
        None: the task's, the paper's equations for the others
    :param n_iters: MPPI iterations per env step (warm-started; None: the task's, 1 for the paper's tasks)
    :param n_target_iters: MPPI iterations per Q target planned cold from ``s'`` (``q_targets="replan"``, and the rows
        without samples under the other schemes)
    :param q_targets: how the free energy F(s') of a target is estimated: ``"replan"``, the paper's, runs
        ``n_target_iters`` cold-started MPPI iterations at s' (a full planner run per target); ``"warm"`` runs one
        iteration at s' warm-started from the mean planned there when the agent acted; ``"replay"`` recomputes the
        free energy of the samples planned at s' when acting with the current Q, no physics (their control costs make
        it an importance-sampled estimate of the same free energy). The last two keep the acting plans with each
        transition (:class:`~sb3_mpq.buffers.PlannedReplayBuffer`, its bytes per transition in docs/mpq.md); None: the
        task's
    :param learning_rate: Adam learning rate of the Q-network, constant or a schedule of the remaining progress
    :param buffer_size: replay buffer size
    :param learning_starts: env steps to collect before the first gradient step (actions are planned from the start;
        None: the task's, one episode for the MuJoCo tasks, else 100)
    :param batch_size: minibatch size K of each gradient step (None: 64 for the MuJoCo tasks, else
        128)
    :param tau: Polyak coefficient of the target network (only with ``use_target_network``)
    :param train_freq: update the model every ``train_freq`` steps, or a tuple such as ``(1, "episode")`` (None:
        ``(1, "episode")`` for the MuJoCo tasks, else 1)
    :param gradient_steps: gradient steps (minibatches M) per update, -1: as many as env steps collected (None: 20
        for the MuJoCo tasks, else 1)
    :param n_epochs: passes over each update's minibatches; the first computes their targets (each an MPPI run on
        the model, at the Q-function of the moment: the paper's one pass), the others fit them again at no planning
        cost
    :param use_target_network: compute targets with a Polyak-averaged Q-network; MPQ does not (the paper), SoftQ does
    :param action_noise: optional extra exploration noise on the planned (scaled) actions
    :param replay_buffer_class: replay buffer class (None: :class:`~sb3_mpq.buffers.PlannedReplayBuffer` where the
        targets replay acting plans, else :class:`~sb3_mpq.buffers.EpisodeReplayBuffer` to calibrate with, else
        ``DictReplayBuffer``)
    :param replay_buffer_kwargs: keyword arguments of the replay buffer
    :param policy_kwargs: keyword arguments of the policy (``net_arch``, ``activation_fn``, ...)
    :param calibrate_model: after every real episode, refit the planner model's biased parameter ranges to k-step
        predictions of the real transitions in the replay buffer (:class:`~sb3_mpq.calibration.ModelCalibration`;
        logged as ``calibration/<parameter>_mean``, ``_std``, ``calibration/prediction_error`` and, on the episode
        just ended before the refit, ``calibration/heldout_error`` against the prior's ``prior_heldout_error``; saved
        with the model). Needs a model that draws biased parameters and predicts at given ones (the pendulum's, the MuJoCo
        tasks', the stock envs with a vectorized reward)
    :param calibration_kwargs: keyword arguments of :class:`~sb3_mpq.calibration.ModelCalibration` (population,
        k_steps, breadth_floor, ...)
    :param stats_window_size: episodes averaged in the rollout logs
    :param tensorboard_log: tensorboard log folder (None: no logging)
    :param verbose: 0 no output, 1 info, 2 debug
    :param seed: seed of the Q-network, the planner's noise and the model's parameter draws
    :param device: torch device of the Q-network
    :param _init_setup_model: build the networks and the planner at creation
    """

    # Both names map to the same policy: the Q-network reads observation["observation"] only.
    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpPolicy": MlpPolicy, "MultiInputPolicy": MlpPolicy}
    policy: PlanningPolicy

    def __init__(
        self,
        policy: str | type[MPQPolicy],
        env: GymEnv | str,
        model_env: str | None = None,
        model_env_kwargs: dict[str, Any] | None = None,
        horizon: int | None = None,
        n_samples: int | None = None,
        noise_cov: float | list[float] | None = None,
        temperature: float | None = None,
        step_size: float | None = None,
        gamma: float | None = None,
        n_iters: int | None = None,
        n_target_iters: int | None = None,
        q_targets: str | None = None,
        noise_smoothing: float = 0.0,
        planner_kwargs: dict[str, Any] | None = None,
        learning_rate: float | Schedule = 1e-3,
        buffer_size: int = 1_000_000,
        learning_starts: int | None = None,
        batch_size: int | None = None,
        tau: float = 0.005,
        train_freq: int | tuple[int, str] | None = None,
        gradient_steps: int | None = None,
        n_epochs: int = 1,
        use_target_network: bool = False,
        action_noise: ActionNoise | None = None,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        calibrate_model: bool = False,
        calibration_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        _check_arguments(locals())
        real_spec = find_env_spec(env)
        if model_env is None and real_spec is None and _init_setup_model:
            raise ValueError(
                "MPQ plans on a model env built from an env id, and this env has no registered spec. "
                "Pass model_env='<registered env id>' (and model_env_kwargs) explicitly."
            )
        defaults = task_settings(model_env if model_env is not None else real_spec)  # what the model's task declares
        env = maybe_make_env(env, verbose)  # SB3 would make it too; made here to check the bounds before SB3 asserts
        _check_action_bounds(getattr(env, "action_space", None), type(self).__name__)
        q_targets = defaults["q_targets"] if q_targets is None else q_targets
        horizon = defaults["horizon"] if horizon is None else horizon
        n_samples = defaults["n_samples"] if n_samples is None else n_samples
        if calibrate_model and q_targets == "replan":  # calibration draws runs of real transitions from the buffer
            if replay_buffer_class is None:
                replay_buffer_class = EpisodeReplayBuffer
            elif not issubclass(replay_buffer_class, EpisodeReplayBuffer):
                raise ValueError(
                    "calibrate_model fits the model to runs of consecutive real transitions, which an EpisodeReplayBuffer "
                    f"(sb3_mpq.buffers) hands out; got replay_buffer_class={replay_buffer_class.__name__}. Subclass "
                    "EpisodeReplayBuffer."
                )
        if q_targets != "replan":  # the targets read the acting plans that the buffer keeps
            if replay_buffer_class is None:
                replay_buffer_class = PlannedReplayBuffer
            elif not issubclass(replay_buffer_class, PlannedReplayBuffer):
                raise ValueError(
                    f"q_targets={q_targets!r} reads the plans made when acting, which only a PlannedReplayBuffer "
                    f"(sb3_mpq.buffers) keeps; got replay_buffer_class={replay_buffer_class.__name__}. Subclass "
                    "PlannedReplayBuffer, or use q_targets='replan'."
                )
            replay_buffer_kwargs = {**(replay_buffer_kwargs or {}), "n_samples": n_samples, "horizon": horizon}
        super().__init__(
            # A class, not the alias: SB3 rejects the name "MlpPolicy" with Dict observations.
            self._get_policy_from_name(policy) if isinstance(policy, str) else policy,
            env,
            learning_rate,
            buffer_size=buffer_size,
            learning_starts=defaults["learning_starts"] if learning_starts is None else learning_starts,
            batch_size=defaults["batch_size"] if batch_size is None else batch_size,
            tau=tau,
            gamma=defaults["gamma"] if gamma is None else gamma,
            train_freq=defaults["train_freq"] if train_freq is None else train_freq,
            gradient_steps=defaults["gradient_steps"] if gradient_steps is None else gradient_steps,
            action_noise=action_noise,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            support_multi_env=True,
            sde_support=False,
        )
        self.model_env = model_env or (real_spec.id if real_spec else None)
        # The biased model unless dynamics is given: {"model_substeps": 5} alone must not plan on the true one
        self.model_env_kwargs = {"dynamics": "biased", **(model_env_kwargs or {})}
        # Rebuilding the model env on load needs no registry when the spec came from the real env; the real env's
        # own wrappers (Monitor, ...) are not part of the model.
        self.model_env_spec = (
            dataclasses.replace(real_spec, additional_wrappers=()) if model_env is None and real_spec is not None else None
        )
        self.horizon = horizon
        self.n_samples = n_samples
        self.q_targets = q_targets
        self.noise_cov = defaults["noise_cov"] if noise_cov is None else noise_cov
        self.temperature = defaults["temperature"] if temperature is None else temperature
        self.step_size = defaults["step_size"] if step_size is None else step_size
        self.n_iters = defaults["n_iters"] if n_iters is None else n_iters
        self.noise_smoothing = noise_smoothing
        # The task's declared options (BallInCupSparse: unclipped samples), then the caller's on top.
        self.planner_kwargs = {**defaults["planner_kwargs"], **(planner_kwargs or {})}
        unknown = set(self.planner_kwargs) - set(PLANNER_OPTIONS)
        if unknown:
            raise ValueError(f"Unknown planner_kwargs {sorted(unknown)}; the planner's options are {list(PLANNER_OPTIONS)}")
        self.n_target_iters = defaults["n_target_iters"] if n_target_iters is None else n_target_iters
        self.n_epochs = n_epochs
        if issubclass(self.policy_class, MPQPolicy):  # a planning-only policy (MPPI's) has no network to copy
            self.policy_kwargs["use_target_network"] = use_target_network
        self.planner: MPPIPlanner | None = None  # the policy's, once built
        self._rollout_state: PlannerState | None = None  # the training rollouts' warm start, apart from predict()'s
        self._planner_counts: dict[str, int] = {}  # filled by save(): the planner's fault counts a loaded model keeps
        self.n_dropped_targets = 0
        self.algorithm_name = type(self).__name__  # saved: load() refuses a file of another of these algorithms
        self._generator_states: dict[str, dict] = {}  # filled by save(): the streams a loaded model continues
        self.n_nonfinite_steps = 0  # real env steps that returned an inf or NaN observation or reward
        self.n_real_env_warnings = 0  # real env steps whose MuJoCo simulation diverged (and was reset)
        # The actions (n_envs, A) planned at the last transitions' next states when they were stored, taken next
        self._planned_actions: np.ndarray | None = None
        self._timers = StepTimers()
        self.calibration = ModelCalibration(**(calibration_kwargs or {})) if calibrate_model else None
        self.calibrated_ranges: dict[str, tuple[float, float]] | None = None  # the model's ranges after the last refit

        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        self._check_spaces()
        self.policy_kwargs["planning"] = self.planning_settings()
        super()._setup_model()
        self.planner = self.policy.planner
        self._check_time_step(self.planner.model)
        if self.calibration is not None:
            check_calibratable(self.planner.model)
        self._seed_planner(self.seed)

    def planning_settings(self) -> dict[str, Any]:
        """The picklable settings the policy builds its model env and planner from (:class:`PlanningPolicy`)."""
        settings = {name: getattr(self, name) for name in PLANNING_ARGUMENTS}
        if self.model_env_spec is not None:  # the real env's own spec: no registry needed on load
            settings["model_env"] = self.model_env_spec
        return {**settings, "parameter_ranges": self.calibrated_ranges, "seed": self.seed}

    @property
    def n_nonfinite_samples(self) -> dict[str, int]:
        """Planner samples whose cost or Q value was inf / NaN (given zero weight), acting ("rollout") and in the
        Q targets ("train"); counted by the planner."""
        assert self.planner is not None
        return self.planner.n_nonfinite_samples

    def _check_spaces(self) -> None:
        name = type(self).__name__
        if not isinstance(self.action_space, spaces.Box):
            raise TypeError(
                f"{name} plans continuous actions: the action space must be a gymnasium.spaces.Box, got {self.action_space}. "
                "For discrete actions use a discrete algorithm such as DQN."
            )
        space = self.observation_space
        if not isinstance(space, spaces.Dict) or "state" not in space.spaces or "observation" not in space.spaces:
            raise ValueError(
                f"{name} needs Dict observations with an 'observation' entry (the Q-function input) and a 'state' "
                f"entry (the simulator state the planner resets its model to), got {space}. "
                "Use an env of mpq_envs or add a 'state' entry to your env's observations."
            )
        for key in ("observation", "state"):
            if not isinstance(space[key], spaces.Box) or len(space[key].shape) != 1:
                raise ValueError(f"observation['{key}'] must be a 1-D Box, got {space[key]}")
        if not np.issubdtype(space["state"].dtype, np.floating):
            raise ValueError(f"observation['state'] must have a float dtype, got {space['state'].dtype}")
        if space["state"].dtype != np.float64:
            warnings.warn(
                f"observation['state'] is {space['state'].dtype}: the planner resets its model to rounded states and its "
                "rollouts drift from the real system's. Return the state as float64.",
                stacklevel=3,
            )
        self._check_vec_normalize(self._vec_normalize_env)

    def _check_vec_normalize(self, vec_normalize: VecNormalize | None) -> None:
        if vec_normalize is None or not (vec_normalize.norm_obs or vec_normalize.norm_reward):
            return
        keys = vec_normalize.norm_obs_keys if vec_normalize.norm_obs else []
        if "state" in keys:
            raise ValueError(
                "VecNormalize normalizes observation['state']: the planner would reset its model to normalized states. "
                "MPQ needs raw states, features and rewards (its planner adds the model's raw costs to the Q-values): "
                "remove VecNormalize, or create it with norm_obs=False, norm_reward=False."
            )
        raise ValueError(
            f"VecNormalize normalizes {'the observations ' + str(keys) if keys else ''}"
            f"{' and ' if keys and vec_normalize.norm_reward else ''}{'the rewards' if vec_normalize.norm_reward else ''}: "
            "MPQ's planner feeds the model's raw features and costs to the same Q-function, so the Q-function must "
            "learn from raw ones too. Remove VecNormalize, or create it with norm_obs=False, norm_reward=False."
        )

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        super().set_env(env, force_reset)
        self._check_vec_normalize(self._vec_normalize_env)

    def _check_time_step(self, model) -> None:
        """Refuse a model whose env step lasts another time than the real env's (a ``control_step`` given to one)."""
        model_dt = getattr(model, "dt", None)
        if model_dt is None or self.env is None:
            return
        try:
            real_dt = self.env.get_attr("dt", indices=[0])[0]
        except AttributeError:
            return
        if not np.isclose(real_dt, model_dt):
            raise ValueError(
                f"The model env {self.model_env!r} steps {model_dt} s per action, the real env {real_dt} s: its plans would "
                "be for another time scale. Give the model env the same control step, e.g. "
                f"model_env_kwargs={{..., 'control_step': {real_dt}}}."
            )

    def _seed_planner(self, seed: int | None) -> None:
        calibration_seed = self.policy.seed_planner(seed)
        if self.calibration is not None:
            self.calibration.rng = np.random.default_rng(calibration_seed)

    def set_random_seed(self, seed: int | None = None) -> None:
        super().set_random_seed(seed)
        if self.planner is not None:
            self._seed_planner(seed)

    def _excluded_save_params(self) -> list[str]:
        # Kept: the rollouts' warm start and the actions planned ahead, which a resumed run continues from
        return [*super()._excluded_save_params(), "planner", "n_nonfinite_samples"]

    def _generators(self) -> dict[str, Any]:
        """The generators a run draws from besides the process's own: the planner's noise, the model's parameter
        draws and calibration's windows (those a user's model has as ``rng``)."""
        assert self.planner is not None
        generators = {"planner": self.planner, "model": self.planner.model, "calibration": self.calibration}
        return {
            name: owner for name, owner in generators.items() if isinstance(getattr(owner, "rng", None), np.random.Generator)
        }

    def save(
        self,
        path: str | pathlib.Path | io.BufferedIOBase,
        exclude: Iterable[str] | None = None,
        include: Iterable[str] | None = None,
    ) -> None:
        # Their states go into the file, so a loaded model continues their streams instead of replaying them
        self._generator_states = {name: owner.rng.bit_generator.state for name, owner in self._generators().items()}
        self._planner_counts = dict(self.n_nonfinite_samples)
        with ctrl_c_after_writing():
            super().save(path, exclude, include)

    def save_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase) -> None:
        """Save the replay buffer as a pickle file, only the rows written so far (:mod:`sb3_mpq.saving`).

        :param path: the file (created with its folders if a path) or a writable binary stream
        """
        save_replay_buffer(self, path)

    @classmethod
    def load(
        cls: type[SelfMPQ],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        **kwargs: Any,
    ) -> SelfMPQ:
        """SB3's load, with the overrides in ``kwargs`` checked as the constructor checks its arguments, and a file
        of another of this project's algorithms refused (a SoftQ file loaded as MPQ would lose its target network)."""
        defaults = {name: parameter.default for name, parameter in inspect.signature(MPQ.__init__).parameters.items()}
        _check_arguments({**defaults, **kwargs})
        model = super().load(path, env, device, custom_objects, print_system_info, force_reset, **kwargs)
        if model.q_targets != "replan" and not issubclass(model.replay_buffer_class, PlannedReplayBuffer):
            model.q_targets = "replan"  # a file from before q_targets: the paper's targets it was trained with
        saved_as = model.__dict__.get("algorithm_name")
        if saved_as is not None and saved_as != cls.__name__:
            raise TypeError(f"{path} was saved by {saved_as}: load it with {saved_as}.load, not {cls.__name__}.load")
        for name, owner in model._generators().items():  # trained_agents/'s files keep none: re-seeded from seed
            if name in model._generator_states:
                owner.rng.bit_generator.state = model._generator_states[name]
        model.planner.n_nonfinite_samples.update(model._planner_counts)
        return model

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        # The Adam moments are saved too: a resumed run continues the same optimization.
        return ["policy", "policy.optimizer"], []

    def _sample_action(
        self, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        # The planner explores from the first step (Algorithm 1): no random warm-up actions. Rollouts keep their own
        # warm start, so predict() calls in callbacks (EvalCallback) do not disturb it.
        action, self._planned_actions = self._planned_actions, None
        if action is None:  # no transition awaits its plan: the first step, or after every env's episode ended
            started = time.perf_counter()
            action, self._rollout_state, _ = self.policy.plan(self.policy.states_of(self._last_obs), self._rollout_state)
            self._timers.add("acting", time.perf_counter() - started)
        self.logger.record("rollout/n_nonfinite_samples", self.planner.n_nonfinite_samples["rollout"])
        self.logger.record("rollout/n_model_warnings", self.planner.n_model_warnings)  # acting and training
        buffer_action = self.policy.scale_action(action)
        if action_noise is not None:
            buffer_action = np.clip(buffer_action + action_noise(), -1, 1)
            action = self.policy.unscale_action(buffer_action)
        return action, buffer_action

    def _store_transition(self, replay_buffer, buffer_action, new_obs, reward, dones, infos) -> None:
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        self._count_nonfinite_steps(replay_buffer)
        self._count_real_divergences(infos)
        dones = np.asarray(dones, dtype=bool)
        keeps_plans = isinstance(replay_buffer, PlannedReplayBuffer)
        if keeps_plans:
            self._plan_truncated(replay_buffer, dones, infos)
        if self._rollout_state is not None:
            self._rollout_state.means[dones] = 0.0  # a new episode starts from the cold mean
        if self.calibration is not None and np.any(dones):  # after each real episode, before its gradient steps
            started = time.perf_counter()
            self._calibrate()
            self._timers.add("update", time.perf_counter() - started)
        if keeps_plans and not dones.all():
            self._plan_next_actions(replay_buffer, dones)

    def _count_nonfinite_steps(self, buffer: DictReplayBuffer) -> None:
        """Count the real env steps just stored whose observation or reward has an inf or NaN entry, warning at the
        first with what it was. train() leaves out every transition that has one, as its s' or as its s."""
        row = (buffer.pos - 1) % buffer.buffer_size
        parts = {f"observation[{key!r}]": array[row] for key, array in buffer.next_observations.items()}
        parts["reward"] = buffer.rewards[row][:, None]
        bad = {name: ~np.isfinite(value.reshape(buffer.n_envs, -1)).all(axis=1) for name, value in parts.items()}
        faulty = np.logical_or.reduce(list(bad.values()))
        if not faulty.any():
            return
        if self.n_nonfinite_steps == 0:
            env = int(np.argmax(faulty))
            what = " and ".join(name for name, flags in bad.items() if flags[env])
            warnings.warn(
                f"The real env's step {self.num_timesteps} (env {env}) returned inf or NaN in its {what}: the "
                "transitions with it are kept in the replay buffer but never trained on. Further such steps are counted "
                "in train/n_nonfinite_steps. Check the real system's sensors and rewards if this persists.",
                RuntimeWarning,
                stacklevel=2,
            )
        self.n_nonfinite_steps += int(faulty.sum())

    def _count_real_divergences(self, infos: list[dict]) -> None:
        """Count the real env steps whose MuJoCo simulation diverged (MuJoCo reset its state: ``info["mujoco_diverged"]``
        of the MuJoCo envs), warning at the first: the transition is real, but not what the real system would do."""
        diverged = sum(bool(info.get("mujoco_diverged", False)) for info in infos)
        if diverged and self.n_real_env_warnings == 0:
            warnings.warn(
                f"The real env's MuJoCo simulation diverged at step {self.num_timesteps}, and MuJoCo reset its state: "
                "counted in rollout/n_real_env_warnings. Check the real env's time step, actuator limits and model.",
                RuntimeWarning,
                stacklevel=2,
            )
        self.n_real_env_warnings += diverged
        self.logger.record("rollout/n_real_env_warnings", self.n_real_env_warnings)

    def _plan_next_actions(self, buffer: PlannedReplayBuffer, dones: np.ndarray) -> None:
        """Plan the next real step's actions now, from the states just reached, and keep each running episode's
        samples with the transition that reached its state: its replayed target needs them, and the gradient steps
        that this step may trigger come before the next action. So the newest transition has its samples when it
        is trained on, and no target is planned for it; the price is that the next action is planned with the Q
        before those gradient steps (one gradient step older under the per-step schedule)."""
        started = time.perf_counter()
        action, self._rollout_state, result = self.policy.plan(
            self.policy.states_of(self._last_obs), self._rollout_state, keep_samples=True
        )
        envs = np.flatnonzero(~dones)  # an ended episode's s' is not acted from: the next state is a reset
        assert result.samples is not None
        buffer.add_plans(envs, result.samples.take(envs), result.mean[envs])
        self._planned_actions = action
        self._timers.add("acting", time.perf_counter() - started)

    def _plan_truncated(self, buffer: PlannedReplayBuffer, dones: np.ndarray, infos: list[dict]) -> None:
        """Plan from the last state of each episode cut by its time limit, as the agent would have acted there, and
        keep the plan with its transition: the agent never acts from that s', and its target still needs F(s')."""
        envs = [i for i in np.flatnonzero(dones) if infos[i].get("TimeLimit.truncated", False)]
        if not envs or self._rollout_state is None:
            return
        started = time.perf_counter()
        states = self.policy.states_of({"state": np.stack([infos[i]["terminal_observation"]["state"] for i in envs])})
        _, _, result = self.policy.plan(states, PlannerState(self._rollout_state.means[envs]), keep_samples=True)
        assert result.samples is not None
        buffer.add_plans(np.array(envs), result.samples, result.mean)
        self._timers.add("acting", time.perf_counter() - started)

    def _calibrate(self) -> None:
        """Refit the planner model's parameter ranges to windows of the replay buffer and log them."""
        assert self.calibration is not None and self.planner is not None
        windows = self._calibration_windows()
        if windows is None:
            return
        stats = self.calibration.update(self.planner.model, windows, heldout=self._calibration_windows(newest=True))
        self.calibrated_ranges = self.planner.model.parameter_ranges()
        for name, value in stats.items():
            self.logger.record(f"calibration/{name}", value)

    def _calibration_windows(self, newest: bool = False) -> Windows | None:
        """Windows of real transitions from the replay buffer (:meth:`EpisodeReplayBuffer.windows`), in env units."""
        assert self.calibration is not None and isinstance(self.replay_buffer, EpisodeReplayBuffer)
        drawn = self.replay_buffer.windows(self.calibration.k_steps, self.calibration.n_windows, self.calibration.rng, newest)
        if drawn is None:
            return None
        states, actions, next_states = drawn
        unscaled = self.policy.unscale_action(actions.reshape(-1, actions.shape[-1])).reshape(actions.shape)
        return Windows(states=states, actions=unscaled, next_states=next_states)

    def _setup_learn(self, total_timesteps: int, callback=None, reset_num_timesteps: bool = True, *args, **kwargs):
        if reset_num_timesteps or self._last_obs is None:  # SB3 resets the env: the next plan is from a fresh start
            self._rollout_state = None
            self._planned_actions = None
        self._timers = StepTimers()
        return super()._setup_learn(total_timesteps, callback, reset_num_timesteps, *args, **kwargs)

    def _on_step(self) -> None:
        super()._on_step()
        self._timers.steps += self.n_envs
        for name in self._timers.seconds:
            self.logger.record(f"time/{name}_ms_per_step", self._timers.ms_per_step(name))

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        assert self.planner is not None and self.replay_buffer is not None
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        target_cost = self.policy.terminal_cost(use_target=True)
        q_losses, free_energies, q_means, target_means, grad_norms = [], [], [], [], []
        fitted: list[tuple[th.Tensor, th.Tensor, th.Tensor, th.Tensor]] = []  # observations, actions, targets, valid

        def fit(observations: th.Tensor, actions: th.Tensor, target: th.Tensor, valid: th.Tensor) -> None:
            # Only the valid rows go through the network: a NaN input times its zero gradient is still NaN in the
            # weights' gradient.
            rows = valid[:, 0]
            q_values = self.policy.q_net(observations[rows], actions[rows])
            loss = F.mse_loss(q_values, target[rows])
            self.policy.optimizer.zero_grad()
            loss.backward()
            # The norm before the step (inf: no clipping), logged to tell a diverging fit from a moving target.
            grad_norms.append(float(th.nn.utils.clip_grad_norm_(self.policy.q_net.parameters(), float("inf"))))
            self.policy.optimizer.step()
            self._n_updates += 1  # gradient steps taken: a minibatch whose every target was dropped takes none
            if self.policy.q_net_target is not None:
                polyak_update(self.policy.q_net.parameters(), self.policy.q_net_target.parameters(), self.tau)
            q_losses.append(loss.item())
            q_means.append(float(q_values.detach().mean()))

        started = time.perf_counter()
        for _ in range(gradient_steps):
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            free_energy, invalid = self._target_free_energies(data, target_cost)
            free_energy_th = th.as_tensor(free_energy, dtype=th.float32, device=self.device).unsqueeze(1)
            target = -data.rewards + (1 - data.dones) * self.gamma * free_energy_th  # (K, 1), cost units
            # A target is dropped when all samples at s' failed (its free energy is the stand-in) or it overflowed; a
            # transition with a non-finite observation or reward is never trained on (counted when it was stored).
            finite = finite_rows(data.observations, data.next_observations, data.rewards)
            valid = th.isfinite(target) & ~th.as_tensor(invalid, device=self.device).unsqueeze(1)
            self.n_dropped_targets += int((~valid & finite).sum())
            valid &= finite
            if not valid.any():
                continue
            fitted.append((data.observations["observation"].float(), data.actions.float(), target, valid))
            fit(*fitted[-1])
            target_means.append(float(target[valid].mean()))
            needed = ~invalid & (data.dones.cpu().numpy()[:, 0] == 0)  # a terminated row's F is not computed
            if needed.any():
                free_energies.append(float(free_energy[needed].mean()))
        for _ in range(self.n_epochs - 1):  # the same minibatches and targets again, in the same order
            for batch in fitted:
                fit(*batch)
        self._timers.add("update", time.perf_counter() - started)
        self.logger.record("time/update_ms_per_step", self._timers.ms_per_step("update"))  # with this update in it
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if q_losses:
            self.logger.record("train/q_loss", np.mean(q_losses))
            self.logger.record("train/free_energy", np.mean(free_energies) if free_energies else np.nan)
            self.logger.record("train/q_value", np.mean(q_means))
            self.logger.record("train/q_target", np.mean(target_means))
            self.logger.record("train/grad_norm", np.mean(grad_norms))
        self.logger.record("train/n_nonfinite_samples", self.n_nonfinite_samples["train"])
        self.logger.record("train/n_dropped_targets", self.n_dropped_targets)
        self.logger.record("train/n_nonfinite_steps", self.n_nonfinite_steps)

    def _target_free_energies(self, data, target_cost) -> tuple[np.ndarray, np.ndarray]:
        """F(s') of a minibatch's next states by the ``q_targets`` scheme, and which are invalid (K,) each. Under
        "warm" and "replay", a row without acting samples is planned as under "replan", and a terminated one, whose
        target is its cost alone, not at all."""
        assert self.planner is not None
        next_states = data.next_observations["state"].cpu().numpy()  # (K, state_dim)
        if self.q_targets == "replan":  # all K next states in one batched planner call: K * N rollouts per iteration
            result = self.planner.plan(next_states, None, target_cost, self.n_target_iters, for_value=True)
            self.planner.count_nonfinite(result.n_nonfinite.sum(), "train")
            return result.free_energy, result.invalid_free_energy
        free_energy, invalid = np.zeros(len(next_states)), np.zeros(len(next_states), dtype=bool)
        needed = data.dones.cpu().numpy()[:, 0] == 0
        replayed, planned = needed & data.has_plan, needed & ~data.has_plan
        if replayed.any():
            plans = data.plans.take(replayed)
            if self.q_targets == "replay":
                soft = self.planner.softmin_of(plans, target_cost)
                free_energy[replayed], invalid[replayed] = soft.free_energy, soft.invalid
                self.planner.count_nonfinite(soft.nonfinite.sum(), "train")
            else:
                result = self.planner.plan(next_states[replayed], data.means[replayed], target_cost, 1, for_value=True)
                free_energy[replayed], invalid[replayed] = result.free_energy, result.invalid_free_energy
                self.planner.count_nonfinite(result.n_nonfinite.sum(), "train")
        if planned.any():
            result = self.planner.plan(next_states[planned], None, target_cost, self.n_target_iters, for_value=True)
            free_energy[planned], invalid[planned] = result.free_energy, result.invalid_free_energy
            self.planner.count_nonfinite(result.n_nonfinite.sum(), "train")
        return free_energy, invalid

    def close(self) -> None:
        """Stop the planner's model (its rollout threads) and close the model env (planning again restarts them)."""
        if self.planner is not None and hasattr(self.planner.model, "close"):
            self.planner.model.close()
        if self.policy.model_env is not None:
            self.policy.model_env.close()

    def learn(
        self: SelfMPQ,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfMPQ:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name or type(self).__name__,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )


def finite_rows(observations: dict[str, th.Tensor], next_observations: dict[str, th.Tensor], rewards: th.Tensor) -> th.Tensor:
    """(K, 1) bool: the minibatch rows whose observations, next observations and reward are all finite."""
    parts = [*observations.values(), *next_observations.values(), rewards]
    return th.stack([th.isfinite(part.reshape(len(rewards), -1)).all(dim=1) for part in parts]).all(dim=0).unsqueeze(1)


class StepTimers:
    """Wall-clock seconds spent acting (planning each real step) and updating (Q targets, gradient steps,
    calibration) since ``learn()`` started, and the real steps taken: logged as ``time/acting_ms_per_step`` and
    ``time/update_ms_per_step``."""

    def __init__(self) -> None:
        self.seconds = {"acting": 0.0, "update": 0.0}
        self.steps = 0

    def add(self, name: str, seconds: float) -> None:
        self.seconds[name] += seconds

    def ms_per_step(self, name: str) -> float:
        return 1000.0 * self.seconds[name] / max(self.steps, 1)
