"""Infinite-horizon MPPI (Bhardwaj et al., "Information Theoretic Model Predictive Q-Learning", L4DC 2020, Sec. 3.2).

Batched over E start states: every iteration samples N action sequences per state, rolls all E * N of them
through the model in one call and moves each state's mean. Nothing here knows about Stable-Baselines3.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np
from gymnasium import spaces

# terminal_cost(features (B, F), actions (B, A)) -> (B,): the cost-to-go Q(s_{H-1}, a_{H-1}).
TerminalCost = Callable[[np.ndarray, np.ndarray], np.ndarray]

# The free energy of a state whose every sample cost was inf or NaN, or whose free energy overflowed: finite, so no
# NaN travels on (the planner flags such states in PlanResult.invalid_free_energy and MPQ drops their targets).
NONFINITE_COST = 1e30

# MPPIPlanner's options beyond the paper's Table 3: the details of its authors' public MPPI code.
PLANNER_OPTIONS = ("clip_samples", "noise_filter", "discount_control_cost", "fresh_free_energy")


class BatchedModel(Protocol):
    """What the planner needs from a model of the system (the envs' ``make_model()``; duck-typed). A MuJoCo model
    also counts its diverged simulations as ``n_warnings`` (:attr:`MPPIPlanner.n_model_warnings`)."""

    action_space: spaces.Box
    state_dim: int
    feature_dim: int

    def rollout(self, states: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """states (B, state_dim), actions (B, H, A) -> costs (B, H) with costs[:, t] = c(s_t, a_t), the Q-features
        (B, feature_dim) of s_{H-1}, and terminated (B, H): whether env step t ended the episode (the env's own
        ``terminated``; the costs after it are 0). A model whose episodes never end may return (costs, features)."""
        ...

    def seed(self, seed: int | None = None) -> None: ...


@dataclass
class PlanResult:
    mean: np.ndarray  # (E, H, A) the updated control means
    free_energy: np.ndarray  # (E,) from the samples of the last iteration
    n_nonfinite: np.ndarray  # (E,) samples, over all iterations, whose cost was inf or NaN (given zero weight)
    # (E,) bool: every sample of the last iteration was inf or NaN, or the free energy overflowed; it is then the
    # stand-in NONFINITE_COST, junk for a target
    invalid_free_energy: np.ndarray
    # the last iteration's samples, with what their free energy needs besides Q (plan(..., keep_samples=True))
    samples: Samples | None = None


class Samples(NamedTuple):
    """N sampled sequences from each of E states: what their sample costs S_n need besides the terminal Q, so that
    the free energy can be recomputed later with another Q-function and no physics (:meth:`MPPIPlanner.softmin_of`)."""

    path_costs: np.ndarray  # (E, N): sum_{t=0}^{H-2} gamma^t c(s_t, a_t), the costs before the terminal value
    control_costs: np.ndarray  # (E, N): lambda * sum_t 1/2 u_t^T Sigma^-1 (u_t + 2 eps_t), the importance weight
    features: np.ndarray  # (E, N, F): the Q-features of s_{H-1}
    last_actions: np.ndarray  # (E, N, A): a_{H-1}, the terminal Q's action
    terminated: np.ndarray  # (E, N) bool: the episode ended before s_{H-1}, so there is no terminal value

    def take(self, index: np.ndarray) -> Samples:
        """The samples of the states ``index`` selects (an index array or a boolean mask over E)."""
        return Samples(*(field[index] for field in self))


class Softmin(NamedTuple):
    """:func:`softmin`'s result for E states of N samples each."""

    weights: np.ndarray  # (E, N) = softmax(-S / lambda) per row
    free_energy: np.ndarray  # (E,) = -lambda * log(1/N sum_n exp(-S_n / lambda)), NONFINITE_COST where invalid
    nonfinite: np.ndarray  # (E, N): the samples whose cost was inf or NaN
    invalid: np.ndarray  # (E,): no usable free energy (every sample non-finite, or F overflowed)


def softmin(sample_costs: np.ndarray, temperature: float) -> Softmin:
    """MPPI's weights and free energy of sample costs S (E, N) at temperature lambda (:class:`Softmin`).

    A sample with an inf or NaN cost gets zero weight; when every sample of a row has one, the weights are uniform and
    the row is invalid, so F is never NaN and the weights always form a distribution. A row is invalid too where a
    finite best cost minus lambda * log(1/N ...) overflows (a huge best cost and temperature); its F is NONFINITE_COST.

    The exponent is shifted by each row's best cost before dividing by lambda, (S_n - S_min) / lambda >= 0, so that no
    finite cost and no temperature down to the smallest positive float makes inf - inf: a gap that overflows gives
    its sample zero weight, and the best sample always weighs the most.
    """
    nonfinite = ~np.isfinite(sample_costs)
    every_sample = nonfinite.all(axis=1, keepdims=True)  # (E, 1): nothing to prefer, the stand-in for all of them
    costs = np.where(nonfinite, np.where(every_sample, NONFINITE_COST, np.inf), sample_costs)  # (E, N)
    best = costs.min(axis=1, keepdims=True)  # (E, 1), finite
    with np.errstate(over="ignore"):  # a gap / lambda beyond the float range is +inf: a weight of exactly 0
        gaps = (costs - best) / temperature  # (E, N), >= 0, 0 for the best sample
    unnormalized = np.exp(-gaps)  # (E, N) in [0, 1], the best sample is 1
    total = unnormalized.sum(axis=1, keepdims=True)  # (E, 1), in [1, N]
    with np.errstate(over="ignore"):  # a huge best cost and temperature overflow to inf: flagged below
        free_energy = best[:, 0] - temperature * (np.log(total[:, 0]) - np.log(sample_costs.shape[1]))  # (E,)
    invalid = every_sample[:, 0] | ~np.isfinite(free_energy)
    return Softmin(unnormalized / total, np.where(invalid, NONFINITE_COST, free_energy), nonfinite, invalid)


def rollout_of(model: BatchedModel, states: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``model.rollout``'s (costs, features, terminated), with terminated all False for a model that returns only
    (costs, features): one whose episodes never end."""
    out = model.rollout(states, actions)
    if len(out) == 2:
        costs, features = out
        return costs, features, np.zeros(np.shape(costs), dtype=bool)
    costs, features, terminated = out
    return costs, features, np.asarray(terminated, dtype=bool)


def check_real(value: object, name: str, meaning: str) -> float:
    """``value`` as a float if it is a real number (Python's or numpy's; not a bool, not a string), else an error
    naming the argument ``name`` and what it means; its range is checked by the caller."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} ({meaning}) must be a number, got {value!r}")
    return float(value)


def check_flag(value: object, name: str, meaning: str) -> bool:
    """``value`` if it is a bool (Python's or numpy's), else an error naming ``name``: a string such as "no" is not
    taken as True."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} ({meaning}) must be True or False, got {value!r}")
    return bool(value)


def check_count(value: object, name: str, meaning: str, minimum: int = 1) -> int:
    """``value`` as an int if it is an integer (Python's or numpy's, not a bool) >= ``minimum``, else an error naming
    the argument ``name`` and what it means: the one rule for every count of the planner and the algorithms."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum} ({meaning}), got {value!r}")
    return int(value)


class MPPIPlanner:
    """Batched infinite-horizon MPPI with a terminal soft Q-function.

    Sample cost of sequence n from state s, with actions a_t = u_t + eps_t (clipped to the bounds; eps is the noise
    actually applied after clipping):

        S_n = sum_{t=0}^{H-2} gamma^t c(s_t, a_t) + gamma^{H-1} Q(s_{H-1}, a_{H-1})
              + lambda * sum_{t=0}^{H-1} 1/2 u_t^T Sigma^-1 (u_t + 2 eps_t)

    Without a terminal cost the last step costs c(s_{H-1}, a_{H-1}) (plain finite-horizon MPPI, value 0 after H).
    Weights w = softmax(-S / lambda), update u_t <- u_t + alpha * sum_n w_n eps_t^n, and the free energy
    F(s) = -lambda * log(1/N sum_n exp(-S_n / lambda)). With H = 1, F is the soft value of sampled actions.

    :param model: batched model of the (biased) system
    :param horizon: H, the number of actions per sequence (>= 1)
    :param n_samples: N, sequences per start state (>= 1)
    :param noise_cov: diagonal of Sigma, a scalar or one value per action dimension (> 0)
    :param temperature: lambda (> 0)
    :param step_size: alpha, the fraction of the weighted noise added to the mean (> 0)
    :param gamma: discount factor in (0, 1]
    :param noise_smoothing: beta in [0, 1): the noise of each sequence is an AR(1) process along the horizon,
        eps_t = beta eps_{t-1} + sqrt(1 - beta^2) w_t, with the same per-step covariance Sigma. 0 (the default) is
        the paper's white noise; smooth noise explores sparse-cost tasks better
    :param seed: seed of the sampling noise

    Four details of the paper's authors' public MPPI (mohakbhardwaj/mjmpc), each off by default (the paper's
    equations) and measured on BallInCupSparse (results/archive/bic_mppi_options, bic_mpq_options):

    :param clip_samples: True (the default): samples are clipped to the bounds and eps is the noise actually applied.
        False (mjmpc): the rollouts still apply clipped actions (the actuator's limit) but the mean update and the
        control cost use the unclipped noise
    :param noise_filter: mjmpc's ``filter_coeffs`` (b0, b1, b2): eps_t <- b0 eps_t + b1 eps_{t-1} + b2 eps_{t-2} for
        t >= 2, in place, so correlated and not variance-preserving (mjmpc's tuned configs: (0.25, 0.8, 0)); None: off
    :param discount_control_cost: discount the control cost along the horizon by gamma^t, as mjmpc does
    :param fresh_free_energy: the free energy from N fresh samples around the updated mean (one more rollout
        batch), as mjmpc's value estimate, instead of from the last iteration's samples
    """

    def __init__(
        self,
        model: BatchedModel,
        horizon: int,
        n_samples: int,
        noise_cov: float | np.ndarray,
        temperature: float,
        step_size: float,
        gamma: float,
        noise_smoothing: float = 0.0,
        seed: int | None = None,
        clip_samples: bool = True,
        noise_filter: tuple[float, float, float] | None = None,
        discount_control_cost: bool = False,
        fresh_free_energy: bool = False,
    ):
        if noise_filter is not None:
            noise_filter = tuple(float(c) for c in noise_filter)
            if len(noise_filter) != 3 or not all(np.isfinite(noise_filter)):
                raise ValueError(f"noise_filter must be three finite coefficients (b0, b1, b2), got {noise_filter}")
            if noise_smoothing:
                raise ValueError("noise_filter and noise_smoothing both shape the noise in time: give one of them")
        noise_smoothing = check_real(noise_smoothing, "noise_smoothing", "the AR(1) coefficient of the noise")
        temperature = check_real(temperature, "temperature", "lambda")
        step_size = check_real(step_size, "step_size", "alpha")
        gamma = check_real(gamma, "gamma", "the discount factor")
        clip_samples = check_flag(clip_samples, "clip_samples", "samples clipped to the bounds")
        discount_control_cost = check_flag(discount_control_cost, "discount_control_cost", "gamma^t on the control cost")
        fresh_free_energy = check_flag(fresh_free_energy, "fresh_free_energy", "fresh samples for the free energy")
        if not 0 <= noise_smoothing < 1:
            raise ValueError(f"noise_smoothing (the AR(1) coefficient of the noise) must be in [0, 1), got {noise_smoothing}")
        horizon = check_count(horizon, "horizon", "actions per planned sequence; 1 is soft Q-learning")
        n_samples = check_count(n_samples, "n_samples", "sampled sequences per state")
        if not np.isfinite(temperature) or temperature <= 0:
            raise ValueError(f"temperature (lambda) must be > 0, got {temperature}; the paper uses 0.01 to 0.15")
        if not np.isfinite(step_size) or step_size <= 0:
            raise ValueError(f"step_size (alpha) must be > 0, got {step_size}")
        if not 0 < gamma <= 1:
            raise ValueError(f"gamma must be in (0, 1], got {gamma}")
        space = model.action_space
        if not isinstance(space, spaces.Box):
            raise TypeError(f"MPPI needs a continuous (Box) action space, the model has {space}")
        if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
            raise ValueError(
                f"MPPI clips samples to the action bounds, which must be finite: low={space.low}, high={space.high}"
            )
        action_dim = int(np.prod(space.shape))
        cov = np.asarray(noise_cov, dtype=np.float64)
        if cov.ndim > 1 or cov.size not in (1, action_dim):
            raise ValueError(
                f"noise_cov (the diagonal of Sigma) must be a scalar or one value per action dimension ({action_dim}), "
                f"got {noise_cov}"
            )
        cov = np.broadcast_to(cov.reshape(-1), (action_dim,)).copy()
        with np.errstate(divide="ignore", over="ignore"):
            inverse_overflows = not np.all(np.isfinite(1.0 / cov))
        if not np.all(np.isfinite(cov)) or np.any(cov <= 0) or inverse_overflows:
            raise ValueError(
                f"noise_cov (the diagonal of Sigma) must be positive and finite, with a finite inverse, got {noise_cov}"
            )

        self.model = model
        self.horizon = int(horizon)
        self.n_samples = int(n_samples)
        self.temperature = float(temperature)
        self.step_size = float(step_size)
        self.gamma = float(gamma)
        self.action_dim = action_dim
        self.noise_std = np.sqrt(cov)  # (A,)
        self.noise_smoothing = float(noise_smoothing)
        self.inv_cov = 1.0 / cov  # (A,)
        self.low = space.low.astype(np.float64).reshape(-1)
        self.high = space.high.astype(np.float64).reshape(-1)
        self.discounts = self.gamma ** np.arange(self.horizon)  # (H,)
        self.clip_samples = bool(clip_samples)
        self.noise_filter = noise_filter
        self.discount_control_cost = bool(discount_control_cost)
        # Per-step weights of the control cost, folded into Sigma^-1 once: no extra work per call.
        control_weights = self.discounts if self.discount_control_cost else np.ones(self.horizon)  # (H,)
        self.weighted_inv_cov = control_weights[:, None] * self.inv_cov  # (H, A)
        self.fresh_free_energy = bool(fresh_free_energy)
        self.rng = np.random.default_rng(seed)
        # Samples whose cost or terminal value was inf / NaN (given zero weight): acting, and planning Q targets
        self.n_nonfinite_samples = {"rollout": 0, "train": 0}

    def seed(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)

    def count_nonfinite(self, n_nonfinite: int, where: str) -> None:
        """Add ``n_nonfinite`` samples with an inf or NaN cost or Q-value to ``n_nonfinite_samples[where]``
        ("rollout" or "train"), warning at the first of all."""
        n_nonfinite = int(n_nonfinite)
        if n_nonfinite:
            if sum(self.n_nonfinite_samples.values()) == 0:
                warnings.warn(
                    f"{n_nonfinite} planner samples had an inf or NaN cost or Q-value ({where}); they get zero weight. "
                    f"Counted in {where}/n_nonfinite_samples. Check the model env and the Q-network if this persists.",
                    RuntimeWarning,
                    stacklevel=3,
                )
            self.n_nonfinite_samples[where] += n_nonfinite

    @property
    def n_model_warnings(self) -> int:
        """The model's simulations that diverged (a MuJoCo model's ``n_warnings``; 0 for a model without)."""
        return int(getattr(self.model, "n_warnings", 0))

    def initial_mean(self, n_states: int) -> np.ndarray:
        """The cold start: zero mean, the prior's, shape (E, H, A)."""
        return np.zeros((n_states, self.horizon, self.action_dim))

    @staticmethod
    def shift(mean: np.ndarray) -> np.ndarray:
        """Warm start for the next time step: drop the executed action, append the prior's zero."""
        shifted = np.empty_like(mean)
        shifted[:, :-1] = mean[:, 1:]
        shifted[:, -1] = 0.0
        return shifted

    def sample_noise(self, shape: tuple[int, int, int, int]) -> np.ndarray:
        """Zero-mean noise (E, N, H, A) with per-step covariance Sigma, white or AR(1)-smoothed along the horizon."""
        noise = self.rng.standard_normal(shape)
        beta = self.noise_smoothing
        if beta > 0:
            innovation_scale = np.sqrt(1 - beta**2)
            for t in range(1, shape[2]):  # H steps: a short loop over time, vectorized over samples
                noise[:, :, t] = beta * noise[:, :, t - 1] + innovation_scale * noise[:, :, t]
        if self.noise_filter is not None:
            b0, b1, b2 = self.noise_filter
            for t in range(2, shape[2]):
                noise[:, :, t] = b0 * noise[:, :, t] + b1 * noise[:, :, t - 1] + b2 * noise[:, :, t - 2]
        return noise * self.noise_std

    def draw_samples(self, flat_states: np.ndarray, mean: np.ndarray) -> tuple[Samples, np.ndarray, np.ndarray]:
        """Sample N sequences around ``mean`` (E, H, A) from ``flat_states`` (E * N, state_dim), each start state
        repeated N times, and roll them out: (their :class:`Samples`, each one's last-step cost c(s_{H-1}, a_{H-1})
        (E, N), the applied noise eps (E, N, H, A))."""
        n_states, horizon, action_dim = mean.shape
        noise = self.sample_noise((n_states, self.n_samples, horizon, action_dim))
        actions = np.clip(mean[:, None] + noise, self.low, self.high)  # (E, N, H, A): what the actuators apply
        eps = actions - mean[:, None] if self.clip_samples else noise  # (E, N, H, A)
        flat_actions = actions.reshape(n_states * self.n_samples, horizon, action_dim)
        costs, features, step_terminated = rollout_of(self.model, flat_states, flat_actions)  # (E*N, H), (E*N, F), (E*N, H)
        shape = (n_states, self.n_samples)
        with np.errstate(invalid="ignore", over="ignore"):  # inf / NaN costs are expected faults: softmin handles them
            path_costs = costs[:, :-1] @ self.discounts[:-1]
            control_costs = 0.5 * np.einsum("ehd,enhd->en", mean * self.weighted_inv_cov, mean[:, None] + 2 * eps)
        samples = Samples(
            path_costs.reshape(shape),
            self.temperature * control_costs,
            features.reshape(*shape, -1),
            actions[:, :, -1],
            step_terminated[:, :-1].any(axis=1).reshape(shape),
        )
        return samples, costs[:, -1].reshape(shape), eps

    def sample_costs(
        self, samples: Samples, terminal_cost: TerminalCost | None, last_costs: np.ndarray | None = None
    ) -> np.ndarray:
        """S (E, N) of ``samples``: their path and control costs, and the discounted terminal value Q(s_{H-1}, a_{H-1})
        (zero where the episode ended before s_{H-1}), or without a terminal cost the discounted ``last_costs``."""
        with np.errstate(invalid="ignore", over="ignore"):
            if terminal_cost is None:
                assert last_costs is not None, "without a terminal cost the last step's cost is part of S"
                end = self.discounts[-1] * last_costs
            else:
                n_states, n_samples, feature_dim = samples.features.shape
                q = terminal_cost(
                    samples.features.reshape(n_states * n_samples, feature_dim),
                    samples.last_actions.reshape(n_states * n_samples, -1),
                )
                q = np.asarray(q, dtype=np.float64).reshape(n_states, n_samples)
                end = np.where(samples.terminated, 0.0, self.discounts[-1] * q)
            return samples.path_costs + end + samples.control_costs

    def softmin_of(self, samples: Samples, terminal_cost: TerminalCost) -> Softmin:
        """The weights and free energy of stored ``samples`` under ``terminal_cost``: no physics, one Q evaluation of
        E * N terminal states. The control costs make it an importance-sampled estimate of the same free energy
        whatever mean the samples were drawn around (MPQ's replayed Q targets)."""
        return softmin(self.sample_costs(samples, terminal_cost), self.temperature)

    def plan(
        self,
        states: np.ndarray,
        mean: np.ndarray | None = None,
        terminal_cost: TerminalCost | None = None,
        n_iters: int = 1,
        for_value: bool = False,
        keep_samples: bool = False,
    ) -> PlanResult:
        """Run ``n_iters`` MPPI updates from ``states`` (E, state_dim), starting at ``mean`` (E, H, A; None: cold).
        ``for_value``: the free energy is wanted (Q targets), so ``fresh_free_energy`` samples anew for it;
        ``keep_samples``: return the samples the free energy came from (:class:`Samples`)."""
        n_iters = check_count(n_iters, "n_iters", "MPPI iterations")
        states = np.asarray(states, dtype=np.float64)
        if states.ndim != 2:
            raise ValueError(f"states must have shape (n_states, state_dim), got {states.shape}")
        mean = self.initial_mean(len(states)) if mean is None else np.array(mean, dtype=np.float64)
        if mean.shape != (len(states), self.horizon, self.action_dim):
            raise ValueError(f"mean must have shape {(len(states), self.horizon, self.action_dim)}, got {mean.shape}")
        if not np.all(np.isfinite(mean)):  # np.clip passes NaN through: a NaN mean would be a NaN action
            raise ValueError("mean (the warm start) must be finite; pass None for the cold start")
        flat_states = np.repeat(states, self.n_samples, axis=0)  # (E * N, state_dim)
        n_nonfinite = np.zeros(len(states), dtype=np.int64)
        for _ in range(n_iters):
            samples, last_costs, eps = self.draw_samples(flat_states, mean)
            soft = softmin(self.sample_costs(samples, terminal_cost, last_costs), self.temperature)
            n_nonfinite += soft.nonfinite.sum(axis=1)
            with np.errstate(over="ignore"):  # a step that overflows ends at the bound it heads for
                mean = np.clip(mean + self.step_size * np.einsum("en,enhd->ehd", soft.weights, eps), self.low, self.high)
        if self.fresh_free_energy and for_value:
            samples, last_costs, _ = self.draw_samples(flat_states, mean)
            soft = softmin(self.sample_costs(samples, terminal_cost, last_costs), self.temperature)
            n_nonfinite += soft.nonfinite.sum(axis=1)
        return PlanResult(
            mean, soft.free_energy, n_nonfinite, invalid_free_energy=soft.invalid, samples=samples if keep_samples else None
        )

    def free_energy(self, states: np.ndarray, terminal_cost: TerminalCost | None = None, n_iters: int = 1) -> np.ndarray:
        """F(s) (E,) after ``n_iters`` cold-started iterations: the soft value used in MPQ's Q targets."""
        return self.plan(states, None, terminal_cost, n_iters, for_value=True).free_energy
