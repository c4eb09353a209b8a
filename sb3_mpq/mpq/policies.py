from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn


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


class MPQPolicy(BasePolicy):
    """Holds MPQ's soft Q-network (and, for SoftQ, its target network). Actions come from the planner in
    :meth:`sb3_mpq.MPQ.predict`, not from this policy.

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
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            normalize_images=False,
        )
        self.net_arch = [100, 100] if net_arch is None else list(net_arch)
        self.activation_fn = activation_fn
        self.use_target_network = use_target_network
        if not q_scale > 0:
            raise ValueError(f"q_scale must be > 0, got {q_scale}")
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

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        raise NotImplementedError(
            "MPQPolicy holds the Q-function only: actions come from the planner. Call model.predict(obs) on the "
            "MPQ / SoftQ / MPPI algorithm instead of model.policy.predict(obs)."
        )

    def forward(self, obs: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(obs, deterministic)


MlpPolicy = MPQPolicy
