"""Gymnasium envs of the MPQ paper with true vs biased dynamics and batched models (import name: ``mpq_envs``)."""

import gymnasium as gym
from gymnasium.envs.registration import register, registry

from mpq_envs.pendulum import PendulumModel, PendulumSwingupEnv
from mpq_envs.stock_tasks import STOCK_TASKS

__all__ = ["PendulumModel", "PendulumSwingupEnv"]

if "MPQ/PendulumSwingup-v0" not in registry:
    register(id="MPQ/PendulumSwingup-v0", entry_point="mpq_envs.pendulum:PendulumSwingupEnv", max_episode_steps=200)
for version in ("v1", "v0"):  # v0: the archived runs' and trained_agents/' ids (each class's Version History)
    if f"MPQ/BallInCupSparse-{version}" not in registry:
        register(f"MPQ/BallInCupSparse-{version}", "mpq_envs.ball_in_cup:BallInCupSparseEnv", max_episode_steps=80)
    if f"MPQ/FrankaDrawerOpen-{version}" not in registry:
        register(f"MPQ/FrankaDrawerOpen-{version}", "mpq_envs.franka_drawer:FrankaDrawerOpenEnv", max_episode_steps=100)
if "MPQ/GymMujoco-v0" not in registry:
    # Any gymnasium.envs.mujoco env with a "state" entry: gym.make("MPQ/GymMujoco-v0", env_id="Hopper-v5").
    register(id="MPQ/GymMujoco-v0", entry_point="mpq_envs.gym_mujoco:MujocoStateObservation")
if "MPQ/FetchPushBlock-v0" not in registry:
    register(id="MPQ/FetchPushBlock-v0", entry_point="mpq_envs.fetch_push:FetchPushBlockEnv", max_episode_steps=100)
for stock_id, task in STOCK_TASKS.items():  # the stock suite: MPQ/Hopper-v5 is Hopper-v5 with its uncertain parameters
    if f"MPQ/{stock_id}" not in registry:
        register(
            id=f"MPQ/{stock_id}",
            entry_point="mpq_envs.gym_mujoco:MujocoStateObservation",
            kwargs={"env_id": stock_id, "uncertain": task.uncertain},
            max_episode_steps=gym.spec(stock_id).max_episode_steps,
        )
