"""Issue 24's reliability round two: each example a new user hit, as a test. Bad constructor arguments, predict
inputs and physical parameters are refused at once, naming what is valid; counters count what happened; MuJoCo's
warnings are counted, not written to the working directory."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.logger import configure

import mpq_envs  # noqa: F401
from mpq_envs.gym_mujoco import EnvStepModel
from mpq_envs.mujoco_model import MujocoWarnings
from sb3_mpq import MPPI, MPQ, SoftQ

ENV_ID = "MPQ/PendulumSwingup-v0"
SMALL = dict(horizon=3, n_samples=8, learning_starts=10, batch_size=8, buffer_size=1000)


PLANNER_ARGUMENTS = [
    (dict(n_iters=2.5), ValueError, r"n_iters must be an integer >= 1"),
    (dict(horizon=float("nan")), ValueError, r"horizon must be an integer >= 1 .*got nan"),
    (dict(noise_cov=[1, 2]), ValueError, r"noise_cov .* one value per action dimension \(1\)"),
    (dict(model_env="CartPole-v1"), TypeError, r"'CartPole-v1' has no batched model"),
    (dict(model_env_kwargs="biased"), TypeError, r"model_env_kwargs must be a dict"),
    (dict(planner_kwargs=["clip_samples"]), TypeError, r"planner_kwargs must be a dict"),
    (dict(gamma=float("nan")), ValueError, r"gamma must be in \(0, 1\]"),
    (dict(temperature=float("inf")), ValueError, r"temperature .* must be > 0"),
]
TRAINING_ARGUMENTS = [
    (dict(n_target_iters=0), ValueError, r"n_target_iters must be an integer >= 1"),
    (dict(batch_size=0), ValueError, r"batch_size must be an integer >= 1"),
    (dict(learning_starts=-1), ValueError, r"learning_starts .* must be an integer >= 0"),
    (dict(gradient_steps=-2), ValueError, r"gradient_steps must be an integer >= 0, or -1"),
    (dict(tau=1.5), ValueError, r"tau .* must be in \[0, 1\]"),
    (dict(learning_rate=float("nan")), ValueError, r"learning_rate must be a finite number > 0"),
]
CONSTRUCTOR_CASES = [
    (model_class, *case)
    for model_class in (MPQ, SoftQ, MPPI)
    for case in PLANNER_ARGUMENTS + (TRAINING_ARGUMENTS if model_class is not MPPI else [])  # MPPI learns nothing
]


@pytest.mark.parametrize("model_class, kwargs, error, message", CONSTRUCTOR_CASES)
def test_bad_constructor_arguments_are_refused_at_construction_by_name(model_class, kwargs, error, message):
    with pytest.raises(error, match=message):
        model_class("MlpPolicy", ENV_ID, **kwargs)


@pytest.fixture(scope="module")
def pendulum():
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL)
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    return model, obs


@pytest.mark.parametrize(
    "state, episode_start, error, message",
    [
        ((np.full((1, 3, 1), np.nan),), None, ValueError, "inf or NaN"),
        ((np.zeros((4, 3, 1)),), None, ValueError, r"shape \(1, 3, 1\)"),
        ((np.zeros((1, 5, 1)),), None, ValueError, r"shape \(1, 3, 1\)"),
        ("mean", None, TypeError, "one-element tuple"),
        (None, np.array([True, False]), ValueError, r"one flag per env \(1\)"),
    ],
)
def test_bad_predict_state_or_episode_start_is_refused(pendulum, state, episode_start, error, message):
    model, obs = pendulum
    with pytest.raises(error, match=message):
        model.predict(obs, state=state, episode_start=episode_start)


def test_a_huge_cost_scale_or_a_tiny_temperature_acts_finitely(pendulum):
    _, obs = pendulum
    model = MPQ("MlpPolicy", ENV_ID, seed=0, temperature=1e-308, **SMALL)
    action, state = model.predict(obs)
    assert np.isfinite(action).all() and np.abs(action).max() <= 2.0
    action, _ = model.predict(obs, state=state)  # the returned warm start is accepted back
    assert np.isfinite(action).all()


TASK_PARAMETERS = [
    ("MPQ/PendulumSwingup-v0", "m"),
    ("MPQ/PendulumSwingup-v0", "l"),
    ("MPQ/BallInCupSparse-v0", "ball_mass"),
    ("MPQ/FetchPushBlock-v0", "block_size"),
    ("MPQ/FrankaDrawerOpen-v0", "frictionloss"),
]


@pytest.mark.parametrize("env_id, parameter", TASK_PARAMETERS)
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1.0, 1e-300, "heavy"])
def test_every_task_refuses_nonfinite_or_unphysical_parameters_by_name(env_id, parameter, value):
    if value == 1e-300 and parameter == "frictionloss":
        value = -1e-300  # a friction's floor is 0
    with pytest.raises(ValueError, match=rf"dynamics\['{parameter}'\] must be a finite number >= "):
        gym.make(env_id, dynamics={parameter: value})


def test_a_model_env_with_unphysical_parameters_is_refused_before_training():
    with pytest.raises(ValueError, match=r"dynamics\['m'\] must be a finite number >= 0.01"):
        MPQ("MlpPolicy", ENV_ID, model_env_kwargs={"dynamics": {"m": float("nan")}})


def test_zero_damping_and_friction_are_physical():
    env = gym.make("MPQ/FrankaDrawerOpen-v0", dynamics={"frictionloss": 0.0, "damping": 0.0})
    env.reset(seed=0)
    _, reward, *_ = env.step(env.action_space.sample())
    assert np.isfinite(reward)


class AllTargetsDroppedModel(mpq_envs.pendulum.PendulumModel):
    def rollout(self, states, actions):
        costs, features = super().rollout(states, actions)
        return np.full_like(costs, np.nan), features


class AllTargetsDroppedEnv(mpq_envs.pendulum.PendulumSwingupEnv):
    def make_model(self, seed=None):
        return AllTargetsDroppedModel(self.dynamics, seed=seed)


gym.register("MPQTest/AllNaN-v0", entry_point=AllTargetsDroppedEnv, max_episode_steps=200)


def test_n_updates_counts_gradient_steps_taken_not_minibatches_dropped(tmp_path):
    model = MPQ("MlpPolicy", ENV_ID, seed=0, model_env="MPQTest/AllNaN-v0", **SMALL)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    with pytest.warns(RuntimeWarning, match="inf or NaN"):
        model.learn(20)
    assert model.n_dropped_targets > 0 and model._n_updates == 0
    assert model.logger.name_to_value["train/n_updates"] == 0


def test_the_clone_and_step_model_sees_mujocos_silent_resets_and_counts_warnings(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo's default handler would append to MUJOCO_LOG.TXT here
    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5")
    obs, _ = env.reset(seed=0)
    model = EnvStepModel("InvertedPendulum-v5", n_threads=1)
    diverging = obs["state"].copy()
    diverging[3:] = 1e200  # velocities MuJoCo finds unstable: it resets the state and warns
    before = MujocoWarnings.count
    costs, features = model.rollout(np.stack([diverging, obs["state"]]), np.zeros((2, 3, 1)))
    assert np.isnan(costs[0]).all() and np.isnan(features[0]).all()  # reset, so not this rollout's: zero weight
    assert np.isfinite(costs[1]).all() and np.isfinite(features[1]).all()
    assert model.n_warnings >= 1 and MujocoWarnings.count > before
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_diverging_mujoco_rollouts_are_counted_logged_and_not_logged_to_disk(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    env = gym.make("MPQ/BallInCupSparse-v0")
    model = MPPI("MlpPolicy", env, horizon=2, n_samples=4, seed=0)
    obs, _ = env.reset(seed=0)
    obs["state"][1:] = 1e30
    model.predict(obs)
    assert model.planner.model.n_warnings > 0
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(1)
    assert model.logger.name_to_value["rollout/n_model_warnings"] == model.planner.model.n_warnings
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_stock_mujoco_env_trains_on_the_per_episode_schedule():
    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5")
    model = MPQ("MlpPolicy", env, model_env_kwargs={"dynamics": "true"}, horizon=2, n_samples=4)
    assert (model.train_freq.frequency, model.train_freq.unit.value) == (1, "episode")
    assert (model.gradient_steps, model.batch_size) == (20, 64)
