"""MPPI alone on BallInCupSparse: success on fixed start states for planner settings given as JSON dicts.

    python examples/ball_in_cup_mppi.py --config '{"horizon": 4}' '{"horizon": 32, "model_env_kwargs": {"dynamics": "true"}}'

Each config is a dict of :class:`sb3_mpq.MPPI` keyword arguments; each agent runs one episode (4 s) from each of the
start states of seeds 1000, 1001, ... of the real system.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym

import mpq_envs  # noqa: F401
from sb3_mpq import MPPI
from sb3_mpq.evaluation import evaluate_records

ENV_ID = "MPQ/BallInCupSparse-v1"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", nargs="+", default=['{"horizon": 4}'], help="JSON dicts of MPPI keyword arguments")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    env = gym.make(ENV_ID)
    for config in args.config:
        start = time.perf_counter()
        agent = MPPI("MlpPolicy", ENV_ID, seed=args.seed, **json.loads(config))
        records = evaluate_records(agent, env, range(1000, 1000 + args.episodes))
        costs, successes = records.costs, records.successes
        print(
            f"{config:<90} success {successes.mean():.2f}  mean cost {costs.mean():6.1f}  "
            f"({time.perf_counter() - start:.0f} s)",
            flush=True,
        )


if __name__ == "__main__":
    main()
