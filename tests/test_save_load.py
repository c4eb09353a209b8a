"""Save and load, as SB3's tests/test_save_load.py: every algorithm on every registered env keeps its settings, its
Q-network, its planner's model and its next plan."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from task_checks import ENVS, SETTINGS, build

import mpq_envs  # noqa: F401
from sb3_mpq import MPPI, MPQ, SoftQ

PENDULUM = "MPQ/PendulumSwingup-v0"
SMALL = dict(horizon=4, n_samples=8, learning_starts=50, batch_size=16)


def test_every_registered_env_is_covered():
    """Every MPQ/ env class is saved and loaded below (the stock suite's ids are MPQ/GymMujoco-v0's class)."""
    registered = {env_id for env_id in gym.registry if env_id.startswith("MPQ/")}
    assert set(ENVS) <= registered
    assert {gym.spec(env_id).entry_point for env_id in registered} == {gym.spec(env_id).entry_point for env_id in ENVS}


def test_every_registered_env_ends_its_episodes_at_its_specs_max_episode_steps():
    """Tools read a made env's spec.max_episode_steps: every MPQ/ id registers one, but the adapter of any MuJoCo id,
    MPQ/GymMujoco-v0, whose made env's spec gives the wrapped id's."""
    for env_id in (env_id for env_id in gym.registry if env_id.startswith("MPQ/") and env_id != "MPQ/GymMujoco-v0"):
        assert gym.spec(env_id).max_episode_steps, env_id
    env = gym.make("MPQ/GymMujoco-v0", env_id="Reacher-v5")
    assert env.spec.max_episode_steps == gym.spec("Reacher-v5").max_episode_steps == 50
    env.reset(seed=0)
    assert [env.step(env.action_space.sample())[3] for _ in range(50)][-1]  # truncated at the 50th step


@pytest.mark.parametrize("env_id", list(ENVS))
@pytest.mark.parametrize("model_class", [MPQ, SoftQ, MPPI])
def test_a_saved_model_loads_with_its_settings_and_plans_the_same(model_class, env_id, tmp_path):
    model = build(model_class, env_id)
    if model_class is not MPPI:
        model.learn(8)  # two gradient steps: a Q-network that is not the initial one
    model.save(tmp_path / "model")
    env = gym.make(env_id, **ENVS[env_id][0])
    loaded = model_class.load(tmp_path / "model", env=env)
    for name in SETTINGS:
        assert getattr(loaded, name) == getattr(model, name), name
    assert loaded.planner.model.dynamics == model.planner.model.dynamics
    saved_weights, loaded_weights = model.policy.state_dict(), loaded.policy.state_dict()
    assert saved_weights.keys() == loaded_weights.keys()
    for key, value in saved_weights.items():
        th.testing.assert_close(loaded_weights[key], value)
    obs, _ = env.reset(seed=0)
    actions = []
    for agent in (model, loaded):
        agent.set_random_seed(1)
        actions.append(agent.predict(obs, episode_start=np.ones(1, dtype=bool))[0])
    np.testing.assert_allclose(actions[0], actions[1], rtol=0, atol=1e-6)
    assert env.action_space.contains(actions[0].astype(env.action_space.dtype))


@pytest.mark.parametrize("model_class", [MPQ, SoftQ, MPPI])
def test_explicit_model_dynamics_and_every_setting_survive_save_load(tmp_path, model_class):
    kwargs = dict(horizon=4, n_samples=8, temperature=0.2) if model_class is MPPI else dict(SMALL, temperature=0.2, n_epochs=2)
    if model_class is SoftQ:
        kwargs.pop("horizon")
    model = model_class("MlpPolicy", PENDULUM, seed=0, model_env_kwargs={"dynamics": {"m": 1.2}}, **kwargs).learn(120)
    model.save(tmp_path / "model.zip")
    obs, _ = gym.make(PENDULUM).reset(seed=3)

    for env in [None, gym.make(PENDULUM)]:
        loaded = model_class.load(tmp_path / "model.zip", env=env)
        settings = ["horizon", "n_samples", "noise_cov", "temperature", "step_size", "gamma", "n_iters", "n_target_iters"]
        for name in [*settings, "n_epochs"]:
            assert getattr(loaded, name) == getattr(model, name), name
        assert loaded.model_env_kwargs == {"dynamics": {"m": 1.2}}
        assert loaded.planner is not None and loaded.planner.model.dynamics == {"m": 1.2, "l": 1.0}
        for key, value in model.policy.state_dict().items():
            th.testing.assert_close(loaded.policy.state_dict()[key], value)
        actions = []
        for agent in (model, loaded):
            agent.set_random_seed(11)
            actions.append(agent.predict(obs, episode_start=np.array([True]))[0])
        np.testing.assert_array_equal(actions[0], actions[1])


def test_loaded_model_keeps_learning(tmp_path):
    model = MPQ("MlpPolicy", PENDULUM, seed=0, **SMALL).learn(100)
    model.save(tmp_path / "model")
    loaded = MPQ.load(tmp_path / "model", env=gym.make(PENDULUM))
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded.num_timesteps == 200


@pytest.mark.parametrize("buffer_size", [1_000_000, 60])  # mostly empty, and full after wrapping around
def test_a_saved_replay_buffer_is_the_size_of_its_transitions_and_loads_whole(tmp_path, buffer_size):
    """At SB3's default capacity this 100-step buffer pickled whole is 72 MB (BallInCup's, 388 MB); saved, it is the
    rows it holds, and loaded it is the buffer that was saved, capacity and unwritten zeros included."""
    model = MPQ("MlpPolicy", PENDULUM, seed=0, **dict(SMALL, buffer_size=buffer_size)).learn(100)
    path = tmp_path / "buffer.pkl"
    model.save_replay_buffer(path)
    assert path.stat().st_size < 100_000
    loaded = MPQ("MlpPolicy", PENDULUM, seed=0, **dict(SMALL, buffer_size=buffer_size))
    loaded.load_replay_buffer(path)
    saved, restored = model.replay_buffer, loaded.replay_buffer
    assert (restored.buffer_size, restored.pos, restored.full) == (saved.buffer_size, saved.pos, saved.full)
    assert restored.full == (buffer_size == 60)
    for name in ("actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(getattr(restored, name), getattr(saved, name))
    for name in ("observations", "next_observations"):
        for key, array in getattr(saved, name).items():
            np.testing.assert_array_equal(getattr(restored, name)[key], array)
    drawn = []
    for buffer in (saved, restored):  # the same seed draws the same minibatch from both
        np.random.seed(3)
        drawn.append(buffer.sample(16))
    np.testing.assert_array_equal(drawn[1].rewards.numpy(), drawn[0].rewards.numpy())
    for key, value in drawn[0].observations.items():
        np.testing.assert_array_equal(drawn[1].observations[key].numpy(), value.numpy())


def test_a_checkpoint_keeps_any_off_policy_models_buffer_at_its_size_and_resumes_it_whole(tmp_path):
    """ResumableCheckpoint writes SAC's buffer (SB3's class, whose own save pickles the whole capacity) at the size
    of its transitions too; the resumed model has the buffer it had."""
    from stable_baselines3 import SAC

    from sb3_mpq.callbacks import ResumableCheckpoint

    checkpoint = ResumableCheckpoint(100, tmp_path)
    model = SAC("MultiInputPolicy", PENDULUM, learning_starts=50, seed=0).learn(100, callback=checkpoint)
    (saved,) = tmp_path.glob("*replay_buffer*.pkl")
    assert saved.stat().st_size < 100_000
    resumed = ResumableCheckpoint(100, tmp_path).resume(SAC, gym.make(PENDULUM))
    before, after = model.replay_buffer, resumed.replay_buffer
    assert (after.buffer_size, after.pos, after.full) == (before.buffer_size, before.pos, False)
    for name in ("observations", "next_observations"):
        for key, array in getattr(before, name).items():
            np.testing.assert_array_equal(getattr(after, name)[key], array)
    np.testing.assert_array_equal(after.actions, before.actions)


@pytest.mark.parametrize("optimize_memory_usage", [False, True])
def test_a_buffer_file_written_here_trains_on_in_plain_sb3(tmp_path, optimize_memory_usage):
    """The trimmed file unpickles at full capacity, so plain SB3 (SAC.load_replay_buffer, not ours) gets the buffer
    that was saved and trains on past the rows written: once an IndexError at the next write."""
    from stable_baselines3 import SAC

    from sb3_mpq.saving import save_replay_buffer

    kwargs = dict(learning_starts=50, seed=0, buffer_size=1000, optimize_memory_usage=optimize_memory_usage)
    if optimize_memory_usage:  # SB3 refuses the two together
        kwargs["replay_buffer_kwargs"] = {"handle_timeout_termination": False}
    model = SAC("MlpPolicy", "Pendulum-v1", **kwargs).learn(211)
    save_replay_buffer(model, tmp_path / "buffer.pkl")
    assert (tmp_path / "buffer.pkl").stat().st_size < 100_000
    plain = SAC("MlpPolicy", "Pendulum-v1", **kwargs)
    plain.load_replay_buffer(tmp_path / "buffer.pkl")
    assert type(plain.replay_buffer) is type(model.replay_buffer) and len(plain.replay_buffer.actions) == 1000
    np.testing.assert_array_equal(plain.replay_buffer.observations, model.replay_buffer.observations)
    plain.learn(100, reset_num_timesteps=False)
    assert plain.replay_buffer.pos == 311


def test_a_model_saved_before_q_targets_loads_and_trains_on_with_the_papers_targets(tmp_path):
    from stable_baselines3.common.save_util import load_from_zip_file, save_to_zip_file

    MPQ("MlpPolicy", PENDULUM, seed=0, q_targets="replan", **SMALL).learn(60).save(tmp_path / "now")
    data, params, variables = load_from_zip_file(tmp_path / "now")
    for name in ("q_targets", "algorithm_name"):  # what a file of the version before holds not
        del data[name]
    save_to_zip_file(tmp_path / "before", data=data, params=params, pytorch_variables=variables)
    loaded = MPQ.load(tmp_path / "before", env=gym.make(PENDULUM))
    assert loaded.q_targets == "replan"  # not the pendulum's new default, which needs the acting plans kept
    loaded.learn(60, reset_num_timesteps=False)
    assert loaded._n_updates > 0
