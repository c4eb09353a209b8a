"""The drawer's opening over the episode, on the test starts where a FrankaDrawerOpen run reached the target opening
and ended outside it: the trained MPQ against MPPI at H = 10, each with fresh planner noise.

    .venv/bin/python docs/results/t2_franka200/drawer_traces.py docs/results/t2_franka200/runs/mpq_h10_seed0.json \
        trained_agents/mpq/MPQ-FrankaDrawerOpen-v0_1/MPQ-FrankaDrawerOpen-v0.zip
"""

import json
import sys

import gymnasium as gym
import numpy as np

import mpq_envs  # noqa: F401
from sb3_mpq import MPPI, MPQ
from sb3_mpq.evaluation import evaluate_records


class DrawerOpening(gym.Wrapper):
    """Records the drawer's opening after every step of the episode."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.drawer, self.opening = env.unwrapped.model.joint("drawer").qposadr[0], []

    def reset(self, **kwargs):
        self.opening = []
        return super().reset(**kwargs)

    def step(self, action):
        result = super().step(action)
        self.opening.append(self.unwrapped.data.qpos[self.drawer])
        return result


run_json, model_zip = sys.argv[1], sys.argv[2]
run = json.load(open(run_json))
steps_and_wins = zip(run["test_first_success_steps"], run["test_episode_successes"], strict=True)
lost = [i for i, (first, won) in enumerate(steps_and_wins) if first >= 0 and not won]
print("lost starts", lost)
env = DrawerOpening(gym.make("MPQ/FrankaDrawerOpen-v0"))
agents = {"mpq": MPQ.load(model_zip, env=env), "mppi": MPPI("MlpPolicy", env, horizon=10, seed=0)}
for i in lost[:6]:
    for name, agent in agents.items():
        won = evaluate_records(agent, env, [2000 + i]).successes[0]  # the test starts: seeds 2000 and up
        o = np.array(env.opening)
        print(f"start {2000 + i} {name:5s} success {won}  opening every 10 steps (target 0.15):",
              " ".join(f"{x:.3f}" for x in o[9::10]), f" max {o.max():.3f} final {o[-1]:.3f}", flush=True)  # fmt: skip
