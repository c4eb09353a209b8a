"""examples/custom_mujoco_task.py: the recipe for a user's own MJCF gives a task MPQ plans on, learns on and saves."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from example_scripts import load_example
from gymnasium.utils.env_checker import check_env
from task_checks import assert_load_plans_the_same

from sb3_mpq import MPQ


@pytest.fixture(scope="module")
def custom_task():
    example = load_example("custom_mujoco_task")
    example.register_task()
    return example


def test_the_env_passes_gymnasiums_checker(custom_task):
    env = gym.make(custom_task.ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs["observation"].shape == (3,) and obs["state"].shape == env.observation_space["state"].shape


def test_the_model_reproduces_the_env_at_true_parameters(custom_task):
    assert custom_task.model_matches_env(n_steps=100) < 1e-12
    # The check can fail: an env whose parameters differ from its model's shows at once.
    heavy_env = gym.make(custom_task.ENV_ID, dynamics={"pole_mass": 1.3}).unwrapped
    start = heavy_env.reset(seed=0)[0]["state"]
    actions = np.zeros((1, 20, 1))
    true_model = gym.make(custom_task.ENV_ID).unwrapped.make_model(seed=0)
    heavy_states, _ = heavy_env.make_model(seed=0).env_step_trajectory(start[None], actions)
    true_states, _ = true_model.env_step_trajectory(start[None], actions)
    assert np.abs(heavy_states - true_states).max() > 1e-3


def test_biased_model_draws_each_rollouts_parameters_from_the_stated_ranges(custom_task):
    model = gym.make(custom_task.ENV_ID, dynamics="biased").unwrapped.make_model(seed=0)
    models = model.models_for(24)
    masses = np.array([m.body("pole").mass[0] for m in models])
    dampings = np.array([m.dof_damping[0] for m in models])
    assert len(set(masses)) == 24 and np.all((0.9 <= masses) & (masses <= 1.5))
    assert np.all((0.05 <= dampings) & (dampings <= 0.5))


def test_mpq_learns_saves_and_loads_on_the_custom_task(custom_task, tmp_path):
    env = gym.make(custom_task.ENV_ID)
    model = MPQ("MlpPolicy", env, **custom_task.PLANNER, n_target_iters=1, train_freq=(1, "episode"), gradient_steps=2,
                batch_size=16, learning_starts=0, seed=0)  # fmt: skip
    q_before = [p.detach().clone() for p in model.policy.q_net.parameters()]
    model.learn(400)  # two episodes
    assert model.num_timesteps == 400 and model.logger.name_to_value["train/n_updates"] == 4
    assert any(not np.allclose(a, b.detach()) for a, b in zip(q_before, model.policy.q_net.parameters(), strict=True))
    assert_load_plans_the_same(model, custom_task.ENV_ID, tmp_path / "mpq_custom")


def test_the_example_runs_as_written(custom_task, capsys):
    costs = custom_task.main(["--timesteps", "200", "--eval-episodes", "1"])  # an episode and its update
    printed = capsys.readouterr().out
    assert "largest difference 0.0e+00" in printed
    assert set(costs) == {"mpq", "mppi"} and all(np.isfinite(v).all() and len(v) == 1 for v in costs.values())
