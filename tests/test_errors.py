"""Bad input gets an error that says what is wrong and what to do."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import mpq_envs  # noqa: F401
from mpq_envs.pendulum import PendulumModel, PendulumSwingupEnv
from sb3_mpq import MPPI, MPQ, SoftQ

ENV_ID = "MPQ/PendulumSwingup-v0"


class WeakPendulumEnv(PendulumSwingupEnv):
    """A model env whose actuator is half as strong: a different action space from the real pendulum."""

    def make_model(self, seed=None):
        model = PendulumModel(self.dynamics, seed=seed)
        model.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        return model


class NoStateEnv(gym.Env):
    observation_space = spaces.Box(-1, 1, shape=(3,))
    action_space = spaces.Box(-1, 1, shape=(1,))

    def reset(self, *, seed=None, options=None):
        return np.zeros(3, dtype=np.float32), {}

    def step(self, action):
        return np.zeros(3, dtype=np.float32), 0.0, False, False, {}


class DiscretePendulumEnv(PendulumSwingupEnv):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.action_space = spaces.Discrete(3)


gym.register("MPQTest/WeakPendulum-v0", entry_point=WeakPendulumEnv, max_episode_steps=200)
gym.register("MPQTest/NoState-v0", entry_point=NoStateEnv, max_episode_steps=10)
gym.register("MPQTest/DiscretePendulum-v0", entry_point=DiscretePendulumEnv, max_episode_steps=10)


@pytest.mark.parametrize("model_class", [MPQ, SoftQ, MPPI])
def test_non_box_action_space(model_class):
    with pytest.raises(TypeError, match="action space must be a gymnasium.spaces.Box"):
        model_class("MlpPolicy", "MPQTest/DiscretePendulum-v0")


def test_observation_without_state():
    with pytest.raises(ValueError, match="'state' entry"):
        MPQ("MlpPolicy", "MPQTest/NoState-v0")


def test_predict_without_state():
    model = MPQ("MlpPolicy", ENV_ID, horizon=2, n_samples=4)
    with pytest.raises(ValueError, match="'state' entry"):
        model.predict(np.zeros(3))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(temperature=0.0), "temperature .* must be > 0"),
        (dict(temperature=-0.1), "temperature .* must be > 0"),
        (dict(horizon=0), "horizon must be an integer >= 1"),
        (dict(n_samples=0), "n_samples must be an integer >= 1"),
        (dict(noise_cov=-1.0), "noise_cov"),
    ],
)
@pytest.mark.parametrize("model_class", [MPQ, MPPI])
def test_bad_planner_settings(model_class, kwargs, message):
    with pytest.raises(ValueError, match=message):
        model_class("MlpPolicy", ENV_ID, **kwargs)


def test_model_env_with_another_action_space():
    with pytest.raises(ValueError, match="same action space"):
        MPQ("MlpPolicy", ENV_ID, model_env="MPQTest/WeakPendulum-v0")


def test_unknown_model_env_id():
    with pytest.raises(ValueError, match="Unknown model env id 'MPQ/NoSuchEnv-v0'"):
        MPQ("MlpPolicy", ENV_ID, model_env="MPQ/NoSuchEnv-v0")


def test_env_without_spec_needs_model_env():
    with pytest.raises(ValueError, match="model_env="):
        MPQ("MlpPolicy", PendulumSwingupEnv())
    MPQ("MlpPolicy", PendulumSwingupEnv(), model_env=ENV_ID)  # fine with an explicit model env


def test_a_policy_without_its_algorithms_planner_says_so():
    model = MPQ("MlpPolicy", ENV_ID, horizon=2, n_samples=4)
    policy = type(model.policy)(model.observation_space, model.action_space, lambda _: 1e-3)
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    with pytest.raises(RuntimeError, match="has no planner: the algorithm attaches it"):
        policy.predict(obs)
