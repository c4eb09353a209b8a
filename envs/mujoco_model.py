"""Batched models of MuJoCo envs: B start states x H actions through ``mujoco.rollout`` on a persistent thread pool.

A MuJoCo task's model subclasses :class:`MujocoModel` and says, vectorized over the batch, what an env step costs
and what the Q-features of a state are. The state is MuJoCo's full physics state (``mjSTATE_FULLPHYSICS``: time,
qpos, qvel, act, mocap, ...), the same vector the env returns as ``observation["state"]``.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Sequence

import mujoco
import numpy as np
from gymnasium import spaces
from mujoco import rollout

from mpq_envs.parameter_writing import EnvDynamics, ModelPool, write_parameters
from mpq_envs.parameters import Parameter, parse_dynamics, sample_parameters

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


class MujocoWarnings:
    """MuJoCo's warnings counted instead of printed: by default MuJoCo writes each to the terminal and appends it to
    ``MUJOCO_LOG.TXT`` in the working directory, and a diverging biased model in a planner raises one per diverged
    rollout, thousands a second (megabytes of log). Installed by the models (:meth:`install`) unless the process has
    a handler of its own; the first warning of each kind still reaches the user, as a Python ``RuntimeWarning``.
    Models attribute the warnings raised during their rollouts to themselves (``n_warnings``)."""

    count = 0
    _seen_kinds: set[str] = set()

    @classmethod
    def install(cls) -> None:
        if mujoco.get_mju_user_warning() is None:
            mujoco.set_mju_user_warning(cls._handle)

    @classmethod
    def _handle(cls, message: str) -> None:
        cls.count += 1
        kind = message.split(" at ")[0].split(". ")[0]  # the message without its DOF number and time
        if kind not in cls._seen_kinds:
            cls._seen_kinds.add(kind)
            warnings.warn(
                f"MuJoCo: {message} Further MuJoCo warnings are counted (the planner gives diverged rollouts zero "
                "weight), not printed: see the model's n_warnings, logged by MPQ as rollout/n_model_warnings.",
                RuntimeWarning,
                stacklevel=2,
            )


# MuJoCo's warnings for a state it resets because the simulation diverged (mj_checkPos / Vel / Acc).
DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)


def divergence_count(data: mujoco.MjData) -> int:
    """How often MuJoCo has reset ``data`` because its simulation diverged (the counters survive the reset). A real
    env step that raises it reports ``info["mujoco_diverged"]``, which MPQ counts."""
    return sum(data.warning[kind].number for kind in DIVERGENCE_WARNINGS)


def get_state(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The full physics state of ``data`` as a float64 vector (what the planner resets its model to)."""
    state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, state, STATE_SPEC)
    return state


def set_state(model: mujoco.MjModel, data: mujoco.MjData, state: np.ndarray) -> None:
    mujoco.mj_setState(model, data, np.asarray(state, dtype=np.float64), STATE_SPEC)
    mujoco.mj_forward(model, data)


def reset_data(
    model: mujoco.MjModel, data: mujoco.MjData, env_dynamics: EnvDynamics, rng: np.random.Generator, options: dict | None
) -> bool:
    """The reset of an env of your own that is not a ``MujocoEnv`` (examples/custom_mujoco_task.py): the parameters
    drawn for the episode, MuJoCo's reset, then the start state ``options["state"]`` where one is given (a chosen
    start). Returns whether it was; if not, the env draws its own. (:class:`~mpq_envs.mujoco_task.MujocoAssetTaskEnv`
    does the same through ``MujocoEnv.reset``.)"""
    env_dynamics.draw(rng)
    mujoco.mj_resetData(model, data)
    if options is not None and "state" in options:
        set_state(model, data, options["state"])
        return True
    return False


def qpos_index(model: mujoco.MjModel, joints: str | Sequence[str]) -> int | np.ndarray:
    """Where a joint's (first) qpos entry lies in the full physics state [time, qpos, qvel, ...]; an array for
    several joints."""
    if isinstance(joints, str):
        return 1 + int(model.jnt_qposadr[model.joint(joints).id])
    return np.array([qpos_index(model, joint) for joint in joints])


def qvel_index(model: mujoco.MjModel, joints: str | Sequence[str]) -> int | np.ndarray:
    """Where a joint's (first) qvel entry lies in the full physics state [time, qpos, qvel, ...]."""
    if isinstance(joints, str):
        return 1 + model.nq + int(model.jnt_dofadr[model.joint(joints).id])
    return np.array([qvel_index(model, joint) for joint in joints])


def add_sensors(spec: mujoco.MjSpec, sensors) -> None:
    """Add sensors (name, mjtSensor, mjtObj, object name) to a spec: the kinematics a task's costs and features need."""
    for name, sensor_type, object_type, object_name in sensors:
        spec.add_sensor(name=name, type=sensor_type, objtype=object_type, objname=object_name)


def sensor_slices(model: mujoco.MjModel) -> dict[str, slice]:
    """Where each named sensor's values lie in ``sensordata``."""
    slices = {}
    for i in range(model.nsensor):
        sensor = model.sensor(i)
        slices[sensor.name] = slice(int(sensor.adr[0]), int(sensor.adr[0] + sensor.dim[0]))
    return slices


class TaskLayout:
    """The base of a task's layout: where things lie in its state, which starts with MuJoCo's full physics state
    [time, qpos, qvel, ...] (its first ``physics_dim`` values), and in its ``sensordata`` (``sensor``: a slice per
    named sensor). A task's layout adds the indices and the geometry that its cost and features read."""

    def __init__(self, model: mujoco.MjModel):
        self.physics_dim = mujoco.mj_stateSize(model, STATE_SPEC)
        self.sensor = sensor_slices(model)
        self._model = model

    def joint(self, joints: str | Sequence[str]) -> tuple[int, int] | tuple[np.ndarray, np.ndarray]:
        """Where joints' (first) qpos and qvel entries lie in the state: two ints for a name, two arrays for several."""
        return qpos_index(self._model, joints), qvel_index(self._model, joints)


def ended_before(terminated: np.ndarray) -> np.ndarray:
    """The env steps (B, H) that come after an episode's end, from per-step ``terminated`` flags (B, H)."""
    return (np.cumsum(terminated, axis=1) - terminated) > 0


def default_thread_count() -> int:
    """Rollout threads by default: the cores this process may run on (its affinity where the OS has one, e.g. after
    ``taskset``), so that runs pinned side by side do not oversubscribe."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


class MujocoModel:
    """Open-loop rollouts of an MjModel for the planner: ``rollout(states, actions) -> (costs, features)``.

    Each action is held for ``frame_skip`` physics steps (one env step). ``costs[:, t]`` is the cost of the env step
    that applies ``a_t`` from ``s_t`` (a function of the state it reaches, ``s_{t+1}``, and of ``a_t``), and the
    features are those of ``s_{H-1}``, the state at which the planner's terminal Q(s_{H-1}, a_{H-1}) is evaluated.

    A rollout that MuJoCo stops because the simulation diverged (it then pads the remaining states with the last one,
    so time stops advancing) gets NaN costs from that env step on, and NaN features when it diverged before
    ``s_{H-1}``: the planner gives such samples zero weight and counts them.

    Subclasses implement :meth:`step_costs` and :meth:`features`; :meth:`controls` maps actions to MuJoCo controls
    (default: ``ctrl`` = action; ``control_spec`` says which inputs they are, e.g. mocap poses), :meth:`models_for`
    may return a model per rollout (sampled parameters), and :meth:`env_step_trajectory` may run the env steps one
    call at a time where a control depends on the state reached (a mocap target set from the gripper's pose).
    Sensors (added through ``mujoco.MjSpec`` where kinematics are needed) must be position or velocity stage.

    :param model: the MjModel (true parameters unless :meth:`models_for` says otherwise)
    :param frame_skip: physics steps per env step
    :param action_space: the env's action space
    :param feature_dim: size of the Q-features
    :param n_threads: rollout threads (None: the cores this process may use); one MjData each
    :param seed: seed of parameter draws (used by subclasses through ``self.rng``)
    :param parameters: the task's dynamics parameters (:mod:`mpq_envs.parameters`)
    :param dynamics: ``"true"``, ``"biased"`` (a fresh draw for every rollout of every call) or explicit values
    :param max_model_copies: MjModel copies kept for per-rollout draws (larger batches share the call's draws)
    :param redraw_fraction: under ``"biased"`` dynamics, the fraction of each call's draws that are new, in (0, 1]; the
        others are earlier draws reused at random (:class:`~mpq_envs.parameter_writing.ModelPool`). 1, the default, draws
        afresh for every rollout; less saves ``mj_setConst`` work where it rivals the physics (BallInCupSparse)
    :param extra_state_dim: entries the task appends to the physics state that the physics does not change (a goal):
        the state is then [full physics state, extra], and costs and features see the extra entries unchanged
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        frame_skip: int,
        action_space: spaces.Box,
        feature_dim: int,
        n_threads: int | None = None,
        seed: int | None = None,
        extra_state_dim: int = 0,
        parameters: Sequence[Parameter] = (),
        dynamics: str | dict[str, float] = "true",
        max_model_copies: int = 512,
        redraw_fraction: float = 1.0,
    ):
        if frame_skip < 1:
            raise ValueError(f"frame_skip must be >= 1, got {frame_skip}")
        self.model = model
        self.frame_skip = int(frame_skip)
        self.action_space = action_space
        self.feature_dim = int(feature_dim)
        self.physics_dim = mujoco.mj_stateSize(model, STATE_SPEC)
        self.extra_state_dim = int(extra_state_dim)
        self.state_dim = self.physics_dim + self.extra_state_dim
        self.n_threads = default_thread_count() if n_threads is None else int(n_threads)
        self.rng = np.random.default_rng(seed)
        self.parameters, self.dynamics = tuple(parameters), parse_dynamics(dynamics, parameters)
        self.model_pool = ModelPool(model, parameters, max_model_copies, redraw_fraction) if parameters else None
        self._calibration_pool: ModelPool | None = None
        if self.dynamics != "true":  # explicit values (and a first draw for "biased"): in the shared model
            values = sample_parameters(self.dynamics, parameters, self.rng, 1)
            write_parameters(model, parameters, {name: v[0] for name, v in values.items()}, mujoco.MjData(model))
        self._datas: list[mujoco.MjData] = []
        self._rollout_threads: rollout.Rollout | None = None
        self._outputs: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
        self._checked_shapes: set[tuple[int, ...]] = set()
        self.n_warnings = 0  # MuJoCo warnings (diverged rollouts) raised during this model's rollouts
        MujocoWarnings.install()

    @property
    def dt(self) -> float:
        """Seconds per env step: what the real env's ``dt`` must be for the model's plans to mean the same."""
        return self.frame_skip * float(self.model.opt.timestep)

    # What a task defines -----------------------------------------------------------------------------------------

    def step_costs(self, next_states: np.ndarray, next_sensordata: np.ndarray | None, actions: np.ndarray) -> np.ndarray:
        """Costs (B, H) of the env steps that reach ``next_states`` (B, H, state_dim) by ``actions`` (B, H, A);
        ``next_sensordata`` (B, H, nsensordata) are the sensors there (None without sensors)."""
        raise NotImplementedError

    def features(self, states: np.ndarray, sensordata: np.ndarray | None) -> np.ndarray:
        """Q-features (B, feature_dim) of full physics states (B, state_dim) with their sensors (B, nsensordata)."""
        raise NotImplementedError

    def step_terminations(self, next_states: np.ndarray, next_sensordata: np.ndarray | None) -> np.ndarray | None:
        """Whether each env step (B, H) that reaches ``next_states`` (B, H, state_dim) ends the episode, the env's own
        ``terminated``; None (the default, the paper's tasks): the task never ends before its time limit."""
        return None

    def controls(self, actions: np.ndarray) -> np.ndarray:
        """MuJoCo controls (B, H, nu) for env actions (B, H, A)."""
        return actions

    control_spec: int = mujoco.mjtState.mjSTATE_CTRL.value

    def models_for(self, n_rollouts: int) -> mujoco.MjModel | list[mujoco.MjModel]:
        """The model of each rollout: the shared model, or under ``"biased"`` dynamics a fresh draw per rollout."""
        if self.dynamics != "biased":
            return self.model
        assert self.model_pool is not None  # "biased" needs parameters
        return self.model_pool.models(self.dynamics, self.rng, n_rollouts)

    # Calibration: the parameter distribution and predictions at given parameters (sb3_mpq.calibration) ------------

    def parameter_ranges(self) -> dict[str, tuple[float, float]]:
        """The uniform ranges that ``"biased"`` draws come from."""
        return {p.name: p.biased_range for p in self.parameters}

    def set_parameter_ranges(self, ranges: dict[str, tuple[float, float]]) -> None:
        """Draw ``"biased"`` parameters from these ranges from now on (a calibrated distribution)."""
        self.parameters = tuple(dataclasses.replace(p, biased_range=tuple(ranges[p.name])) for p in self.parameters)
        if self.model_pool is not None:
            self.model_pool.parameters = list(self.parameters)

    def parameter_floors(self) -> dict[str, float]:
        """Each parameter's physical floor: a value below it simulates as the floor (a calibration refits on that)."""
        return {p.name: p.floor for p in self.parameters}

    def dynamics_state(self, states: np.ndarray) -> np.ndarray:
        """The part of states (..., state_dim) that the dynamics move and a calibration compares: qpos and qvel."""
        return states[..., 1 : 1 + self.model.nq + self.model.nv]

    def predict_states(self, values: dict[str, np.ndarray], states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The states (P, W, k, state_dim) that P parameter draws (``values``: (P,) per parameter) predict from W
        real states (W, state_dim) under the real actions that followed them (W, k, A). A value below its
        parameter's physical floor predicts as the floor does, as it would in a planner's draw."""
        table = np.stack([p.at_floor(np.asarray(values[p.name], dtype=np.float64)) for p in self.parameters], axis=1)
        if self._calibration_pool is None:  # its own copies: the planner's keep their draws
            self._calibration_pool = ModelPool(self.model, self.parameters, max_models=512)
        n_draws, n_windows = len(table), len(states)
        models = [model for model in self._calibration_pool.models_with(table) for _ in range(n_windows)]
        physics = np.tile(np.asarray(states, dtype=np.float64)[:, : self.physics_dim], (n_draws, 1))
        next_states, _ = self.env_step_trajectory(physics, np.tile(actions, (n_draws, 1, 1)), models)
        return next_states.reshape(n_draws, n_windows, actions.shape[1], self.physics_dim)

    # The batched rollout -----------------------------------------------------------------------------------------

    def seed(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)

    def _ensure_rollout_threads(self) -> None:
        if self._rollout_threads is None:
            self._datas = [mujoco.MjData(self.model) for _ in range(max(1, self.n_threads))]
            self._rollout_threads = rollout.Rollout(nthread=self.n_threads if self.n_threads > 1 else 0)

    def _output_arrays(self, n_rollouts: int, n_physics_steps: int) -> tuple[np.ndarray, np.ndarray]:
        key = (n_rollouts, n_physics_steps)
        if key not in self._outputs:
            states = np.empty((n_rollouts, n_physics_steps, self.physics_dim))
            sensordata = np.empty((n_rollouts, n_physics_steps, self.model.nsensordata))
            self._outputs = {key: (states, sensordata)}  # one batch shape at a time: acting and targets alternate rarely
        return self._outputs[key]

    def physics_rollout(
        self, states: np.ndarray, controls: np.ndarray, models: mujoco.MjModel | list[mujoco.MjModel] | None = None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Raw ``mujoco.rollout``: physics states (B, physics_dim), controls (B, T, ncontrol) -> states and sensordata
        (B, T, .) of each physics step (``models``: one per rollout, default :meth:`models_for`). MuJoCo computes
        sensors before it integrates, so ``sensordata[:, k]`` belongs to ``states[:, k - 1]`` (k = 0: the start
        state). The output arrays are reused by the next call of the same shape."""
        self._ensure_rollout_threads()
        assert self._rollout_threads is not None
        n_rollouts, n_physics_steps = controls.shape[:2]
        models = self.models_for(n_rollouts) if models is None else models
        if isinstance(models, mujoco.MjModel):
            models = [models] * n_rollouts
        out_states, out_sensordata = self._output_arrays(n_rollouts, n_physics_steps)
        # mujoco.rollout's argument checks cost about 0.3 ms a call (two mj_stateSize per model): done once per shape.
        shape = (n_rollouts, n_physics_steps, controls.shape[2], states.shape[1])
        warnings_before = MujocoWarnings.count
        self._rollout_threads.rollout(
            models,
            self._datas,
            np.ascontiguousarray(states, dtype=np.float64),
            np.ascontiguousarray(controls, dtype=np.float64),
            control_spec=self.control_spec,
            skip_checks=shape in self._checked_shapes,
            nstep=n_physics_steps,
            state=out_states,
            sensordata=out_sensordata,
        )
        self._checked_shapes.add(shape)
        self.n_warnings += MujocoWarnings.count - warnings_before
        return out_states, (out_sensordata if self.model.nsensordata else None)

    def env_step_trajectory(
        self, states: np.ndarray, actions: np.ndarray, models: list[mujoco.MjModel] | None = None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Physics states (B, physics_dim), actions (B, H, A) -> the physics states s_1 .. s_H reached after each env
        step (B, H, physics_dim) and their sensors (B, H, nsensordata), or None without sensors (``models``: one
        per rollout, default :meth:`models_for`).

        Open loop, one ``mujoco.rollout`` call. With sensors it runs one physics step more than the H env steps,
        because the sensors of a state are computed at the step that leaves it."""
        horizon = actions.shape[1]
        controls = np.repeat(self.controls(actions), self.frame_skip, axis=1)  # (B, H * frame_skip, ncontrol)
        if self.model.nsensordata:
            controls = np.concatenate([controls, controls[:, -1:]], axis=1)
        physics_states, physics_sensordata = self.physics_rollout(states, controls, models)
        env_step_ends = np.arange(1, horizon + 1) * self.frame_skip - 1  # physics step that ends env step t
        next_sensordata = None if physics_sensordata is None else physics_sensordata[:, env_step_ends + 1]
        return physics_states[:, env_step_ends], next_sensordata

    def sensors_at(self, states: np.ndarray, models: mujoco.MjModel | list[mujoco.MjModel] | None = None) -> np.ndarray:
        """Sensors (B, nsensordata) of physics states (B, physics_dim): one physics step, threaded like a rollout."""
        controls = np.zeros((len(states), 1, mujoco.mj_stateSize(self.model, self.control_spec)))
        _, sensordata = self.physics_rollout(states, controls, self.model if models is None else models)
        assert sensordata is not None, "sensors_at needs a model with sensors"
        return sensordata[:, 0].copy()

    def rollout(self, states: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """states (B, state_dim), actions (B, H, A) -> costs (B, H), features of s_{H-1} (B, feature_dim), and
        terminated (B, H) from :meth:`step_terminations`: the costs after a terminating step are 0."""
        n_rollouts, horizon = actions.shape[:2]
        states = np.asarray(states, dtype=np.float64)
        physics_states = states[:, : self.physics_dim]
        next_physics, next_sensordata = self.env_step_trajectory(physics_states, actions)  # (B, H, physics_dim)
        if self.extra_state_dim:  # the task's entries (a goal) stay what they were at the start
            extra = np.broadcast_to(states[:, None, self.physics_dim :], (n_rollouts, horizon, self.extra_state_dim))
            next_states = np.concatenate([next_physics, extra], axis=2)  # (B, H, state_dim)
        else:
            next_states = next_physics
        costs = np.asarray(self.step_costs(next_states, next_sensordata, actions), dtype=np.float64)  # (B, H)
        terminated = self.step_terminations(next_states, next_sensordata)
        if terminated is None:
            terminated = np.zeros(costs.shape, dtype=bool)
        else:
            terminated = np.asarray(terminated, dtype=bool)
            costs[ended_before(terminated)] = 0.0  # nothing more is paid after the episode's end

        diverged = self.diverged_steps(states, next_states)
        costs[diverged] = np.nan

        if horizon == 1:
            last_states = states
            last_sensordata = self.sensors_at(physics_states) if self.model.nsensordata else None
            last_diverged = np.zeros(n_rollouts, dtype=bool)
        else:
            last_states = next_states[:, horizon - 2]
            last_sensordata = None if next_sensordata is None else next_sensordata[:, horizon - 2]
            last_diverged = diverged[:, horizon - 2]
        features = np.asarray(self.features(last_states, last_sensordata), dtype=np.float64)  # (B, F)
        features[last_diverged] = np.nan
        return costs, features, terminated

    def diverged_steps(self, states: np.ndarray, next_states: np.ndarray) -> np.ndarray:
        """Which env steps (B, H) of rollouts from ``states`` (B, .) to ``next_states`` (B, H, .) come at or after a
        divergence: time (state entry 0) advances by timestep at every physics step unless MuJoCo stopped the
        rollout."""
        env_step_ends = np.arange(1, next_states.shape[1] + 1) * self.frame_skip - 1
        expected_time = states[:, :1] + self.model.opt.timestep * (env_step_ends + 1)  # (B, H)
        late = np.abs(next_states[:, :, 0] - expected_time) > 0.5 * self.model.opt.timestep
        return np.maximum.accumulate(late, axis=1)

    def close(self) -> None:
        if self._rollout_threads is not None:
            self._rollout_threads.close()
            self._rollout_threads = None

    def __getstate__(self) -> dict:
        # MjData and the thread pool are rebuilt where the model is used (after a copy or in a worker process).
        state = self.__dict__.copy()
        state.update(_datas=[], _rollout_threads=None, _outputs={}, _checked_shapes=set(), _calibration_pool=None)
        return state
