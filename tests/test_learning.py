"""Long learning runs (marked slow: `make test-slow`, about 3 minutes on 2 cores)."""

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
