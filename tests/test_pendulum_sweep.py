"""examples/pendulum_sweep.py: with --validate-every, the policy of the best validation is the one tested."""

from __future__ import annotations

import copy

import torch as th
from example_scripts import load_example

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ


def test_best_validation_keeps_the_policy_of_its_lowest_cost():
    sweep = load_example("pendulum_sweep")
    policies, costs = {}, iter([3.0, 1.0, 2.0, 1.0])  # lowest at the 2nd validation; a later tie does not replace it

    def validate(agent: MPQ) -> float:
        policies[agent.num_timesteps] = copy.deepcopy(agent.policy.state_dict())
        return next(costs)

    model = MPQ("MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=2, n_samples=4, learning_starts=20, batch_size=16, seed=0)
    validation = sweep.BestValidation(validate, every=50)
    model.learn(200, callback=validation)
    assert validation.costs == [(50, 3.0), (100, 1.0), (150, 2.0), (200, 1.0)]
    assert validation.best_step == 100
    best = validation.best_policy
    assert all(th.equal(best[name], policies[100][name]) for name in policies[100])
    assert not all(th.equal(best[name], policies[200][name]) for name in policies[200])  # trained on after it
