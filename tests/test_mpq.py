"""MPQ, SoftQ and MPPI through the SB3 API: learn, predict, evaluate, save/load, logs."""

import copy
import csv

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import configure

import mpq_envs  # noqa: F401
from sb3_mpq import MPPI, MPQ, SoftQ
from sb3_mpq.evaluation import discounted_costs, evaluate_records, paired_gain
from sb3_mpq.planner import PlanResult

ENV_ID = "MPQ/PendulumSwingup-v0"
SMALL = dict(horizon=4, n_samples=8, learning_starts=50, batch_size=16)


@pytest.mark.parametrize("model_class", [MPQ, SoftQ, MPPI])
def test_learn_and_predict(model_class):
    kwargs = dict(horizon=4, n_samples=8) if model_class is MPPI else dict(SMALL)
    if model_class is SoftQ:
        kwargs.pop("horizon")
    model = model_class("MlpPolicy", ENV_ID, seed=0, **kwargs).learn(250)
    assert model.num_timesteps == 250
    obs = model.env.reset()
    actions, _ = model.predict(obs)
    assert actions.shape == (1, 1) and np.all(np.abs(actions) <= 2.0)
    single_obs, _ = gym.make(ENV_ID).reset(seed=0)
    action, _ = model.predict(single_obs)
    assert action.shape == (1,)


def test_paper_defaults_and_model_env():
    model = MPQ("MlpPolicy", ENV_ID)
    assert (model.horizon, model.n_samples, model.noise_cov, model.temperature, model.step_size) == (8, 24, 4.0, 0.15, 0.5)
    assert model.gamma == 0.9 and model.n_target_iters == 3
    assert model.n_iters == 1 and MPPI("MlpPolicy", ENV_ID).n_iters == 1  # the paper's one iteration per step
    assert MPQ("MlpPolicy", ENV_ID, n_iters=3).n_iters == 3
    assert model.model_env == ENV_ID and model.model_env_kwargs == {"dynamics": "biased"}
    assert model.planner.model.dynamics == "biased"
    assert model.policy.q_net_target is None  # MPQ uses no target network
    assert SoftQ("MlpPolicy", ENV_ID).policy.q_net_target is not None
    assert SoftQ("MlpPolicy", ENV_ID).horizon == 1
    true_mppi = MPPI("MlpPolicy", ENV_ID, horizon=32, model_env_kwargs={"dynamics": "true"})
    assert true_mppi.planner.model.dynamics == "true" and true_mppi.planner.horizon == 32


@pytest.mark.parametrize("algo", [MPQ, SoftQ])
def test_the_papers_mujoco_tasks_train_after_every_episode_by_default(algo, tmp_path):
    """Algorithm 1's schedule (20 minibatches of 64 after every episode) on the MuJoCo tasks, where a Q target is an
    MPPI run: SB3's step-by-step default would take 10 to 100 times longer. The pendulum keeps SB3's; arguments win."""
    model = algo("MlpPolicy", "MPQ/BallInCupSparse-v1")
    assert (model.train_freq.frequency, model.train_freq.unit.value) == (1, "episode")
    assert (model.gradient_steps, model.batch_size) == (20, 64)
    model.save(tmp_path / "model")
    loaded = algo.load(tmp_path / "model")
    assert (loaded.train_freq, loaded.gradient_steps, loaded.batch_size) == (model.train_freq, 20, 64)
    pendulum = algo("MlpPolicy", ENV_ID)
    assert (pendulum.train_freq.frequency, pendulum.train_freq.unit.value, pendulum.gradient_steps) == (1, "step", 1)
    assert pendulum.batch_size == 128
    chosen = algo("MlpPolicy", "MPQ/BallInCupSparse-v1", train_freq=4, gradient_steps=2, batch_size=16)
    assert (chosen.train_freq.frequency, chosen.train_freq.unit.value) == (4, "step")
    assert (chosen.gradient_steps, chosen.batch_size) == (2, 16)
    # MPPI learns nothing: learn(n) takes n steps, not to the end of an episode.
    assert MPPI("MlpPolicy", "MPQ/BallInCupSparse-v1").learn(30).num_timesteps == 30


def test_default_q_network_is_the_papers():
    model = MPQ("MlpPolicy", ENV_ID)
    layers = list(model.policy.q_net.net)
    linear = [layer for layer in layers if isinstance(layer, th.nn.Linear)]
    assert [(layer.in_features, layer.out_features) for layer in linear] == [(4, 100), (100, 100), (100, 1)]
    assert sum(isinstance(layer, th.nn.Tanh) for layer in layers) == 2
    assert isinstance(model.policy.optimizer, th.optim.Adam)
    assert model.policy.optimizer.param_groups[0]["lr"] == 1e-3


def test_training_logs_q_loss_and_free_energy(tmp_path):
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(200, log_interval=1)  # one episode: 150 gradient steps
    with open(tmp_path / "progress.csv") as file:
        rows = list(csv.DictReader(file))
    columns = ["train/q_loss", "train/free_energy", "train/q_value", "train/q_target", "train/grad_norm"]
    for column in [*columns, "rollout/ep_rew_mean", "time/total_timesteps"]:
        assert rows[-1][column] != "", column
    assert np.isfinite(float(rows[-1]["train/q_loss"])) and float(rows[-1]["train/grad_norm"]) > 0
    assert float(rows[-1]["train/free_energy"]) > 0  # costs are positive, so is their soft value
    assert float(rows[-1]["train/q_target"]) > 0  # a cost plus the discounted free energy


def test_train_regresses_q_on_free_energy_targets():
    # y = c + gamma * (1 - done) * F(s'), with F from the planner at the batch's next states, n_target_iters iterations
    # (the paper's targets; tests/test_q_targets.py has the others).
    model = MPQ("MlpPolicy", ENV_ID, seed=0, q_targets="replan", **SMALL).learn(200)
    buffer = model.replay_buffer
    next_states = buffer.next_observations["state"][: buffer.pos, 0]
    calls = []

    def fake_plan(states, mean, terminal_cost, n_iters, for_value=False):
        assert for_value  # a target is a value: the planner may sample afresh for it (fresh_free_energy)
        calls.append((states, mean, n_iters))
        n_states = len(states)
        free_energy = np.sin(states[:, 0]) * 5.0 + 10.0  # a known function of s'
        return PlanResult(np.zeros((n_states, 4, 1)), free_energy, np.zeros(n_states, int), np.zeros(n_states, bool))

    model.planner.plan = fake_plan
    model.policy.optimizer.param_groups[0]["lr"] = 3e-3
    model.learning_rate = model.lr_schedule = lambda _: 3e-3
    model.train(gradient_steps=1500, batch_size=64)
    assert all(n_iters == model.n_target_iters and mean is None for _, mean, n_iters in calls)  # cold-started
    assert all(len(states) == 64 for states, _, _ in calls)  # one batched planner call per minibatch
    assert np.isin(calls[0][0][:, 0], next_states[:, 0]).all()

    obs = th.as_tensor(buffer.observations["observation"][: buffer.pos, 0])
    actions = th.as_tensor(buffer.actions[: buffer.pos, 0])
    target = -buffer.rewards[: buffer.pos, 0] + model.gamma * (np.sin(next_states[:, 0]) * 5.0 + 10.0)
    with th.no_grad():
        q = model.policy.q_net(obs, actions).squeeze(-1).numpy()
    assert np.sqrt(np.mean((q - target) ** 2)) < 0.2 * np.std(target)


def test_more_epochs_fit_the_same_targets_again_without_planning():
    # n_epochs > 1 buys gradient steps without planner calls: the later passes reuse the first pass's minibatches
    # and targets, so the Q-function ends closer to them; n_epochs = 1 is the paper's one step per target.
    model = MPQ("MlpPolicy", ENV_ID, seed=0, q_targets="replan", **SMALL).learn(200)
    start = copy.deepcopy((model.policy.state_dict(), model.policy.optimizer.state_dict(), model._n_updates))
    calls, samples = [], []

    def fake_plan(states, mean, terminal_cost, n_iters, for_value=False):
        calls.append(len(states))
        free_energy = np.sin(states[:, 0]) * 5.0 + 10.0  # a known function of s'
        return PlanResult(np.zeros((len(states), 4, 1)), free_energy, np.zeros(len(states), int), np.zeros(len(states), bool))

    def recording_sample(*args, original=model.replay_buffer.sample, **kwargs):
        samples.append(original(*args, **kwargs))
        return samples[-1]

    model.planner.plan, model.replay_buffer.sample = fake_plan, recording_sample
    errors = {}
    for n_epochs in (1, 4):
        model.policy.load_state_dict(start[0])
        model.policy.optimizer.load_state_dict(start[1])
        model._n_updates, model.n_epochs = start[2], n_epochs
        model.set_random_seed(3)  # the same minibatches for both
        calls.clear(), samples.clear()
        model.train(gradient_steps=5, batch_size=32)
        assert calls == [32] * 5  # one planner call per minibatch, whatever n_epochs
        assert model._n_updates - start[2] == 5 * n_epochs
        with th.no_grad():
            squared = []
            for data in samples:
                free_energy = th.sin(data.next_observations["state"][:, :1]) * 5.0 + 10.0
                target = -data.rewards + (1 - data.dones) * model.gamma * free_energy
                squared.append((model.policy.q_net(data.observations["observation"], data.actions) - target) ** 2)
            errors[n_epochs] = float(th.cat(squared).mean())
    assert errors[4] < 0.8 * errors[1]


def test_predict_episode_start_resets_the_warm_start():
    model = MPQ("MlpPolicy", ENV_ID, seed=0, horizon=4, n_samples=8)
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    model.set_random_seed(5)
    fresh, _ = model.predict(obs)
    _, state = model.predict(obs)
    _, state = model.predict(obs, state=state)  # a warm mean now
    model.set_random_seed(5)
    warm, _ = model.predict(obs, state=state)
    model.set_random_seed(5)
    reset, _ = model.predict(obs, state=state, episode_start=np.array([True]))
    np.testing.assert_array_equal(fresh, reset)
    assert not np.array_equal(fresh, warm)


def test_warm_start_travels_in_the_returned_state():
    """As RecurrentPPO's RNNStates: the state predict returns is the next call's warm start, and only that; without
    it every call plans cold (the policy keeps nothing between calls)."""
    from sb3_mpq.mpq.policies import PlannerState

    model = MPQ("MlpPolicy", ENV_ID, seed=0, horizon=4, n_samples=8)
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    model.set_random_seed(1)
    cold, state = model.predict(obs, episode_start=np.array([True]))
    assert isinstance(state, PlannerState) and state.means.shape == (1, 4, 1)
    np.testing.assert_array_equal(state.means[0, -1], 0.0)  # shifted: the prior's zero appended
    model.set_random_seed(1)
    again, _ = model.predict(obs)  # no state: cold again, whatever was planned before
    np.testing.assert_array_equal(cold, again)
    model.set_random_seed(1)
    warm, _ = model.predict(obs, state=state)
    assert not np.array_equal(cold, warm)


def test_many_envs_and_evaluate_policy():
    env = make_vec_env(ENV_ID, n_envs=2, seed=0)
    model = MPQ("MlpPolicy", env, seed=0, **SMALL).learn(200)
    assert model.num_timesteps == 200 and model._rollout_state.means.shape == (2, 4, 1)
    mean_reward, std_reward = evaluate_policy(model, make_vec_env(ENV_ID, n_envs=2, seed=1), n_eval_episodes=2)
    assert np.isfinite(mean_reward) and mean_reward < 0


def test_noise_smoothing_reaches_the_planner_and_survives_save_load(tmp_path):
    model = MPPI("MlpPolicy", ENV_ID, horizon=4, n_samples=8, noise_smoothing=0.8)
    assert model.planner.noise_smoothing == 0.8
    model.save(tmp_path / "mppi")
    assert MPPI.load(tmp_path / "mppi").planner.noise_smoothing == 0.8
    assert MPQ("MlpPolicy", ENV_ID, **SMALL).planner.noise_smoothing == 0.0  # the paper's white noise by default


@pytest.mark.parametrize("model_class", [MPQ, MPPI])
def test_the_authors_planner_options_reach_the_planner_and_survive_save_load(tmp_path, model_class):
    options = dict(clip_samples=False, noise_filter=[0.25, 0.8, 0.0], discount_control_cost=True, fresh_free_energy=True)
    model = model_class("MlpPolicy", ENV_ID, horizon=4, n_samples=8, planner_kwargs=options)
    model.save(tmp_path / "model")
    for planner in (model.planner, model_class.load(tmp_path / "model").planner):
        assert not planner.clip_samples and planner.noise_filter == (0.25, 0.8, 0.0)
        assert planner.discount_control_cost and planner.fresh_free_energy
    default = MPQ("MlpPolicy", ENV_ID, **SMALL).planner  # the paper's equations by default
    assert default.clip_samples and default.noise_filter is None
    assert not default.discount_control_cost and not default.fresh_free_energy
    # BallInCupSparse declares unclipped samples (measured); a caller's options are added to it, and can undo it.
    assert not model_class("MlpPolicy", "MPQ/BallInCupSparse-v1").planner.clip_samples
    mixed = model_class("MlpPolicy", "MPQ/BallInCupSparse-v1", planner_kwargs={"discount_control_cost": True}).planner
    assert not mixed.clip_samples and mixed.discount_control_cost
    assert model_class("MlpPolicy", "MPQ/BallInCupSparse-v1", planner_kwargs={"clip_samples": True}).planner.clip_samples
    with pytest.raises(ValueError, match=r"Unknown planner_kwargs \['clip'\]"):
        model_class("MlpPolicy", ENV_ID, planner_kwargs={"clip": False})


def test_cost_traces_are_the_rewards_of_the_episodes():
    """The per-step costs the pendulum results are analysed with are minus the rewards the env returned, per
    seeded episode, zero-padded after an episode ends; the discounted and undiscounted sums follow from them."""

    class RecordRewards(gym.Wrapper):
        def reset(self, **kwargs):
            self.rewards.append([])
            return self.env.reset(**kwargs)

        def step(self, action):
            obs, reward, terminated, truncated, info = self.env.step(action)
            self.rewards[-1].append(float(reward))
            return obs, reward, terminated, truncated, info

    env = RecordRewards(gym.make(ENV_ID, max_episode_steps=12))
    env.rewards = []
    records = evaluate_records(MPPI("MlpPolicy", ENV_ID, horizon=4, seed=0), env, [5, 6])
    traces, successes = records.traces, records.successes
    assert traces.shape == (2, 12) and not successes.any()
    np.testing.assert_array_equal(traces, -np.array(env.rewards))
    np.testing.assert_allclose(discounted_costs(traces, 1.0), traces.sum(axis=1))
    np.testing.assert_allclose(discounted_costs(traces, 0.5), (traces * 0.5 ** np.arange(12)).sum(axis=1))
    assert traces[0, 0] != traces[1, 0]  # the seeds give different start states


def test_evaluations_play_sacs_mean_action_not_a_sample_of_its_exploring_policy():
    """SB3's predict samples SAC's actions unless told deterministic=True: a test of SAC would score its exploration
    noise. Two evaluations on the same starts give the same episodes; sampled ones would not."""
    from stable_baselines3 import SAC

    env = gym.make(ENV_ID, max_episode_steps=20)
    sac = SAC("MultiInputPolicy", env, seed=0)
    first, second = (evaluate_records(sac, env, [5, 6]).traces for _ in range(2))
    np.testing.assert_array_equal(first, second)
    assert not np.array_equal(evaluate_records(sac, env, [5, 6], deterministic=False).traces, first)


def test_zero_initialized_q_adds_nothing_to_the_plan_until_it_learns(tmp_path):
    """With ``zero_init_output`` the untrained Q-function is 0 whatever its hidden layers, so the first plans use the
    model's costs alone (no random terminal value); the option survives save/load, and learning moves Q from 0."""
    env = gym.make(ENV_ID)
    kwargs = dict(horizon=4, seed=0, learning_starts=10, policy_kwargs={"zero_init_output": True})
    mpq, other_init = MPQ("MlpPolicy", ENV_ID, **kwargs), MPQ("MlpPolicy", ENV_ID, **kwargs)
    th.manual_seed(1)
    for layer in other_init.policy.q_net.net[:-1]:
        if isinstance(layer, th.nn.Linear):
            layer.reset_parameters()
    obs, _ = env.reset(seed=3)
    for _ in range(3):
        action, _ = mpq.predict(obs)
        np.testing.assert_array_equal(action, other_init.predict(obs)[0])
        obs, *_ = env.step(action)
    features = th.as_tensor(obs["observation"][None], dtype=th.float32)
    assert float(mpq.policy.q_net(features, th.zeros(1, 1))) == 0.0
    mpq.learn(30)
    assert float(mpq.policy.q_net(features, th.zeros(1, 1))) != 0.0
    mpq.save(tmp_path / "mpq")
    assert MPQ.load(tmp_path / "mpq").policy.zero_init_output


@pytest.mark.parametrize("model_class", [MPQ, SoftQ, MPPI])
@pytest.mark.parametrize("n_envs", [1, 3])
def test_the_policy_plans_as_sb3_calls_it(model_class, n_envs):
    """``model.policy.predict(obs, state, episode_start)`` is what ``model.predict`` does (SB3's delegation), for one
    env and a VecEnv, with the policy keeping each env's warm start and restarting it on ``episode_start``."""
    kwargs = dict(horizon=3, n_samples=8) if model_class is not SoftQ else dict(n_samples=8)
    model = model_class("MlpPolicy", ENV_ID, seed=0, **kwargs)
    obs = make_vec_env(ENV_ID, n_envs=n_envs, seed=0).reset()
    starts = np.ones(n_envs, dtype=bool)
    model.set_random_seed(3)
    by_model = [model.predict(obs, episode_start=starts)[0], model.predict(obs)[0]]
    model.set_random_seed(3)
    policy_actions, state = model.policy.predict(obs, episode_start=starts)
    by_policy = [policy_actions, model.policy.predict(obs)[0]]
    for expected, got in zip(by_model, by_policy, strict=True):
        assert got.shape == (n_envs, 1)
        np.testing.assert_array_equal(expected, got)
    assert state[0].shape == (n_envs, model.planner.horizon, 1)


def test_fixed_start_evaluation_keeps_the_best_model(tmp_path):
    """The paper's protocol as an SB3 callback: the same seeded starts at every evaluation (before training, then
    every eval_freq steps), logged, and the best model (success, then cost) saved."""
    from sb3_mpq.callbacks import FixedStartEvalCallback

    callback = FixedStartEvalCallback(
        gym.make(ENV_ID), seeds=2, eval_freq=200, best_model_save_path=str(tmp_path), log_path=str(tmp_path)
    )
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(400, callback=callback)
    log = np.load(tmp_path / "evaluations.npz")
    assert log["timesteps"].tolist() == [0, 200, 400] and log["seeds"].tolist() == [1000, 1001]
    costs = log["costs"].mean(axis=1)
    assert callback.best == (int(log["timesteps"][costs.argmin()]), 0.0, pytest.approx(costs.min()))
    assert model.logger.name_to_value["eval/mean_cost"] == pytest.approx(costs[-1])
    best = MPQ.load(tmp_path / "best_model")
    assert best.num_timesteps == callback.best[0]
    replay = evaluate_records(best, gym.make(ENV_ID), [1000, 1001]).costs
    assert replay.shape == (2,) and np.isfinite(replay).all()
    with pytest.raises(ValueError, match="give eval_env or env_id"):
        FixedStartEvalCallback().init_callback(model)  # only an rl-zoo3 run gives it one
    with pytest.raises(ValueError, match="not both"):
        FixedStartEvalCallback(gym.make(ENV_ID), env_id=ENV_ID)


def test_a_run_stopped_and_resumed_from_its_checkpoint_loses_nothing(tmp_path):
    """ResumableCheckpoint: the model, its replay buffer, the evaluations and the best model as they were at the
    checkpoint come back; the resumed run takes the gradient steps of one run straight through and keeps its
    evaluation schedule; only the newest checkpoint stays."""
    from sb3_mpq.callbacks import FixedStartEvalCallback, ResumableCheckpoint

    def run(folder, steps: int, resume: bool = False):
        evaluation = FixedStartEvalCallback(gym.make(ENV_ID), seeds=1, eval_freq=100, best_model_save_path=folder / "best")
        checkpoint = ResumableCheckpoint(100, folder / "checkpoints", callbacks=[evaluation])
        model = checkpoint.resume(MPQ, gym.make(ENV_ID)) if resume else MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL)
        model.learn(steps - model.num_timesteps, callback=[evaluation, checkpoint], reset_num_timesteps=False)
        return model, evaluation, checkpoint

    straight, straight_eval, _ = run(tmp_path / "straight", 300)
    first, first_eval, checkpoint = run(tmp_path / "split", 250)  # it stops between two evaluations
    assert sorted(path.name for path in (tmp_path / "split" / "checkpoints").iterdir()) == [
        "rl_model_250_steps.zip", "rl_model_replay_buffer_250_steps.pkl", "rl_model_run_250_steps.pkl",
        "rl_model_state_250_steps", "rl_model_state_250_steps.json",
    ]  # fmt: skip
    best_at_checkpoint = first_eval.best
    first.save(tmp_path / "split" / "best" / "best_model")  # as if a later best was saved, then the run stopped
    resumed, resumed_eval, _ = run(tmp_path / "split", 300, resume=True)
    assert resumed_eval.history[0][0] == 0 and resumed_eval.best[0] in (best_at_checkpoint[0], 300)
    assert [steps for steps, _ in resumed_eval.history] == [steps for steps, _ in straight_eval.history] == [0, 100, 200, 300]
    assert resumed._n_updates == straight._n_updates and resumed.replay_buffer.size() == straight.replay_buffer.size() == 300
    assert MPQ.load(tmp_path / "split" / "best" / "best_model").num_timesteps == resumed_eval.best[0]
    with pytest.raises(ValueError, match="save_freq .* must be an integer >= 1"):
        ResumableCheckpoint(0, tmp_path)


def test_a_checkpoint_is_due_at_the_first_rollout_end_past_each_multiple(tmp_path):
    """Rollouts of 3 steps end at 99 and 102: the checkpoint every 100 steps is written at 102, and one at the end."""
    from sb3_mpq.callbacks import ResumableCheckpoint

    checkpoint, saved = ResumableCheckpoint(100, tmp_path), []
    save = checkpoint.save
    checkpoint.save = lambda: (saved.append(checkpoint.num_timesteps), save())[1]
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **dict(SMALL, train_freq=3)).learn(110, callback=checkpoint)
    assert saved == [102, model.num_timesteps] and model.num_timesteps >= 110


def test_paired_gain_is_the_mean_difference_with_its_standard_error_and_refuses_unpaired_results():
    a, b = np.array([[1.0, 0.0, 1.0], [1.0, 1.0, 0.0]]), np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    gain, error, n = paired_gain(a, b)
    assert (gain, n) == (pytest.approx(2 / 6), 6)
    assert error == pytest.approx(np.std([1, 0, 0, 0, 1, 0], ddof=1) / np.sqrt(6))
    with pytest.raises(ValueError, match="same episodes"):
        paired_gain(a, b[:, :2])


def test_model_env_kwargs_reach_the_planners_model_only():
    """model_env_kwargs configure the env the planner's model is built from, never the real system it acts on."""
    real = gym.make("MPQ/BallInCupSparse-v1")
    model = MPQ("MlpPolicy", real, model_env_kwargs={"dynamics": "biased", "redraw_fraction": 0.5}, horizon=2, n_samples=4)
    assert model.planner.model.model_pool.redraw_fraction == 0.5
    acted_on = model.get_env().envs[0].unwrapped
    assert acted_on is real.unwrapped and acted_on.redraw_fraction == 1.0 and acted_on.dynamics == "true"
    unsaid = MPQ("MlpPolicy", real, model_env_kwargs={"redraw_fraction": 0.5}, horizon=2, n_samples=4)
    assert unsaid.model_env_kwargs == {"dynamics": "biased", "redraw_fraction": 0.5}  # biased unless told otherwise
    with pytest.raises(ValueError, match=r"redraw_fraction must be in \(0, 1\]"):  # refused where it goes
        MPQ("MlpPolicy", real, model_env_kwargs={"dynamics": "biased", "redraw_fraction": 2}, horizon=2, n_samples=4)
