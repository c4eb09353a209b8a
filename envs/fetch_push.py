"""FetchPushBlock from the MPQ paper: gymnasium-robotics' FetchPush (the Fetch arm pushes a block to a goal on a
table) with a dense cost, 4 s episodes, the paper's 33 Q-features and a biased block (Table 1), and its batched
``mujoco.rollout`` model.

The physics, reset and control are gymnasium-robotics' own (``MujocoFetchPushEnv``, its ``push.xml``): the arm is
driven through a mocap body welded to the gripper, and every env step sets the mocap to the gripper's current pose
plus 0.05 x the action, then runs 20 physics steps of 2 ms; the gripper's fingers are blocked. Differences from
``FetchPush-v4``: the action is the 3 position deltas (the blocked gripper's 4th action does nothing there), the
episode lasts 100 steps (4 s, the paper's) instead of 50, the cost is the block-to-goal distance (the "dense"
reward), and the model is compiled with sensors for the kinematics the planner needs (they do not change physics).
"""

from __future__ import annotations

import os
from typing import Any, ClassVar

import gymnasium_robotics.envs
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium_robotics.envs.fetch.push import MODEL_XML_PATH, MujocoFetchPushEnv
from gymnasium_robotics.utils import mujoco_utils, rotations

from mpq_envs.mujoco_model import (
    MujocoModel,
    TaskLayout,
    add_sensors,
    divergence_count,
    get_state,
    set_state,
)
from mpq_envs.mujoco_task import MujocoTaskEnv
from mpq_envs.parameters import Parameter, with_convention

PUSH_XML = os.path.join(os.path.dirname(gymnasium_robotics.envs.__file__), "assets", MODEL_XML_PATH)
FRAME_SKIP = 20  # gymnasium-robotics' n_substeps: an env step is 0.04 s
EPISODE_STEPS = 100  # 4 s, the paper's
POSITION_GAIN = 0.05  # gymnasium-robotics: the mocap moves by at most 5 cm per step
MOCAP_ROTATION = np.array([1.0, 0.0, 1.0, 0.0])  # gymnasium-robotics adds it to the gripper's quaternion every step
SUCCESS_DISTANCE = 0.05
GOAL_DIM = 3
FINGER_JOINTS = ("robot0:r_gripper_finger_joint", "robot0:l_gripper_finger_joint")
FEATURE_DIM = 33
# A copy of the model (its meshes) takes about 8 MB: larger batches share these many fresh draws per call.
MAX_MODEL_COPIES = 64
# contacts="task": the robot collides with the table and the block only, not with itself or the floor (its base's
# mesh on the floor and its torso's on its shoulder took most of each physics step: results/archive/fetch_contacts/).
# Bit 0: the floor's contacts, bit 1: the table's and the block's; a pair collides where one geom's contype meets the
# other's conaffinity.
ROBOT_CONTACT_BITS, OBJECT_CONTACT_BITS = (0, 2), (3, 3)  # (contype, conaffinity); the floor keeps (1, 1)

SENSORS = (
    ("gripper_pos", mujoco.mjtSensor.mjSENS_FRAMEPOS, mujoco.mjtObj.mjOBJ_XBODY, "robot0:gripper_link"),
    ("gripper_quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT, mujoco.mjtObj.mjOBJ_XBODY, "robot0:gripper_link"),
    ("grip_pos", mujoco.mjtSensor.mjSENS_FRAMEPOS, mujoco.mjtObj.mjOBJ_SITE, "robot0:grip"),
    ("grip_vel", mujoco.mjtSensor.mjSENS_FRAMELINVEL, mujoco.mjtObj.mjOBJ_SITE, "robot0:grip"),
    ("block_pos", mujoco.mjtSensor.mjSENS_FRAMEPOS, mujoco.mjtObj.mjOBJ_SITE, "object0"),
    ("block_quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT, mujoco.mjtObj.mjOBJ_SITE, "object0"),
    ("block_vel", mujoco.mjtSensor.mjSENS_FRAMELINVEL, mujoco.mjtObj.mjOBJ_SITE, "object0"),
    ("block_angvel", mujoco.mjtSensor.mjSENS_FRAMEANGVEL, mujoco.mjtObj.mjOBJ_SITE, "object0"),
)

# Table 1: every block parameter a uniform draw with bias 0.35 and sigma 0.45: by the authors' code (the default) from
# 0.74 to 1.96 x true, by the caption from -0.10 to 0.80 x true (mpq_envs.parameters.scaled_range). Floors: 1 % of the
# true mass, inertia and size (a block must have them), zero friction.
BIAS, SIGMA = 0.35, 0.45
PARAMETERS = (
    Parameter.scaled("block_mass", 2.0, BIAS, SIGMA, 0.02, "body_mass", ("body", "object0")),
    Parameter.scaled("block_inertia", 8.33e-4, BIAS, SIGMA, 8.33e-6, "body_inertia", ("body", "object0")),
    Parameter.scaled("block_sliding_friction", 1.0, BIAS, SIGMA, 0.0, "geom_friction", ("geom", "object0"), 0),
    Parameter.scaled("block_torsional_friction", 0.005, BIAS, SIGMA, 0.0, "geom_friction", ("geom", "object0"), 1),
    Parameter.scaled("block_rolling_friction", 1e-4, BIAS, SIGMA, 0.0, "geom_friction", ("geom", "object0"), 2),
    Parameter.scaled("block_size", 0.025, BIAS, SIGMA, 2.5e-4, "geom_size", ("geom", "object0")),
)


def build_model(contacts: str = "all") -> mujoco.MjModel:
    """gymnasium-robotics' push.xml with the planner's sensors and its mocap weld reset (as its env setup does);
    ``contacts="task"``: the robot collides with the table and the block only (:data:`ROBOT_CONTACT_BITS`)."""
    if contacts not in ("all", "task"):
        raise ValueError(f"contacts must be 'all' or 'task' (the robot's with the table and block only), got {contacts!r}")
    spec = mujoco.MjSpec.from_file(PUSH_XML)
    add_sensors(spec, SENSORS)
    if contacts == "task":
        for geom in spec.geoms:
            if geom.parent.name.startswith("robot0:") and geom.contype:
                geom.contype, geom.conaffinity = ROBOT_CONTACT_BITS
            elif geom.parent.name in ("table0", "object0"):
                geom.contype, geom.conaffinity = OBJECT_CONTACT_BITS
    model = spec.compile()
    mujoco_utils.reset_mocap_welds(model, mujoco.MjData(model))
    return model


class FetchLayout(TaskLayout):
    """Where things are in the state [full physics state, goal (3)] and in the sensordata."""

    def __init__(self, model: mujoco.MjModel, substeps: int = FRAME_SKIP):
        super().__init__(model)
        self.fingers, self.finger_vels = self.joint(FINGER_JOINTS)
        self.block = self.joint("object0:joint")[0] + np.arange(3)  # free joint: its position
        self.goal = self.physics_dim + np.arange(GOAL_DIM)
        self.dt = substeps * model.opt.timestep  # an env step, 0.04 s, whatever the model's physics step

    def distance(self, states: np.ndarray) -> np.ndarray:
        """Block to goal distance, (...,)."""
        return np.linalg.norm(states[..., self.goal] - states[..., self.block], axis=-1)

    def features(self, states: np.ndarray, sensordata: np.ndarray) -> np.ndarray:
        """The paper's 33 Q-features (its appendix), with gymnasium-robotics' quantities (velocities times the env
        step, the block's velocity relative to the gripper): gripper position, block position, block - gripper,
        finger positions (2), block Euler angles, block velocity, block angular velocity, finger velocities (2),
        gripper velocity, d(gripper, block), goal - block, d(goal, block), goal. (..., 33)"""
        grip = sensordata[..., self.sensor["grip_pos"]]
        grip_vel = sensordata[..., self.sensor["grip_vel"]] * self.dt
        block = sensordata[..., self.sensor["block_pos"]]
        block_vel = sensordata[..., self.sensor["block_vel"]] * self.dt - grip_vel
        block_angvel = sensordata[..., self.sensor["block_angvel"]] * self.dt
        block_euler = rotations.quat2euler(sensordata[..., self.sensor["block_quat"]])
        goal = states[..., self.goal]
        to_block, to_goal = block - grip, goal - block
        return np.concatenate(
            [
                grip,
                block,
                to_block,
                states[..., self.fingers],
                block_euler,
                block_vel,
                block_angvel,
                states[..., self.finger_vels] * self.dt,
                grip_vel,
                np.linalg.norm(to_block, axis=-1, keepdims=True),
                to_goal,
                np.linalg.norm(to_goal, axis=-1, keepdims=True),
                goal,
            ],
            axis=-1,
        )


def action_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)


class FetchPushModel(MujocoModel):
    """Batched FetchPushBlock: each env step sets the mocap from the gripper pose the previous step reached, so the
    H env steps are H ``mujoco.rollout`` calls (each threaded over the batch); cost = block-to-goal distance; a block
    parameter draw per rollout when ``dynamics="biased"``.

    :param bias_convention: how Table 1's bias and sigma give the biased range: ``"code"`` or ``"caption"``
        (:func:`mpq_envs.parameters.scaled_range`)
    :param substeps: physics steps per env step; fewer than the env's 20 lengthen the physics step so that an env step
        still lasts 0.04 s (a coarser, cheaper simulator of the same task: it is a biased one anyway)
    :param contacts: ``"all"`` (gymnasium-robotics') or ``"task"``: the robot collides with the table and the block
        only, not with itself or the floor, a cheaper simulator of the same push
    ``options`` go to :class:`~mpq_envs.mujoco_model.MujocoModel`: ``n_threads``, ``seed``, ``redraw_fraction``."""

    control_spec = mujoco.mjtState.mjSTATE_MOCAP_POS.value | mujoco.mjtState.mjSTATE_MOCAP_QUAT.value

    def __init__(
        self,
        dynamics: str | dict[str, float] = "biased",
        bias_convention: str = "code",
        substeps: int = FRAME_SKIP,
        contacts: str = "all",
        **options,
    ):
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f"substeps (physics steps per 0.04 s env step) must be an integer >= 1, got {substeps!r}")
        model = build_model(contacts)
        model.opt.timestep *= FRAME_SKIP / substeps  # the same 0.04 s per env step
        super().__init__(
            model,
            substeps,
            action_space(),
            FEATURE_DIM,
            extra_state_dim=GOAL_DIM,
            parameters=with_convention(PARAMETERS, bias_convention),
            dynamics=dynamics,
            max_model_copies=MAX_MODEL_COPIES,
            **options,
        )
        self.layout = FetchLayout(model, substeps)

    def env_step_trajectory(self, states, actions, models=None):
        n_rollouts, horizon = actions.shape[:2]
        models = self.models_for(n_rollouts) if models is None else models  # one draw per rollout for all its steps
        sensordata = self.sensors_at(states, models)  # (B, nsensordata) of s_0
        next_states = np.empty((n_rollouts, horizon, self.physics_dim))
        next_sensordata = np.empty((n_rollouts, horizon, self.model.nsensordata))
        # One more physics step than the env step, for the sensors of the state it reaches.
        substeps = self.frame_skip
        controls = np.empty((n_rollouts, substeps + 1, 7))  # (B, physics steps, mocap pos + quat)
        current = states
        for t in range(horizon):
            controls[:] = self.mocap_controls(sensordata, actions[:, t])[:, None]
            physics_states, physics_sensordata = self.physics_rollout(current, controls, models)
            next_states[:, t] = physics_states[:, substeps - 1]
            next_states[:, t, self.layout.fingers] = 0.0  # gymnasium-robotics' step callback: fingers blocked
            sensordata = next_sensordata[:, t] = physics_sensordata[:, substeps]
            current = next_states[:, t]
        return next_states, next_sensordata

    def mocap_controls(self, sensordata: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """gymnasium-robotics' control: the mocap pose (B, 7) = the gripper's pose (from its sensors, (B, nsensordata))
        + 0.05 x the actions (B, 3), its quaternion + [1, 0, 1, 0]."""
        gripper_pos = sensordata[:, self.layout.sensor["gripper_pos"]]
        gripper_quat = sensordata[:, self.layout.sensor["gripper_quat"]]
        return np.concatenate([gripper_pos + POSITION_GAIN * actions, gripper_quat + MOCAP_ROTATION], axis=1)

    def step_costs(self, next_states, next_sensordata, actions):
        return self.layout.distance(next_states)

    def features(self, states, sensordata):
        return self.layout.features(states, sensordata)


class _FetchPushWithSensors(MujocoFetchPushEnv):
    """gymnasium-robotics' FetchPush on the model of :func:`build_model` (the same physics, with the sensors)."""

    def _initialize_simulation(self):
        self.model = build_model()
        self.data = mujoco.MjData(self.model)
        self._model_names = mujoco_utils.MujocoModelNames(self.model)
        self.model.vis.global_.offwidth = self.width
        self.model.vis.global_.offheight = self.height
        self._env_setup(initial_qpos=self.initial_qpos)
        self.initial_time = self.data.time
        self.initial_qpos = np.copy(self.data.qpos)
        self.initial_qvel = np.copy(self.data.qvel)


class FetchPushBlockEnv(MujocoTaskEnv):
    """The MPQ paper's FetchPushBlock: gymnasium-robotics' FetchPush with the block's physics uncertain (Table 1).

    ## Description
    The Fetch arm's gripper, moved in Cartesian space, pushes a block across a table to a goal.

    ## Action Space
    ``Box(-1, 1, (3,), float32)``: the gripper's x, y and z displacement targets (gymnasium-robotics' scale).

    ## Observation Space
    ``Dict``: ``"observation"`` (33,), the paper's Q-features; ``"state"`` (47,), MuJoCo's full physics state
    followed by the goal (3), float64.

    ## Rewards
    Minus the block-to-goal distance every step.

    ## Starting State
    Block and goal drawn every episode within gymnasium-robotics' ranges (15 cm about the gripper). As there, nothing
    keeps the goal off the block: 6 % of the test starts (seeds 2000-2299) and 9 % of the validation starts
    (1000-1299) begin with the block within 5 cm of it, so doing nothing wins them.

    ## Episode End
    Never terminated; truncated after 100 steps of 0.04 s (4 s, the registered ``max_episode_steps``).
    ``info["is_success"]``: the block within 5 cm of the goal, read at the episode's last step.

    ## Arguments
    :param dynamics: ``"true"`` (gymnasium-robotics' block, the default), ``"biased"`` (the block's mass, inertia,
        friction and size drawn from Table 1's biased distribution, read by ``bias_convention``, at every reset) or a
        dict such as ``{"block_mass": 1.0}``
    :param resample: when ``"biased"`` parameters are drawn: ``"reset"`` or ``"step"`` (domain randomization)
    :param render_mode: ``"rgb_array"`` or None
    :param redraw_fraction: the planner's model's share of new parameter draws per call (:class:`MujocoTaskEnv`)
    :param model_substeps: physics steps per env step of the planner's model (:meth:`make_model`; the env itself always
        runs gymnasium-robotics' 20): fewer make a coarser, cheaper model of the same 0.04 s steps
    :param model_contacts: the planner's model's contacts: ``"task"`` (the default: the robot's with the table and the
        block only: faster physics, the same plans at true parameters, docs/RESULTS.md) or
        ``"all"`` (gymnasium-robotics'); the env itself keeps them all

    ## Version History
    - v0: the planner's model collides with the table and block only (``model_contacts="task"``), the biased ranges
      read as the authors' code reads Table 1 (``bias_convention="code"``); the earliest committed runs had every
      contact and the caption's reading.
    """

    model_class = FetchPushModel
    # MPQ's settings on this task (sb3_mpq.defaults): the paper's Table 3, its case study's H = 10, Algorithm 1's
    # schedule; the paper's equations (none of the authors' MPPI details won more validation starts:
    # results/archive/fetch_mppi_options).
    mpq_settings: ClassVar[dict[str, Any]] = dict(
        horizon=10, n_samples=36, noise_cov=3.0, temperature=0.01, step_size=0.5, gamma=0.9, n_iters=1, n_target_iters=3,
        # Algorithm 1: M minibatches of K after every episode (the paper gives no M and K) from the first one's end; a
        # Q target is an MPPI run, so SB3's gradient step per env step would train 10 to 100 times slower
        train_freq=(1, "episode"), gradient_steps=20, batch_size=64, learning_starts=100,
    )  # fmt: skip

    def __init__(self, model_substeps: int = FRAME_SKIP, model_contacts: str = "task", **kwargs: Any):
        self.model_substeps, self.model_contacts = model_substeps, model_contacts
        self.fetch = _FetchPushWithSensors(reward_type="dense", render_mode=kwargs.get("render_mode"))
        layout = FetchLayout(self.fetch.model)
        super().__init__(self.fetch.model, self.fetch.data, PARAMETERS, FEATURE_DIM, layout.physics_dim + GOAL_DIM, **kwargs)
        self.layout = layout
        self.action_space = action_space()

    def model_kwargs(self) -> dict[str, Any]:
        return {"bias_convention": self.bias_convention, "substeps": self.model_substeps, "contacts": self.model_contacts}

    def _state(self) -> np.ndarray:
        return np.concatenate([get_state(self.model, self.data), self.fetch.goal])

    def _get_obs(self) -> dict[str, np.ndarray]:
        state = self._state()
        return {"observation": self.layout.features(state, self.data.sensordata.copy()), "state": state}

    def _info(self, state: np.ndarray) -> dict[str, bool]:
        return {"is_success": bool(self.layout.distance(state) < SUCCESS_DISTANCE)}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.env_dynamics.draw(self.np_random)
        self.fetch.reset(seed=seed)
        if options is not None and "state" in options:
            state = np.asarray(options["state"], dtype=np.float64)
            set_state(self.model, self.data, state[: self.layout.physics_dim])
            self.fetch.goal = state[self.layout.physics_dim :].copy()
        obs = self._get_obs()
        return obs, self._info(obs["state"])

    def step(self, action):
        self.env_dynamics.before_step(self.np_random)
        diverged = divergence_count(self.data)
        self.fetch.step(np.append(np.asarray(action, dtype=np.float64), 0.0))  # the blocked gripper's action
        obs = self._get_obs()
        info = {**self._info(obs["state"]), "mujoco_diverged": divergence_count(self.data) > diverged}
        return obs, -float(self.layout.distance(obs["state"])), False, False, info

    def render(self) -> np.ndarray | None:
        return self.fetch.render() if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        super().close()  # the models it made
        self.fetch.close()
