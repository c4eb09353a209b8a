"""Any Gymnasium MuJoCo env (``gymnasium.envs.mujoco``) for MPQ: its observation plus MuJoCo's full physics state,
and a batched model of it with cost = -reward.

    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5")
    model = MPQ("MlpPolicy", env, model_env_kwargs={"dynamics": "true"}, horizon=5)

Name the parameters you are unsure of (:func:`mpq_envs.uncertain.uncertain_parameters`) and the env takes biased
dynamics, domain randomization and per-rollout draws, as the paper's tasks do:

    uncertain = {"pole_mass": {"field": "body_mass", "name": "pole", "range": [0.5, 2.0], "scale": True},
                 "hinge_damping": {"field": "dof_damping", "name": "hinge", "range": [0.0, 0.5]}}
    env = gym.make("MPQ/GymMujoco-v0", env_id="InvertedPendulum-v5", uncertain=uncertain)
    model = MPQ("MlpPolicy", env, horizon=5)  # plans on the biased model: a fresh draw per rollout

Two models, both the env's own steps to machine precision (tests/test_gym_mujoco_rewards.py):

- :class:`GymMujocoModel`, for the v5 envs whose reward, termination and observation are functions of qpos, qvel,
  body positions and the action (HalfCheetah, Hopper, InvertedPendulum, Pusher, Swimmer, Walker2d:
  :mod:`mpq_envs.gym_mujoco_rewards`): ``mujoco.rollout`` on a thread pool, as the paper's tasks' models run;
- :class:`EnvStepModel`, the clone-and-step fallback for the others (their rewards or observations read contact or
  constraint forces, or RK4's last-stage kinematics): each rollout restores the start state into one of
  ``n_threads`` private copies of the env and calls its ``step`` H times, at Python speed, about the env's own steps
  per second per thread.
"""

from __future__ import annotations

import weakref
from concurrent.futures import ThreadPoolExecutor
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco import MujocoEnv

from mpq_envs.gym_mujoco_rewards import BODY_POSITION, VECTORIZED_REWARDS
from mpq_envs.mujoco_model import (
    MujocoModel,
    MujocoWarnings,
    add_sensors,
    default_thread_count,
    divergence_count,
    ended_before,
    get_state,
    sensor_slices,
    set_state,
)
from mpq_envs.parameter_writing import EnvDynamics, ParameterWriter
from mpq_envs.parameters import Parameter, parse_dynamics, sample_parameters
from mpq_envs.uncertain import uncertain_parameters


def mujoco_env_of(env: gym.Env, env_id: str) -> MujocoEnv:
    """The MujocoEnv under ``env``'s wrappers, or a clear error."""
    if not isinstance(env.unwrapped, MujocoEnv):
        raise TypeError(
            f"{env_id!r} is not a Gymnasium MuJoCo env (gymnasium.envs.mujoco.MujocoEnv): got {type(env.unwrapped)}"
        )
    return env.unwrapped


def make_mujoco_env(env_id: str, env_kwargs: dict[str, Any] | None) -> MujocoEnv:
    return mujoco_env_of(gym.make(env_id, disable_env_checker=True, **(env_kwargs or {})), env_id)


class EnvStepModel:
    """Batched model of a Gymnasium MuJoCo env by stepping private copies of it (see the module docstring).

    Costs are minus the rewards of ``env.step``; after a termination the rollout stays where it ended at cost 0
    (nothing more is earned or paid). Features are the env's observation at s_{H-1}. A rollout whose simulation
    diverged, which MuJoCo silently resets to the model's initial state, gets NaN costs from that step on (and NaN
    features if it diverged before s_{H-1}), as :class:`~mpq_envs.mujoco_model.MujocoModel`'s do: the planner gives
    it zero weight and counts it.

    With ``parameters``, ``dynamics`` is ``"true"`` (the env's own values), explicit values, or ``"biased"``: a
    fresh draw for every rollout, written into its env copy before the rollout (a few array writes and
    ``mj_setConst``, microseconds beside the Python of its steps).
    """

    def __init__(
        self,
        env_id: str,
        env_kwargs: dict[str, Any] | None = None,
        n_threads: int | None = None,
        parameters: tuple[Parameter, ...] = (),
        dynamics: str | dict[str, float] = "true",
        seed: int | None = None,
    ):
        self.env_id, self.env_kwargs = env_id, dict(env_kwargs or {})
        self.parameters, self.dynamics = tuple(parameters), parse_dynamics(dynamics, parameters)
        self.n_threads = default_thread_count() if n_threads is None else max(1, int(n_threads))
        self.envs = [make_mujoco_env(env_id, env_kwargs) for _ in range(self.n_threads)]
        template = self.envs[0]
        self.action_space = template.action_space
        self.state_dim = len(get_state(template.model, template.data))
        self.feature_dim = int(np.prod(template.observation_space.shape))
        self._writer = ParameterWriter(template.model, self.parameters)  # the copies share the template's layout
        self._scratch = [mujoco.MjData(env.model) for env in self.envs]  # mj_setConst's workspaces
        if isinstance(self.dynamics, dict):  # explicit values: written once
            for env, scratch in zip(self.envs, self._scratch, strict=True):
                self._writer.write(env.model, [self.dynamics[p.name] for p in self.parameters], scratch)
        self.rng = np.random.default_rng(seed)
        self._executor = ThreadPoolExecutor(self.n_threads) if self.n_threads > 1 else None
        self.n_warnings = 0  # MuJoCo warnings (diverged rollouts) raised during this model's rollouts
        MujocoWarnings.install()

    def seed(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)

    def _rollout_chunk(self, env: MujocoEnv, scratch, states, actions, values, costs, features, ended) -> None:
        horizon = actions.shape[1]
        for i in range(len(states)):
            if values is not None:  # this rollout's parameter draw
                self._writer.write(env.model, values[i], scratch)
            set_state(env.model, env.data, states[i])
            features[i] = env._get_obs()
            costs[i] = 0.0
            ended[i] = False
            divergences = divergence_count(env.data)
            for t in range(horizon):
                observation, reward, terminated, _, _ = env.step(actions[i, t])
                if divergence_count(env.data) != divergences:  # MuJoCo reset the state: the rest is not this rollout's
                    costs[i, t:] = np.nan
                    if t < horizon - 1:
                        features[i] = np.nan
                    break
                costs[i, t] = -reward
                if terminated or t < horizon - 1:
                    features[i] = observation  # ends as the observation of s_{H-1}, or of the terminal state
                if terminated:
                    ended[i, t] = True
                    break

    def rollout(self, states: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """states (B, state_dim), actions (B, H, A) -> costs (B, H), features of s_{H-1} (B, feature_dim), and
        terminated (B, H): the env step that ended the episode, the env's own ``terminated``."""
        costs = np.empty(actions.shape[:2])
        terminated = np.empty(actions.shape[:2], dtype=bool)
        features = np.empty((len(states), self.feature_dim))
        values = None
        if self.dynamics == "biased":  # drawn here, in one stream, so that a seed gives the same draws on any thread count
            drawn = sample_parameters("biased", self.parameters, self.rng, len(states))
            values = np.stack([drawn[p.name] for p in self.parameters], axis=1)  # (B, n_parameters)
        chunks = np.array_split(np.arange(len(states)), len(self.envs))
        jobs = [(k, idx) for k, idx in enumerate(chunks) if len(idx)]

        def run(job):
            k, idx = job
            chunk_costs = np.empty((len(idx), actions.shape[1]))
            chunk_features = np.empty((len(idx), self.feature_dim))
            chunk_ended = np.empty((len(idx), actions.shape[1]), dtype=bool)
            chunk_values = None if values is None else values[idx].tolist()
            outputs = (chunk_costs, chunk_features, chunk_ended)
            self._rollout_chunk(self.envs[k], self._scratch[k], states[idx], actions[idx], chunk_values, *outputs)
            costs[idx], features[idx], terminated[idx] = chunk_costs, chunk_features, chunk_ended

        warnings_before = MujocoWarnings.count
        if self._executor is None:
            for job in jobs:
                run(job)
        else:
            list(self._executor.map(run, jobs))
        self.n_warnings += MujocoWarnings.count - warnings_before
        return costs, features, terminated

    def close(self) -> None:
        """Stop the rollout threads and close the env copies."""
        if self._executor is not None:
            self._executor.shutdown()
            self._executor = None
        for env in self.envs:
            env.close()


class GymMujocoModel(MujocoModel):
    """Batched model of a Gymnasium MuJoCo v5 env whose reward is vectorized (:mod:`mpq_envs.gym_mujoco_rewards`):
    ``mujoco.rollout`` on the env's MjModel with the env's frame skip, costs = -reward, features = the env's
    observation, and what :class:`EnvStepModel` does at a termination (the rollout stays where it ended at cost 0;
    the features are the terminal observation). Parameter draws per rollout, as the paper's tasks' models do.

    Built from an env of its own (one of ``VECTORIZED_REWARDS``' classes, made with the real env's arguments: the
    reward's weights and ranges among them), whose MjModel it takes over; the other arguments are
    :class:`~mpq_envs.mujoco_model.MujocoModel`'s.
    """

    def __init__(
        self,
        env: MujocoEnv,
        n_threads: int | None = None,
        seed: int | None = None,
        parameters: tuple[Parameter, ...] = (),
        dynamics: str | dict[str, float] = "true",
    ):
        self.env_id = env.spec.id if env.spec is not None else type(env).__name__
        self.terms = VECTORIZED_REWARDS[type(env)](env)
        model = env.model
        if self.terms.sensors:  # the bodies its reward reads: the env's MJCF again, with a frame sensor on each
            # After an RK4 step data.xpos holds its last stage's kinematics, which no sensor reproduces.
            assert env.model.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4, "body positions need a one-stage integrator"
            spec = mujoco.MjSpec.from_file(env.fullpath)
            add_sensors(spec, [(name, *BODY_POSITION, name) for name in self.terms.sensors])
            model = spec.compile()
            self.terms.sensor = sensor_slices(model)
        self.nq, self.nv = model.nq, model.nv
        feature_dim = int(np.prod(env.observation_space.shape))
        super().__init__(
            model, env.frame_skip, env.action_space, feature_dim, n_threads, seed, parameters=parameters, dynamics=dynamics
        )

    def rollout(self, states: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """states (B, state_dim), actions (B, H, A) -> costs (B, H), features (B, feature_dim), terminated (B, H)."""
        states = np.asarray(states, dtype=np.float64)
        horizon = actions.shape[1]
        models = self.models_for(len(states))  # one draw per rollout, for its steps and its start's sensors
        controls = np.repeat(self.controls(actions), self.frame_skip, axis=1)
        physics_states, physics_sensordata = self.physics_rollout(states, controls, models)
        env_step_ends = np.arange(1, horizon + 1) * self.frame_skip - 1
        next_states = physics_states[:, env_step_ends]
        path = np.concatenate([states[:, None], next_states], axis=1)  # s_0 .. s_H: (B, H + 1, state_dim)
        qpos, qvel = path[..., 1 : 1 + self.nq], path[..., 1 + self.nq : 1 + self.nq + self.nv]
        sensors = None
        if physics_sensordata is not None:
            # What env.step reads from data.xpos after mj_step: the kinematics of the state before its last physics
            # step (mj_step computes them before it integrates), the sensors of that step. At s_0, the env's own
            # after its reset's mj_forward.
            after_steps = physics_sensordata[:, env_step_ends]
            sensors = np.concatenate([self.sensors_at(states, models)[:, None], after_steps], axis=1)
        rewards, terminated = self.terms.reward(
            qpos[:, :-1], qpos[:, 1:], qvel[:, 1:], actions, None if sensors is None else sensors[:, 1:]
        )
        after_end = ended_before(terminated)
        costs = np.where(after_end, 0.0, -rewards)
        first_end = np.where(terminated.any(axis=1), terminated.argmax(axis=1), horizon)
        feature_step = np.where(first_end < horizon, first_end + 1, horizon - 1)  # into path: s_{H-1} or the end
        rows = np.arange(len(states))
        at_feature = None if sensors is None else sensors[rows, feature_step]
        features = self.terms.observation(qpos[rows, feature_step], qvel[rows, feature_step], at_feature)
        features = features.astype(np.float64)
        diverged = self.diverged_steps(states, next_states)
        costs[diverged & ~after_end] = np.nan
        features[(feature_step > 0) & diverged[rows, np.maximum(feature_step - 1, 0)]] = np.nan
        return costs, features, terminated & ~after_end

    def step_costs(self, next_states, next_sensordata, actions):
        raise NotImplementedError("GymMujocoModel computes its costs in rollout (they need the state before each step)")


class MujocoStateObservation(gym.ObservationWrapper):
    """Any Gymnasium MuJoCo env with Dict observations: ``"observation"`` (the env's own, the Q-features) and
    ``"state"`` (MuJoCo's full physics state, float64), and its batched model (:meth:`make_model`, clone-and-step).
    Rewards, terminations and the time limit are the env's. Wrap an env, or give its id:

        env = MujocoStateObservation(gym.make("Hopper-v5"))
        env = gym.make("MPQ/GymMujoco-v0", env_id="Hopper-v5")  # the same, registered for MPQ's model_env

    :param env: a Gymnasium MuJoCo env (made from a registered id: the model makes copies of it by that id), or its id
    :param env_id: instead of ``env``, a registered Gymnasium MuJoCo env id, e.g. ``"InvertedPendulum-v5"``
    :param env_kwargs: with ``env_id``, its keyword arguments
    :param uncertain: the parameters you are unsure of, by name (:func:`mpq_envs.uncertain.uncertain_parameters`);
        None: the env's own physics only
    :param dynamics: ``"true"`` (the env's own values), ``"biased"`` (a draw from the uncertain ranges per episode or
        step; the model: per rollout) or a dict of explicit values; anything but ``"true"`` needs ``uncertain``
    :param resample: ``"reset"`` (a draw per episode) or ``"step"`` (per step: domain randomization)
    :param n_threads: threads of the model (:meth:`make_model`)
    """

    # The generic settings, SB3's per-step schedule included: with replayed Q targets (no physics) it beat Algorithm
    # 1's 20 minibatches an episode on Hopper and HalfCheetah at 1.3-1.5x acting (results/archive/stock_suite/RULE.md).
    mpq_settings: ClassVar[dict[str, Any]] = {}

    def __init__(
        self,
        env: gym.Env | str | None = None,
        env_id: str | None = None,
        env_kwargs: dict[str, Any] | None = None,
        uncertain: dict[str, dict] | None = None,
        dynamics: str | dict[str, float] = "true",
        resample: str = "reset",
        n_threads: int | None = None,
    ):
        if isinstance(env, str):  # MujocoStateObservation("Hopper-v5"), as the class it replaces was called
            env, env_id = None, env
        if (env is None) == (env_id is None):
            raise ValueError("Give the MuJoCo env to wrap (env=...) or its registered id (env_id=...), one of them")
        if env is None:
            env = gym.make(env_id, **(env_kwargs or {}))  # with its TimeLimit
        elif env.spec is None:
            raise ValueError("The wrapped env must come from gym.make(<registered id>): its model makes copies of it by id")
        else:
            env_id, env_kwargs = env.spec.id, env.spec.kwargs
        if uncertain is None and dynamics != "true":
            raise ValueError(
                f"{env_id!r} has no biased parameter distribution, so dynamics must be 'true', got {dynamics!r}. "
                "Name the parameters you are unsure of with uncertain={'pole_mass': {'field': 'body_mass', 'name': "
                "'pole', 'range': [0.5, 2.0], 'scale': True}, ...} (mpq_envs.uncertain.uncertain_parameters), or plan "
                "on the true model with MPQ(..., model_env_kwargs={'dynamics': 'true'})."
            )
        super().__init__(env)
        self.env_id, self.env_kwargs, self.n_threads = env_id, dict(env_kwargs or {}), n_threads
        self._mujoco_env = mujoco_env_of(env, env_id)
        # Read from the env's model before any draw is written into it: the MJCF's own values are the true ones.
        self.uncertain = uncertain
        self.parameters = () if uncertain is None else uncertain_parameters(self._mujoco_env.model, uncertain)
        self._dynamics = EnvDynamics(self._mujoco_env.model, self.parameters, dynamics, resample)
        self.dynamics, self.resample = self._dynamics.dynamics, self._dynamics.resample
        self._draws = np.random.default_rng()
        self._models: weakref.WeakSet[EnvStepModel] = weakref.WeakSet()
        state_dim = len(get_state(self._mujoco_env.model, self._mujoco_env.data))
        self.observation_space = spaces.Dict(
            {
                "observation": env.observation_space,
                "state": spaces.Box(-np.inf, np.inf, shape=(state_dim,), dtype=np.float64),
            }
        )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """The episode's parameter draw (under ``"biased"`` dynamics), then the env's own reset. The draws have a
        generator of their own, seeded from ``seed``, so that the env's start states are those of the stock env."""
        if seed is not None:
            self._draws = np.random.default_rng([seed, 1])
        self._dynamics.draw(self._draws)
        return super().reset(seed=seed, options=options)

    def step(self, action):
        self._dynamics.before_step(self._draws)  # domain randomization: a draw every step
        diverged = divergence_count(self._mujoco_env.data)
        observation, reward, terminated, truncated, info = super().step(action)
        info["mujoco_diverged"] = divergence_count(self._mujoco_env.data) > diverged
        return observation, reward, terminated, truncated, info

    def observation(self, observation: np.ndarray) -> dict[str, np.ndarray]:
        return {"observation": observation, "state": get_state(self._mujoco_env.model, self._mujoco_env.data)}

    def true_parameters(self) -> dict[str, float]:
        """The MJCF's value of each uncertain parameter (1 for a scaled one: what a calibration should find)."""
        return {p.name: p.true for p in self.parameters}

    def make_model(self, seed: int | None = None) -> GymMujocoModel | EnvStepModel:
        """The batched model of this env, with its dynamics (``"biased"``: a draw per rollout): through
        ``mujoco.rollout`` where its reward is vectorized (:class:`GymMujocoModel`), else clone-and-step
        (:class:`EnvStepModel`); :meth:`close` closes it too."""
        if type(self._mujoco_env) in VECTORIZED_REWARDS:
            template = make_mujoco_env(self.env_id, self.env_kwargs)  # the model's own MjModel
            model = GymMujocoModel(template, self.n_threads, seed, self.parameters, self.dynamics)
        else:
            model = EnvStepModel(self.env_id, self.env_kwargs, self.n_threads, self.parameters, self.dynamics, seed)
        self._models.add(model)
        return model

    def close(self) -> None:
        for model in list(self._models):
            model.close()
        super().close()
