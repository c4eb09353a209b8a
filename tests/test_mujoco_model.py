"""MuJoCo models: mujoco.rollout batches reproduce the real env, diverged rollouts are detected, and the generic
Gymnasium MuJoCo env trains MPQ through the clone-and-step model."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium import spaces

import mpq_envs  # noqa: F401
from mpq_envs.gym_mujoco import EnvStepModel, GymMujocoModel, MujocoStateObservation
from mpq_envs.mujoco_model import MujocoModel, get_state
from sb3_mpq import MPQ
from sb3_mpq.planner import MPPIPlanner

GYM_ENV = "InvertedPendulum-v5"


class InvertedPendulumModel(MujocoModel):
    """InvertedPendulum-v5 vectorized: reward 1 while |hinge angle| <= 0.2; features [qpos, qvel]."""

    def __init__(self, env: gym.Env, **kwargs):
        mujoco_env = env.unwrapped
        super().__init__(mujoco_env.model, mujoco_env.frame_skip, mujoco_env.action_space, feature_dim=4, **kwargs)

    def step_costs(self, next_states, next_sensordata, actions):
        return -(np.abs(next_states[..., 2]) <= 0.2).astype(float)  # state = [time, qpos (2), qvel (2)]

    def features(self, states, sensordata):
        return states[:, 1:5]


def env_trajectory(env, actions):
    """Rewards and [qpos, qvel] along the real env for open-loop actions (H, A) from its current state."""
    rewards, observations = [], []
    for action in actions:
        observations.append(env.unwrapped._get_obs())
        _, reward, _, _, _ = env.step(action)
        rewards.append(reward)
    return np.array(rewards), np.array(observations)


@pytest.mark.parametrize("n_threads", [1, 2])
def test_batched_rollout_reproduces_the_env(n_threads):
    env = gym.make(GYM_ENV)
    model = InvertedPendulumModel(env, n_threads=n_threads)
    rng = np.random.default_rng(0)
    starts, expected_costs, expected_features = [], [], []
    actions = rng.uniform(-3, 3, size=(6, 5, 1))  # (B, H, A)
    for i in range(len(actions)):
        env.reset(seed=i)
        starts.append(get_state(env.unwrapped.model, env.unwrapped.data))
        rewards, observations = env_trajectory(env, actions[i])
        expected_costs.append(-rewards)
        expected_features.append(observations[-1])  # s_{H-1}
    costs, features, _ = model.rollout(np.array(starts), actions)
    np.testing.assert_array_equal(costs, np.array(expected_costs))
    np.testing.assert_allclose(features, np.array(expected_features), rtol=0, atol=1e-12)
    assert (costs == -1).any() and (costs == 0).any()  # some rollouts fall within 5 steps, some do not


DIVERGING_XML = """
<mujoco>
  <option timestep="0.002"><flag gravity="disable"/></option>
  <worldbody>
    <geom type="plane" size="5 5 .1"/>
    <body name="box" pos="0 0 -.3" euler="30 45 90">
      <freejoint name="free"/>
      <geom type="box" size=".1 .2 .4"/>
    </body>
  </worldbody>
  <actuator><motor joint="free" gear="0 0 0 0 0 0"/></actuator>
  <keyframe><key name="resting" qpos="0 0 .5 1 0 0 0"/></keyframe>
</mujoco>
"""  # the box starts deep inside the plane: the contact solver blows up after ~15 s (MuJoCo's own rollout test)


class DivergingBoxModel(MujocoModel):
    def __init__(self):
        model = mujoco.MjModel.from_xml_string(DIVERGING_XML)
        super().__init__(model, frame_skip=500, action_space=spaces.Box(-1, 1, (1,)), feature_dim=3, n_threads=1)

    def step_costs(self, next_states, next_sensordata, actions):
        return np.linalg.norm(next_states[..., 1:4], axis=-1)  # distance of the box from the origin

    def features(self, states, sensordata):
        return states[:, 1:4]


def diverging_and_resting_states(model):
    data = mujoco.MjData(model.model)
    diverging = get_state(model.model, data)
    mujoco.mj_resetDataKeyframe(model.model, data, 0)
    return np.array([diverging, get_state(model.model, data)])


def test_diverged_rollouts_get_nan_costs_and_features():
    model = DivergingBoxModel()
    states = diverging_and_resting_states(model)
    costs, features, _ = model.rollout(states, np.zeros((2, 20, 1)))  # 20 env steps of 1 s: diverges at 14.4 s
    assert np.isnan(costs[0, -1]) and np.isnan(features[0]).all()  # diverged: NaN from the divergence on
    assert np.isfinite(costs[0, :14]).all()  # finite before it
    assert np.isfinite(costs[1]).all() and np.isfinite(features[1]).all()  # the resting box never diverges


def test_planner_survives_diverged_rollouts():
    model = DivergingBoxModel()
    planner = MPPIPlanner(model, horizon=20, n_samples=4, noise_cov=0.1, temperature=1.0, step_size=0.5, gamma=0.99)
    result = planner.plan(diverging_and_resting_states(model))
    assert result.n_nonfinite.tolist() == [4, 0] and result.invalid_free_energy.tolist() == [True, False]
    assert np.isfinite(result.mean).all() and np.isfinite(result.free_energy[1])


def env_rollout(env, actions):
    """What the clone-and-step model promises: costs -reward until a termination, 0 after it; the observation of
    s_{H-1}, or of the state where the env terminated."""
    costs, features = np.zeros(len(actions)), env.unwrapped._get_obs()
    for t, action in enumerate(actions):
        observation, reward, terminated, _, _ = env.step(action)
        costs[t] = -reward
        if terminated:
            return costs, observation, True
        if t < len(actions) - 1:
            features = observation
    return costs, features, False


def test_clone_and_step_model_is_the_env():
    env = gym.make(GYM_ENV)
    model = EnvStepModel(GYM_ENV, n_threads=2)
    actions = np.random.default_rng(1).uniform(-3, 3, size=(8, 6, 1))
    starts, expected_costs, expected_features, terminations = [], [], [], []
    for i in range(len(actions)):
        env.reset(seed=10 + i)
        starts.append(get_state(env.unwrapped.model, env.unwrapped.data))
        costs, features, terminated = env_rollout(env, actions[i])
        expected_costs.append(costs)
        expected_features.append(features)
        terminations.append(terminated)
    assert any(terminations) and not all(terminations)
    costs, features, terminated = model.rollout(np.array(starts), actions)
    np.testing.assert_array_equal(costs, np.array(expected_costs))
    np.testing.assert_array_equal(features, np.array(expected_features))
    np.testing.assert_array_equal(terminated.any(axis=1), terminations)
    assert (terminated.sum(axis=1) <= 1).all()  # the step that ended the episode, once


def test_any_gym_mujoco_env_trains_mpq(tmp_path):
    env = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV)
    assert set(env.observation_space.spaces) == {"observation", "state"}
    obs, _ = env.reset(seed=0)
    assert obs["state"].shape == (5,) and obs["observation"].shape == (4,)
    kwargs = dict(model_env_kwargs={"dynamics": "true"}, horizon=3, n_samples=8, learning_starts=20, batch_size=8)
    # SB3's per-step schedule, so that learn(80) stops at 80 steps (the default, per episode, ends the episode).
    model = MPQ("MlpPolicy", env, seed=0, train_freq=1, gradient_steps=1, **kwargs).learn(80)
    assert model.num_timesteps == 80 and isinstance(model.planner.model, GymMujocoModel)  # its reward is vectorized
    # The generic noise: a std of a sixteenth of the action range ([-3, 3]), what measured best on two stock envs.
    np.testing.assert_allclose(model.planner.noise_std, [6 / 16])
    model.save(tmp_path / "mpq")
    loaded = MPQ.load(tmp_path / "mpq", env=env)
    action, _ = loaded.predict(obs)
    assert action.shape == (1,) and np.abs(action).max() <= 3.0


def test_gym_mujoco_env_refuses_biased_dynamics_and_non_mujoco_ids():
    with pytest.raises(ValueError, match="model_env_kwargs"):
        MujocoStateObservation(env_id=GYM_ENV, dynamics="biased")
    with pytest.raises(TypeError, match="not a Gymnasium MuJoCo env"):
        MujocoStateObservation(gym.make("CartPole-v1"))


@pytest.mark.parametrize(
    "env_id, task_kwargs",
    [
        ("MPQ/BallInCupSparse-v1", {"control_step": 0.04}),
        ("MPQ/FetchPushBlock-v0", {"bias_convention": "caption"}),
        ("MPQ/FrankaDrawerOpen-v1", {"bias_convention": "caption"}),
    ],
)
def test_every_mujoco_task_shares_the_base_env(env_id, task_kwargs):
    """MujocoTaskEnv: the planner's model carries the env's dynamics, redraw fraction and the task's own arguments; a
    render mode the task cannot render is refused, and without one render() returns None."""
    from mpq_envs.mujoco_task import MujocoTaskEnv

    env = gym.make(env_id, dynamics="biased", redraw_fraction=0.5, **task_kwargs).unwrapped
    assert isinstance(env, MujocoTaskEnv)
    model = env.make_model(seed=0)
    assert model.dynamics == "biased" and model.model_pool.redraw_fraction == 0.5
    if "control_step" in task_kwargs:
        assert model.dt == env.dt == 0.04
    else:  # the model draws from the env's reading of Table 1
        assert [p.biased_range for p in model.model_pool.parameters] == [p.biased_range for p in env.parameters]
    assert env.render() is None
    with pytest.raises(ValueError, match="render_mode must be None or one of"):
        type(env)(render_mode="human")  # (gym.make would wrap it in its HumanRendering)


def test_the_state_wrapper_adds_the_state_to_any_mujoco_env_and_plans():
    """MujocoStateObservation on a stock env made by the user: the Dict observation, its model, and MPQ on it."""
    wrapped = MujocoStateObservation(gym.make(GYM_ENV))
    obs, _ = wrapped.reset(seed=0)
    assert set(obs) == {"observation", "state"} and obs["state"].dtype == np.float64
    model_env_kwargs = {"env_id": GYM_ENV, "dynamics": "true"}  # no uncertain parameters: the true model
    model = MPQ("MlpPolicy", wrapped, model_env="MPQ/GymMujoco-v0", model_env_kwargs=model_env_kwargs, horizon=2, n_samples=4)
    assert isinstance(model.planner.model, GymMujocoModel) and model.planner.model.env_id == GYM_ENV
    action, _ = model.predict(obs)
    assert action.shape == wrapped.action_space.shape


def test_closing_the_model_or_its_env_stops_the_rollout_threads():
    model = MPQ("MlpPolicy", "MPQ/BallInCupSparse-v1", horizon=2, n_samples=4)
    obs, _ = gym.make("MPQ/BallInCupSparse-v1").reset(seed=0)
    model.predict(obs)
    assert model.planner.model._rollout_threads is not None  # the persistent thread pool
    model.close()
    assert model.planner.model._rollout_threads is None
    env = gym.make("MPQ/FrankaDrawerOpen-v1").unwrapped
    franka = env.make_model()
    start = env.reset(seed=0)[0]["state"]
    franka.rollout(np.stack([start, start]), np.zeros((2, 1, *env.action_space.shape)))
    env.close()
    assert franka._rollout_threads is None
    for env_id in (GYM_ENV, "InvertedDoublePendulum-v5"):  # vectorized, and clone-and-step
        wrapped = gym.make("MPQ/GymMujoco-v0", env_id=env_id, n_threads=2)
        stock = wrapped.get_wrapper_attr("make_model")()
        stock.rollout(np.zeros((2, stock.state_dim)), np.zeros((2, 1, *wrapped.action_space.shape)))
        wrapped.close()
        assert (stock._rollout_threads if isinstance(stock, GymMujocoModel) else stock._executor) is None
