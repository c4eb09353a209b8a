"""Reliability: save / resume in a fresh process, determinism across processes, many envs, bad input, numerical
faults in the model or the Q-function, Ctrl-C during learn(), and counters that count what happened."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize
from task_checks import ENVS, build

import mpq_envs  # noqa: F401
from mpq_envs.gym_mujoco import EnvStepModel
from mpq_envs.mujoco_model import MujocoWarnings
from mpq_envs.pendulum import PendulumModel, PendulumSwingupEnv
from sb3_mpq import MPPI, MPQ, SoftQ

ENV_ID = "MPQ/PendulumSwingup-v0"
SMALL = dict(horizon=4, n_samples=8, learning_starts=50, batch_size=16)
FRESH_PROCESS = [sys.executable, str(Path(__file__).with_name("fresh_process.py"))]


def run_fresh(*args: str, timeout: float = 240) -> None:
    subprocess.run([*FRESH_PROCESS, *args], check=True, timeout=timeout)


def small_kwargs(model_class):
    if model_class is MPPI:
        return dict(horizon=4, n_samples=8)
    return {k: v for k, v in SMALL.items() if not (model_class is SoftQ and k == "horizon")}


# 1. Save / load / resume


@pytest.mark.parametrize("model_class", [MPQ, SoftQ, MPPI])
def test_save_load_resume_in_a_fresh_process(tmp_path, model_class):
    model = model_class("MlpPolicy", ENV_ID, seed=0, model_env_kwargs={"dynamics": {"m": 1.3}}, **small_kwargs(model_class))
    model.learn(120)
    model.save(tmp_path / "model.zip")
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    run_fresh(
        "load", model_class.__name__, str(tmp_path / "model.zip"), str(tmp_path / "buffer.pkl"), str(tmp_path / "out.npz")
    )
    loaded = np.load(tmp_path / "out.npz")

    for key, value in model.policy.state_dict().items():
        np.testing.assert_array_equal(loaded[f"param/{key}"], value.numpy(), err_msg=key)
    assert hasattr(model.policy, "optimizer") == (model_class is not MPPI)  # MPPI's policy is the planner alone
    optimizer_state = model.policy.optimizer.state_dict()["state"] if model_class is not MPPI else {}
    assert sum(k.startswith("optim/") for k in loaded.files) == sum(len(group) for group in optimizer_state.values())
    for group_index, group in optimizer_state.items():
        for key, value in group.items():
            np.testing.assert_array_equal(loaded[f"optim/{group_index}/{key}"], np.asarray(value))
    buffer = model.replay_buffer
    size = buffer.buffer_size if buffer.full else buffer.pos
    assert size == (1 if model_class is MPPI else 120)
    np.testing.assert_array_equal(loaded["buffer/state"], buffer.observations["state"][:size])
    np.testing.assert_array_equal(loaded["buffer/next_state"], buffer.next_observations["state"][:size])
    np.testing.assert_array_equal(loaded["buffer/actions"], buffer.actions[:size])
    np.testing.assert_array_equal(loaded["buffer/rewards"], buffer.rewards[:size])
    assert str(loaded["model_dynamics"]) == str({"m": 1.3, "l": 1.0})  # the model env rebuilt from saved settings
    from fresh_process import probe_actions

    np.testing.assert_array_equal(loaded["actions"], probe_actions(model))  # same reseed, same plans
    assert loaded["timesteps"].tolist() == [120, 180]  # learn(reset_num_timesteps=False) carries on


def test_a_run_killed_between_checkpoints_resumes_in_a_fresh_process_bit_for_bit(tmp_path):
    """A run with calibration and an evaluation callback dies mid-episode, 130 steps after its last checkpoint (no
    saving at the end: os._exit); a fresh process resumes it from that checkpoint. Its Q parameters, replay buffer
    (with the acting plans), calibrations, evaluations and next 20 planned actions equal a straight run's exactly:
    every generator the run draws from is checkpointed (torch, numpy's, the planner's, the model's draws,
    calibration's, the action space's) and the training env's episode in progress with them."""
    from fresh_process import CHECKPOINT_EVERY, CHECKPOINTED_STEPS

    stop_at = CHECKPOINT_EVERY + 130
    assert CHECKPOINT_EVERY < stop_at < 2 * CHECKPOINT_EVERY < CHECKPOINTED_STEPS and stop_at % 200  # mid-episode
    straight = subprocess.Popen([*FRESH_PROCESS, "checkpointed", str(tmp_path / "straight"), "0", str(tmp_path / "a.npz")])
    killed = subprocess.run([*FRESH_PROCESS, "checkpointed", str(tmp_path / "resumed"), str(stop_at), "-"], timeout=240)
    assert killed.returncode == 3  # it died, leaving the checkpoint of step 150
    run_fresh("checkpointed", str(tmp_path / "resumed"), "0", str(tmp_path / "b.npz"))
    assert straight.wait(timeout=240) == 0
    a, b = np.load(tmp_path / "a.npz"), np.load(tmp_path / "b.npz")
    assert a.files == b.files and any(key.startswith("buffer/plans/") for key in a.files)
    assert len(a["buffer/actions"]) == CHECKPOINTED_STEPS and len(a["next_actions"]) == 20
    assert str(a["calibration"]).count("prediction_error") == 2  # a refit after each episode, one after the resume
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


# 2. Determinism


@pytest.mark.parametrize("model_class", [MPQ])
def test_same_seed_gives_the_same_run_in_two_processes(tmp_path, model_class):
    from fresh_process import train

    # The two processes and the other seed's run here, all at once: each run is its own, whatever runs beside it.
    runs = [subprocess.Popen([*FRESH_PROCESS, "train", model_class.__name__, "3", str(tmp_path / f"{n}.npz")]) for n in "ab"]
    try:
        train(model_class.__name__, "4", str(tmp_path / "c.npz"))  # another seed: no second process needed to differ
        assert [run.wait(timeout=240) for run in runs] == [0, 0]
    finally:
        for run in runs:
            run.kill()
    first, second = np.load(tmp_path / "a.npz"), np.load(tmp_path / "b.npz")
    assert np.isfinite(first["losses"][60:]).all()  # updates from step 40 on: losses are real numbers
    for key in ("actions", "losses", "costs"):
        np.testing.assert_array_equal(first[key], second[key], err_msg=key)
    assert not np.array_equal(np.load(tmp_path / "c.npz")["actions"], first["actions"])


@pytest.mark.parametrize("env_id", list(ENVS))
@pytest.mark.parametrize("model_class", [MPQ, SoftQ, MPPI])
def test_the_same_seed_gives_the_same_run_on_every_env(model_class, env_id):
    runs = []
    for _ in range(2):
        model = build(model_class, env_id)
        if model_class is not MPPI:
            model.learn(8)  # transitions collected by planning, two gradient steps
        obs, _ = gym.make(env_id, **ENVS[env_id][0]).reset(seed=5)
        runs.append((model.policy.state_dict(), model.predict(obs, episode_start=np.ones(1, dtype=bool))[0]))
    (weights_a, action_a), (weights_b, action_b) = runs
    assert all(th.equal(weights_a[key], weights_b[key]) for key in weights_a)
    np.testing.assert_array_equal(action_a, action_b)


def test_planner_noise_ignores_global_random_state():
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL)
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    actions = []
    for global_seed in (1, 2):
        model.set_random_seed(9)  # also seeds the global generators: scramble them after it
        np.random.seed(global_seed)
        th.manual_seed(global_seed)
        actions.append(model.predict(obs, episode_start=np.array([True]))[0])
    np.testing.assert_array_equal(actions[0], actions[1])


# 3. Many envs


class CountingModel:
    """Wraps a model and records the batch shape of every rollout call."""

    def __init__(self, model):
        self.model = model
        self.calls: list[tuple[int, ...]] = []

    def __getattr__(self, name):
        return getattr(self.model, name)

    def rollout(self, states, actions):
        self.calls.append(actions.shape)
        return self.model.rollout(states, actions)


def test_one_planner_call_per_step_for_all_envs():
    env = make_vec_env(ENV_ID, n_envs=3, seed=0)
    model = MPQ("MlpPolicy", env, seed=0, **dict(SMALL, learning_starts=1000))  # no training: rollout calls only
    model.planner.model = CountingModel(model.planner.model)
    model.learn(30)
    assert model.num_timesteps == 30  # 10 steps of 3 envs
    # One batch per iteration, for each of the 10 steps and the step after them (planned ahead, its samples kept)
    assert model.planner.model.calls == [(3 * 8, 4, 1)] * 11 * model.n_iters


def test_each_envs_warm_start_resets_when_its_episode_ends():
    short = lambda: gym.make(ENV_ID, max_episode_steps=5)  # noqa: E731
    long = lambda: gym.make(ENV_ID, max_episode_steps=200)  # noqa: E731
    model = MPQ("MlpPolicy", DummyVecEnv([short, long]), seed=0, **SMALL)
    warm_starts = []
    original = model.policy.plan
    model.policy.plan = lambda states, state, *args, **kwargs: (
        warm_starts.append(None if state is None else np.copy(state.means)) or original(states, state, *args, **kwargs)
    )
    model.learn(10)  # 5 steps of 2 envs: env 0 ends its episode at the last step, and the next actions are planned
    assert np.all(warm_starts[-1][0] == 0)
    assert np.any(warm_starts[-1][1] != 0)


def test_subproc_vec_env_learn_and_evaluate():
    # "module:id" makes the worker processes import mpq_envs, which registers the MPQ/... ids there.
    env = make_vec_env(f"mpq_envs:{ENV_ID}", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    try:
        model = MPQ("MlpPolicy", env, seed=0, **SMALL).learn(120)
        assert model.num_timesteps == 120 and model.replay_buffer.pos == 60
        mean_reward, _ = evaluate_policy(model, env, n_eval_episodes=2)
        assert np.isfinite(mean_reward)
    finally:
        env.close()


# 4. Bad input


@pytest.fixture(scope="module")
def pendulum_model():
    return MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL)


@pytest.mark.parametrize(
    "observation, error, message",
    [
        (np.zeros(3), ValueError, "Dict observation with a 'state'"),
        ({"observation": np.zeros(3)}, ValueError, "Dict observation with a 'state'"),
        ({"state": np.zeros(3)}, ValueError, r"shape \(2,\)"),
        ({"state": np.zeros((2, 3))}, ValueError, r"\(n_envs, 2\)"),
        ({"state": np.zeros((2, 1, 2))}, ValueError, "shape"),
        ({"state": np.array(["a", "b"])}, TypeError, "numbers"),
    ],
)
def test_bad_observations_at_predict(pendulum_model, observation, error, message):
    with pytest.raises(error, match=message):
        pendulum_model.predict(observation)


class Float32StatePendulumEnv(PendulumSwingupEnv):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.observation_space["state"] = gym.spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)


class UnboundedPendulumEnv(PendulumSwingupEnv):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.action_space = gym.spaces.Box(-np.inf, np.inf, shape=(1,), dtype=np.float32)


gym.register("MPQTest/Float32StatePendulum-v0", entry_point=Float32StatePendulumEnv, max_episode_steps=200)
gym.register("MPQTest/UnboundedPendulum-v0", entry_point=UnboundedPendulumEnv, max_episode_steps=200)


def test_float32_state_warns():
    with pytest.warns(UserWarning, match="float64"):
        MPQ("MlpPolicy", "MPQTest/Float32StatePendulum-v0", model_env=ENV_ID, **SMALL)


def test_infinite_action_bounds_are_rejected():
    with pytest.raises(ValueError, match="finite"):
        MPQ("MlpPolicy", "MPQTest/UnboundedPendulum-v0", model_env=ENV_ID, **SMALL)


@pytest.mark.parametrize("noise_cov", [0.0, -1.0, [np.nan], np.inf])
def test_sigma_must_be_positive(noise_cov):
    with pytest.raises(ValueError, match="noise_cov"):
        MPQ("MlpPolicy", ENV_ID, noise_cov=noise_cov, **SMALL)


@pytest.mark.parametrize(
    "vec_normalize_kwargs, message",
    [
        (dict(), "normalizes observation\\['state'\\]"),
        (dict(norm_obs_keys=["observation"], norm_reward=False), "the observations \\['observation'\\]"),
        (dict(norm_obs=False), "the rewards"),
    ],
)
def test_vec_normalize_is_rejected(vec_normalize_kwargs, message):
    env = VecNormalize(make_vec_env(ENV_ID, n_envs=1), **vec_normalize_kwargs)
    with pytest.raises(ValueError, match=message):
        MPQ("MlpPolicy", env, **SMALL)
    model = MPQ("MlpPolicy", make_vec_env(ENV_ID, n_envs=1), **SMALL)
    with pytest.raises(ValueError, match="norm_obs=False, norm_reward=False"):
        model.set_env(env)


def test_vec_normalize_without_normalization_is_accepted():
    env = VecNormalize(make_vec_env(ENV_ID, n_envs=1), norm_obs=False, norm_reward=False)
    assert MPQ("MlpPolicy", env, **SMALL).learn(60).num_timesteps == 60


# 5. Numerical faults


class FaultyPendulumModel(PendulumModel):
    """Every 5th rollout's costs are NaN, every 7th diverges (NaN features), and start states with theta > 2.5
    fail in every rollout (all samples equally bad)."""

    def rollout(self, states, actions):
        costs, features, _ = super().rollout(states, actions)
        costs[::5] = np.nan
        features[::7] = np.nan
        failing = states[:, 0] > 2.5
        costs[failing], features[failing] = np.inf, np.nan
        return costs, features


class FaultyPendulumEnv(PendulumSwingupEnv):
    def make_model(self, seed=None):
        return FaultyPendulumModel(self.dynamics, seed=seed)


gym.register("MPQTest/FaultyPendulum-v0", entry_point=FaultyPendulumEnv, max_episode_steps=200)


@pytest.mark.parametrize("model_class", [MPQ, SoftQ])
def test_faulty_model_is_survived_counted_and_never_nan(tmp_path, model_class):
    env = gym.make(ENV_ID)
    kwargs = small_kwargs(model_class) | dict(model_env="MPQTest/FaultyPendulum-v0", learning_starts=20)
    model = model_class("MlpPolicy", env, seed=0, **kwargs)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    with pytest.warns(RuntimeWarning, match="inf or NaN"):
        model.learn(260)
    assert model.n_nonfinite_samples["rollout"] > 0 and model.n_nonfinite_samples["train"] > 0
    assert model.n_dropped_targets > 0  # next states with theta > 2.5: every sample failed
    assert all(th.isfinite(p).all() for p in model.policy.parameters())
    logged = model.logger.name_to_value
    assert logged["train/n_nonfinite_samples"] == model.n_nonfinite_samples["train"]
    assert logged["train/n_dropped_targets"] == model.n_dropped_targets
    assert np.isfinite(logged["train/q_loss"])
    actions = model.replay_buffer.actions[: model.replay_buffer.pos]
    assert np.isfinite(actions).all() and np.abs(actions).max() <= 1.0
    obs, _ = env.reset(options={"state": [3.0, 0.0]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once per model, not at every step
        action, _ = model.predict(obs)
    assert np.isfinite(action).all() and np.abs(action).max() <= 2.0


def test_nan_q_network_does_not_poison_the_plan():
    model = MPQ("MlpPolicy", ENV_ID, seed=0, **SMALL)
    with th.no_grad():
        model.policy.q_net.net[-1].bias.fill_(float("nan"))
    obs, _ = gym.make(ENV_ID).reset(seed=0)
    with pytest.warns(RuntimeWarning, match="zero weight"):
        action, _ = model.predict(obs)
    assert np.isfinite(action).all() and np.abs(action).max() <= 2.0
    assert model.n_nonfinite_samples["rollout"] == 8 * model.n_iters  # every sample of every iteration


# 7. Interrupts


def default_sigint() -> None:
    """In the child: Ctrl-C's default action, also when this test runs where SIGINT is ignored (a background job of a
    non-interactive shell: Python then installs no KeyboardInterrupt handler, and the child would never stop)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("model_class", [MPQ, MPPI])
def test_ctrl_c_during_learn_leaves_a_loadable_model(tmp_path, model_class):
    path = str(tmp_path / "interrupted.zip")
    process = subprocess.Popen(
        [*FRESH_PROCESS, "interrupt", model_class.__name__, path],
        stdout=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    watchdog = threading.Timer(300, process.kill)  # a child that never answers ends the readlines below (EOF)
    watchdog.start()
    try:
        assert process.stdout.readline().strip() == "training"
        process.send_signal(signal.SIGINT)
        saved = process.stdout.readline().strip()
        assert process.wait(timeout=120) == 0
    finally:
        watchdog.cancel()
        process.kill()
    timesteps = int(saved.removeprefix("saved at "))
    assert timesteps >= 150
    model = model_class.load(path, env=gym.make(ENV_ID))
    model.load_replay_buffer(path + ".buffer")
    assert model.num_timesteps == timesteps
    if model_class is MPQ:
        assert model.replay_buffer.pos in (timesteps - 1, timesteps)  # at most the step in flight is lost
    model.learn(20, reset_num_timesteps=False)
    assert model.num_timesteps == timesteps + 20


@pytest.mark.parametrize("what", ["model", "replay buffer"])
def test_ctrl_c_while_saving_finishes_the_file_then_interrupts(tmp_path, monkeypatch, what):
    """Ctrl-C landing inside a checkpoint's write (the moment rl-zoo3's Ctrl-C test once hit) still leaves a whole
    file, and then interrupts as a KeyboardInterrupt, which rl-zoo3 and users catch to save the model."""
    from stable_baselines3.common import save_util

    model = MPQ("MlpPolicy", ENV_ID, **SMALL, seed=0)
    model.learn(60)
    writer_module, writer = (th, "save") if what == "model" else (save_util.pickle, "dump")
    write = getattr(writer_module, writer)

    def ctrl_c_midway(*args, **kwargs):
        signal.raise_signal(signal.SIGINT)
        return write(*args, **kwargs)

    monkeypatch.setattr(writer_module, writer, ctrl_c_midway)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # also where pytest runs with SIGINT ignored
    path = tmp_path / "checkpoint"
    try:
        with pytest.raises(KeyboardInterrupt):
            model.save(path) if what == "model" else model.save_replay_buffer(path)
    finally:
        signal.signal(signal.SIGINT, previous)
    monkeypatch.undo()
    if what == "model":
        assert MPQ.load(path).num_timesteps == 60
    else:
        model.load_replay_buffer(path)
        assert model.replay_buffer.size() == 60


# 8. Honest counters: gradient steps taken, MuJoCo's warnings and silent resets

SMALL_FAULTS = dict(horizon=3, n_samples=8, learning_starts=10, batch_size=8, buffer_size=1000)


class AllTargetsDroppedModel(mpq_envs.pendulum.PendulumModel):
    def rollout(self, states, actions):
        costs, features, _ = super().rollout(states, actions)
        return np.full_like(costs, np.nan), features


class AllTargetsDroppedEnv(mpq_envs.pendulum.PendulumSwingupEnv):
    def make_model(self, seed=None):
        return AllTargetsDroppedModel(self.dynamics, seed=seed)


gym.register("MPQTest/AllNaN-v0", entry_point=AllTargetsDroppedEnv, max_episode_steps=200)


def test_n_updates_counts_gradient_steps_taken_not_minibatches_dropped(tmp_path):
    model = MPQ("MlpPolicy", ENV_ID, seed=0, model_env="MPQTest/AllNaN-v0", **SMALL_FAULTS)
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
    costs, features, _ = model.rollout(np.stack([diverging, obs["state"]]), np.zeros((2, 3, 1)))
    assert np.isnan(costs[0]).all() and np.isnan(features[0]).all()  # reset, so not this rollout's: zero weight
    assert np.isfinite(costs[1]).all() and np.isfinite(features[1]).all()
    assert model.n_warnings >= 1 and MujocoWarnings.count > before
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_diverging_mujoco_rollouts_are_counted_logged_and_not_logged_to_disk(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    env = gym.make("MPQ/BallInCupSparse-v1")
    model = MPPI("MlpPolicy", env, horizon=2, n_samples=4, seed=0)
    obs, _ = env.reset(seed=0)
    obs["state"][1:] = 1e30
    model.predict(obs)
    assert model.planner.model.n_warnings > 0
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(1)
    assert model.logger.name_to_value["rollout/n_model_warnings"] == model.planner.model.n_warnings
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_stock_mujoco_env_trains_on_sb3s_per_step_schedule_with_replayed_targets():
    """The schedule results/archive/stock_suite/RULE.md chose: a minibatch of 128 every step, its targets replayed."""
    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5")
    model = MPQ("MlpPolicy", env, model_env_kwargs={"dynamics": "true"}, horizon=2, n_samples=4)
    assert (model.train_freq.frequency, model.train_freq.unit.value) == (1, "step")
    assert (model.gradient_steps, model.batch_size, model.q_targets) == (1, 128, "replay")
