"""BallInCupSparse: the batched model is the env, the paper's parameters and ranges, sparse cost and success."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mpq_envs  # noqa: F401
from mpq_envs.ball_in_cup import PARAMETERS, BallInCupModel, BallInCupSparseEnv, action_space, build_model
from mpq_envs.mujoco_model import MujocoModel
from sb3_mpq import MPQ
from sb3_mpq.defaults import task_settings

ENV_ID = "MPQ/BallInCupSparse-v1"


def env_rollouts(env, seeds, actions):
    """Start states, costs (B, H) and the features of s_{H-1} from stepping the env with open-loop actions."""
    starts, costs, features = [], [], []
    for seed, sequence in zip(seeds, actions, strict=True):
        obs, _ = env.reset(seed=seed)
        starts.append(obs["state"])
        step_costs = []
        for t, action in enumerate(sequence):
            if t == len(sequence) - 1:
                features.append(obs["observation"])
            obs, reward, _, _, _ = env.step(action)
            step_costs.append(-reward)
        costs.append(step_costs)
    return np.array(starts), np.array(costs), np.array(features)


@pytest.mark.parametrize("dynamics", ["true", {"ball_mass": 0.3, "string_stiffness": 1.0}])
def test_model_reproduces_the_env(dynamics):
    env = gym.make(ENV_ID, dynamics=dynamics)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(8, 60, 2))  # (B, H, A), 1.2 s
    starts, costs, features = env_rollouts(env, range(8), actions)
    model_costs, model_features, _ = BallInCupModel(dynamics, n_threads=2).rollout(starts, actions)
    np.testing.assert_array_equal(model_costs, costs)
    np.testing.assert_array_equal(model_features, features)
    assert (costs == 0).any() and (costs == 1).any()  # some steps with the ball in the cup, some without


def test_observation_and_state_sizes_and_env_checker():
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=0)
    assert obs["observation"].shape == (12,) and obs["state"].shape == (11,)  # time, qpos (5), qvel (5)
    assert env.unwrapped.model.opt.timestep == 0.01 and env.unwrapped.dt == pytest.approx(0.05)
    assert info["is_success"] is False and info["ball_below_rim"] in (True, False)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("control_step, steps", [(0.02, 200), (0.04, 100), (0.05, 80)])
def test_episodes_last_their_max_episode_steps_at_any_control_step_and_the_model_steps_as_the_env(control_step, steps):
    assert gym.spec(ENV_ID).max_episode_steps == 80  # 4 s at the default 0.05 s
    env = gym.make(ENV_ID, control_step=control_step, max_episode_steps=steps)
    env.reset(seed=0)
    for step in range(1, steps + 1):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert not terminated and truncated == (step == steps)
    assert env.unwrapped.data.time == pytest.approx(4.0)
    model = env.unwrapped.make_model()
    assert model.frame_skip == round(control_step / 0.01) and model.dt == pytest.approx(control_step)
    actions = np.random.default_rng(1).uniform(-1, 1, size=(3, 10, 2))
    starts, costs, features = env_rollouts(gym.make(ENV_ID, control_step=control_step), range(3), actions)
    model_costs, model_features, _ = BallInCupModel("true", control_step, n_threads=1).rollout(starts, actions)
    np.testing.assert_array_equal(model_costs, costs)
    np.testing.assert_array_equal(model_features, features)


@pytest.mark.parametrize("task", ["BallInCupSparse", "FrankaDrawerOpen"])
def test_the_archived_runs_ids_make_v1_and_say_they_are_out_of_date(task):
    """The -v0 ids, which the archived runs and trained_agents/ name, make the -v1 env with its episode length."""
    old, new = f"MPQ/{task}-v0", f"MPQ/{task}-v1"
    assert gym.spec(old).entry_point == gym.spec(new).entry_point
    assert gym.spec(old).max_episode_steps == gym.spec(new).max_episode_steps
    with pytest.warns(DeprecationWarning, match="out of date"):
        assert type(gym.make(old).unwrapped) is type(gym.make(new).unwrapped)


def test_a_control_step_off_the_physics_grid_is_refused_and_so_is_a_model_of_another_time_scale():
    for bad in (0.025, 0.0, -0.02, float("nan")):
        with pytest.raises(ValueError, match="control_step must be a positive multiple of the physics step"):
            gym.make(ENV_ID, control_step=bad)
    real = gym.make(ENV_ID, control_step=0.02)
    assert MPQ("MlpPolicy", real).planner.model.dt == pytest.approx(0.02)  # the model env from the real env's spec
    with pytest.raises(ValueError, match=r"steps 0.05 s per action, the real env 0.02 s"):
        MPQ("MlpPolicy", real, model_env=ENV_ID)


def test_the_cup_is_the_control_suites_and_starts_below_its_rim_need_a_swing():
    env = BallInCupSparseEnv()
    cup = env.model.body("cup").id
    assert env.model.body_subtreemass[cup] == pytest.approx(0.065, abs=0.002)  # five capsules of density 1000
    below = []
    for seed in range(40):
        obs, info = env.reset(seed=seed)
        ball_z = env.layout.ball_position(obs["state"])[1]
        assert info["ball_below_rim"] == (ball_z < 0.6)  # the rim: the cup body's origin, at z = 0.6 at rest
        below.append(info["ball_below_rim"])
    assert 0.3 < np.mean(below) < 0.9  # the Suite's start box spans the rim


def ball_in_cup_state(env: BallInCupSparseEnv) -> np.ndarray:
    env.reset(seed=0)
    env.data.qpos[:] = 0.0
    env.data.qpos[env.layout.ball[1] - 1] = 0.55 - 0.2 - 0.02  # ball just above the cup's target centre
    mujoco.mj_forward(env.model, env.data)
    return env._get_obs()["state"]


def test_sparse_cost_and_success():
    env = gym.make(ENV_ID)
    state = ball_in_cup_state(env.unwrapped)
    obs, info = env.reset(options={"state": state})
    assert info["is_success"] is True
    obs, reward, terminated, truncated, info = env.step(np.zeros(2))
    assert reward == 0.0 and info["is_success"] is True and not terminated
    obs, _ = env.reset(seed=1)
    assert env.unwrapped.layout.in_cup(obs["state"]) == False  # noqa: E712  (random starts hang below the cup)
    _, reward, _, _, info = env.step(np.zeros(2))
    assert reward == -1.0 and info["is_success"] is False


def test_paper_parameters_and_biased_ranges():
    model = BallInCupModel("true").model
    ball = model.body("ball").id
    assert model.body_mass[ball] == 0.058
    np.testing.assert_array_equal(model.body_inertia[ball], 1.47e-5)
    assert model.tendon_stiffness[model.tendon("string").id] == 0.05
    biased = BallInCupModel("biased", seed=0)
    copies = biased.models_for(200)
    for parameter, values in [
        ("ball_mass", [m.body_mass[ball] for m in copies]),
        ("ball_inertia", [m.body_inertia[ball][0] for m in copies]),
        ("string_stiffness", [m.tendon_stiffness[0] for m in copies]),
    ]:
        low, high = next(p.biased_range for p in PARAMETERS if p.name == parameter)
        assert low <= min(values) and max(values) <= high, parameter
        assert len(set(values)) == 200, parameter  # a fresh draw per rollout
    first_masses = [float(m.body_mass[ball]) for m in copies]
    again = [float(m.body_mass[ball]) for m in biased.models_for(200)]  # the next planning step: fresh draws
    assert len(set(again)) == 200 and not set(again) & set(first_masses)


@pytest.mark.parametrize("redraw_fraction", [1.0, 0.1])
def test_a_target_batch_shares_draws_but_never_within_one_start_state(redraw_fraction):
    n_states, n_samples, max_copies = 10, 36, 50  # 360 rollouts, 50 draws
    model = MujocoModel(
        build_model(),
        2,
        action_space(),
        12,
        seed=0,
        parameters=PARAMETERS,
        dynamics="biased",
        max_model_copies=max_copies,
        redraw_fraction=redraw_fraction,
    )
    for _ in range(2):  # the first call makes the copies, the second reuses them
        models = model.models_for(n_states * n_samples)
        assert len(models) == n_states * n_samples and len({id(m) for m in models}) == max_copies
        for state in range(n_states):  # the planner's rollouts are state-major: N consecutive samples per start state
            block = models[state * n_samples : (state + 1) * n_samples]
            assert len({id(m) for m in block}) == n_samples


def ball_masses(models) -> list[float]:
    ball = models[0].body("ball").id
    return [float(m.body_mass[ball]) for m in models]


def test_a_redraw_fraction_renews_that_share_of_each_call_and_reuses_the_rest_at_random():
    model = BallInCupSparseEnv(dynamics="biased", redraw_fraction=0.25).make_model(seed=0)
    (mass,) = [p for p in PARAMETERS if p.name == "ball_mass"]
    first = ball_masses(model.models_for(200))
    assert len(set(first)) == 200  # the copies made by a call are all drawn, none keeps the template's value
    second = ball_masses(model.models_for(200))
    assert len(set(second)) == 200 and len(set(second) - set(first)) == 50  # ceil(0.25 * 200) new draws
    reused = [m for m in second if m in first]
    assert reused != [m for m in first if m in second]  # picked at random, not in the order of the last call
    command = ball_masses(model.models_for(36))  # one planning command: 36 of the 200 copies, 9 of them redrawn
    assert len(set(command)) == 36 and len(set(command) - set(second)) == 9
    assert all(mass.biased_range[0] <= m <= mass.biased_range[1] for m in first + second + command)


@pytest.mark.parametrize("env_id", ["MPQ/BallInCupSparse-v1", "MPQ/FetchPushBlock-v0", "MPQ/FrankaDrawerOpen-v1"])
def test_every_task_passes_its_redraw_fraction_to_its_model_and_refuses_a_bad_one(env_id):
    assert gym.make(env_id, dynamics="biased", redraw_fraction=0.5).unwrapped.make_model().model_pool.redraw_fraction == 0.5
    assert gym.make(env_id).unwrapped.make_model().model_pool.redraw_fraction == 1.0  # fresh draws unless asked
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match=r"redraw_fraction must be in \(0, 1\]"):
            gym.make(env_id, redraw_fraction=bad)


@pytest.mark.parametrize("parameter", [p for p in PARAMETERS], ids=lambda p: p.name)
def test_each_parameter_changes_the_physics(parameter):
    env = BallInCupSparseEnv()
    state = ball_in_cup_state(env)  # in the cup: mass, inertia (rolling contact) and the string all matter
    controls = np.repeat(np.random.default_rng(0).uniform(-1, 1, size=(1, 30, 2)), 2, axis=1)
    finals = []
    for value in parameter.biased_range:
        states, _ = BallInCupModel({parameter.name: value}, n_threads=1).physics_rollout(state[None], controls)
        finals.append(states[0, -1].copy())
    assert np.abs(finals[0] - finals[1]).max() > 1e-3


def test_bad_dynamics():
    with pytest.raises(ValueError, match="known ones"):
        BallInCupSparseEnv(dynamics={"cup_mass": 1.0})
    with pytest.raises(ValueError, match="'true', 'biased'"):
        BallInCupSparseEnv(dynamics="randomized")


def test_paper_defaults_and_mpq_learn_save_load(tmp_path):
    defaults = task_settings(ENV_ID)
    assert (defaults["horizon"], defaults["n_samples"], defaults["noise_cov"]) == (4, 36, 4.0)
    kwargs = dict(n_samples=8, learning_starts=20, batch_size=8, train_freq=1, gradient_steps=1)
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **kwargs).learn(60)
    assert model.horizon == 4 and model.planner.model.dynamics == "biased"
    model.save(tmp_path / "mpq")
    loaded = MPQ.load(tmp_path / "mpq", env=gym.make(ENV_ID))
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    action, _ = loaded.predict(obs)
    assert action.shape == (2,) and np.abs(action).max() <= 1.0


@pytest.mark.parametrize("resample, n_distinct", [("reset", 1), ("step", 6)])
def test_domain_randomization_draws_parameters_every_step(resample, n_distinct):
    env = BallInCupSparseEnv(dynamics="biased", resample=resample)
    env.reset(seed=0)
    masses = []
    for _ in range(6):
        env.step(np.zeros(2))
        masses.append(float(env.model.body_mass[env.model.body("ball").id]))
    assert len(set(masses)) == n_distinct
    assert all(0.0087 <= mass <= 0.87 for mass in masses)


def test_the_asset_is_the_model_the_env_steps():
    """The MJCF lives in envs/assets/ball_in_cup.xml; its timestep is the one control steps are multiples of, and the
    catch test reads the target and ball sizes from it."""
    from mpq_envs.ball_in_cup import ASSET, BallInCupLayout, build_model

    model = build_model()
    assert ASSET.is_file() and model.opt.timestep == 0.01  # the physics step the module's docstring states
    layout = BallInCupLayout(model)
    np.testing.assert_allclose(layout.catch_margin, [0.025, 0.025])  # the Suite's target box less the ball's radius
