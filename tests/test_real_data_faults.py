"""Real data that goes bad: inf and NaN observations, states and rewards from the real env, during training and
calibration. Nothing non-finite reaches the Q-network's weights, and the counters count each faulty step once."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ
from sb3_mpq.calibration import ModelCalibration, Windows

ENV_ID = "MPQ/PendulumSwingup-v0"


class Faults(gym.Wrapper):
    """The real pendulum with a fault at chosen steps: ``{step: (what, value)}``, what one of "observation" (the
    Q-features), "state" or "reward", value nan, inf or -inf."""

    def __init__(self, env: gym.Env, faults: dict[int, tuple[str, float]]):
        super().__init__(env)
        self.faults, self.n_steps = faults, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        fault = self.faults.get(self.n_steps)
        self.n_steps += 1
        if fault is not None:
            what, value = fault
            if what == "reward":
                reward = value
            else:
                obs = {**obs, what: np.full_like(obs[what], value)}
        return obs, reward, terminated, truncated, info


def q_is_finite(model: MPQ) -> bool:
    return all(bool(th.isfinite(p).all()) for p in model.policy.q_net.parameters())


def test_one_nan_observation_never_reaches_the_q_network():
    """The issue's reproducer: one NaN observation at step 30 wrote NaN into every weight at the first gradient step,
    and every later target was dropped (1,648 in this run)."""
    env = Faults(gym.make(ENV_ID), {30: ("observation", np.nan)})
    model = MPQ("MlpPolicy", env, learning_starts=40, batch_size=16, horizon=4, n_samples=8, seed=0)
    with pytest.warns(RuntimeWarning, match=r"step 31 \(env 0\) returned inf or NaN in its observation\['observation'\]"):
        model.learn(150)
    assert q_is_finite(model)
    assert model.n_nonfinite_steps == 1 and model.n_dropped_targets == 0
    assert model.logger.name_to_value["train/n_nonfinite_steps"] == 1


@pytest.mark.parametrize("calibrate", [False, True])
def test_random_faults_in_every_part_of_the_real_data_are_counted_once_and_never_trained_on(calibrate):
    rng = np.random.default_rng(7)
    steps = rng.choice(np.arange(5, 400), size=24, replace=False)
    kinds = [("observation", "state", "reward")[i % 3] for i in range(len(steps))]
    values = rng.choice([np.nan, np.inf, -np.inf], size=len(steps))
    env = Faults(gym.make(ENV_ID), {int(s): (k, float(v)) for s, k, v in zip(steps, kinds, values, strict=True)})
    kwargs = dict(calibrate_model=True, calibration_kwargs={"population": 16, "n_windows": 64}) if calibrate else {}
    model = MPQ("MlpPolicy", env, learning_starts=40, batch_size=16, horizon=4, n_samples=8, seed=0, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        model.learn(400)
    assert q_is_finite(model) and model._n_updates == 400 - 40  # learning went on
    assert model.n_nonfinite_steps == len(steps)
    q_before = [p.detach().clone() for p in model.policy.q_net.parameters()]
    model.learn(20, reset_num_timesteps=False)
    assert any(not th.equal(a, b) for a, b in zip(q_before, model.policy.q_net.parameters(), strict=True))
    if calibrate:
        assert model.calibration.n_dropped_windows > 0 and len(model.calibration.history) == 2
        assert np.isfinite(model.calibration.history[-1]["prediction_error"])


def pendulum_windows(n: int, k: int, rng: np.random.Generator) -> tuple[Windows, object]:
    model = mpq_envs.pendulum.PendulumModel("biased", seed=0)
    states = np.stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)], axis=1)
    actions = rng.uniform(-2, 2, (n, k, 1))
    truth = mpq_envs.pendulum.PendulumModel("true").predict_states({"m": np.ones(1), "l": np.ones(1)}, states, actions)
    return Windows(states, actions, truth[0]), model


def test_a_calibration_window_with_a_nan_state_is_dropped_not_the_update():
    """One NaN made every draw's error inf: the update found no evidence and the ranges stayed on the prior."""
    rng = np.random.default_rng(0)
    windows, model = pendulum_windows(32, 5, rng)
    windows.next_states[3, 2, 0] = np.nan
    calibration = ModelCalibration(population=32, seed=0)
    prior = model.parameter_ranges()
    stats = calibration.update(model, windows)
    assert model.parameter_ranges() != prior and np.isfinite(stats["prediction_error"])
    assert stats["n_dropped_windows"] == 1 == calibration.n_dropped_windows


class Blowup(gym.Wrapper):
    """The real InvertedPendulum with its velocities set past MuJoCo's limit before chosen steps: MuJoCo resets the
    diverged simulation, as a real env with a bad time step or model would."""

    def __init__(self, env: gym.Env, steps: set[int]):
        super().__init__(env)
        self.steps, self.n_steps = steps, 0

    def step(self, action):
        if self.n_steps in self.steps:
            self.env.unwrapped.data.qvel[:] = 1e11
        self.n_steps += 1
        return self.env.step(action)


def test_the_real_envs_diverged_steps_are_counted_and_warned_of():
    env = Blowup(gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5"), {20, 45})
    model = MPQ("MlpPolicy", env, model_env_kwargs={"dynamics": "true"}, horizon=3, n_samples=4, learning_starts=10,
                batch_size=8, seed=0)  # fmt: skip
    with pytest.warns(RuntimeWarning, match=r"real env's MuJoCo simulation diverged at step 21"):
        model.learn(60)
    assert model.n_real_env_warnings == 2 == model.logger.name_to_value["rollout/n_real_env_warnings"]
