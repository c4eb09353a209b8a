"""FetchPushBlock: the batched model is gymnasium-robotics' FetchPush, the paper's features, block parameters and
ranges, cost and success."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mpq_envs  # noqa: F401
from mpq_envs.fetch_push import PARAMETERS, FetchPushBlockEnv, FetchPushModel
from sb3_mpq import MPQ
from sb3_mpq.defaults import task_settings

ENV_ID = "MPQ/FetchPushBlock-v0"


def scripted_push(env, seed: int, n_steps: int):
    """Drive the gripper behind the block, then push it toward the goal; the start state, the actions (H, 3) and
    the env's costs (H,) and features of s_{H-1}."""
    obs, _ = env.reset(seed=seed)
    start, actions, costs = obs["state"], [], []
    for t in range(n_steps):
        features = obs["observation"]
        gripper, block, goal = features[0:3], features[3:6], features[30:33]
        behind = block - 0.05 * (goal - block) / np.linalg.norm(goal - block)
        action = np.clip(((behind if t < n_steps // 2 else goal) - gripper) / 0.05, -1, 1)
        actions.append(action)
        obs, reward, _, _, _ = env.step(action)
        costs.append(-reward)
    return start, np.array(actions), np.array(costs), features


@pytest.mark.parametrize("n_threads", [1, 2])
def test_model_reproduces_gymnasium_robotics_pushes(n_threads):
    env = gym.make(ENV_ID)
    runs = [scripted_push(env, seed, 40) for seed in range(3)]
    starts, actions, costs, features = (np.array(x) for x in zip(*runs, strict=True))
    model_costs, model_features, _ = FetchPushModel("true", n_threads=n_threads).rollout(starts, actions)

    assert (np.abs(costs[:, -1] - costs[:, 0]) > 0.05).all()  # every block was pushed: contact is exercised
    # Before the gripper touches the block the model is the env to rounding; in contact the two agree to the
    # constraint solver's tolerance (1e-8 per step, amplified by the pushes).
    first_touch = np.argmax(np.abs(costs - costs[:, :1]) > 0, axis=1)
    for row, t in enumerate(first_touch):
        np.testing.assert_allclose(model_costs[row, :t], costs[row, :t], rtol=0, atol=1e-12)
    np.testing.assert_allclose(model_costs, costs, rtol=0, atol=2e-5)
    np.testing.assert_allclose(model_features, features, rtol=0, atol=2e-4)


def test_observation_is_the_papers_33_features_and_gymnasium_robotics_state():
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=0)
    assert obs["observation"].shape == (33,) and obs["state"].shape == (47,)  # time, qpos 22, qvel 21, goal 3
    assert env.spec.max_episode_steps == 100 and env.unwrapped.fetch.dt == pytest.approx(0.04)  # 4 s episodes
    for _ in range(5):
        obs, reward, _, _, info = env.step(np.array([0.5, -0.3, 0.1]))
    features = obs["observation"]
    fetch = env.unwrapped.fetch._get_obs()
    # gymnasium-robotics' 25 entries: ours swap its last two groups into the paper's order.
    ours_in_gym_order = np.concatenate([features[:20], features[22:25], features[20:22]])
    np.testing.assert_allclose(ours_in_gym_order, fetch["observation"], rtol=0, atol=1e-12)
    block, goal = features[3:6], features[30:33]
    np.testing.assert_array_equal(goal, fetch["desired_goal"])
    np.testing.assert_allclose(features[26:29], goal - block)
    assert features[29] == pytest.approx(np.linalg.norm(goal - block)) == pytest.approx(-reward)
    assert features[25] == pytest.approx(np.linalg.norm(block - features[0:3]))
    check_env(env.unwrapped, skip_render_check=True)


def test_block_and_goal_are_randomized_and_success_is_within_5_cm():
    env = FetchPushBlockEnv()
    blocks, goals = [], []
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        blocks.append(obs["observation"][3:6])
        goals.append(obs["observation"][30:33])
    assert len({tuple(b.round(6)) for b in blocks}) == 4 and len({tuple(g.round(6)) for g in goals}) == 4
    state = obs["state"].copy()
    for offset, success in [(0.04, True), (0.06, False)]:
        state[env.layout.goal] = state[env.layout.block] + np.array([offset, 0.0, 0.0])
        obs, info = env.reset(options={"state": state})
        assert info["is_success"] is success
        obs, reward, _, _, info = env.step(np.zeros(3))
        assert info["is_success"] is success and reward == pytest.approx(-offset, abs=1e-3)


@pytest.mark.parametrize("convention", ["code", "caption"])
def test_biased_draws_follow_table_1(convention):
    model = FetchPushBlockEnv(dynamics="biased", bias_convention=convention).make_model(seed=0)
    block_body, block_geom = model.model.body("object0").id, model.model.geom("object0").id
    masses, sliding, sizes = [], [], []
    for _ in range(8):  # 8 planning steps of 50 rollouts: the copies are reused with fresh draws
        copies = model.models_for(50)
        masses += [m.body_mass[block_body] for m in copies]
        sliding += [m.geom_friction[block_geom, 0] for m in copies]
        sizes += [m.geom_size[block_geom].copy() for m in copies]
    masses, sliding, sizes = np.array(masses), np.array(sliding), np.array(sizes)
    assert (sizes[:, 0] == sizes[:, 1]).all()
    if convention == "code":  # mean 1.35 x true, uniform within mean x (1 +- 0.45): [0.7425, 1.9575] x true
        for values, true in ((masses, 2.0), (sliding, 1.0), (sizes[:, 0], 0.025)):
            assert 0.7425 * true <= values.min() < 0.8 * true and 1.9 * true < values.max() <= 1.9575 * true
        assert 2.55 < np.mean(masses) < 2.85  # 2 kg x 1.35: no draw on a floor
    else:  # mean 0.35 x true, +-0.45 x true about it ([-0.1, 0.8] x true), clipped at the floors
        assert masses.min() == pytest.approx(0.02) and 1.4 < masses.max() <= 1.6
        assert sliding.min() == 0.0 and 0.7 < sliding.max() <= 0.8
        assert sizes.max() <= 0.8 * 0.025
        assert 0.6 < np.mean(masses) < 0.8  # 2 kg x 0.35, lifted a little by the floor
        assert 0.07 < np.mean(masses == 0.02) < 0.2  # (0.02 + 0.2) / 1.8 = 12 % of the masses on the floor


def test_the_env_draws_by_its_convention_too_and_refuses_an_unknown_one():
    env = FetchPushBlockEnv(dynamics="biased")
    block = env.model.body("object0").id
    masses = []
    for seed in range(20):
        env.reset(seed=seed)
        masses.append(float(env.model.body_mass[block]))
    assert 0.7425 * 2 <= min(masses) and max(masses) <= 1.9575 * 2
    with pytest.raises(ValueError, match="bias_convention must be one of"):
        FetchPushBlockEnv(bias_convention="paper")

    assert {p.name for p in PARAMETERS} == {
        "block_mass",
        "block_inertia",
        "block_sliding_friction",
        "block_torsional_friction",
        "block_rolling_friction",
        "block_size",
    }


@pytest.mark.parametrize("parameter", ["block_mass", "block_inertia", "block_size"])
def test_block_parameters_change_the_push(parameter):
    env = gym.make(ENV_ID)
    start, actions, _, _ = scripted_push(env, 1, 30)
    block_costs = []
    for value in (0.05, 0.8 * next(p.true for p in PARAMETERS if p.name == parameter)):
        costs, _, _ = FetchPushModel({parameter: value}, n_threads=1).rollout(start[None], actions[None])
        block_costs.append(costs[0])
    assert np.abs(block_costs[0] - block_costs[1]).max() > 1e-3


def test_domain_randomization_redraws_the_block_every_step():
    env = FetchPushBlockEnv(dynamics="biased", resample="step")
    env.reset(seed=0)
    masses = set()
    for _ in range(4):
        env.step(np.zeros(3))
        masses.add(float(env.model.body_mass[env.model.body("object0").id]))
    assert len(masses) == 4


def test_paper_defaults_and_mpq_learns():
    defaults = task_settings(ENV_ID)
    assert (defaults["horizon"], defaults["n_samples"], defaults["noise_cov"], defaults["temperature"]) == (10, 36, 3.0, 0.01)
    kwargs = dict(horizon=2, n_samples=4, learning_starts=6, batch_size=4, n_target_iters=1, train_freq=1, gradient_steps=1)
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **kwargs).learn(10)
    assert model.planner.model.dynamics == "biased" and model.replay_buffer.size() == 10


def test_mujoco_model_sensors_are_those_of_the_returned_states():
    model = FetchPushModel("true", n_threads=1)
    env = FetchPushBlockEnv()
    obs, _ = env.reset(seed=0)
    actions = np.full((1, 3, 3), 0.7)
    next_states, next_sensordata = model.env_step_trajectory(obs["state"][None, :-3], actions)
    data = mujoco.MjData(model.model)
    for t in range(3):
        mujoco.mj_setState(model.model, data, next_states[0, t], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_forward(model.model, data)
        np.testing.assert_allclose(next_sensordata[0, t], data.sensordata, rtol=0, atol=1e-12)


def test_block_friction_is_inert_under_mujocos_contact_rule():
    """MuJoCo gives a contact the larger friction of its two geoms; the table and fingers have at least the block's
    true friction, so Table 1's friction draws (at most 0.8 x true) change nothing (documented in fetch_push.py)."""
    env = gym.make(ENV_ID)
    start, actions, _, _ = scripted_push(env, 1, 30)
    low = {name: 0.0 for name in ("block_sliding_friction", "block_torsional_friction", "block_rolling_friction")}
    high = {"block_sliding_friction": 0.8, "block_torsional_friction": 0.004, "block_rolling_friction": 8e-5}
    costs = [FetchPushModel(values, n_threads=1).rollout(start[None], actions[None])[0] for values in (low, high)]
    np.testing.assert_array_equal(costs[0], costs[1])


def test_a_coarser_model_keeps_the_env_step_and_its_features():
    """model_substeps < 20: a cheaper planner model of the same 0.04 s steps; its features of a state are the env's,
    and over one env step it stays near the fine model (the block barely moves, the gripper follows the mocap)."""
    env = FetchPushBlockEnv(model_substeps=5)
    obs, _ = env.reset(seed=0)
    coarse, fine = env.make_model(), FetchPushBlockEnv().make_model()
    assert coarse.dt == fine.dt == pytest.approx(0.04) and coarse.frame_skip == 5
    actions = np.full((1, 3, 3), 0.5)
    (coarse_costs, coarse_features, _), (fine_costs, fine_features, _) = (
        m.rollout(obs["state"][None], actions) for m in (coarse, fine)
    )
    np.testing.assert_allclose(coarse_features, fine_features, atol=2e-2)
    np.testing.assert_allclose(coarse_costs, fine_costs, atol=5e-3)
    with pytest.raises(ValueError, match="substeps .* must be an integer >= 1"):
        FetchPushBlockEnv(model_substeps=0).make_model()


def test_the_task_contacts_model_pushes_the_block_as_the_full_one():
    """model_contacts="task": in the planner's model the robot collides with the table and the block only, and a push
    that moves the block moves it as with every contact; the env itself keeps them all."""

    env = FetchPushBlockEnv()  # the default
    obs, _ = env.reset(seed=0)
    task, full = env.make_model(), FetchPushBlockEnv(model_contacts="all").make_model()
    robot = np.array([task.model.body(int(b)).name.startswith("robot0:") for b in task.model.geom_bodyid])
    assert np.all(task.model.geom_contype[robot] == 0) and np.all(env.model.geom_contype[5:] == 1)
    layout = task.layout
    block, gripper = obs["state"][layout.block], env.data.site("robot0:grip").xpos.copy()
    toward = (block - gripper) / np.abs(block - gripper).max()
    actions = np.broadcast_to(0.5 * toward, (1, 25, 3))  # a push at the block, half speed, 1 s
    pushed = [m.env_step_trajectory(obs["state"][None, : m.physics_dim], actions)[0][0][:, layout.block] for m in (task, full)]
    moved = np.linalg.norm(pushed[1] - block, axis=1)
    assert moved.max() > 0.02
    at = int(np.argmax(moved > 0.02))  # the push has moved the block 2 cm: the two models within 5 mm of each other
    assert np.linalg.norm(pushed[0][at] - pushed[1][at]) < 5e-3
    with pytest.raises(ValueError, match="contacts must be 'all' or 'task'"):
        FetchPushBlockEnv(model_contacts="none").make_model()
