"""FetchPushBlock's planner model with only the task's contacts: how close, how fast.

gymnasium-robotics' Fetch spends most of each physics step in mesh collisions the push never uses (the base on the
floor, the torso on the shoulder). This probe builds the planner's model at true parameters with every contact
("all") and with the robot colliding with the table and the block only ("task"), at ``--substeps`` and at
gymnasium-robotics' 20, rolls each out from the same validation starts (seeds 1000, ...) under the same noisy pushes
at the block, and reports the block's distance from where the env's own physics (all contacts, 20 substeps) puts it
after 1 s, how far it moved, each model's physics steps per second on one thread, and the share of a physics step
that its collision detection takes (MuJoCo's timers).

    .venv/bin/python docs/results/fetch_contacts/probe.py --starts 50 --substeps 5
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import mujoco
import numpy as np

import mpq_envs  # noqa: F401
from mpq_envs.fetch_push import FetchPushModel
from mpq_envs.mujoco_model import STATE_SPEC

parser = argparse.ArgumentParser()
parser.add_argument("--starts", type=int, default=50)
parser.add_argument("--substeps", type=int, default=5)
parser.add_argument("--steps", type=int, default=25)
args = parser.parse_args()

env = gym.make("MPQ/FetchPushBlock-v0")
layout = env.unwrapped.make_model().layout
states, directions = [], []
for i in range(args.starts):
    state = env.reset(seed=1000 + i)[0]["state"]
    toward = state[layout.block] - env.unwrapped.data.site("robot0:grip").xpos
    states.append(state)
    directions.append(toward / np.abs(toward).max())
states = np.stack(states)
rng = np.random.default_rng(0)
# Pushes at the block, with noise, as a planner's sequences that reach it look: most move the block.
actions = np.clip(np.array(directions)[:, None] + 0.5 * rng.standard_normal((args.starts, args.steps, 3)), -1, 1)


def collision_share(model: mujoco.MjModel, state: np.ndarray, steps: int = 500) -> float:
    """The share of a physics step that MuJoCo's timers give to collision detection, over ``steps`` steps."""
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, state[: mujoco.mj_stateSize(model, STATE_SPEC)], STATE_SPEC)
    for _ in range(steps):
        mujoco.mj_step(model, data)
    timers = data.timer
    return float(timers[mujoco.mjtTimer.mjTIMER_POS_COLLISION].duration / timers[mujoco.mjtTimer.mjTIMER_STEP].duration)


result = {"args": vars(args)}
trajectories = {}
variants = [("all", 20), ("all", args.substeps), ("task", args.substeps), ("task", 20)]  # the first: the env's physics
for contacts, substeps in variants:
    model = FetchPushModel("true", substeps=substeps, contacts=contacts, n_threads=1, seed=0)
    start = time.perf_counter()
    next_states, _ = model.env_step_trajectory(states[:, : model.physics_dim], actions)  # (starts, steps, physics)
    seconds = time.perf_counter() - start
    trajectories[contacts, substeps] = next_states
    result[f"{contacts}_{substeps}_physics_steps_per_s"] = args.starts * args.steps * substeps / seconds
    result[f"{contacts}_{substeps}_collision_share_of_step"] = collision_share(model.model, states[0])
    model.close()
reference = trajectories["all", 20]
moved = np.linalg.norm(reference[:, 24][:, layout.block] - states[:, layout.block], axis=1)
result["block_moved_m_1s"] = {"median": float(np.median(moved)), "share_moved_1cm": float((moved > 0.01).mean())}
for (contacts, substeps), trajectory in list(trajectories.items())[1:]:
    gap = np.linalg.norm(trajectory[:, 24][:, layout.block] - reference[:, 24][:, layout.block], axis=1)
    result[f"{contacts}_{substeps}_block_gap_m_1s"] = {"median": float(np.median(gap)), "p90": float(np.percentile(gap, 90))}
print(json.dumps(result, indent=2))
