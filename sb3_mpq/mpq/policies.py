from __future__ import annotations

import copy
import warnings
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_mpq.planner import MPPIPlanner, PlanResult, TerminalCost, check_real


def count_nonfinite(counts: dict[str, int], n_nonfinite: int, where: str) -> None:
    """Add ``n_nonfinite`` planner samples whose cost or Q-value was inf / NaN (they got zero weight) to
    ``counts[where]`` ("rollout": acting, "train": targets), warning at the first of all."""
    n_nonfinite = int(n_nonfinite)
    if n_nonfinite:
        if sum(counts.values()) == 0:
            warnings.warn(
                f"{n_nonfinite} planner samples had an inf or NaN cost or Q-value ({where}); they get zero weight. "
                f"Counted in {where}/n_nonfinite_samples. Check the model env and the Q-network if this persists.",
                RuntimeWarning,
                stacklevel=3,
            )
        counts[where] += n_nonfinite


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
    Q). The algorithm builds the planner on its model env and attaches it (:meth:`attach_planner`), at creation and
    on load.

    As sb3-contrib's recurrent policies, the policy owns each env's state, here the warm-started control means
    (n_envs, H, A): :meth:`predict` returns them as ``state``, takes them back, and restarts env i from the cold mean
    where ``episode_start[i]``. Called without ``state``, it keeps them itself between calls. MPPI is stochastic
    through its samples: ``deterministic`` changes nothing.

    :param observation_space: Dict space with ``"observation"`` and ``"state"`` entries
    :param action_space: Box action space
    :param lr_schedule: learning rate schedule (unused: nothing to learn)
    """

    def __init__(self, observation_space: spaces.Dict, action_space: spaces.Box, lr_schedule: Schedule, **kwargs: Any):
        super().__init__(observation_space, action_space, normalize_images=False, **kwargs)
        self.planner: MPPIPlanner | None = None
        self.n_iters = 1
        self.nonfinite_counts = {"rollout": 0, "train": 0}
        self._means: np.ndarray | None = None  # predict()'s own warm starts, for calls without state

    def attach_planner(self, planner: MPPIPlanner, n_iters: int, nonfinite_counts: dict[str, int]) -> None:
        """Plan with ``planner`` and ``n_iters`` iterations per call, counting faulty samples in ``nonfinite_counts``
        (the algorithm's, saved with it)."""
        self.planner, self.n_iters, self.nonfinite_counts = planner, int(n_iters), nonfinite_counts
        self._means = None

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
                f"This {type(self).__name__} has no planner: the algorithm attaches it (MPQ(...) or MPQ.load(...)); "
                "a policy loaded on its own has only its network."
            )
        return self.planner

    def plan(
        self,
        states: np.ndarray,
        mean: np.ndarray | None,
        episode_start: np.ndarray | None = None,
        keep_samples: bool = False,
    ) -> tuple[np.ndarray, np.ndarray, PlanResult]:
        """First actions (n_envs, A) from ``n_iters`` iterations warm-started at ``mean`` (None, or another number
        of envs: cold), the means shifted for the next step, and the planner's result (with its last iteration's
        samples where ``keep_samples``: MPQ keeps them for its replayed targets)."""
        planner = self._attached_planner()
        if mean is None or mean.shape[0] != len(states):
            mean = planner.initial_mean(len(states))
        if episode_start is not None:
            mean = np.where(np.asarray(episode_start, dtype=bool).reshape(-1, 1, 1), 0.0, mean)
        result = planner.plan(states, mean, self.terminal_cost(), self.n_iters, keep_samples=keep_samples)
        count_nonfinite(self.nonfinite_counts, result.n_nonfinite.sum(), "rollout")
        return result.mean[:, 0].astype(self.action_space.dtype), planner.shift(result.mean), result

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Plan from ``observation["state"]`` and return the first action of each env's updated mean, and the
        means as ``state`` (``evaluate_policy`` and rl-zoo3 pass it back)."""
        states = self.states_of(observation)
        if not np.all(np.isfinite(states)):  # the planner would return its warm start, as if it had planned
            bad = sorted({int(i) for i in np.argwhere(~np.isfinite(states))[:, 1]})
            raise ValueError(
                f"observation['state'] has inf or NaN entries (at {bad}): the planner cannot reset its model to it. "
                "Pass the state the env returned; a real system whose sensors fail needs a fallback of its own."
            )
        single = np.asarray(observation["state"]).ndim == 1  # type: ignore[index]
        mean = self._means if state is None else self._warm_start(state, len(states))
        if episode_start is not None:
            episode_start = np.asarray(episode_start)
            if episode_start.size != len(states):
                raise ValueError(f"episode_start must have one flag per env ({len(states)}), got shape {episode_start.shape}")
        actions, next_mean, _ = self.plan(states, mean, episode_start)
        if state is None:
            self._means = next_mean
        return (actions[0] if single else actions), (next_mean,)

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
    ):
        super().__init__(
            observation_space, action_space, lr_schedule, optimizer_class=optimizer_class, optimizer_kwargs=optimizer_kwargs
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
