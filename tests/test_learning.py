"""Long learning runs (marked slow: `make test-slow`, about 2 minutes on 2 cores)."""

import gymnasium as gym
import numpy as np
import pytest

import mpq_envs  # noqa: F401
from sb3_mpq import MPPI, MPQ
from sb3_mpq.evaluation import evaluate_records

ENV_ID = "MPQ/PendulumSwingup-v0"
EVAL_SEEDS = range(1000, 1006)


@pytest.mark.slow
def test_mpq_on_a_biased_model_learns_to_swing_up_where_mppi_does_not():
    env = gym.make(ENV_ID)
    mppi = MPPI("MlpPolicy", ENV_ID, horizon=8, seed=0)
    mppi_cost = evaluate_records(mppi, env, EVAL_SEEDS).costs.mean()
    mpq = MPQ("MlpPolicy", ENV_ID, horizon=8, seed=0).learn(4000)
    mpq_cost = evaluate_records(mpq, env, EVAL_SEEDS).costs.mean()
    long_true = MPPI("MlpPolicy", ENV_ID, horizon=32, model_env_kwargs={"dynamics": "true"}, seed=0)
    long_true_cost = evaluate_records(long_true, env, EVAL_SEEDS).costs.mean()
    assert mppi_cost > 900  # H = 8 alone never swings up: it hangs around the bottom
    assert mpq_cost < 0.5 * mppi_cost
    assert mpq_cost < 2.0 * long_true_cost
    assert np.isfinite(mpq_cost)


@pytest.mark.slow
def test_replayed_targets_learn_ball_in_cups_swing_up_catches_in_100_episodes():
    """BallInCupSparse at its defaults (replayed Q targets): the deciding runs won 0.80 to 0.95 of 40 validation
    starts after 100 episodes (results/archive/q_targets); MPPI at the same H wins about a third."""
    env_id = "MPQ/BallInCupSparse-v1"
    mpq = MPQ("MlpPolicy", env_id, seed=100).learn(8000)
    records = evaluate_records(mpq, gym.make(env_id), range(1000, 1020))
    below = np.array([info["ball_below_rim"] for info in records.start_infos])
    assert np.mean(records.successes) >= 0.7
    assert np.mean(records.successes[below] & (records.first_success_steps[below] > 10)) >= 0.5  # swung up and caught
    assert mpq.replay_buffer.plan_arrays["has_plan"][: mpq.replay_buffer.pos].mean() > 0.98  # targets from plans
