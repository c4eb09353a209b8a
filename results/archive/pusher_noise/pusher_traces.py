"""What MPQ does on Pusher-v5 that MPPI at the same H does not: the fingertip's distance to the object and the
object's to the goal over each test episode, for a trained MPQ and for MPPI at H = 10, on the true model, at the
generic noise, each with fresh planner noise.

    .venv/bin/python docs/results/pusher_noise/pusher_traces.py runs/pusher_noise/checkpoints/mpq_seed0/best/best_model.zip
"""

import sys

import gymnasium as gym
import numpy as np

import mpq_envs  # noqa: F401
from sb3_mpq import MPPI, MPQ
from sb3_mpq.evaluation import evaluate_records

TEST_STARTS = range(2000, 2005)  # the run's test starts


class Distances(gym.Wrapper):
    """Records the fingertip-object and object-goal distances after every step of the episode."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.tip_to_object, self.object_to_goal = [], []

    def reset(self, **kwargs):
        self.tip_to_object, self.object_to_goal = [], []
        return super().reset(**kwargs)

    def step(self, action):
        result = super().step(action)
        pusher = self.unwrapped
        tip, block, goal = (pusher.get_body_com(name) for name in ("tips_arm", "object", "goal"))
        self.tip_to_object.append(np.linalg.norm(tip - block))
        self.object_to_goal.append(np.linalg.norm(block - goal))
        return result


model_zip = sys.argv[1]
env = Distances(gym.make("MPQ/GymMujoco-v0", env_id="Pusher-v5"))
planner = dict(model_env_kwargs={"env_id": "Pusher-v5", "dynamics": "true"}, noise_cov=0.0625)
agents = {"mpq": MPQ.load(model_zip, env=env, **planner), "mppi": MPPI("MlpPolicy", env, horizon=10, seed=0, **planner)}
for seed in TEST_STARTS:
    for name, agent in agents.items():
        cost = evaluate_records(agent, env, [seed]).costs[0]
        tip, goal = np.array(env.tip_to_object), np.array(env.object_to_goal)
        print(f"start {seed} {name:4s} cost {cost:5.1f}  object to goal every 20 steps:",
              " ".join(f"{x:.3f}" for x in goal[19::20]), f" min {goal.min():.3f}  tip to object, mean {tip.mean():.3f}",
              flush=True)  # fmt: skip
