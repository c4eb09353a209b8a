from __future__ import annotations

import copy
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.envs.registration import EnvSpec, load_env_creator
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_mpq.defaults import default_noise_cov
from sb3_mpq.planner import MPPIPlanner, PlanResult, TerminalCost, check_real


class PlannerState(NamedTuple):
    """What a planning policy carries from one step to the next, as RecurrentPPO's ``RNNStates``: each env's
    warm-started control means (n_envs, H, A), the plan the next step starts from."""

    means: np.ndarray


# The algorithm's arguments that say how its policy plans (all but the model's calibrated ranges and the seed)
PLANNING_ARGUMENTS = (
    "model_env", "model_env_kwargs", "horizon", "n_samples", "noise_cov", "temperature", "step_size", "gamma",
    "n_iters", "noise_smoothing", "planner_kwargs",
)  # fmt: skip


def unused_schedule(progress_remaining: float) -> float:
    """The learning rate of a policy loaded on its own (it plans; training goes through its algorithm)."""
    return 0.0


class QNetwork(nn.Module):
    """Soft Q-function in cost units: Q(features, scaled action) -> (batch, 1).

    The features are divided by ``feature_scale`` and the network's output is multiplied by ``q_scale``, so that
    a tanh network sees inputs and produces outputs of order one.
    """

    def __init__(
        self,
        feature_dim: int,
        action_dim: int,
        net_arch: list[int],
        activation_fn: type[nn.Module],
        feature_scale: th.Tensor | None = None,
        q_scale: float = 1.0,
        zero_init_output: bool = False,
    ):
        super().__init__()
        self.net = nn.Sequential(*create_mlp(feature_dim + action_dim, 1, net_arch, activation_fn))
        if zero_init_output:  # Q = 0 until the first gradient step: no random terminal value in the first plans
            nn.init.zeros_(self.net[-1].weight)
            nn.init.zeros_(self.net[-1].bias)
        self.register_buffer("feature_scale", th.ones(feature_dim) if feature_scale is None else feature_scale.float())
        self.q_scale = q_scale

    def forward(self, features: th.Tensor, scaled_actions: th.Tensor) -> th.Tensor:
        return self.q_scale * self.net(th.cat([features / self.feature_scale, scaled_actions], dim=-1))


def feature_scale_of(space: spaces.Box) -> th.Tensor:
    """Per-feature bound max(|low|, |high|) where it is finite and positive, else 1."""
    bound = np.maximum(np.abs(space.low), np.abs(space.high)).astype(np.float64)
    return th.as_tensor(np.where(np.isfinite(bound) & (bound > 0), bound, 1.0), dtype=th.float32)


class PlanningPolicy(BasePolicy):
    """A policy that acts by planning: infinite-horizon MPPI (:class:`~sb3_mpq.planner.MPPIPlanner`) from each env's
    ``observation["state"]``, with the policy's terminal cost (none here: plain MPPI; :class:`MPQPolicy`'s learned
    Q). The policy builds its model env and planner from ``planning``, picklable settings that its algorithm puts in
    ``policy_kwargs``, as sb3-contrib's policies build their critics, so ``MPQPolicy.load(path)`` plans on its own.

    As RecurrentPPO's policies, :meth:`predict` returns each env's warm start as ``state`` (a :class:`PlannerState`),
    takes it back, and restarts env i from the cold mean where ``episode_start[i]``; without ``state`` every env starts
    cold (``evaluate_policy`` and rl-zoo3's ``enjoy`` pass it back). MPPI is stochastic through its samples:
    ``deterministic`` changes nothing.

    :param observation_space: Dict space with ``"observation"`` and ``"state"`` entries
    :param action_space: Box action space
    :param lr_schedule: learning rate schedule (unused: nothing to learn)
    :param planning: the planner's settings: ``model_env`` (a registered id or an ``EnvSpec``), ``model_env_kwargs``,
        ``horizon``, ``n_samples``, ``noise_cov`` (None: a sixteenth of each action's range), ``temperature``,
        ``step_size``, ``gamma``, ``n_iters`` (iterations per step), ``noise_smoothing``, ``planner_kwargs``,
        ``parameter_ranges`` (a calibrated model's, or None) and ``seed``; None: no planner (only a network)
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        planning: dict[str, Any] | None = None,
        **kwargs: Any,
    ):
        super().__init__(observation_space, action_space, normalize_images=False, **kwargs)
        self.planning = None if planning is None else dict(planning)
        self.planner: MPPIPlanner | None = None
        self.model_env: gym.Env | None = None
        self.n_iters = 1
        if self.planning is not None:
            self._build_planner(self.planning)

    def _build_planner(self, planning: dict[str, Any]) -> None:
        """The model env and the planner on its batched model, checked against this policy's spaces."""
        model_env = planning["model_env"]
        try:
            spec = model_env if isinstance(model_env, EnvSpec) else gym.spec(model_env)
        except gym.error.Error as error:
            raise ValueError(
                f"Unknown model env id {model_env!r} ({error}). Register it first, e.g. `import mpq_envs` "
                "for the MPQ/... envs, or pass model_env='<registered env id>'."
            ) from error
        name = spec.id
        entry_point = spec.entry_point if callable(spec.entry_point) else load_env_creator(spec.entry_point)
        stock = isinstance(entry_point, type) and issubclass(entry_point, MujocoEnv)
        no_model = TypeError(
            f"The model env {name!r} has no batched model: its unwrapped env must define "
            "make_model(seed) returning a model with rollout(states, actions) -> (costs, features, terminated)."
            + (
                f" {name!r} is a Gymnasium MuJoCo env: plan on its MPQ wrapper, model_env='MPQ/GymMujoco-v0', "
                f"model_env_kwargs={{'env_id': {name!r}, 'dynamics': 'biased', 'uncertain': {{...}}}} (or "
                f"'dynamics': 'true' without uncertain), or make the real env as gym.make('MPQ/GymMujoco-v0', "
                f"env_id={name!r}, uncertain=...), whose id the model then takes"
                if stock
                else ""
            )
        )
        if isinstance(entry_point, type) and not hasattr(entry_point, "make_model"):
            raise no_model  # before making it: such an env would fail on the model's kwargs (dynamics=...) instead
        self.model_env = gym.make(spec, disable_env_checker=True, **planning["model_env_kwargs"])
        try:  # on the env or on a wrapper of it (mpq_envs.gym_mujoco.MujocoStateObservation)
            make_model = self.model_env.get_wrapper_attr("make_model")
        except AttributeError:
            raise no_model from None
        model = make_model()
        if not isinstance(model.action_space, spaces.Box) or (
            model.action_space.shape != self.action_space.shape
            or not np.allclose(model.action_space.low, self.action_space.low)
            or not np.allclose(model.action_space.high, self.action_space.high)
        ):
            raise ValueError(
                f"The model env {name!r} acts in {model.action_space}, the real env in {self.action_space}. "
                "Planned actions are executed on the real env, so both must have the same action space."
            )
        for key, dim in (("state", model.state_dim), ("observation", model.feature_dim)):
            if self.observation_space[key].shape != (dim,):
                raise ValueError(
                    f"The model env {name!r} expects {key} of size {dim}, the real env's "
                    f"observation['{key}'] has shape {self.observation_space[key].shape}. Use a model of the same task."
                )
        if planning.get("parameter_ranges") is not None:  # a calibrated model plans on the distribution it found
            model.set_parameter_ranges(planning["parameter_ranges"])
        noise_cov = default_noise_cov(self.action_space) if planning["noise_cov"] is None else planning["noise_cov"]
        self.planner = MPPIPlanner(
            model,
            planning["horizon"],
            planning["n_samples"],
            noise_cov,
            planning["temperature"],
            planning["step_size"],
            planning["gamma"],
            noise_smoothing=planning["noise_smoothing"],
            **planning["planner_kwargs"],
        )
        self.n_iters = int(planning["n_iters"])
        self.seed_planner(planning.get("seed"))

    def seed_planner(self, seed: int | None) -> np.random.SeedSequence:
        """Seed the planner's noise and its model's parameter draws from ``seed``; returns a third child seed, for
        the algorithm's own draws (calibration's windows)."""
        planner_seed, model_seed, rest = np.random.SeedSequence(seed).spawn(3)
        planner = self._attached_planner()
        planner.seed(planner_seed)
        planner.model.seed(model_seed)
        return rest

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return dict(
            observation_space=self.observation_space,
            action_space=self.action_space,
            lr_schedule=unused_schedule,
            planning=self.planning,
        )

    def terminal_cost(self, use_target: bool = False) -> TerminalCost | None:
        """The planner's cost-to-go at s_{H-1}: none for plain MPPI."""
        return None

    def states_of(self, observation: dict[str, np.ndarray] | Any) -> np.ndarray:
        """``observation["state"]`` as (n_envs, state_dim) float64, checked."""
        if not isinstance(observation, dict) or "state" not in observation:
            raise ValueError(
                f"{type(self).__name__}.predict needs the Dict observation with a 'state' entry that the env returns, "
                f"got {type(observation).__name__}"
            )
        planner = self._attached_planner()
        state_dim = planner.model.state_dim
        states = np.asarray(observation["state"])
        if states.dtype.kind not in "fiu":
            raise TypeError(f"observation['state'] must be numbers, got dtype {states.dtype}")
        if states.ndim not in (1, 2) or states.shape[-1] != state_dim:
            raise ValueError(
                f"observation['state'] must have shape ({state_dim},) for one env or (n_envs, {state_dim}), got "
                f"{states.shape}. Pass the observation the env (or VecEnv) returned, unchanged."
            )
        return states.astype(np.float64).reshape(-1, state_dim)

    def _attached_planner(self) -> MPPIPlanner:
        if self.planner is None:
            raise RuntimeError(
                f"This {type(self).__name__} has no planner: it was made without planning settings (planning=None). "
                "Make it through its algorithm (MPQ(...)), or load one saved with them (MPQPolicy.load)."
            )
        return self.planner

    def plan(
        self,
        states: np.ndarray,
        state: PlannerState | None,
        episode_start: np.ndarray | None = None,
        keep_samples: bool = False,
    ) -> tuple[np.ndarray, PlannerState, PlanResult]:
        """First actions (n_envs, A) from ``n_iters`` iterations warm-started at ``state`` (None, or another number
        of envs: cold), the state for the next step, and the planner's result (with its last iteration's samples
        where ``keep_samples``: MPQ keeps them for its replayed targets)."""
        planner = self._attached_planner()
        mean = planner.initial_mean(len(states)) if state is None or len(state.means) != len(states) else state.means
        if episode_start is not None:
            mean = np.where(np.asarray(episode_start, dtype=bool).reshape(-1, 1, 1), 0.0, mean)
        result = planner.plan(states, mean, self.terminal_cost(), self.n_iters, keep_samples=keep_samples)
        planner.count_nonfinite(result.n_nonfinite.sum(), "rollout")
        return result.mean[:, 0].astype(self.action_space.dtype), PlannerState(planner.shift(result.mean)), result

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, PlannerState]:
        """Plan from ``observation["state"]`` and return the first action of each env's updated mean, and the
        means as ``state`` (``evaluate_policy`` and rl-zoo3 pass it back; None: every env starts cold)."""
        states = self.states_of(observation)
        if not np.all(np.isfinite(states)):  # the planner would return its warm start, as if it had planned
            bad = sorted({int(i) for i in np.argwhere(~np.isfinite(states))[:, 1]})
            raise ValueError(
                f"observation['state'] has inf or NaN entries (at {bad}): the planner cannot reset its model to it. "
                "Pass the state the env returned; a real system whose sensors fail needs a fallback of its own."
            )
        single = np.asarray(observation["state"]).ndim == 1  # type: ignore[index]
        warm = None if state is None else PlannerState(self._warm_start(state, len(states)))
        if episode_start is not None:
            episode_start = np.asarray(episode_start)
            if episode_start.size != len(states):
                raise ValueError(f"episode_start must have one flag per env ({len(states)}), got shape {episode_start.shape}")
        actions, next_state, _ = self.plan(states, warm, episode_start)
        return (actions[0] if single else actions), next_state

    def _warm_start(self, state: Any, n_envs: int) -> np.ndarray:
        """The warm-started means of a ``state`` given back to :meth:`predict`, checked."""
        planner = self._attached_planner()
        shape = (n_envs, planner.horizon, planner.action_dim)
        if not isinstance(state, (tuple, list)) or len(state) != 1:
            raise TypeError(
                f"state must be the one-element tuple that predict returned, (means of shape {shape},), or None, "
                f"got {type(state).__name__}"
            )
        mean = np.asarray(state[0])
        if mean.shape != shape or mean.dtype.kind != "f":
            raise ValueError(
                f"state[0] must be predict's warm-start means of shape {shape} (n_envs, horizon, action_dim), got "
                f"{mean.dtype} of shape {mean.shape}. Pass back the state predict returned for the same envs, or None."
            )
        if not np.all(np.isfinite(mean)):  # np.clip passes NaN through: it would be the action
            raise ValueError("state[0], the warm-start means, has inf or NaN values: pass back the state predict returned")
        return mean

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        assert isinstance(observation, dict)
        actions, _ = self.predict({key: value.cpu().numpy() for key, value in observation.items()})
        return th.as_tensor(actions, device=self.device).reshape(-1, *self.action_space.shape)

    def forward(self, obs: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(obs, deterministic)


class MPQPolicy(PlanningPolicy):
    """MPQ's policy: plans as :class:`PlanningPolicy` with its soft Q-network as the terminal cost, and holds that
    network (and, for SoftQ, its target network) and its optimizer.

    The Q input is the ``"observation"`` entry of the Dict observation and the action scaled to [-1, 1].

    :param observation_space: Dict space with ``"observation"`` and ``"state"`` entries
    :param action_space: Box action space
    :param lr_schedule: learning rate schedule
    :param net_arch: hidden layer sizes (the paper: two layers of 100)
    :param activation_fn: activation (the paper: tanh)
    :param use_target_network: keep a Polyak-averaged copy of the Q-network for the targets (SoftQ)
    :param normalize_features: divide each feature by its observation-space bound where that is finite (for the
        pendulum, theta_dot by 8), so the tanh units do not saturate
    :param q_scale: the network outputs Q / q_scale. Q is a discounted sum of costs, about 1 / (1 - gamma) = 10
        per-step costs at the paper's gamma = 0.9: the default 10 keeps the outputs of order one per unit cost
    :param zero_init_output: start the output layer at zero, so that Q = 0 until the first gradient step: the
        untrained agent plans on the model's costs alone instead of adding a random terminal value
    :param optimizer_class: optimizer (the paper: Adam)
    :param optimizer_kwargs: extra optimizer arguments
    :param planning: the planner's settings (:class:`PlanningPolicy`)
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.Tanh,
        use_target_network: bool = False,
        normalize_features: bool = True,
        q_scale: float = 10.0,
        zero_init_output: bool = False,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        planning: dict[str, Any] | None = None,
    ):
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            planning,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
        )
        self.net_arch = [100, 100] if net_arch is None else list(net_arch)
        self.activation_fn = activation_fn
        self.use_target_network = use_target_network
        if not 0 < check_real(q_scale, "q_scale", "the Q-network's output scale") < np.inf:
            raise ValueError(f"q_scale must be finite and > 0, got {q_scale}")
        self.normalize_features = normalize_features
        self.q_scale = float(q_scale)
        self.zero_init_output = zero_init_output
        feature_space = observation_space["observation"]
        self.q_net = QNetwork(
            int(feature_space.shape[0]),
            int(action_space.shape[0]),
            self.net_arch,
            activation_fn,
            feature_scale_of(feature_space) if normalize_features else None,
            self.q_scale,
            zero_init_output,
        )
        self.q_net_target = copy.deepcopy(self.q_net).requires_grad_(False) if use_target_network else None
        self.optimizer = self.optimizer_class(self.q_net.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            use_target_network=self.use_target_network,
            normalize_features=self.normalize_features,
            q_scale=self.q_scale,
            zero_init_output=self.zero_init_output,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
        )
        return data

    def terminal_cost(self, use_target: bool = False) -> TerminalCost:
        """Q(s_{H-1}, a_{H-1}) for the planner, from the Q-network (or its target copy)."""
        q_net = self.q_net_target if use_target and self.q_net_target is not None else self.q_net

        def q_values(features: np.ndarray, actions: np.ndarray) -> np.ndarray:
            with th.no_grad():
                features_th = th.as_tensor(features, dtype=th.float32, device=self.device)
                actions_th = th.as_tensor(self.scale_action(actions), dtype=th.float32, device=self.device)
                return q_net(features_th, actions_th).squeeze(-1).cpu().numpy().astype(np.float64)

        return q_values


MlpPolicy = MPQPolicy
