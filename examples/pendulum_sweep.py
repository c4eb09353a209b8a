"""MPQ settings sweep on PendulumSwingup: train with each setting and seed, evaluate on fixed start states.

Each ``--config`` is a JSON dict of MPQ keyword arguments; each is trained for ``--timesteps`` steps per seed and
evaluated on the ``--eval-episodes`` start states of seeds 1000, 1001, ... of the real pendulum (mean episode cost,
lower is better). A learning rate written ``"lin_1e-3"`` decays linearly to 0, as in rl-zoo3's configs.

``--validate-every K`` also evaluates the model every K training steps on ``--validation-episodes`` other start
states (seeds 3000, 3001, ...) and keeps the Q-network of its best validation; that one is then tested on the same
start states as the final model (the paper's Algorithm 1 returns "theta_N or the best theta on validation").

    python examples/pendulum_sweep.py --seeds 0 1 --config '{}' '{"n_samples": 48}' '{"gradient_steps": 4}'
    python examples/pendulum_sweep.py --seeds 0 1 2 --eval-episodes 30 --validate-every 400
"""

from __future__ import annotations

import argparse
import copy
import json
from collections.abc import Callable

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.utils import LinearSchedule

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ
from sb3_mpq.evaluation import evaluate_records

ENV_ID = "MPQ/PendulumSwingup-v0"
TEST_SEED, VALIDATION_SEED = 1000, 3000


class BestValidation(BaseCallback):
    """Every ``every`` steps, ``validate(model)`` (a mean episode cost); keeps the policy of the lowest."""

    def __init__(self, validate: Callable[[MPQ], float], every: int):
        super().__init__()
        self.validate, self.every = validate, every
        self.costs: list[tuple[int, float]] = []  # (step, validation cost)
        self.best_step, self.best_policy = 0, None

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every == 0:
            cost = float(self.validate(self.model))
            if not self.costs or cost < min(c for _, c in self.costs):
                self.best_step, self.best_policy = self.num_timesteps, copy.deepcopy(self.model.policy.state_dict())
            self.costs.append((self.num_timesteps, cost))
        return True


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", nargs="+", default=["{}"], help="JSON dicts of MPQ keyword arguments")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--timesteps", type=int, default=4000)
    parser.add_argument("--eval-episodes", type=int, default=10, help="start states: seeds 1000, 1001, ...")
    parser.add_argument("--validate-every", type=int, default=0, help="steps between validations (0: none)")
    parser.add_argument("--validation-episodes", type=int, default=10, help="start states: seeds 3000, 3001, ...")
    args = parser.parse_args(argv)
    env = gym.make(ENV_ID)
    test_seeds = range(TEST_SEED, TEST_SEED + args.eval_episodes)
    validation_env = gym.make(ENV_ID)
    validation_seeds = range(VALIDATION_SEED, VALIDATION_SEED + args.validation_episodes)

    def validate(agent: MPQ) -> float:
        return float(evaluate_records(agent, validation_env, validation_seeds).costs.mean())

    for config in args.config:
        costs, best_costs, best_steps = [], [], []
        for seed in args.seeds:
            kwargs = json.loads(config)
            if str(kwargs.get("learning_rate", "")).startswith("lin_"):
                kwargs["learning_rate"] = LinearSchedule(float(kwargs["learning_rate"][4:]), 0.0, 1.0)
            model = MPQ("MlpPolicy", ENV_ID, seed=seed, **kwargs)
            validation = BestValidation(validate, args.validate_every) if args.validate_every else None
            model.learn(args.timesteps, callback=validation)
            costs.append(float(evaluate_records(model, env, test_seeds).costs.mean()))
            if validation is not None and validation.best_policy is not None:
                model.policy.load_state_dict(validation.best_policy)
                best_costs.append(float(evaluate_records(model, env, test_seeds).costs.mean()))
                best_steps.append(validation.best_step)
        print(f"{config:<60} per seed {np.round(costs, 1).tolist()}  mean {np.mean(costs):.1f}", flush=True)
        if best_costs:
            print(
                f"{'  its best validations (steps ' + str(best_steps) + ')':<60} per seed {np.round(best_costs, 1).tolist()}"
                f"  mean {np.mean(best_costs):.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
