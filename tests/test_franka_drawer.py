"""FrankaDrawerOpen: the batched model is the env, the 39 features, the paper's cost, randomized arm, success and the
damping / frictionloss distribution."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mpq_envs  # noqa: F401
from mpq_envs.franka_drawer import JOINTS, NOMINAL_ARM, FrankaDrawerModel, FrankaDrawerOpenEnv
from sb3_mpq import MPQ
from sb3_mpq.defaults import task_settings

ENV_ID = "MPQ/FrankaDrawerOpen-v1"


def scripted_pull(env, seed: int, n_steps: int):
    """Resolved-rate control to the handle, then backwards: start state, actions (H, 7), costs (H,), features of
    s_{H-1}, the final obs."""
    obs, _ = env.reset(seed=seed)
    model, data = env.unwrapped.model, env.unwrapped.data
    site = model.site("end_effector").id
    start, actions, costs = obs["state"], [], []
    for t in range(n_steps):
        features = obs["observation"]
        goal = features[3:6] + (np.zeros(3) if t < n_steps // 2 else np.array([-0.15, 0.0, 0.0]))
        relative = features[34:38]
        rotation_error = data.site_xmat[site].reshape(3, 3) @ (2 * relative[1:] * np.sign(relative[0]))
        jac_pos, jac_rot = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jac_pos, jac_rot, site)
        jac = np.vstack([jac_pos, jac_rot])[:, :7]
        error = np.concatenate([5 * (goal - features[0:3]), rotation_error])
        action = np.clip(jac.T @ np.linalg.solve(jac @ jac.T + 1e-3 * np.eye(6), error), -1, 1)
        actions.append(action)
        obs, reward, _, _, _ = env.step(action)
        costs.append(-reward)
    return start, np.array(actions), np.array(costs), features, obs


@pytest.mark.parametrize("n_threads", [1, 2])
def test_model_reproduces_the_env_through_grasp_and_pull(n_threads):
    env = gym.make(ENV_ID)
    runs = [scripted_pull(env, seed, 50) for seed in range(3)]
    starts, actions, costs, features, finals = zip(*runs, strict=True)
    assert all(final["state"][10] > 0.05 for final in finals)  # every drawer was pulled open: contact exercised
    model_costs, model_features, _ = FrankaDrawerModel("true", n_threads=n_threads).rollout(
        np.array(starts), np.array(actions)
    )
    np.testing.assert_allclose(model_costs, np.array(costs), rtol=0, atol=1e-12)
    np.testing.assert_allclose(model_features, np.array(features), rtol=0, atol=1e-12)


@pytest.mark.parametrize("control_step, steps", [(0.04, 100), (0.02, 200)])
def test_episodes_last_their_max_episode_steps_at_any_control_step_and_the_model_steps_as_the_env(control_step, steps):
    assert gym.spec(ENV_ID).max_episode_steps == 100  # 4 s at the default 0.04 s
    env = gym.make(ENV_ID, control_step=control_step, max_episode_steps=steps)
    env.reset(seed=0)
    for step in range(1, steps + 1):
        _, _, terminated, truncated, _ = env.step(np.zeros(7))
        assert not terminated and truncated == (step == steps)
    assert env.unwrapped.data.time == pytest.approx(4.0)
    start, actions, costs, features, _ = scripted_pull(env, 0, 20)
    model = env.unwrapped.make_model()
    assert model.dt == pytest.approx(control_step)
    model_costs, model_features, _ = FrankaDrawerModel("true", control_step=control_step).rollout(start[None], actions[None])
    np.testing.assert_allclose(model_costs[0], costs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(model_features[0], features, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="control_step must be a positive multiple of the physics step 0.004"):
        gym.make(ENV_ID, control_step=0.03)


def test_observation_cost_and_env_checker():
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=0)
    assert obs["observation"].shape == (39,) and obs["state"].shape == (21,)  # time, qpos 10, qvel 10
    assert env.spec.max_episode_steps == 100 and info["is_success"] is False
    obs, reward, _, _, _ = env.step(np.full(7, 0.3))
    f = obs["observation"]
    np.testing.assert_allclose(f[6:9], f[3:6] - f[0:3])
    assert f[33] == pytest.approx(np.linalg.norm(f[6:9]))
    assert f[38] == pytest.approx(2 * np.arccos(min(abs(f[34]), 1.0)))
    opening = obs["state"][10]
    assert f[29] == opening and f[31] == pytest.approx(abs(0.15 - opening)) and f[32] == pytest.approx(f[31] / 0.15)
    # The paper's cost: d(ee, handle) + 0.08 d_ang - 1 + d_drawer / d_max.
    assert -reward == pytest.approx(f[33] + 0.08 * f[38] - 1.0 + f[32])
    check_env(env.unwrapped, skip_render_check=True)


def test_arm_configuration_is_randomized_and_clear_of_the_cabinet():
    env = FrankaDrawerOpenEnv()
    arms = []
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        arm = obs["state"][1:8]
        assert np.abs(arm - NOMINAL_ARM).max() <= 0.15 and obs["state"][10] == 0.0  # drawer closed
        assert not env._touches_cabinet()
        arms.append(arm)
    assert len({tuple(a.round(6)) for a in arms}) == 5


def test_start_noise_widens_the_arm_configurations():
    spread = {}
    for noise in (0.15, 0.6):
        env = gym.make(ENV_ID, start_noise=noise)
        arms = np.array([env.reset(seed=seed)[0]["state"][1:8] for seed in range(20)])
        assert np.abs(arms - NOMINAL_ARM).max() <= noise and not env.unwrapped._touches_cabinet()
        spread[noise] = np.abs(arms - NOMINAL_ARM).max()
    assert spread[0.6] > 0.3
    with pytest.raises(ValueError, match="start_noise"):
        FrankaDrawerOpenEnv(start_noise=-0.1)


def test_success_is_the_drawer_within_1_cm_of_the_target():
    env = FrankaDrawerOpenEnv()
    obs, _ = env.reset(seed=0)
    for opening, success in [(0.145, True), (0.13, False)]:
        state = obs["state"].copy()
        state[10] = opening
        _, info = env.reset(options={"state": state})
        assert info["is_success"] is success


@pytest.mark.parametrize("convention, high", [("code", 1.21), ("caption", 1.01)])
def test_damping_and_frictionloss_draws_follow_table_1(convention, high):
    model = FrankaDrawerOpenEnv(dynamics="biased", bias_convention=convention).make_model(seed=0)
    dofs = model.model.jnt_dofadr[[model.model.joint(name).id for name in JOINTS]]
    damping, friction = [], []
    for _ in range(5):
        for copy in model.models_for(60):
            assert len(set(copy.dof_damping[dofs])) == 1  # one draw for the 8 joints
            damping.append(copy.dof_damping[dofs[0]])
            friction.append(copy.dof_frictionloss[dofs[0]])
    damping, friction = np.array(damping), np.array(friction)
    # code: mean 1.1 x 0.1, uniform within mean x (1 +- 10): [-0.99, 1.21]; caption: mean 0.1 x 0.1, +-10 x 0.1 about
    # it: [-0.99, 1.01]. Clipped at 0 either way (about half the draws).
    assert damping.min() == 0.0 and high - 0.1 < damping.max() <= high and friction.max() <= high
    assert 0.35 < np.mean(damping == 0.0) < 0.6 and 0.35 < np.mean(friction == 0.0) < 0.6


@pytest.mark.parametrize("parameter", ["damping", "frictionloss"])
def test_joint_parameters_change_the_motion(parameter):
    env = gym.make(ENV_ID)
    start, actions, _, _, _ = scripted_pull(env, 0, 30)
    costs = [FrankaDrawerModel({parameter: value}, n_threads=1).rollout(start[None], actions[None])[0] for value in (0, 1)]
    assert np.abs(costs[0] - costs[1]).max() > 1e-3


def test_domain_randomization_redraws_every_step():
    env = FrankaDrawerOpenEnv(dynamics="biased", resample="step")
    env.reset(seed=0)
    dof = env.model.jnt_dofadr[env.model.joint("drawer").id]
    draws = set()
    for _ in range(6):
        env.step(np.zeros(7))
        draws.add(float(env.model.dof_frictionloss[dof]))
    assert len(draws) >= 3  # about half the draws are clipped to 0


def test_paper_defaults_and_mpq_learns():
    defaults = task_settings(ENV_ID)
    planner = (defaults["horizon"], defaults["n_samples"], defaults["temperature"], defaults["n_target_iters"])
    assert planner == (10, 36, 0.05, 1)
    kwargs = dict(horizon=3, n_samples=6, learning_starts=8, batch_size=4, train_freq=1, gradient_steps=1)
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **kwargs).learn(12)
    assert model.planner.model.dynamics == "biased"
