"""Gymnasium's MuJoCo v5 rewards, terminations and observations, vectorized over batches of states, so that a stock
env's model runs through ``mujoco.rollout`` (:class:`mpq_envs.gym_mujoco.GymMujocoModel`) instead of stepping copies
of the env at Python speed.

Each is written from the env's ``step``, ``_get_rew``, ``is_healthy`` and ``_get_obs`` (gymnasium 1.x, the v5
envs) and reads the env's own weights and ranges, so an env made with other ``reward`` arguments is reproduced too;
``tests/test_gym_mujoco_rewards.py`` holds each equal to ``env.step``. Body positions (Pusher's arm, object and
goal) come from frame sensors added to the planner's copy of the MJCF (``sensors``). The others keep the
clone-and-step model: Ant's, Humanoid's, HumanoidStandup's and InvertedDoublePendulum's rewards or observations read
contact or constraint forces, and Reacher's reads ``data.xpos`` after an RK4 step, the kinematics of RK4's last
stage, not of the state reached, which no sensor gives.
"""

from __future__ import annotations

import mujoco
import numpy as np
from gymnasium.envs.mujoco.half_cheetah_v5 import HalfCheetahEnv
from gymnasium.envs.mujoco.hopper_v5 import HopperEnv
from gymnasium.envs.mujoco.inverted_pendulum_v5 import InvertedPendulumEnv
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv
from gymnasium.envs.mujoco.pusher_v5 import PusherEnv
from gymnasium.envs.mujoco.swimmer_v5 import SwimmerEnv
from gymnasium.envs.mujoco.walker2d_v5 import Walker2dEnv

BODY_POSITION = (mujoco.mjtSensor.mjSENS_FRAMEPOS, mujoco.mjtObj.mjOBJ_XBODY)  # env.get_body_com: the body's frame


class VectorizedReward:
    """An env's step outcome from qpos and qvel before and after it, and the sensors after it, over any leading
    shape (B, H).

    ``sensors``: the bodies whose positions it reads, added to the planner's MJCF as frame sensors named after them;
    ``self.sensor`` maps each name to its slice of ``sensordata`` (set by the model).

    :param env: the env whose weights and ranges it reads
    """

    sensors: tuple[str, ...] = ()

    def __init__(self, env: MujocoEnv):
        self.dt = float(env.dt)
        self.sensor: dict[str, slice] = {}

    def body(self, sensordata: np.ndarray, name: str) -> np.ndarray:
        return sensordata[..., self.sensor[name]]

    def observation(self, qpos: np.ndarray, qvel: np.ndarray, sensordata: np.ndarray | None = None) -> np.ndarray:
        """``env._get_obs()`` of states: (..., obs_dim)."""
        raise NotImplementedError

    def reward(self, qpos_before, qpos, qvel, actions, sensordata=None) -> tuple[np.ndarray, np.ndarray]:
        """The reward (...,) of the steps from ``qpos_before`` to (``qpos``, ``qvel``) by ``actions`` (..., A), and
        whether each terminated the episode (...,)."""
        raise NotImplementedError


class ForwardReward(VectorizedReward):
    """Forward speed of the root along x minus a quadratic control cost: HalfCheetah and Swimmer, which never end.

    ``excluded``: how many leading qpos entries the observation leaves out (the root's position, unless the env
    was made with ``exclude_current_positions_from_observation=False``)."""

    excluded = 1

    def __init__(self, env: MujocoEnv):
        super().__init__(env)
        self.forward_weight = float(env._forward_reward_weight)
        self.ctrl_weight = float(env._ctrl_cost_weight)
        self.skip = self.excluded if env._exclude_current_positions_from_observation else 0

    def observation(self, qpos, qvel, sensordata=None):
        return np.concatenate([qpos[..., self.skip :], self.velocities(qvel)], axis=-1)

    def velocities(self, qvel: np.ndarray) -> np.ndarray:
        return qvel

    def healthy(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray | None:
        return None  # never ends

    def reward(self, qpos_before, qpos, qvel, actions, sensordata=None):
        forward = self.forward_weight * (qpos[..., 0] - qpos_before[..., 0]) / self.dt
        reward = forward - self.ctrl_weight * np.sum(np.square(actions), axis=-1)
        healthy = self.healthy(qpos, qvel)
        if healthy is None:
            return reward, np.zeros(reward.shape, dtype=bool)
        reward = reward + healthy * self.healthy_reward
        return reward, ~healthy & self.terminate_when_unhealthy


class SwimmerReward(ForwardReward):
    excluded = 2  # its root's x and y


class Walker2dReward(ForwardReward):
    """Forward speed, a reward for staying healthy (height and torso angle in range), the control cost; ends when
    unhealthy. The observation clips the velocities to [-10, 10]."""

    def __init__(self, env: MujocoEnv):
        super().__init__(env)
        self.healthy_reward = float(env._healthy_reward)
        self.terminate_when_unhealthy = bool(env._terminate_when_unhealthy)
        self.z_range, self.angle_range = env._healthy_z_range, env._healthy_angle_range

    def velocities(self, qvel):
        return np.clip(qvel, -10, 10)

    def healthy(self, qpos, qvel):
        z, angle = qpos[..., 1], qpos[..., 2]
        return in_range(z, self.z_range) & in_range(angle, self.angle_range)


class HopperReward(Walker2dReward):
    """Walker2d's terms, and healthy also needs every qpos[2:] and qvel entry within the state range."""

    def __init__(self, env: MujocoEnv):
        super().__init__(env)
        self.state_range = env._healthy_state_range

    def healthy(self, qpos, qvel):
        state = np.concatenate([qpos[..., 2:], qvel], axis=-1)
        return super().healthy(qpos, qvel) & np.all(in_range(state, self.state_range), axis=-1)


class InvertedPendulumReward(VectorizedReward):
    """1 for every step that keeps the pole within 0.2 rad of upright, which ends the episode otherwise."""

    def observation(self, qpos, qvel, sensordata=None):
        return np.concatenate([qpos, qvel], axis=-1)

    def reward(self, qpos_before, qpos, qvel, actions, sensordata=None):
        observation = self.observation(qpos, qvel)
        terminated = ~np.all(np.isfinite(observation), axis=-1) | (np.abs(observation[..., 1]) > 0.2)
        return (~terminated).astype(np.float64), terminated


class PusherReward(VectorizedReward):
    """Minus the arm's distance to the object, the object's to the goal, and a quadratic control cost; never ends."""

    sensors = ("tips_arm", "object", "goal")

    def __init__(self, env: MujocoEnv):
        super().__init__(env)
        self.near_weight, self.dist_weight = float(env._reward_near_weight), float(env._reward_dist_weight)
        self.ctrl_weight = float(env._reward_control_weight)

    def observation(self, qpos, qvel, sensordata=None):
        bodies = [self.body(sensordata, name) for name in self.sensors]
        return np.concatenate([qpos[..., :7], qvel[..., :7], *bodies], axis=-1)

    def reward(self, qpos_before, qpos, qvel, actions, sensordata=None):
        tips, target, goal = (self.body(sensordata, name) for name in self.sensors)
        near = -np.linalg.norm(target - tips, axis=-1) * self.near_weight
        dist = -np.linalg.norm(target - goal, axis=-1) * self.dist_weight
        reward = dist - np.square(actions).sum(axis=-1) * self.ctrl_weight + near
        return reward, np.zeros(reward.shape, dtype=bool)


def in_range(values: np.ndarray, bounds: tuple[float, float]) -> np.ndarray:
    """Strictly inside (low, high), as the envs' health checks compare."""
    return (bounds[0] < values) & (values < bounds[1])


VECTORIZED_REWARDS: dict[type[MujocoEnv], type[VectorizedReward]] = {
    HalfCheetahEnv: ForwardReward,
    SwimmerEnv: SwimmerReward,
    Walker2dEnv: Walker2dReward,
    HopperEnv: HopperReward,
    InvertedPendulumEnv: InvertedPendulumReward,
    PusherEnv: PusherReward,
}
