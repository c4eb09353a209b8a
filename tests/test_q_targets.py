"""The Q-target schemes: replayed acting plans and warm-started targets against the paper's re-planning, and the
buffer that keeps the plans (sb3_mpq.buffers)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.env_util import make_vec_env

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ, SoftQ
from sb3_mpq.buffers import PlannedReplayBuffer
from sb3_mpq.planner import MPPIPlanner
from tests.test_planner import QuadraticModel

PENDULUM = "MPQ/PendulumSwingup-v0"
SMALL = dict(horizon=4, n_samples=8, learning_starts=20, batch_size=16, seed=0)


def test_replayed_samples_give_the_acting_free_energy_with_the_same_q():
    planner = MPPIPlanner(QuadraticModel([1.0, -0.5]), 3, 64, 1.0, 0.7, 0.5, 0.9, seed=0)
    q = lambda features, actions: (actions**2).sum(axis=1)  # noqa: E731
    result = planner.plan(np.zeros((5, 1)), None, q, n_iters=2, keep_samples=True)
    replayed = planner.softmin_of(result.samples, q)
    np.testing.assert_allclose(replayed.free_energy, result.free_energy, rtol=1e-12)
    other = planner.softmin_of(result.samples, lambda f, a: 2 * q(f, a))  # another Q: another free energy, no physics
    assert len(planner.model.calls) == 2 and (other.free_energy > result.free_energy).all()


def test_replayed_samples_from_a_shifted_mean_estimate_the_same_free_energy():
    # Two steps of 1/2 q a^2 (one running cost, one terminal Q) under the prior N(0, Sigma): F = lambda log(1 + q Sigma
    # / lambda) whatever mean the samples came from, the control cost being the importance weight.
    q, lam, cov = 1.0, 1.0, 1.0
    planner = MPPIPlanner(QuadraticModel([0.0], q=q), 2, 20_000, cov, lam, 0.5, 1.0, seed=0)
    terminal = lambda features, actions: 0.5 * q * (actions**2).sum(axis=1)  # noqa: E731
    expected = lam * np.log(1 + q * cov / lam)
    for shift in (0.0, 0.4, -0.6):
        mean = np.full((1, 2, 1), shift)
        samples = planner.plan(np.zeros((1, 1)), mean, terminal, keep_samples=True).samples
        np.testing.assert_allclose(planner.softmin_of(samples, terminal).free_energy, expected, rtol=0.03)


class EndsAtStepOne(QuadraticModel):
    """Unit costs; the rollouts of odd start states terminate at step 1 (their costs after it are 0)."""

    def rollout(self, states, actions):
        costs = np.ones(actions.shape[:2])
        terminated = np.zeros(actions.shape[:2], dtype=bool)
        ends = states[:, 0] % 2 == 1
        terminated[ends, 1] = True
        costs[ends, 2:] = 0.0
        return costs, states.copy(), terminated


def test_a_rollout_that_terminates_has_no_terminal_value():
    planner = MPPIPlanner(EndsAtStepOne([0.0]), 4, 3, 1e-6, 1.0, 0.5, 0.5, seed=0)  # tiny noise: the control cost ~ 0
    samples = planner.plan(np.array([[0.0], [1.0]]), None, lambda f, a: np.full(len(a), 100.0), keep_samples=True).samples
    assert samples.terminated.tolist() == [[False] * 3, [True] * 3]
    costs = planner.sample_costs(samples, lambda f, a: np.full(len(a), 100.0))
    np.testing.assert_allclose(costs[0], 1 + 0.5 + 0.25 + 0.125 * 100, atol=1e-4)  # c0 + g c1 + g^2 c2 + g^3 Q
    np.testing.assert_allclose(costs[1], 1 + 0.5, atol=1e-4)  # ended at step 1: c0 + g c1, no Q


def test_on_inverted_pendulum_a_falling_rollout_has_no_cost_after_its_fall_and_no_terminal_value():
    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5")
    model = MPQ("MlpPolicy", env, model_env_kwargs={"dynamics": "true"}, horizon=10, seed=0)
    start = env.reset(seed=0)[0]["state"]
    falling = start.copy()
    falling[2], falling[4] = 0.19, 5.0  # the pole near its limit, swinging out
    costs, _, terminated = model.planner.model.rollout(np.stack([start, falling]), np.zeros((2, 10, 1)))
    assert not terminated[0].any() and (costs[0] == -1).all()  # stays up: -1 a step
    k = int(np.argmax(terminated[1]))
    assert terminated[1].sum() == 1 and k < 9
    assert (costs[1, k:] == 0).all() and (costs[1, :k] == -1).all()  # the falling step earns nothing, nor after it
    big_q = lambda features, actions: np.full(len(actions), 50.0)  # noqa: E731
    samples = model.planner.plan(np.stack([start, falling]), None, big_q, keep_samples=True).samples
    assert samples.terminated[1].all()
    falling_costs = model.planner.sample_costs(samples, big_q)[1] - samples.control_costs[1]
    np.testing.assert_allclose(falling_costs, samples.path_costs[1])  # no terminal value added


def mpq(env=PENDULUM, **kwargs):
    return MPQ("MlpPolicy", env, **{**SMALL, **kwargs})


def test_every_transition_keeps_the_plan_made_at_its_next_state_truncated_ones_too():
    model = mpq(q_targets="replay")
    planned = []
    original = model.policy.plan

    def recording_plan(states, mean, episode_start=None, keep_samples=False):
        out = original(states, mean, episode_start, keep_samples)
        planned.append((states.copy(), out[2].mean.copy()))
        return out

    model.policy.plan = recording_plan
    model.learn(450)  # two episodes of 200 steps end by their time limit
    buffer = model.replay_buffer
    assert isinstance(buffer, PlannedReplayBuffer)
    has_plan = buffer.plan_arrays["has_plan"][: buffer.pos, 0]
    assert has_plan.all()  # the newest too: the next action is planned as its transition is stored
    for row in (10, 199, 250):  # row 199: the first episode's last transition, cut by its time limit
        states, mean = next((s, m) for s, m in planned if np.array_equal(s[0], buffer.next_observations["state"][row, 0]))
        np.testing.assert_allclose(buffer.plan_arrays["means"][row, 0], mean[0], rtol=1e-6)
    assert buffer.timeouts[199, 0] and buffer.dones[199, 0]


def test_replayed_targets_plan_nothing_when_every_row_has_its_plan():
    model = mpq(q_targets="replay", train_freq=(1, "episode"), gradient_steps=4)
    calls = []
    original = model.planner.plan
    model.planner.plan = lambda *args, **kwargs: calls.append(kwargs.get("for_value", False)) or original(*args, **kwargs)
    model.learn(400)  # the updates come after each episode, when the last transition's plan is kept too
    assert model._n_updates == 8 and not any(calls)  # no planner run for a target: acting calls only
    assert model.logger.name_to_value["train/q_target"] != 0


def test_replayed_targets_under_the_per_step_schedule_plan_nothing_and_act_as_often_as_they_step():
    model = mpq(q_targets="replay", train_freq=1, gradient_steps=1, learning_starts=1)
    calls = []
    original = model.planner.plan
    model.planner.plan = lambda *args, **kwargs: calls.append(kwargs.get("for_value", False)) or original(*args, **kwargs)
    model.learn(150)  # no episode ends: the newest transition has its plan when it is trained on
    assert model._n_updates == 149 and not any(calls)
    assert len(calls) == 151  # one acting plan a step, and the action after the last step, planned ahead
    assert model.logger.name_to_value["train/q_target"] != 0


@pytest.mark.parametrize("scheme", ["replay", "warm", "replan"])
def test_every_scheme_regresses_q_on_finite_targets_and_logs_its_cost(scheme):
    model = mpq(q_targets=scheme).learn(120)
    logged = model.logger.name_to_value
    assert model._n_updates > 0 and model.n_dropped_targets == 0
    assert logged["time/acting_ms_per_step"] > 0 and logged["time/update_ms_per_step"] > 0
    assert isinstance(model.replay_buffer, PlannedReplayBuffer) == (scheme != "replan")


def test_a_terminated_transitions_target_is_its_cost_and_needs_no_free_energy():
    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5")
    model = mpq(env=env, model_env_kwargs={"dynamics": "true"}, q_targets="replay", learning_starts=1)
    model.learn(60)
    buffer = model.replay_buffer
    ended = np.flatnonzero(buffer.dones[: buffer.pos, 0] * (1 - buffer.timeouts[: buffer.pos, 0]))
    assert len(ended) and not buffer.plan_arrays["has_plan"][ended, 0].any()  # never acted from, never planned
    data = buffer._get_samples(ended)
    free_energy, invalid = model._target_free_energies(data, model.policy.terminal_cost())
    assert (free_energy == 0).all() and not invalid.any()


def test_each_env_of_a_vec_env_keeps_its_own_plans():
    env = make_vec_env(PENDULUM, n_envs=2, seed=0)
    model = mpq(env=env, q_targets="replay").learn(100)
    buffer = model.replay_buffer
    has_plan = buffer.plan_arrays["has_plan"][: buffer.pos]
    assert has_plan.all()
    assert not np.array_equal(buffer.plan_arrays["means"][10, 0], buffer.plan_arrays["means"][10, 1])


def test_softq_replays_its_one_step_plans_with_its_target_network():
    model = SoftQ("MlpPolicy", PENDULUM, n_samples=8, learning_starts=20, batch_size=16, seed=0, q_targets="replay")
    model.learn(80)
    assert model.replay_buffer.plan_arrays["features"].shape[2:] == (8, 3) and model._n_updates > 0


def test_the_plans_grow_with_the_transitions_not_the_capacity():
    model = mpq(q_targets="replay", buffer_size=1_000_000)
    buffer = model.replay_buffer
    assert all(len(array) == 0 for array in buffer.plan_arrays.values())
    model.learn(50)
    assert len(buffer.plan_arrays["has_plan"]) == 1024  # the first block, not a million rows
    # N * (2 float64 costs + 1 flag + 4 * (F + A) float32) + 4 * H * A + 1 = 8 * (17 + 16) + 16 + 1
    assert buffer.plan_bytes_per_transition() == 8 * (17 + 4 * (3 + 1)) + 4 * 4 * 1 + 1


def test_a_saved_planned_buffer_loads_whole_and_keeps_only_the_rows_held(tmp_path):
    model = mpq(q_targets="replay").learn(90)
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    loaded = mpq(q_targets="replay")
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    for name, array in model.replay_buffer.plan_arrays.items():
        np.testing.assert_array_equal(loaded.replay_buffer.plan_arrays[name], array[: model.replay_buffer.pos + 1])
    assert (tmp_path / "buffer.pkl").stat().st_size < 1_000_000
    loaded.learn(30, reset_num_timesteps=False)  # and it trains on
    assert loaded.replay_buffer.pos == 120


def test_unknown_schemes_and_buffers_without_plans_are_refused():
    with pytest.raises(ValueError, match=r"q_targets must be one of \['replan', 'warm', 'replay'\]"):
        mpq(q_targets="cached")
    with pytest.raises(ValueError, match="only a PlannedReplayBuffer"):
        mpq(q_targets="replay", replay_buffer_class=DictReplayBuffer)


def test_warm_targets_run_one_iteration_from_the_mean_planned_at_s_prime():
    model = mpq(q_targets="warm", train_freq=(1, "episode"), gradient_steps=3)
    model.learn(200)
    calls = []
    original = model.planner.plan

    def recording(states, mean=None, terminal_cost=None, n_iters=1, for_value=False, keep_samples=False):
        calls.append((mean, n_iters, for_value))
        return original(states, mean, terminal_cost, n_iters, for_value, keep_samples)

    model.planner.plan = recording
    model.train(gradient_steps=3, batch_size=16)
    assert len(calls) == 3 and all(mean is not None and n_iters == 1 and for_value for mean, n_iters, for_value in calls)
    assert model.planner.model is not None and model.q_targets == "warm"


def test_the_tasks_declare_the_schemes_their_deciding_runs_chose():
    assert MPQ("MlpPolicy", PENDULUM).q_targets == "warm"
    assert MPQ("MlpPolicy", "MPQ/BallInCupSparse-v1").q_targets == "replay"
    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5")
    assert MPQ("MlpPolicy", env, model_env_kwargs={"dynamics": "true"}).q_targets == "replay"  # the generic default
