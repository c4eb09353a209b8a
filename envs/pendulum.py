"""PendulumSwingup from the MPQ paper (Bhardwaj et al., L4DC 2020): true vs biased dynamics, and a batched model."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mpq_envs.parameters import Parameter, check_resample, parse_dynamics, sample_parameters

GRAVITY = 10.0
DT = 0.05
MAX_TORQUE = 2.0
MAX_SPEED = 8.0
# Table 1 of the paper: the true m and l, and the biased range each rollout draws them from. Explicit values below
# 1 % of the true ones are refused, the MuJoCo tasks' rule.
PARAMETERS = (Parameter("m", 1.0, (0.9, 1.5), 0.01), Parameter("l", 1.0, (0.9, 1.5), 0.01))
BIASED_RANGES = {p.name: p.biased_range for p in PARAMETERS}


def angle_normalize(theta: np.ndarray) -> np.ndarray:
    return ((theta + np.pi) % (2 * np.pi)) - np.pi


def pendulum_cost(theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
    """The paper's cost theta^2 + 0.1 theta_dot^2 (theta = 0 is upright)."""
    return angle_normalize(theta) ** 2 + 0.1 * theta_dot**2


def pendulum_features(theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
    """Q-function input [cos, sin, theta_dot], shape (..., 3)."""
    return np.stack([np.cos(theta), np.sin(theta), theta_dot], axis=-1)


def pendulum_coefficients(m: np.ndarray | float, l: np.ndarray | float) -> tuple[np.ndarray | float, np.ndarray | float]:
    """The factors of sin(theta) and of the torque in the pendulum's angular acceleration, for mass ``m`` and length
    ``l`` (arrays: one per rollout). The batched model computes them once per call, not at every step."""
    return 3 * GRAVITY / (2 * l), 3.0 / (m * l**2)


def pendulum_step(
    theta: np.ndarray,
    theta_dot: np.ndarray,
    torque: np.ndarray,
    coefficients: tuple[np.ndarray | float, np.ndarray | float],
) -> tuple[np.ndarray, np.ndarray]:
    """One Euler step of the Gymnasium Pendulum equations (``coefficients``: :func:`pendulum_coefficients`).

    The env and the batched model both step through this function, so a model at the true parameters
    reproduces the env bit for bit.
    """
    gravity_factor, torque_factor = coefficients
    torque = np.clip(torque, -MAX_TORQUE, MAX_TORQUE)
    new_theta_dot = theta_dot + (gravity_factor * np.sin(theta) + torque_factor * torque) * DT
    new_theta_dot = np.clip(new_theta_dot, -MAX_SPEED, MAX_SPEED)
    new_theta = theta + new_theta_dot * DT
    return new_theta, new_theta_dot


def pendulum_trajectory(thetas: np.ndarray, theta_dots: np.ndarray, torques: np.ndarray, coefficients) -> None:
    """Step rows 0 .. T-2 of ``thetas`` and ``theta_dots`` (T, B) into rows 1 .. T-1 under ``torques`` (T-1, B), in
    place: the batched rollouts of one call."""
    for t in range(len(torques)):
        thetas[t + 1], theta_dots[t + 1] = pendulum_step(thetas[t], theta_dots[t], torques[t], coefficients)


class PendulumModel:
    """Batched pendulum model: rolls B start states through B action sequences in one vectorized call.

    :param dynamics: ``"true"``, ``"biased"`` (a fresh m, l ~ U[0.9, 1.5] draw per rollout, every call)
        or a dict of explicit parameter values.
    :param seed: seed of the parameter draws.
    """

    state_dim = 2
    feature_dim = 3

    def __init__(self, dynamics: str | dict[str, float] = "true", seed: int | None = None):
        self.dynamics = parse_dynamics(dynamics, PARAMETERS)
        self.action_space = spaces.Box(-MAX_TORQUE, MAX_TORQUE, shape=(1,), dtype=np.float32)
        self.rng = np.random.default_rng(seed)
        self.parameters = PARAMETERS

    def seed(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)

    def parameter_ranges(self) -> dict[str, tuple[float, float]]:
        """The uniform ranges that ``"biased"`` draws come from."""
        return {p.name: p.biased_range for p in self.parameters}

    def set_parameter_ranges(self, ranges: dict[str, tuple[float, float]]) -> None:
        """Draw ``"biased"`` parameters from these ranges from now on (a calibrated distribution)."""
        self.parameters = tuple(dataclasses.replace(p, biased_range=tuple(ranges[p.name])) for p in PARAMETERS)

    def dynamics_state(self, states: np.ndarray) -> np.ndarray:
        """What a calibration compares: the whole state (theta, theta_dot)."""
        return states

    def predict_states(self, values: dict[str, np.ndarray], states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The states (P, W, k, 2) that P draws of m and l predict from W real states (W, 2) under the real actions
        that followed them (W, k, 1)."""
        n_draws, (n_windows, k) = len(values["m"]), actions.shape[:2]
        m, l = (np.repeat(np.asarray(values[name], dtype=np.float64), n_windows) for name in ("m", "l"))
        thetas, theta_dots = np.empty((k + 1, n_draws * n_windows)), np.empty((k + 1, n_draws * n_windows))
        thetas[0], theta_dots[0] = np.tile(states[:, 0], n_draws), np.tile(states[:, 1], n_draws)
        torques = np.tile(actions[:, :, 0], (n_draws, 1)).T  # (k, P * W)
        pendulum_trajectory(thetas, theta_dots, torques, pendulum_coefficients(m, l))
        return np.stack([thetas[1:], theta_dots[1:]], axis=-1).transpose(1, 0, 2).reshape(n_draws, n_windows, k, 2)

    def rollout(self, states: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Roll ``states`` (B, 2) through ``actions`` (B, H, 1).

        :return: ``costs`` (B, H) with ``costs[:, t] = c(s_t, a_t)``, the Q-features (B, 3) of ``s_{H-1}``,
            the state in which the last action is taken, and ``terminated`` (B, H), all False: the swing-up never
            ends before its time limit.
        """
        n_rollouts, horizon = actions.shape[:2]
        params = sample_parameters(self.dynamics, self.parameters, self.rng, n_rollouts)
        coefficients = pendulum_coefficients(params["m"], params["l"])
        torques = np.ascontiguousarray(actions[:, :, 0].T, dtype=np.float64)  # (H, B): one row per step
        thetas, theta_dots = np.empty((horizon, n_rollouts)), np.empty((horizon, n_rollouts))  # s_0 .. s_{H-1}
        thetas[0], theta_dots[0] = states[:, 0], states[:, 1]
        pendulum_trajectory(thetas, theta_dots, torques[: horizon - 1], coefficients)
        costs = pendulum_cost(thetas, theta_dots).T  # (B, H), all steps in one call
        return costs, pendulum_features(thetas[-1], theta_dots[-1]), np.zeros(costs.shape, dtype=bool)


class PendulumSwingupEnv(gym.Env):
    """The MPQ paper's PendulumSwingup: swing a torque-limited pendulum up and hold it there.

    ## Description
    A pendulum of mass m and length l (the real system: m = l = 1) hangs from a motor too weak to lift it straight
    up: it must swing up. The constants are Gymnasium's Pendulum's (g = 10, 0.05 s steps, torque within 2, speed
    within 8); the env and its batched model share one numpy step.

    ## Action Space
    ``Box(-2, 2, (1,), float32)``: the motor's torque.

    ## Observation Space
    ``Dict``: ``"observation"`` (3,), [cos theta, sin theta, theta_dot] (the Q-function input, theta_dot within
    +-8); ``"state"`` (2,), [theta, theta_dot], float64 (what the planner resets its model to).

    ## Rewards
    Minus the paper's cost theta^2 + 0.1 theta_dot^2 (theta 0 upright).

    ## Starting State
    theta uniform in [-pi, pi], theta_dot in [-1, 1].

    ## Episode End
    Never terminated; truncated after 10 s (200 steps of 0.05 s, the registered ``max_episode_steps``). No
    ``info["is_success"]``: the mean episode cost is the measure.

    ## Arguments
    :param dynamics: ``"true"`` (m = l = 1, the default: the real system), ``"biased"`` (m, l ~ U[0.9, 1.5]
        drawn at every reset) or a dict of explicit values such as ``{"m": 1.2}``.
    :param resample: when ``"biased"`` parameters are drawn: ``"reset"`` (once per episode) or ``"step"`` (every
        step: domain randomization, the simulated experience of the paper's MPQ-DR)
    :param render_mode: ``"rgb_array"`` or None

    ## Version History
    - v0: the paper's task.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": int(1 / DT)}
    # MPQ's settings on this task (sb3_mpq.defaults): the paper's Table 3. The paper gives no pendulum horizon; 8
    # (0.4 s) is too short for MPPI alone to swing up. n_iters stays the paper's 1: 2 MPPI iterations per env step
    # cost less on held-out seeds but more on the demo's, where one seed in three fails to swing up from 2 starts
    # (docs/RESULTS.md). The numpy model is cheap enough for SB3's per-step schedule, the generic one. Q targets
    # from one MPPI iteration warm-started at the acting plan's mean: as good as 3 cold ones on validation starts,
    # and with this cheap model no dearer than replaying the acting samples (results/archive/q_targets/RULE.md).
    mpq_settings: ClassVar[dict[str, Any]] = dict(
        horizon=8, n_samples=24, noise_cov=4.0, temperature=0.15, step_size=0.5, gamma=0.9, n_iters=1, n_target_iters=3,
        q_targets="warm",
    )  # fmt: skip

    def __init__(self, dynamics: str | dict[str, float] = "true", render_mode: str | None = None, resample: str = "reset"):
        self.resample = check_resample(resample)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.parameters = PARAMETERS  # the task's Parameter list, as the MuJoCo tasks'
        self.dynamics = parse_dynamics(dynamics, PARAMETERS)
        self.action_space = spaces.Box(-MAX_TORQUE, MAX_TORQUE, shape=(1,), dtype=np.float32)
        high = np.array([1.0, 1.0, MAX_SPEED], dtype=np.float32)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(-high, high, dtype=np.float32),
                "state": spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64),
            }
        )
        self.params = self.true_parameters()
        self._state = np.zeros(2)

    def render(self) -> np.ndarray | None:
        """A 200 x 200 RGB picture of the rod (upright is up)."""
        if self.render_mode != "rgb_array":
            return None
        size = 200
        image = np.full((size, size, 3), 255, dtype=np.uint8)
        radius = np.linspace(0.0, 0.4 * size, 200)
        cols = (size / 2 + radius * np.sin(self._state[0])).astype(int)
        rows = (size / 2 - radius * np.cos(self._state[0])).astype(int)
        for offset in range(-2, 3):
            image[np.clip(rows + offset, 0, size - 1), np.clip(cols, 0, size - 1)] = (200, 60, 40)
            image[np.clip(rows, 0, size - 1), np.clip(cols + offset, 0, size - 1)] = (200, 60, 40)
        return image

    def _draw_parameters(self) -> dict[str, float]:
        """This episode's (or, resampling every step, this step's) m and l."""
        return {name: float(v[0]) for name, v in sample_parameters(self.dynamics, self.parameters, self.np_random, 1).items()}

    def true_parameters(self) -> dict[str, float]:
        """The real pendulum's m and l (what a calibration should find)."""
        return {p.name: p.true for p in self.parameters}

    def make_model(self, seed: int | None = None) -> PendulumModel:
        """The batched model of this env's dynamics (``"biased"``: a fresh draw per rollout)."""
        return PendulumModel(self.dynamics, seed=seed)

    def _get_obs(self) -> dict[str, np.ndarray]:
        theta, theta_dot = self._state
        return {"observation": pendulum_features(theta, theta_dot).astype(np.float32), "state": self._state.copy()}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.params = self._draw_parameters()
        if options is not None and "state" in options:
            self._state = np.asarray(options["state"], dtype=np.float64).copy()
        else:
            self._state = self.np_random.uniform(low=[-np.pi, -1.0], high=[np.pi, 1.0])
        return self._get_obs(), {}

    def step(self, action):
        theta, theta_dot = self._state[:1], self._state[1:]  # (1,) views: the same vectorized code as the model
        cost = float(pendulum_cost(theta, theta_dot)[0])
        torque = np.asarray(action, dtype=np.float64).reshape(1)
        if self.resample == "step":
            self.params = self._draw_parameters()
        coefficients = pendulum_coefficients(self.params["m"], self.params["l"])
        new_theta, new_theta_dot = pendulum_step(theta, theta_dot, torque, coefficients)
        self._state = np.concatenate([new_theta, new_theta_dot])
        return self._get_obs(), -cost, False, False, {"cost": cost}
