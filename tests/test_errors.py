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


def test_unknown_model_env_id_says_what_to_do():
    with pytest.raises(ValueError, match="Unknown model env id 'MPQ/NoSuchEnv-v0'.*Register it first"):
        MPQ("MlpPolicy", ENV_ID, model_env="MPQ/NoSuchEnv-v0")


def test_env_without_spec_needs_model_env():
    with pytest.raises(ValueError, match="model_env="):
        MPQ("MlpPolicy", PendulumSwingupEnv())
    MPQ("MlpPolicy", PendulumSwingupEnv(), model_env=ENV_ID)  # fine with an explicit model env


def test_a_policy_plans_on_its_own_once_saved_and_loaded(tmp_path):
    """The policy builds its planner from the settings it was made with, so MPQPolicy.load plans as its algorithm
    does, seeded alike; one made without them says what to do."""
    from sb3_mpq.mpq.policies import MPQPolicy

    model = MPQ("MlpPolicy", ENV_ID, horizon=2, n_samples=4, seed=3)
    model.policy.save(tmp_path / "policy")
    policy = MPQPolicy.load(tmp_path / "policy")
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    model.set_random_seed(7)
    policy.seed_planner(7)
    np.testing.assert_array_equal(policy.predict(obs)[0], model.predict(obs)[0])
    bare = MPQPolicy(model.observation_space, model.action_space, lambda _: 1e-3)
    with pytest.raises(RuntimeError, match="has no planner: it was made without planning settings"):
        bare.predict(obs)


# Every argument checked at construction, every predict input, every physical parameter (issue 24)

SMALL_FAULTS = dict(horizon=3, n_samples=8, learning_starts=10, batch_size=8, buffer_size=1000)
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
    (dict(n_epochs=0), ValueError, r"n_epochs must be an integer >= 1 \(passes over"),
    (dict(learning_starts=-1), ValueError, r"learning_starts must be an integer >= 0 \(env steps before"),
    (dict(gradient_steps=-2), ValueError, r"gradient_steps must be an integer >= 0 \(.*or -1"),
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
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL_FAULTS)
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
    model = MPQ("MlpPolicy", ENV_ID, seed=0, temperature=1e-308, **SMALL_FAULTS)
    action, state = model.predict(obs)
    assert np.isfinite(action).all() and np.abs(action).max() <= 2.0
    action, _ = model.predict(obs, state=state)  # the returned warm start is accepted back
    assert np.isfinite(action).all()


TASK_PARAMETERS = [
    ("MPQ/PendulumSwingup-v0", "m"),
    ("MPQ/PendulumSwingup-v0", "l"),
    ("MPQ/BallInCupSparse-v1", "ball_mass"),
    ("MPQ/FetchPushBlock-v0", "block_size"),
    ("MPQ/FrankaDrawerOpen-v1", "frictionloss"),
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
    """Zero is a valid value of both (a frictionless joint): the task's joints lose them, the fingers keep theirs, and
    under the same actions from the same start the arm moves otherwise than at the true values, its states and
    rewards finite throughout."""
    positions = {}
    for name, dynamics in {"zero": {"frictionloss": 0.0, "damping": 0.0}, "true": "true"}.items():
        env = gym.make("MPQ/FrankaDrawerOpen-v1", dynamics=dynamics)
        env.reset(seed=0)
        actions = np.random.default_rng(0).uniform(env.action_space.low, env.action_space.high, (10, *env.action_space.shape))
        for action in actions:
            _, reward, *_ = env.step(action)
            assert np.isfinite(reward) and np.isfinite(env.unwrapped.data.qvel).all()
        model, fingers = env.unwrapped.model, [7, 8]
        arm_and_drawer = [i for i in range(model.nv) if i not in fingers]
        expected = 0.0 if name == "zero" else 0.1
        np.testing.assert_array_equal(model.dof_damping[arm_and_drawer], expected)
        np.testing.assert_array_equal(model.dof_frictionloss[arm_and_drawer], expected)
        np.testing.assert_array_equal(model.dof_damping[fingers], 100.0)
        positions[name] = env.unwrapped.data.qpos.copy()
    assert np.abs(positions["zero"] - positions["true"]).max() > 1e-3


def test_mppi_refuses_the_training_arguments_it_has_no_use_for():
    with pytest.raises(TypeError, match=r"MPPI learns nothing: it takes no \['batch_size', 'learning_rate'\]"):
        MPPI("MlpPolicy", ENV_ID, learning_rate=1e-3, batch_size=32)


# Round three: arguments accepted at construction that failed later, or were silently converted (issue 48)

ROUND_THREE = [
    (dict(train_freq=0), ValueError, r"train_freq must be an integer >= 1"),
    (dict(train_freq=-2), ValueError, r"train_freq must be an integer >= 1"),
    (dict(train_freq=(0, "step")), ValueError, r"train_freq must be an integer >= 1"),
    (dict(train_freq=(1, "epoch")), ValueError, r"train_freq must be a count of steps or \(count, 'step' \| 'episode'\)"),
    (dict(action_noise=5), TypeError, r"action_noise must be an SB3 ActionNoise"),
    (dict(policy_kwargs={"q_scale": float("inf")}), ValueError, r"q_scale must be finite and > 0"),
    (dict(planner_kwargs={"clip_samples": "no"}), TypeError, r"clip_samples .* must be True or False, got 'no'"),
    (dict(use_target_network="no"), TypeError, r"use_target_network .* must be True or False, got 'no'"),
    (dict(calibrate_model=True, calibration_kwargs={"k_steps": 2.5}), ValueError, r"k_steps must be an integer >= 1"),
    (dict(calibrate_model=True, calibration_kwargs={"population": float("nan")}), ValueError, r"population must be an"),
    (dict(temperature="0.1"), TypeError, r"temperature \(lambda\) must be a number, got '0.1'"),
    (dict(gamma="0.9"), TypeError, r"gamma \(the discount factor\) must be a number, got '0.9'"),
    (dict(seed=1.5), TypeError, r"seed must be an integer or None, got 1.5"),
]


@pytest.mark.parametrize("kwargs, error, message", ROUND_THREE)
def test_arguments_once_accepted_or_converted_are_refused_by_name(kwargs, error, message):
    with pytest.raises(error, match=message):
        MPQ("MlpPolicy", ENV_ID, **SMALL_FAULTS, **kwargs)


def test_predict_refuses_a_non_finite_state_naming_its_entries(pendulum):
    model, obs = pendulum
    for value in (np.nan, np.inf, -np.inf):
        state = obs["state"].copy()
        state[1] = value
        with pytest.raises(ValueError, match=r"observation\['state'\] has inf or NaN entries \(at \[1\]\)"):
            model.predict({**obs, "state": state})


def test_a_wrapped_stock_env_is_told_which_model_env_to_plan_on():
    from mpq_envs.gym_mujoco import MujocoStateObservation

    told = r"plan on its MPQ wrapper, model_env='MPQ/GymMujoco-v0', .*'env_id': 'HalfCheetah-v5'"
    with pytest.raises(TypeError, match=told):
        MPQ("MlpPolicy", MujocoStateObservation(gym.make("HalfCheetah-v5")))
    model = MPQ(  # and what it says works
        "MlpPolicy",
        MujocoStateObservation(gym.make("HalfCheetah-v5")),
        model_env="MPQ/GymMujoco-v0",
        model_env_kwargs={"env_id": "HalfCheetah-v5", "dynamics": "true"},
        horizon=2,
        n_samples=4,
    )
    assert model.planner.model.state_dim == model.observation_space["state"].shape[0]


def test_load_time_overrides_are_checked_as_at_construction_and_another_algorithms_file_refused(tmp_path):
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL_FAULTS)
    model.save(tmp_path / "mpq")
    with pytest.raises(ValueError, match=r"n_target_iters must be an integer >= 1"):
        MPQ.load(tmp_path / "mpq", n_target_iters=0)
    with pytest.raises(ValueError, match=r"batch_size must be an integer >= 1"):
        MPQ.load(tmp_path / "mpq", batch_size=0)
    with pytest.raises(TypeError, match=r"was saved by MPQ: load it with MPQ.load, not SoftQ.load"):
        SoftQ.load(tmp_path / "mpq")
    assert MPQ.load(tmp_path / "mpq", batch_size=4).batch_size == 4
