"""FrankaDrawerOpen from the MPQ paper: a velocity-controlled 7-DOF Franka Panda opens a cabinet drawer; randomized
damping and frictionloss of the robot and drawer joints (Table 1); and its batched ``mujoco.rollout`` model.

The arm is gymnasium-robotics' Panda (its Franka Kitchen assets: meshes, inertias, the collision geoms); the cabinet,
the drawer on a slide joint and its bar handle are ours. Velocity control: the 7 actions are joint velocity targets
(rad/s, within +-1) tracked by MuJoCo velocity servos (the Panda's force limits, 87 and 12 Nm), with the arm's
gravity compensated (``gravcomp``), as a torque-controlled Panda in velocity mode does; the fingers are held open so
the handle fits between them. Physics at 250 Hz, 10 physics steps per env step of 0.04 s, 100 steps (4 s, the
paper's). The arm starts in a random configuration about a pose facing the drawer every episode.

Cost (Table 3): ``d(ee, handle) + 0.08 d_ang(ee, handle) - 1 + d_drawer / d_max``, read with ``d_drawer`` the
drawer's remaining distance to its target opening (0.15 m) and ``d_max`` that target, so the last term falls from
0 (closed) to -1 (open at the target). ``d_ang`` is the angle between the end effector's frame and the grasp frame
at the handle. Success: the drawer within 1 cm of the target opening at the episode's end.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, ClassVar

import gymnasium_robotics.envs
import mujoco
import numpy as np
from gymnasium import spaces

from mpq_envs.mujoco_model import (
    MujocoModel,
    TaskLayout,
    add_sensors,
    divergence_count,
    get_state,
)
from mpq_envs.mujoco_task import MujocoAssetTaskEnv, frame_skip_of
from mpq_envs.parameter_writing import write_parameters
from mpq_envs.parameters import Parameter, with_convention

FRANKA_ASSETS = os.path.join(os.path.dirname(gymnasium_robotics.envs.__file__), "assets", "kitchen_franka", "franka_assets")
CONTROL_STEP = 0.04  # s: 10 physics steps of 4 ms, 100 steps per 4 s episode
PHYSICS_STEP = 0.004  # s, the asset's timestep
ARM_JOINTS = tuple(f"robot:panda0_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("robot:panda0_finger_joint1", "robot:panda0_finger_joint2")
# The pose the arm starts about: the hand points at the handle (+x) with its fingers opening vertically.
NOMINAL_ARM = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 1.571])
START_NOISE = 0.15  # rad, uniform, per joint
TARGET_OPENING = 0.15  # m: d_max
SUCCESS_TOLERANCE = 0.01
ANGLE_WEIGHT = 0.08
MAX_JOINT_SPEED = 1.0  # rad/s
FEATURE_DIM = 39
MAX_MODEL_COPIES = 256  # about 0.7 MB each

ASSET = Path(__file__).resolve().parent / "assets" / "franka_drawer.xml"

SENSORS = tuple(
    (f"{prefix}_{quantity}", sensor_type, mujoco.mjtObj.mjOBJ_SITE, site)
    for prefix, site in (("ee", "end_effector"), ("handle", "handle"))
    for quantity, sensor_type in (
        ("pos", mujoco.mjtSensor.mjSENS_FRAMEPOS),
        ("quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT),
        ("vel", mujoco.mjtSensor.mjSENS_FRAMELINVEL),
        ("angvel", mujoco.mjtSensor.mjSENS_FRAMEANGVEL),
    )
)

# Table 1: damping and frictionloss of the 7 arm joints and the drawer's, one draw each, uniform with bias 0.1 and
# sigma 10: by the authors' code (the default) from -0.99 to 1.21, by the caption from -0.99 to 1.01
# (mpq_envs.parameters.scaled_range); clipped at the floor 0 either way.
JOINTS = (*ARM_JOINTS, "drawer")
PARAMETERS = (
    Parameter.scaled("damping", 0.1, 0.1, 10.0, 0.0, "dof_damping", ("joint", JOINTS)),
    Parameter.scaled("frictionloss", 0.1, 0.1, 10.0, 0.0, "dof_frictionloss", ("joint", JOINTS)),
)


def build_model() -> mujoco.MjModel:
    """The Panda and the drawer cabinet, with velocity servos, open fingers, gravity compensation and the sensors;
    without the Panda's visual meshes (renders show its collision meshes)."""
    include = {f"franka_{name}.xml": (Path(FRANKA_ASSETS) / f"{name}.xml").read_bytes() for name in ("assets", "chain")}
    spec = mujoco.MjSpec.from_string(ASSET.read_text(), include=include)
    spec.meshdir = str(Path(FRANKA_ASSETS) / "meshes")
    # The visual meshes (massless, contact-free) are 97 % of the model: a copy per rollout would take 23 MB, 0.7 without.
    for geom in [g for g in spec.geoms if g.contype == 0 and g.conaffinity == 0]:
        spec.delete(geom)
    for mesh in [m for m in spec.meshes if m.name.endswith("_viz")]:
        spec.delete(mesh)
    for body in spec.bodies:
        if body.name.startswith("panda0_"):
            body.gravcomp = 1.0
    for joint_name, (kv, force) in zip(ARM_JOINTS, [(80.0, 87.0)] * 4 + [(12.0, 12.0)] * 3, strict=True):
        actuator = spec.add_actuator(name=joint_name.split(":")[1], target=joint_name)
        actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
        actuator.set_to_velocity(kv=kv)
        actuator.ctrlrange, actuator.ctrllimited = [-MAX_JOINT_SPEED, MAX_JOINT_SPEED], True
        actuator.forcerange, actuator.forcelimited = [-force, force], True
    for joint_name in FINGER_JOINTS:
        actuator = spec.add_actuator(name=joint_name.split(":")[1], target=joint_name)
        actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
        actuator.set_to_position(kp=500.0)
        actuator.ctrlrange, actuator.ctrllimited = [0.0, 0.04], True
    add_sensors(spec, SENSORS)
    model = spec.compile()
    # The paper's true damping and frictionloss of the arm and drawer joints (the assets: damping 100 and 10).
    values = {p.name: p.true for p in PARAMETERS}
    write_parameters(model, PARAMETERS, values, mujoco.MjData(model))
    return model


class FrankaLayout(TaskLayout):
    """Indices of the full physics state [time, qpos (7 arm, 2 fingers, drawer), qvel (same)] and the sensors."""

    def __init__(self, model: mujoco.MjModel):
        super().__init__(model)
        self.arm = self.joint(ARM_JOINTS)[0]
        self.drawer, self.drawer_vel = self.joint("drawer")

    def remaining(self, states: np.ndarray) -> np.ndarray:
        """The drawer's distance to its target opening, (...,)."""
        return np.abs(TARGET_OPENING - states[..., self.drawer])

    def angle(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The rotation from the end effector's frame to the handle's grasp frame: quaternion (..., 4), angle (...,)."""
        w0, x0, y0, z0 = np.moveaxis(sensordata[..., self.sensor["ee_quat"]], -1, 0)
        w1, x1, y1, z1 = np.moveaxis(sensordata[..., self.sensor["handle_quat"]], -1, 0)
        x0, y0, z0 = -x0, -y0, -z0  # the ee quaternion's conjugate, times the handle's
        relative = np.stack(
            [
                w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
                w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
                w0 * y1 + y0 * w1 + z0 * x1 - x0 * z1,
                w0 * z1 + z0 * w1 + x0 * y1 - y0 * x1,
            ],
            axis=-1,
        )
        return relative, 2.0 * np.arccos(np.clip(np.abs(relative[..., 0]), 0.0, 1.0))

    def costs(self, states: np.ndarray, sensordata: np.ndarray) -> np.ndarray:
        distance = np.linalg.norm(sensordata[..., self.sensor["handle_pos"]] - sensordata[..., self.sensor["ee_pos"]], axis=-1)
        _, angle = self.angle(sensordata)
        return distance + ANGLE_WEIGHT * angle - 1.0 + self.remaining(states) / TARGET_OPENING

    def features(self, states: np.ndarray, sensordata: np.ndarray) -> np.ndarray:
        """39 Q-features after the paper's list: ee and handle positions, handle - ee, ee and handle velocities
        (linear and angular, 6 each), ee and handle quaternions, the drawer (opening, its speed, the remaining
        distance to the target and its fraction of the target), d(ee, handle), the relative quaternion and angle."""
        sensor = {name: sensordata[..., where] for name, where in self.sensor.items()}
        offset = sensor["handle_pos"] - sensor["ee_pos"]
        relative, angle = self.angle(sensordata)
        opening, remaining = states[..., self.drawer], self.remaining(states)
        drawer = np.stack([opening, states[..., self.drawer_vel], remaining, remaining / TARGET_OPENING], axis=-1)
        return np.concatenate(
            [
                sensor["ee_pos"],
                sensor["handle_pos"],
                offset,
                sensor["ee_vel"],
                sensor["ee_angvel"],
                sensor["handle_vel"],
                sensor["handle_angvel"],
                sensor["ee_quat"],
                sensor["handle_quat"],
                drawer,
                np.linalg.norm(offset, axis=-1, keepdims=True),
                relative,
                angle[..., None],
            ],
            axis=-1,
        )


def action_space() -> spaces.Box:
    return spaces.Box(-MAX_JOINT_SPEED, MAX_JOINT_SPEED, shape=(len(ARM_JOINTS),), dtype=np.float32)


def joint_controls(actions: np.ndarray) -> np.ndarray:
    """MuJoCo ctrl (..., 9) for arm velocity targets (..., 7): the fingers' position servos held open."""
    fingers = np.full((*actions.shape[:-1], len(FINGER_JOINTS)), 0.04)
    return np.concatenate([actions, fingers], axis=-1)


class FrankaDrawerModel(MujocoModel):
    """Batched FrankaDrawerOpen, open loop in one ``mujoco.rollout`` call; a damping and frictionloss draw per
    rollout when ``dynamics="biased"``.

    :param bias_convention: how Table 1's bias and sigma give the biased range: ``"code"`` or ``"caption"``
        (:func:`mpq_envs.parameters.scaled_range`)
    :param control_step: seconds per env step, a multiple of the 4 ms physics step (the env's)
    ``options`` go to :class:`~mpq_envs.mujoco_model.MujocoModel`: ``n_threads``, ``seed``, ``redraw_fraction``."""

    def __init__(
        self,
        dynamics: str | dict[str, float] = "biased",
        bias_convention: str = "code",
        control_step: float = CONTROL_STEP,
        **options,
    ):
        model = build_model()
        super().__init__(
            model,
            frame_skip_of(control_step, float(model.opt.timestep)),
            action_space(),
            FEATURE_DIM,
            parameters=with_convention(PARAMETERS, bias_convention),
            dynamics=dynamics,
            max_model_copies=MAX_MODEL_COPIES,
            **options,
        )
        self.layout = FrankaLayout(model)

    def controls(self, actions):
        return joint_controls(actions)

    def step_costs(self, next_states, next_sensordata, actions):
        return self.layout.costs(next_states, next_sensordata)

    def features(self, states, sensordata):
        return self.layout.features(states, sensordata)


class FrankaDrawerOpenEnv(MujocoAssetTaskEnv):
    """The MPQ paper's FrankaDrawerOpen: a velocity-controlled Franka Panda opens a drawer to 0.15 m (module
    docstring: the model and the cost).

    ## Description
    The arm starts facing a cabinet and must grasp the drawer's bar handle and pull it open to the target opening.
    What the planner does not know is the joints' damping and frictionloss (Table 1).

    ## Action Space
    ``Box(-1, 1, (7,), float32)``: the arm's joint velocity targets in rad/s, tracked by velocity servos.

    ## Observation Space
    ``Dict``: ``"observation"`` (39,), the Q-features after the paper's list (end effector and handle positions,
    velocities and quaternions, the drawer's opening and remaining distance, their distances and relative angle);
    ``"state"`` (21,), MuJoCo's full physics state, float64.

    ## Rewards
    Minus the paper's dense cost (Table 3): ``d(ee, handle) + 0.08 d_ang(ee, handle) - 1 + d_drawer / d_max``.

    ## Starting State
    Each arm joint uniform within ``start_noise`` rad of the pose facing the drawer, at rest; the drawer closed.

    ## Episode End
    Never terminated; truncated after the registered ``max_episode_steps``, 100 (4 s at the default 0.04 s).
    ``info["is_success"]``: the drawer within 1 cm of the target opening, read at the episode's last step.

    ## Arguments
    :param dynamics: ``"true"`` (damping and frictionloss 0.1, the default), ``"biased"`` (both drawn from Table 1's
        distribution, read by ``bias_convention``, at every reset) or a dict such as ``{"damping": 0.5}``
    :param resample: when ``"biased"`` parameters are drawn: ``"reset"`` or ``"step"`` (domain randomization)
    :param render_mode: ``"rgb_array"`` or None
    :param start_noise: half-width (rad) of the uniform draw of each arm joint about the pose facing the drawer at
        every reset; larger values start the hand farther from the handle (a harder task)
    :param redraw_fraction: the planner's model's share of new parameter draws per call (:class:`MujocoTaskEnv`)
    :param control_step: seconds per env step, a multiple of the 4 ms physics step (default 0.04); the planner's
        model steps the same. At another step, pass ``max_episode_steps`` to ``gym.make`` for 4 s episodes.

    ## Version History
    - v1: episodes end at the registered ``max_episode_steps`` (100), as Gymnasium's envs do.
    - v0: the env truncated its own episodes after 4 s at any ``control_step``, and the spec had no
      ``max_episode_steps``; the archived results ran it, the earliest with the biased ranges read by Table 1's
      caption (``bias_convention="caption"``), the later by the authors' code (the default). The id now makes v1,
      which plays the same episodes at the default step, so that those runs' logs and agent load.
    """

    model_class = FrankaDrawerModel
    # MPQ's settings on this task (sb3_mpq.defaults): the paper's Table 3, H = 10 and one target iteration (its
    # appendix), Algorithm 1's schedule.
    mpq_settings: ClassVar[dict[str, Any]] = dict(
        horizon=10, n_samples=36, noise_cov=4.0, temperature=0.05, step_size=0.55, gamma=0.9, n_iters=1, n_target_iters=1,
        # Algorithm 1: M minibatches of K after every episode (the paper gives no M and K) from the first one's end; a
        # Q target is an MPPI run, so SB3's gradient step per env step would train 10 to 100 times slower
        train_freq=(1, "episode"), gradient_steps=20, batch_size=64, learning_starts=100,
    )  # fmt: skip

    def __init__(
        self,
        start_noise: float = START_NOISE,
        control_step: float = CONTROL_STEP,
        **kwargs: Any,
    ):
        if not 0 <= start_noise <= np.pi:
            raise ValueError(f"start_noise (rad, about the nominal arm pose) must be in [0, pi], got {start_noise}")
        self.start_noise = float(start_noise)
        super().__init__(ASSET, PHYSICS_STEP, control_step, PARAMETERS, FEATURE_DIM, **kwargs)
        self.layout = FrankaLayout(self.model)
        self.action_space = action_space()
        self._cabinet_body = self.model.body("cabinet").id

    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        model = build_model()  # the asset with the Panda's chain, its visual meshes left out, the sensors added
        return model, mujoco.MjData(model)

    def model_kwargs(self) -> dict[str, Any]:
        return {"bias_convention": self.bias_convention, "control_step": self.control_step}

    def _get_obs(self) -> dict[str, np.ndarray]:
        state = get_state(self.model, self.data)
        return {"observation": self.layout.features(state, self.data.sensordata.copy()), "state": state}

    def _info(self, state: np.ndarray) -> dict[str, bool]:
        return {"is_success": bool(self.layout.remaining(state) < SUCCESS_TOLERANCE)}

    def _touches_cabinet(self) -> bool:
        bodies = self.model.geom_bodyid[self.data.contact.geom[: self.data.ncon]]  # (ncon, 2)
        root = self.model.body_rootid[bodies]
        return bool(np.any(root == self.model.body_rootid[self._cabinet_body]))

    def reset_model(self) -> dict[str, np.ndarray]:
        self.env_dynamics.draw(self.np_random)
        self.data.ctrl[:] = joint_controls(np.zeros(len(ARM_JOINTS)))
        if not self.start_at_chosen_state():
            while True:  # a random arm configuration about the nominal pose, clear of the cabinet
                noise = self.np_random.uniform(-self.start_noise, self.start_noise, len(ARM_JOINTS))
                self.data.qpos[self.layout.arm - 1] = NOMINAL_ARM + noise
                self.data.qpos[self.layout.joint(FINGER_JOINTS)[0] - 1] = 0.04
                mujoco.mj_forward(self.model, self.data)
                if not self._touches_cabinet():
                    break
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, bool]:
        return self._info(get_state(self.model, self.data))

    def step(self, action):
        self.env_dynamics.before_step(self.np_random)
        diverged = divergence_count(self.data)
        self.do_simulation(joint_controls(np.asarray(action, dtype=np.float64)), self.frame_skip)
        mujoco.mj_forward(self.model, self.data)  # the sensors of the state reached
        obs = self._get_obs()
        cost = float(self.layout.costs(obs["state"], self.data.sensordata))
        info = {**self._info(obs["state"]), "mujoco_diverged": divergence_count(self.data) > diverged}
        return obs, -cost, False, False, info

    def scene_option(self) -> mujoco.MjvOption:
        option = mujoco.MjvOption()
        option.geomgroup[3] = 1  # the Panda's collision meshes
        return option
