"""Throwaway: MPPI H=10 on FrankaDrawerOpen with the arm's velocity-servo gains scaled, biased vs true model."""

import json
import sys
import time

import gymnasium as gym
import torch

import mpq_envs  # noqa
import mpq_envs.franka_drawer as fd
from sb3_mpq import MPPI
from sb3_mpq.evaluation import evaluate_records

scale, dynamics, n = float(sys.argv[1]), sys.argv[2], int(sys.argv[3])
torch.set_num_threads(1)
original = fd.build_model


def build_scaled():
    model = original()
    arm = [model.actuator(j.split(":")[1]).id for j in fd.ARM_JOINTS]
    model.actuator_gainprm[arm, 0] *= scale
    model.actuator_biasprm[arm, 2] *= scale
    return model


fd.build_model = build_scaled
env = gym.make("MPQ/FrankaDrawerOpen-v0")
agent = MPPI("MlpPolicy", "MPQ/FrankaDrawerOpen-v0", seed=0, model_env_kwargs={"dynamics": dynamics})
assert agent.planner.model.model.actuator_gainprm[0, 0] == 80 * scale
t = time.perf_counter()
records = evaluate_records(agent, env, range(2000, 2000 + n))
costs, won = records.costs, records.successes
print(
    json.dumps(
        {
            "scale": scale,
            "dynamics": dynamics,
            "won": won.astype(int).tolist(),
            "success": float(won.mean()),
            "cost": float(costs.mean()),
            "s": time.perf_counter() - t,
        }
    )
)
