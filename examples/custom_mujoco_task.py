"""Bring your own MuJoCo model: a torque-limited pendulum in MJCF whose mass and damping the planner does not know.

Three pieces make an MJCF a task MPQ can plan on, the same three every ``MPQ/...`` MuJoCo task has:

1. its **uncertain parameters**, named as the paper's Table 1 names its own: which MjModel field of which body, geom,
   joint, tendon or actuator, and the biased range the planner's model draws from
   (:func:`mpq_envs.uncertain.uncertain_parameters`; the real system's values are the MJCF's);
2. a **batched model**, a subclass of :class:`mpq_envs.mujoco_model.MujocoModel` that says, vectorized over the batch,
   what an env step costs and what the Q-features of a state are (the rollouts, threads and parameter draws are the
   base class's);
3. a **Gymnasium env** whose observations are ``{"observation": Q-features, "state": MuJoCo's full physics state}``,
   whose ``make_model(seed)`` returns that model, and whose reward is minus the same cost; registered under an id.

Then ``MPQ("MlpPolicy", env_id)`` acts on the env with the planner rolling out ``gym.make(env_id, dynamics="biased")``'s
model: a fresh parameter draw per rollout. The first thing to check for a new task is that the model at the true
parameters reproduces the env (:func:`model_matches_env`; a cost or control mapping that differs between the two shows
there). This script checks it, trains MPQ on the true pendulum and compares it with MPPI at the same horizon. For your
robot, replace the MJCF, the parameters, the cost and the features; the rest stays:

    python examples/custom_mujoco_task.py --timesteps 4000 --seeds 0

To load a saved model elsewhere, import the module that registers the id first (here, this file's ``register_task``).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from mpq_envs.mujoco_model import MujocoModel, TaskLayout, get_state, reset_data
from mpq_envs.parameter_writing import EnvDynamics
from mpq_envs.pendulum import pendulum_cost, pendulum_features
from mpq_envs.uncertain import uncertain_parameters
from sb3_mpq import MPPI, MPQ
from sb3_mpq.evaluation import evaluate_records

ENV_ID = "Custom/MujocoPendulum-v0"
FRAME_SKIP = 2  # physics steps of 0.025 s per env step of 0.05 s: 200 steps are a 10 s episode
# A 1 kg bob on a light 1 m rod, 2 N m of torque at most: not enough to lift it straight up, so it must swing.
PENDULUM_XML = """
<mujoco model="pendulum">
  <option timestep="0.025" integrator="implicitfast"/>
  <worldbody>
    <body name="pole">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.05"/>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 1" size=".02" mass=".01" contype="0" conaffinity="0"/>
      <geom name="bob" type="sphere" pos="0 0 1" size=".05" mass="1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="torque" joint="hinge" gear="2" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
"""

# The planner's belief about the real system (the MJCF's 1.01 kg and 0.05 N m s): a heavier, more damped pendulum.
UNCERTAIN = {
    "pole_mass": {"field": "body_mass", "name": "pole", "range": [0.9, 1.5]},
    "hinge_damping": {"field": "dof_damping", "name": "hinge", "range": [0.05, 0.5]},
}


def build_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(PENDULUM_XML)


PARAMETERS = uncertain_parameters(build_model(), UNCERTAIN)


def action_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)


class PendulumLayout(TaskLayout):
    """Cost and Q-features from full physics states [time, qpos (hinge), qvel (hinge), ...], any leading shape: the
    env calls them on one state, the model on (B, H, state_dim) at once."""

    def __init__(self, model: mujoco.MjModel):
        super().__init__(model)
        self.angle, self.angle_vel = self.joint("hinge")

    # The paper's pendulum cost and features, those of MPQ/PendulumSwingup-v0 (your task writes its own here).
    def cost(self, states: np.ndarray) -> np.ndarray:
        """theta^2 (wrapped to [-pi, pi]) + 0.1 theta_dot^2, theta = 0 upright: (...,)."""
        return pendulum_cost(states[..., self.angle], states[..., self.angle_vel])

    def features(self, states: np.ndarray) -> np.ndarray:
        """[cos, sin of the angle, its rate]: (..., 3)."""
        return pendulum_features(states[..., self.angle], states[..., self.angle_vel])


class MujocoPendulumModel(MujocoModel):
    """The batched model: only the cost and the features are the task's."""

    def __init__(self, dynamics: str | dict[str, float] = "biased", **options):
        model = build_model()
        super().__init__(model, FRAME_SKIP, action_space(), 3, parameters=PARAMETERS, dynamics=dynamics, **options)
        self.layout = PendulumLayout(model)

    def step_costs(self, next_states, next_sensordata, actions):
        return self.layout.cost(next_states)  # (B, H): the cost of the state each env step reaches

    def features(self, states, sensordata):
        return self.layout.features(states)  # (B, 3)


class MujocoPendulumEnv(gym.Env):
    """Swing the pendulum up and hold it there; reward = -cost. (No ``render``: the ``MPQ/...`` tasks show how to add
    one with ``mujoco.Renderer``.)

    :param dynamics: ``"true"`` (the default), ``"biased"`` (drawn from the biased ranges at every reset) or a dict
    :param resample: ``"reset"`` or ``"step"`` (domain randomization: a fresh draw at every step)
    """

    def __init__(self, dynamics: str | dict[str, float] = "true", resample: str = "reset"):
        self.model = build_model()
        self.data = mujoco.MjData(self.model)
        self.env_dynamics = EnvDynamics(self.model, PARAMETERS, dynamics, resample)
        self.layout = PendulumLayout(self.model)
        self.action_space = action_space()
        state_dim = mujoco.mj_stateSize(self.model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(-np.inf, np.inf, shape=(3,), dtype=np.float64),
                "state": spaces.Box(-np.inf, np.inf, shape=(state_dim,), dtype=np.float64),
            }
        )

    def make_model(self, seed: int | None = None) -> MujocoPendulumModel:
        """What the planner rolls out: this env's dynamics setting (``"biased"`` in MPQ's model env)."""
        return MujocoPendulumModel(self.env_dynamics.dynamics, seed=seed)

    def _obs(self) -> dict[str, np.ndarray]:
        state = get_state(self.model, self.data)
        return {"observation": self.layout.features(state), "state": state}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        # Parameters drawn for the episode ("biased" dynamics), then options["state"] or a start of the env's own.
        if not reset_data(self.model, self.data, self.env_dynamics, self.np_random, options):  # anywhere, slowly turning
            self.data.qpos[0] = self.np_random.uniform(-np.pi, np.pi)
            self.data.qvel[0] = self.np_random.uniform(-1, 1)
            mujoco.mj_forward(self.model, self.data)
        return self._obs(), {}

    def step(self, action):
        self.env_dynamics.before_step(self.np_random)
        self.data.ctrl[:] = np.asarray(action, dtype=np.float64)
        mujoco.mj_step(self.model, self.data, nstep=FRAME_SKIP)
        obs = self._obs()
        return obs, -float(self.layout.cost(obs["state"])), False, False, {}


# The paper's Table 3 for its pendulum, the noise in units of this env's action (ctrl in [-1, 1] for 2 N m): an env id
# the paper does not cover gets generic settings (sb3_mpq/defaults.py) unless they are given.
PLANNER = dict(horizon=8, n_samples=24, noise_cov=1.0, temperature=0.15, step_size=0.5, gamma=0.9)


def register_task() -> None:
    if ENV_ID not in gym.registry:
        gym.register(ENV_ID, entry_point=MujocoPendulumEnv, max_episode_steps=200)


def model_matches_env(env_id: str = ENV_ID, n_steps: int = 50, seed: int = 0) -> float:
    """The largest difference between the env's states and costs and its model's (true parameters) along the same
    random open-loop actions from the same start: 0 up to rounding for a faithful model."""
    env = gym.make(env_id, dynamics="true").unwrapped
    start = env.reset(seed=seed)[0]["state"]
    actions = np.random.default_rng(seed).uniform(-1, 1, (1, n_steps, env.action_space.shape[0]))  # (1, T, A)
    states, costs = [], []
    for action in actions[0]:
        obs, reward, *_ = env.step(action)
        states.append(obs["state"])
        costs.append(-reward)
    model = env.make_model(seed=seed)
    model_states, _ = model.env_step_trajectory(start[None], actions)  # (1, T, state_dim)
    model_costs, _, _ = model.rollout(start[None], actions)  # (1, T)
    model.close()
    return float(max(np.abs(model_states[0] - states).max(), np.abs(model_costs[0] - costs).max()))


def main(argv: list[str] | None = None) -> dict[str, list[float]]:
    """Trains MPQ per seed and prints the mean episode cost of MPQ and MPPI (same horizon, biased model)."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=4000, help="MPQ training steps (200 per episode)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--horizon", type=int, default=8)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--save", default=None, help="where to save the last seed's MPQ model (optional)")
    args = parser.parse_args(argv)
    register_task()
    planner = PLANNER | {"horizon": args.horizon}
    print(f"model vs env at the true parameters, 50 steps: largest difference {model_matches_env():.1e}")

    eval_seeds = range(1000, 1000 + args.eval_episodes)
    costs: dict[str, list[float]] = {"mpq": [], "mppi": []}
    for seed in args.seeds:
        start = time.perf_counter()
        # The paper's Algorithm 1 schedule: gradient steps after every episode. Each target is an MPPI run from a
        # replayed state, so on MuJoCo a minibatch costs what acting does for much of an episode; SB3's default of a
        # gradient step per env step would be 200 times that.
        # One MPPI iteration per target (the paper: 3) keeps the default run at about a minute on 2 cores.
        mpq = MPQ(
            "MlpPolicy", gym.make(ENV_ID), **planner, n_target_iters=1, train_freq=(1, "episode"), gradient_steps=20, seed=seed
        )
        mpq.learn(args.timesteps, progress_bar=True)
        wall_s = time.perf_counter() - start
        costs["mpq"].append(float(evaluate_records(mpq, gym.make(ENV_ID), eval_seeds).costs.mean()))
        mppi = MPPI("MlpPolicy", gym.make(ENV_ID), **planner, seed=seed)
        costs["mppi"].append(float(evaluate_records(mppi, gym.make(ENV_ID), eval_seeds).costs.mean()))
        print(
            f"seed {seed}: MPQ {costs['mpq'][-1]:.1f} after {args.timesteps} steps ({wall_s:.0f} s), "
            f"MPPI {costs['mppi'][-1]:.1f}"
        )
        if args.save:
            mpq.save(args.save)
    print(f"\nmean episode cost on {args.eval_episodes} starts, H = {args.horizon}, biased model (lower is better):")
    for agent, values in costs.items():
        print(f"  {agent.upper():<5} {np.mean(values):8.1f}  (seeds {args.seeds}: {', '.join(f'{v:.1f}' for v in values)})")
    return costs


if __name__ == "__main__":
    main()
