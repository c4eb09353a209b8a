"""A replay buffer that keeps, with each transition, the planner's samples from its next state.

When the agent acts at s', its planner has already rolled out N sequences from s'. MPQ's replayed Q targets
(``q_targets="replay"``) recompute the free energy of those samples with the current Q-function at update time: one
forward pass over N terminal states per target and no physics. Warm-started targets (``q_targets="warm"``) start
one MPPI iteration at s' from the mean planned there. Both need what this buffer keeps per transition:

- each sample's discounted cost before the terminal value, and its control-cost term (float64, 2 x N);
- its terminal Q-features and last action (float32, N x (F + A));
- whether its episode ended before s_{H-1} (bool, N);
- the mean planned at s' (float32, H x A), and whether the row has samples at all (bool).

That is ``N * (17 + 4 * (F + A)) + 4 * H * A + 1`` bytes per transition
(:meth:`PlannedReplayBuffer.plan_bytes_per_transition`), 2.4 KB on Hopper-v5 at the generic settings. The arrays
grow with the transitions held (doubling, up to ``buffer_size``), so SB3's default capacity of 1,000,000
preallocates nothing.

A row gets its samples when its transition is stored: MPQ plans the next action from its s' at once (and plans
from a truncated episode's last s', which is never acted from). Rows written before a ``learn()`` restarted the env
have none; their targets are planned as the paper does (:class:`~sb3_mpq.MPQ`); a terminated transition needs none
(its target is the cost).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.type_aliases import DictReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from sb3_mpq.planner import Samples

# The per-row arrays of the plan store: (name, shape after (rows, n_envs), dtype), with N, F, A and H filled in.
_PLAN_FIELDS = (
    ("path_costs", ("N",), np.float64),
    ("control_costs", ("N",), np.float64),
    ("features", ("N", "F"), np.float32),
    ("last_actions", ("N", "A"), np.float32),
    ("terminated", ("N",), np.bool_),
    ("means", ("H", "A"), np.float32),
    ("has_plan", (), np.bool_),
)
_FIRST_ROWS = 1024


class PlannedReplayBufferSamples(NamedTuple):
    """SB3's ``DictReplayBufferSamples`` and, for each sampled transition, the planner's samples at its s'."""

    observations: dict[str, th.Tensor]
    actions: th.Tensor
    next_observations: dict[str, th.Tensor]
    dones: th.Tensor
    rewards: th.Tensor
    discounts: th.Tensor | None  # SB3's n-step discounts (None here)
    has_plan: np.ndarray  # (K,) bool: the row has samples
    plans: Samples  # (K, N, ...) the samples (junk where not has_plan)
    means: np.ndarray  # (K, H, A) float64: the mean planned at s' when the agent acted there


class EpisodeReplayBuffer(DictReplayBuffer):
    """SB3's ``DictReplayBuffer`` that also hands out runs of consecutive real transitions of one episode: what model
    calibration fits its parameter ranges to (:meth:`windows`)."""

    def windows(
        self, k_steps: int, n_windows: int, rng: np.random.Generator, newest: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``n_windows`` runs of ``k_steps`` consecutive transitions of one episode, drawn from the whole buffer, or
        with ``newest`` from the episodes that have just ended: their start states (W, state_dim), the scaled
        actions (W, k, A) and the states reached (W, k, state_dim); None while there are none."""
        size = self.buffer_size if self.full else self.pos
        if size < k_steps:
            return None
        order = (np.arange(size) + (self.pos if self.full else 0)) % self.buffer_size  # oldest first
        ends = np.concatenate([np.zeros((1, self.n_envs)), np.cumsum(self.dones[order] > 0, axis=0)])
        # A window may end with its episode, not run across one: no episode end among its first k - 1 steps.
        valid = np.argwhere(ends[k_steps - 1 : size] - ends[: size - k_steps + 1] == 0)  # (start, env) pairs
        if newest:  # starts in an episode that ended at the newest row: as many ends before them as before that row
            just_ended = self.dones[order[size - 1]] > 0
            envs = valid[:, 1]
            valid = valid[just_ended[envs] & (ends[valid[:, 0], envs] == ends[size - 1, envs])]
        if len(valid) == 0:
            return None
        chosen = valid[rng.choice(len(valid), size=n_windows)]
        steps = order[chosen[:, :1] + np.arange(k_steps)]  # (W, k) buffer rows
        envs = chosen[:, 1:]
        return (
            self.observations["state"][steps[:, 0], envs[:, 0]],
            self.actions[steps, envs],
            self.next_observations["state"][steps, envs],
        )


class PlannedReplayBuffer(EpisodeReplayBuffer):
    """SB3's ``DictReplayBuffer`` with the planner's samples at each transition's next state (module docstring).

    :param buffer_size: capacity in transitions (per env)
    :param observation_space: Dict space with ``"observation"`` (the Q-features) and ``"state"``
    :param action_space: Box action space
    :param device: torch device of the sampled tensors
    :param n_envs: envs of the VecEnv
    :param optimize_memory_usage: as in SB3
    :param handle_timeout_termination: as in SB3: a truncation is not a termination
    :param n_samples: N, the planner's samples per state
    :param horizon: H, the planner's horizon
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Dict,
        action_space: spaces.Box,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        n_samples: int = 1,
        horizon: int = 1,
    ):
        super().__init__(
            buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage, handle_timeout_termination
        )
        self.n_samples, self.horizon = int(n_samples), int(horizon)
        feature_dim = int(observation_space["observation"].shape[0])
        sizes = {"N": self.n_samples, "F": feature_dim, "A": self.action_dim, "H": self.horizon}
        self._plan_shapes = {name: tuple(sizes[d] for d in dims) for name, dims, _ in _PLAN_FIELDS}
        self.plan_arrays: dict[str, np.ndarray] = {
            name: np.zeros((0, n_envs, *self._plan_shapes[name]), dtype=dtype) for name, _, dtype in _PLAN_FIELDS
        }

    def plan_bytes_per_transition(self) -> int:
        """What the plan store adds per transition (and env), in bytes."""
        return sum(int(np.prod(self._plan_shapes[name])) * np.dtype(dtype).itemsize for name, _, dtype in _PLAN_FIELDS)

    def _grow_to(self, rows: int) -> None:
        held = len(self.plan_arrays["has_plan"])
        if rows <= held:
            return
        capacity = min(self.buffer_size, max(rows, 2 * held, _FIRST_ROWS))
        for name, array in self.plan_arrays.items():
            grown = np.zeros((capacity, *array.shape[1:]), dtype=array.dtype)
            grown[:held] = array
            self.plan_arrays[name] = grown

    def add(self, obs, next_obs, action, reward, done, infos: list[dict[str, Any]]) -> None:
        self._grow_to(self.pos + 1)
        self.plan_arrays["has_plan"][self.pos] = False  # a new transition: the samples at its s' come later
        super().add(obs, next_obs, action, reward, done, infos)

    def add_plans(self, envs: np.ndarray, samples: Samples, means: np.ndarray) -> None:
        """Keep the samples and means planned at the next states of the transitions just added for ``envs``: row i of
        ``samples`` and ``means`` (E, ...) belongs to env envs[i]."""
        arrays, rows = self.plan_arrays, (self.pos - 1) % self.buffer_size
        for name in Samples._fields:
            arrays[name][rows, envs] = getattr(samples, name)
        arrays["means"][rows, envs] = means
        arrays["has_plan"][rows, envs] = True

    def _get_samples(self, batch_inds: np.ndarray, env: VecNormalize | None = None) -> PlannedReplayBufferSamples:
        # SB3 draws the env of each row inside _get_samples: drawn here first from the same state of numpy's global
        # generator, so that SB3 draws the same ones and the random stream is DictReplayBuffer's.
        state = np.random.get_state()
        env_indices = np.random.randint(0, high=self.n_envs, size=(len(batch_inds),))
        np.random.set_state(state)
        data: DictReplayBufferSamples = super()._get_samples(batch_inds, env)
        rows = {name: array[batch_inds, env_indices] for name, array in self.plan_arrays.items()}
        plans = Samples(
            *(rows[name].astype(np.float64) if rows[name].dtype == np.float32 else rows[name] for name in Samples._fields)
        )
        return PlannedReplayBufferSamples(
            **data._asdict(), has_plan=rows["has_plan"], plans=plans, means=rows["means"].astype(np.float64)
        )
