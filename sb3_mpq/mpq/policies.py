from __future__ import annotations

import copy
from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn


class QNetwork(nn.Module):
    """Soft Q-function in cost units: Q(features, scaled action) -> (batch, 1)."""

    def __init__(self, feature_dim: int, action_dim: int, net_arch: list[int], activation_fn: type[nn.Module]):
        super().__init__()
        self.net = nn.Sequential(*create_mlp(feature_dim + action_dim, 1, net_arch, activation_fn))

    def forward(self, features: th.Tensor, scaled_actions: th.Tensor) -> th.Tensor:
        return self.net(th.cat([features, scaled_actions], dim=-1))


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
        feature_dim = int(observation_space["observation"].shape[0])
        action_dim = int(action_space.shape[0])
        self.q_net = QNetwork(feature_dim, action_dim, self.net_arch, activation_fn)
        self.q_net_target = copy.deepcopy(self.q_net).requires_grad_(False) if use_target_network else None
        self.optimizer = self.optimizer_class(self.q_net.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            use_target_network=self.use_target_network,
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
