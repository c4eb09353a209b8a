"""Online calibration: the planner's biased parameter ranges refit to k-step predictions of real transitions."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import mpq_envs  # noqa: F401
from mpq_envs.pendulum import BIASED_RANGES, PendulumModel
from sb3_mpq import MPQ
from sb3_mpq.calibration import ModelCalibration, Windows


def real_windows(env_id: str, actions, n_steps: int = 200, k: int = 5, n_windows: int = 32, **env_kwargs) -> Windows:
    """Windows of k real transitions of one episode of ``actions(t, rng)`` on the true env."""
    env = gym.make(env_id, **env_kwargs).unwrapped
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    states, taken = [obs["state"]], []
    for t in range(n_steps):
        taken.append(actions(t, rng))
        obs, *_ = env.step(taken[-1])
        states.append(obs["state"])
    return Windows.of_episodes([(np.array(states), np.array(taken))], k, n_windows, rng)


def test_logged_episodes_give_windows_of_consecutive_steps_inside_one_episode():
    # State t of episode e is 100 e + t, and so is the action taken there: a window's entries tell where they are from.
    episodes = [(100 * e + np.arange(n + 1.0)[:, None], 100 * e + np.arange(n + 0.0)[:, None]) for e, n in enumerate((3, 7))]
    windows = Windows.of_episodes(episodes, 3, 100, np.random.default_rng(0))
    assert len(windows.states) == 1 + 5  # all there are: none runs past its episode's end
    for state, actions, next_states in zip(
        windows.states[:, 0], windows.actions[..., 0], windows.next_states[..., 0], strict=True
    ):
        np.testing.assert_array_equal(actions, state + np.arange(3))
        np.testing.assert_array_equal(next_states, state + 1 + np.arange(3))
    fewer = Windows.of_episodes(episodes, 3, 4, np.random.default_rng(0))
    assert len(np.unique(fewer.states)) == 4  # drawn without replacement
    with pytest.raises(ValueError, match="k_steps=9"):
        Windows.of_episodes(episodes, 9, 4, np.random.default_rng(0))


def random_torques(t, rng):
    return rng.uniform(-2, 2, size=1)


def test_calibration_finds_the_pendulums_true_mass_and_length_and_halves_the_prediction_error():
    windows = real_windows("MPQ/PendulumSwingup-v0", random_torques)
    model, calibration = PendulumModel("biased", seed=0), ModelCalibration(seed=0)
    prior_error = calibration.prediction_error(model, model.parameter_ranges(), windows)
    for _ in range(3):
        stats = calibration.update(model, windows)
    ranges = model.parameter_ranges()
    for name in ("m", "l"):
        (low, high), (prior_low, prior_high) = ranges[name], BIASED_RANGES[name]
        assert low <= 1.0 <= high  # the real pendulum's m = l = 1
        assert prior_low <= low and high <= prior_high  # within the prior
        assert high - low >= calibration.breadth_floor * (prior_high - prior_low) - 1e-12
        assert abs(stats[f"{name}_mean"] - 1.0) < 0.05
    assert calibration.prediction_error(model, ranges, windows) <= prior_error / 2


def test_a_parameter_the_data_cannot_identify_keeps_its_spread():
    # No torque: the swing shows the length (gravity's factor 3 g / 2 l), not the mass (only the torque's factor has it).
    windows = real_windows("MPQ/PendulumSwingup-v0", lambda t, rng: np.zeros(1))
    model, calibration = PendulumModel("biased", seed=0), ModelCalibration(seed=0)
    for _ in range(3):
        calibration.update(model, windows)
    (m_low, m_high), (l_low, l_high) = model.parameter_ranges()["m"], model.parameter_ranges()["l"]
    assert l_high - l_low < 0.1 * 0.6 and l_low <= 1.0 <= l_high
    # Still most of the prior's 0.6 about the truth (plain cross-entropy, refitting m to random elites: 0.36 to 0.40).
    assert m_high - m_low > 0.75 * 0.6 and m_low <= 1.0 <= m_high


def test_a_mujoco_tasks_model_predicts_the_real_states_at_the_true_parameters():
    windows = real_windows("MPQ/BallInCupSparse-v1", lambda t, rng: rng.uniform(-1, 1, size=2), n_steps=60, n_windows=8)
    env = gym.make("MPQ/BallInCupSparse-v1").unwrapped
    model = gym.make("MPQ/BallInCupSparse-v1", dynamics="biased").unwrapped.make_model(seed=0)
    true = {p.name: np.array([p.true]) for p in env.parameters}
    predicted = model.predict_states(true, windows.states, windows.actions)  # (1, W, k, state_dim)
    np.testing.assert_allclose(predicted[0], windows.next_states, rtol=0, atol=1e-10)
    calibration = ModelCalibration(population=16, n_iters=1, seed=0)
    heavy = {name: value * np.array([1.0, 3.0]) for name, value in true.items()}
    assert calibration.errors(model, heavy, windows)[1] > calibration.errors(model, heavy, windows)[0]


def test_a_draw_below_a_physical_floor_predicts_as_the_floor_does_as_in_the_planners_draws():
    # FrankaDrawerOpen's prior (Table 1: mean 1.1 x true, +- 10 x) reaches -0.99: a negative damping blows the
    # simulation up, and the planner never simulates one (its draws are clipped at the floor, 0).
    windows = real_windows("MPQ/FrankaDrawerOpen-v1", lambda t, rng: rng.uniform(-1, 1, size=7), n_steps=20, k=3,
                           n_windows=4)  # fmt: skip
    model = gym.make("MPQ/FrankaDrawerOpen-v1", dynamics="biased").unwrapped.make_model(seed=0)
    assert min(low for low, _ in model.parameter_ranges().values()) < 0
    floors = {p.name: np.array([p.floor, p.floor]) for p in model.parameters}
    below = {name: value - np.array([0.0, 0.5]) for name, value in floors.items()}  # the floor, and 0.5 below it
    predicted = model.predict_states(below, windows.states, windows.actions)
    assert np.isfinite(predicted).all()
    np.testing.assert_array_equal(predicted[1], predicted[0])


def test_a_parameter_at_its_physical_floor_refits_to_a_mean_at_or_above_it():
    # A real drawer with no damping: every prior draw below 0 simulates as 0 and predicts it equally well, so a refit
    # on the drawn values would sit on a mean the physics never takes; the draws are refit as they simulate.
    windows = real_windows("MPQ/FrankaDrawerOpen-v1", lambda t, rng: rng.uniform(-1, 1, size=7), n_steps=30, k=3,
                           n_windows=8, dynamics={"damping": 0.0, "frictionloss": 0.0})  # fmt: skip
    model = gym.make("MPQ/FrankaDrawerOpen-v1", dynamics="biased").unwrapped.make_model(seed=0)
    stats = ModelCalibration(population=32, n_iters=2, seed=0).update(model, windows)
    assert 0.0 <= stats["damping_mean"] < 0.1 and stats["frictionloss_mean"] >= 0.0


def test_a_still_block_does_not_outweigh_what_moves_and_fewer_draws_follow_more():
    # FetchPushBlock's fingers, head and untouched block hardly move: measured in a hundredth of the median spread
    # (1e-8), a block settling 0.1 mm apart scored 1e12. A single draw after a population's reuses the pool's copies.
    windows = real_windows("MPQ/FetchPushBlock-v0", lambda t, rng: rng.uniform(-1, 1, size=3), n_steps=30, k=3,
                           n_windows=8)  # fmt: skip
    model = gym.make("MPQ/FetchPushBlock-v0", dynamics="biased").unwrapped.make_model(seed=0)
    calibration = ModelCalibration(population=16, seed=0)
    prior_draws = calibration.draw(model.parameter_ranges(), 16, model.parameter_floors())
    prior_errors = calibration.errors(model, prior_draws, windows)
    true_error = calibration.errors(model, {p.name: np.array([p.true]) for p in model.parameters}, windows)[0]
    assert np.median(prior_errors) < 10 and true_error < np.median(prior_errors)


def test_a_few_diverging_draws_do_not_make_a_distributions_prediction_error(monkeypatch):
    calibration = ModelCalibration(population=64, seed=0)
    blown_up = np.r_[np.full(60, 0.5), np.full(3, 1e15), [np.inf]]  # FetchPushBlock: a light block's contacts
    monkeypatch.setattr(calibration, "errors", lambda model, values, windows: blown_up)
    assert calibration.prediction_error(PendulumModel("biased"), BIASED_RANGES, windows=None) == 0.5


def test_mpq_calibrates_after_each_episode_logs_it_and_keeps_it_on_load(tmp_path):
    model = MPQ(
        "MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=2, n_samples=4, learning_starts=400, seed=0,
        calibrate_model=True, calibration_kwargs={"population": 16, "n_iters": 2},
    )  # fmt: skip
    model.learn(200)  # one episode, no gradient steps: the calibration alone
    logged = model.logger.name_to_value
    assert {"calibration/m_mean", "calibration/l_std", "calibration/prediction_error"} <= set(logged)
    ranges = model.planner.model.parameter_ranges()
    assert ranges == model.calibrated_ranges and ranges != BIASED_RANGES
    model.save(tmp_path / "mpq")
    loaded = MPQ.load(tmp_path / "mpq")
    assert loaded.planner.model.parameter_ranges() == ranges  # the planner draws from the calibrated ranges
    assert loaded.calibration.prior == BIASED_RANGES


def test_each_refit_is_checked_on_the_episode_just_ended_which_it_predicts_better_than_the_prior():
    model = MPQ(
        "MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=2, n_samples=4, learning_starts=800, seed=0,
        calibrate_model=True, calibration_kwargs={"n_windows": 16},
    )  # fmt: skip
    model.learn(600)  # three episodes, the calibration alone
    newest = model._calibration_windows(newest=True)
    last_episode = model.replay_buffer.observations["state"][400:600, 0]
    assert all(any(np.array_equal(start, state) for state in last_episode) for start in newest.states)
    history = model.calibration.history
    assert len(history) == 3 and all({"heldout_error", "prior_heldout_error"} <= set(stats) for stats in history)
    # Ranges fit to earlier episodes predict a new one better than the prior (the first refit has seen nothing).
    assert all(stats["heldout_error"] < 0.5 * stats["prior_heldout_error"] for stats in history[1:])
    assert "calibration/heldout_error" in model.logger.name_to_value


def test_the_calibrated_planner_test_plays_mppi_on_the_calibrated_ranges_not_the_prior(tmp_path):
    """calibration/mpq.yml's CalibratedPlannerTest: MPPI at the MPQ's planning arguments on the model as calibrated,
    from the test starts, written beside the MPQ's own test; MPPI on the prior biased model plays other episodes."""
    from sb3_mpq import MPPI
    from sb3_mpq.callbacks import CalibratedPlannerTest, FixedStartTest
    from sb3_mpq.evaluation import evaluate_records

    model = MPQ(
        "MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=4, n_samples=8, learning_starts=400, seed=0,
        calibrate_model=True, calibration_kwargs={"population": 16, "n_iters": 2},
    )  # fmt: skip
    where = {"seeds": 2, "log_path": str(tmp_path), "env_id": "MPQ/PendulumSwingup-v0"}
    tests = [FixedStartTest(**where), CalibratedPlannerTest(**where)]
    model.learn(200, callback=tests)
    calibrated = json.loads((tmp_path / "test_calibrated_mppi.json").read_text())
    assert (tmp_path / "test.json").is_file() and calibrated["seeds"] == [2000, 2001]
    on_prior = MPPI("MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=4, n_samples=8, seed=0)
    prior = evaluate_records(on_prior, gym.make("MPQ/PendulumSwingup-v0"), [2000, 2001])
    assert on_prior.planner.model.parameter_ranges() == BIASED_RANGES != model.calibrated_ranges
    assert not np.allclose(calibrated["episode_costs"], prior.costs)


@pytest.mark.parametrize(
    "env_id, env_kwargs, model_env_kwargs, match",
    [
        ("MPQ/PendulumSwingup-v0", {}, {"dynamics": "true"}, "dynamics='true'"),
        ("MPQ/GymMujoco-v0", {"env_id": "InvertedDoublePendulum-v5"}, {"dynamics": "true"}, "EnvStepModel lacks"),
    ],
)
def test_calibration_is_refused_where_there_is_nothing_to_calibrate(env_id, env_kwargs, model_env_kwargs, match):
    with pytest.raises((TypeError, ValueError), match=match):
        MPQ("MlpPolicy", gym.make(env_id, **env_kwargs), model_env_kwargs=model_env_kwargs, calibrate_model=True)


def test_bad_calibration_settings_are_refused_with_what_is_valid():
    with pytest.raises(ValueError, match="population >= 8"):
        ModelCalibration(population=4)
    with pytest.raises(ValueError, match=r"breadth_floor and smoothing must be in \(0, 1\]"):
        ModelCalibration(breadth_floor=0.0)
    with pytest.raises(TypeError, match="calibration_kwargs must be a dict"):
        MPQ("MlpPolicy", "MPQ/PendulumSwingup-v0", calibrate_model=True, calibration_kwargs=16)
