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

run_json, model_zip = sys.argv[1], sys.argv[2]
run = json.load(open(run_json))
steps_and_wins = zip(run["test_first_success_steps"], run["test_episode_successes"], strict=True)
lost = [i for i, (first, won) in enumerate(steps_and_wins) if first >= 0 and not won]
print("lost starts", lost)
env = gym.make("MPQ/FrankaDrawerOpen-v0")
drawer = env.unwrapped.model.joint("drawer").qposadr[0]
agents = {"mpq": MPQ.load(model_zip, env=env), "mppi": MPPI("MlpPolicy", env, horizon=10, seed=0)}
for i in lost[:6]:
    for name, agent in agents.items():
        obs, _ = env.reset(seed=2000 + i)  # the test starts: seeds 2000 and up
        state, start, done, opening = None, np.array([True]), False, []
        while not done:
            action, state = agent.predict(obs, state=state, episode_start=start)
            obs, _, terminated, truncated, info = env.step(action)
            opening.append(env.unwrapped.data.qpos[drawer])
            start, done = np.array([False]), terminated or truncated
        o = np.array(opening)
        print(f"start {2000 + i} {name:5s} success {info['is_success']}  opening every 10 steps (target 0.15):",
              " ".join(f"{x:.3f}" for x in o[9::10]), f" max {o.max():.3f} final {o[-1]:.3f}", flush=True)  # fmt: skip
