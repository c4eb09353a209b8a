"""BallInCupSparse from the MPQ paper: the DeepMind Control Suite ball-in-cup with a sparse cost and biased ball and
string parameters (Table 1), and its batched mujoco.rollout model.

A cup on two motorized slide joints (x, z) swings a ball hanging from it on a string (a length-limited spatial
tendon, 0.3 m). Cost 1 every step, 0 while the ball is in the cup; 4 s episodes (200 steps of 0.02 s); the ball
starts at a random position every episode. Differences from the Control Suite's model, for planning speed and for
the paper's parameters: physics at 100 Hz (the Suite: 500 Hz), the ball's mass and inertia set explicitly, the ball
rolls (a hinge about y, so its inertia matters in contact with the cup), and the string has a stiffness.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from mpq_envs.mujoco_model import MujocoModel, get_state, qpos_index, qvel_index, reset_data
from mpq_envs.parameters import EnvDynamics, Parameter, check_redraw_fraction

FRAME_SKIP = 2  # physics steps of 0.01 s per env step of 0.02 s
CUP_HEIGHT = 0.6  # world z of the cup body at cup_z = 0
BALL_HEIGHT = 0.2  # world z of the ball body at ball_z = 0
TARGET_OFFSET = -0.05  # target site below the cup body
TARGET_HALF_SIZE = 0.05
BALL_RADIUS = 0.025

BALL_IN_CUP_XML = f"""
<mujoco model="ball in cup sparse">
  <option timestep="0.01" integrator="implicitfast"/>
  <default>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="5"/>
    <default class="cup">
      <joint type="slide" damping="3" stiffness="20"/>
      <geom type="capsule" size=".008" mass=".05"/>
    </default>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size=".6 .2 10"/>
    <body name="cup" pos="0 0 {CUP_HEIGHT}" childclass="cup">
      <joint name="cup_x" axis="1 0 0"/>
      <joint name="cup_z" axis="0 0 1"/>
      <geom name="cup_part_0" fromto="-.05 0 0 -.05 0 -.075"/>
      <geom name="cup_part_1" fromto="-.05 0 -.075 -.025 0 -.1"/>
      <geom name="cup_part_2" fromto="-.025 0 -.1 .025 0 -.1"/>
      <geom name="cup_part_3" fromto=".025 0 -.1 .05 0 -.075"/>
      <geom name="cup_part_4" fromto=".05 0 -.075 .05 0 0"/>
      <site name="cup" pos="0 0 -.108" size=".005"/>
      <site name="target" type="box" pos="0 0 {TARGET_OFFSET}" size="{TARGET_HALF_SIZE} .006 {TARGET_HALF_SIZE}"/>
    </body>
    <body name="ball" pos="0 0 {BALL_HEIGHT}">
      <joint name="ball_x" type="slide" axis="1 0 0"/>
      <joint name="ball_z" type="slide" axis="0 0 1"/>
      <joint name="ball_roll" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="0.058" diaginertia="1.47e-5 1.47e-5 1.47e-5"/>
      <geom name="ball" type="sphere" size="{BALL_RADIUS}"/>
      <site name="ball" size=".005"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="x" joint="cup_x"/>
    <motor name="z" joint="cup_z"/>
  </actuator>
  <tendon>
    <spatial name="string" limited="true" range="0 0.3" width="0.001" stiffness="0.05">
      <site site="ball"/>
      <site site="cup"/>
    </spatial>
  </tendon>
</mujoco>
"""


# Table 1 of the paper: true values and the biased uniform ranges. Floors: a positive mass and inertia.
PARAMETERS = (
    Parameter("ball_mass", 0.058, (0.0087, 0.87), 1e-4, "body_mass", ("body", "ball")),
    Parameter("ball_inertia", 1.47e-5, (0.22e-5, 22e-5), 1e-8, "body_inertia", ("body", "ball")),
    Parameter("string_stiffness", 0.05, (0.00375, 1.5), 0.0, "tendon_stiffness", ("tendon", "string")),
)


def build_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(BALL_IN_CUP_XML)


class StateLayout:
    """Indices of the full physics state [time, qpos (cup_x, cup_z, ball_x, ball_z, ball_roll), qvel (same), ...]."""

    def __init__(self, model: mujoco.MjModel):
        self.cup, self.cup_vel = qpos_index(model, ("cup_x", "cup_z")), qvel_index(model, ("cup_x", "cup_z"))
        self.ball, self.ball_vel = qpos_index(model, ("ball_x", "ball_z")), qvel_index(model, ("ball_x", "ball_z"))

    def ball_position(self, states: np.ndarray) -> np.ndarray:
        """World (x, z) of the ball, (..., 2)."""
        return states[..., self.ball] + np.array([0.0, BALL_HEIGHT])

    def target_position(self, states: np.ndarray) -> np.ndarray:
        """World (x, z) of the target in the cup, (..., 2)."""
        return states[..., self.cup] + np.array([0.0, CUP_HEIGHT + TARGET_OFFSET])

    def in_cup(self, states: np.ndarray) -> np.ndarray:
        """The ball lies wholly inside the target box (the Control Suite's test), (...,) bool."""
        offset = np.abs(self.target_position(states) - self.ball_position(states))
        return np.all(offset < TARGET_HALF_SIZE - BALL_RADIUS, axis=-1)

    def features(self, states: np.ndarray) -> np.ndarray:
        """The paper's 12 Q-features: ball and target positions and velocities, their offset, cos and sin of the
        angle of the line from the ball to the target, (..., 12)."""
        ball, target = self.ball_position(states), self.target_position(states)
        offset = target - ball
        angle = np.arctan2(offset[..., 1], offset[..., 0])
        return np.concatenate(
            [
                ball,
                target,
                states[..., self.ball_vel],
                states[..., self.cup_vel],
                offset,
                np.stack([np.cos(angle), np.sin(angle)], -1),
            ],
            axis=-1,
        )


class BallInCupModel(MujocoModel):
    """Batched ball-in-cup: cost 1 unless the reached state has the ball in the cup; a parameter draw per rollout
    when ``dynamics="biased"``.

    ``options`` go to :class:`~mpq_envs.mujoco_model.MujocoModel`: ``n_threads``, ``seed``, ``redraw_fraction``."""

    def __init__(self, dynamics: str | dict[str, float] = "biased", **options):
        model = build_model()
        super().__init__(model, FRAME_SKIP, action_space(), 12, parameters=PARAMETERS, dynamics=dynamics, **options)
        self.layout = StateLayout(model)

    def step_costs(self, next_states, next_sensordata, actions):
        return (~self.layout.in_cup(next_states)).astype(np.float64)

    def features(self, states, sensordata):
        return self.layout.features(states)


def action_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)


class BallInCupSparseEnv(gym.Env):
    """Catch the ball in the cup: cost 1 per step, 0 while the ball is in the cup (reward = -cost).

    Observations: ``"observation"`` the paper's 12 features, ``"state"`` MuJoCo's full physics state.
    ``info["is_success"]``: the ball is in the cup (read at the last step of an episode: success at its end).

    :param dynamics: ``"true"`` (the paper's true parameters, the default), ``"biased"`` (ball mass, inertia and
        string stiffness drawn from Table 1's biased ranges at every reset) or a dict such as ``{"ball_mass": 0.1}``
    :param resample: when ``"biased"`` parameters are drawn: ``"reset"`` (once per episode) or ``"step"`` (every
        step: domain randomization, the simulated experience of the paper's MPQ-DR)
    :param redraw_fraction: for the planner's model (:meth:`make_model`) under ``"biased"`` dynamics, the fraction
        of each planning call's parameter draws that are new: 1 (the default) a fresh draw for every rollout; less
        reuses earlier draws, picked at random, and saves their ``mj_setConst`` (:class:`mpq_envs.parameters.ModelPool`)
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        dynamics: str | dict[str, float] = "true",
        render_mode: str | None = None,
        resample: str = "reset",
        redraw_fraction: float = 1.0,
    ):
        self.redraw_fraction = check_redraw_fraction(redraw_fraction)
        self.render_mode = render_mode
        self.model = build_model()
        self.data = mujoco.MjData(self.model)
        self.parameters = EnvDynamics(self.model, PARAMETERS, dynamics, resample)
        self.dynamics, self.resample = self.parameters.dynamics, self.parameters.resample
        self.layout = StateLayout(self.model)
        self.action_space = action_space()
        state_dim = len(get_state(self.model, self.data))
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(-np.inf, np.inf, shape=(12,), dtype=np.float64),
                "state": spaces.Box(-np.inf, np.inf, shape=(state_dim,), dtype=np.float64),
            }
        )
        self._renderer: mujoco.Renderer | None = None

    def make_model(self, seed: int | None = None) -> BallInCupModel:
        return BallInCupModel(self.dynamics, seed=seed, redraw_fraction=self.redraw_fraction)

    def _obs(self) -> dict[str, np.ndarray]:
        state = get_state(self.model, self.data)
        return {"observation": self.layout.features(state), "state": state}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if not reset_data(self.model, self.data, self.parameters, self.np_random, options):
            # The Control Suite's start: the ball anywhere in a box below the cup, not touching it.
            while True:
                self.data.qpos[self.layout.ball - 1] = self.np_random.uniform([-0.2, 0.2], [0.2, 0.5])
                mujoco.mj_forward(self.model, self.data)
                if self.data.ncon == 0:
                    break
        return self._obs(), {"is_success": bool(self.layout.in_cup(get_state(self.model, self.data)))}

    def step(self, action):
        self.parameters.before_step(self.np_random)
        self.data.ctrl[:] = np.asarray(action, dtype=np.float64)
        mujoco.mj_step(self.model, self.data, nstep=FRAME_SKIP)
        obs = self._obs()
        in_cup = bool(self.layout.in_cup(obs["state"]))
        return obs, -float(not in_cup), False, False, {"is_success": in_cup}

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, 240, 320)
        self._renderer.update_scene(self.data)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
