"""MPQ settings sweep on PendulumSwingup: train with each setting and seed, evaluate on fixed start states.

Each ``--config`` is a JSON dict of MPQ keyword arguments; each is trained for ``--timesteps`` steps per seed and
evaluated on the ``--eval-episodes`` start states of seeds 1000, 1001, ... of the real pendulum (mean episode cost,
lower is better). A learning rate written ``"lin_1e-3"`` decays linearly to 0, as in rl-zoo3's configs.

    python examples/pendulum_sweep.py --seeds 0 1 --config '{}' '{"n_samples": 48}' '{"gradient_steps": 4}'
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np
from stable_baselines3.common.utils import LinearSchedule

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ
from sb3_mpq.evaluation import evaluate_on_seeds

ENV_ID = "MPQ/PendulumSwingup-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", nargs="+", default=["{}"], help="JSON dicts of MPQ keyword arguments")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--timesteps", type=int, default=4000)
    parser.add_argument("--eval-episodes", type=int, default=10, help="start states: seeds 1000, 1001, ...")
    args = parser.parse_args()
    env = gym.make(ENV_ID)
    for config in args.config:
        costs = []
        for seed in args.seeds:
            kwargs = json.loads(config)
            if str(kwargs.get("learning_rate", "")).startswith("lin_"):
                kwargs["learning_rate"] = LinearSchedule(float(kwargs["learning_rate"][4:]), 0.0, 1.0)
            model = MPQ("MlpPolicy", ENV_ID, seed=seed, **kwargs).learn(args.timesteps)
            costs.append(float(evaluate_on_seeds(model, env, range(1000, 1000 + args.eval_episodes)).mean()))
        print(f"{config:<60} per seed {np.round(costs, 1).tolist()}  mean {np.mean(costs):.1f}", flush=True)


if __name__ == "__main__":
    main()
