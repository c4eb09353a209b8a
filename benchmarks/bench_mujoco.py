"""MuJoCo model speed: the physics limit against the planner's achieved rate, for 1 and for all threads.

For a Gymnasium MuJoCo model (default Hopper-v5: 6 DOF, contacts, a stand-in forward-speed cost) or an mpq_envs
task (``--env MPQ/BallInCupSparse-v1``: its own model, biased, a parameter draw per rollout) and E start states x
N samples x H env steps:

- physics limit: raw ``mujoco.rollout`` of the same batch (E * N rollouts, H * frame_skip physics steps) on a
  persistent pool with the same threads, preallocated outputs, its argument checks (Python work per model) done on
  a first call only, as the planner does for each batch shape: physics steps per second;
- planner: one full MPPI iteration of :class:`sb3_mpq.MPPIPlanner` on :class:`mpq_envs.mujoco_model.MujocoModel`
  (sampling, control mapping, rollout, vectorized costs and features, the 2 x 100 tanh Q-network as terminal cost
  on ``--torch-threads`` threads, weights and the mean update): physics steps per second of the same rollouts, and
  its ratio to the limit;
- the clone-and-step fallback (:class:`mpq_envs.gym_mujoco.EnvStepModel`) on the same batch, for comparison.

Each timing is the median over ``--rounds`` rounds, in this one run, of its median over ``--repeats`` calls in a row;
the limit, the planner and the parts below take their rounds in turn, and the ratio is the median of the rounds'
ratios (a shared machine's speed drifts by 10 to 20 % within a minute, which timing one whole block after the other
mistook for overhead). Where the planner's time goes is printed per call: the physics limit's rollout, the parameter
draws (``models_for``: fresh values and ``mj_setConst`` for every rollout under biased dynamics, or for the share
``--redraw-fraction`` of them), the Q-network on
the E * N samples, and the rest (sampling, control mapping, costs, features, weights).

    python benchmarks/bench_mujoco.py --repeats 20
    python benchmarks/bench_mujoco.py --env MPQ/BallInCupSparse-v1 --samples 36 --horizon 4 --states 64
    python benchmarks/bench_mujoco.py --env MPQ/FetchPushBlock-v0 --samples 36 --horizon 10 --repeats 5

FetchPushBlock sets each env step's mocap target from the gripper pose the last step reached, so its model makes
H rollout calls of frame_skip + 1 physics steps (the extra one reads the sensors of the state reached); its limit
is one call of the same H * frame_skip physics steps with the first mocap target held.

With E = 64 an iteration is one of the 3 per batch of 64 Q targets: target throughput is states/s divided by 3.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time

import gymnasium as gym
import mujoco
import numpy as np
import torch
from bench_planner import median_seconds
from mujoco import rollout

import mpq_envs  # noqa: F401
from mpq_envs.gym_mujoco import EnvStepModel
from mpq_envs.mujoco_model import MujocoModel, default_thread_count, get_state
from sb3_mpq import MPPIPlanner
from sb3_mpq.mpq.policies import QNetwork

NOISE_COV = 0.5


class ForwardProgressModel(MujocoModel):
    """A vectorized stand-in cost of the size of a real task's: forward speed and control effort; features
    [qpos[1:], qvel]."""

    def __init__(self, env: gym.Env, n_threads: int):
        mujoco_env = env.unwrapped
        self.nq, self.nv = mujoco_env.model.nq, mujoco_env.model.nv
        super().__init__(mujoco_env.model, mujoco_env.frame_skip, env.action_space, self.nq - 1 + self.nv, n_threads)

    def step_costs(self, next_states, next_sensordata, actions):
        x_velocity = next_states[..., 1 + self.nq]  # state = [time, qpos, qvel, ...]
        return -x_velocity + 1e-3 * np.square(actions).sum(axis=-1)

    def features(self, states, sensordata):
        return states[:, 2 : 1 + self.nq + self.nv]


def interleaved_seconds(functions: dict, repeats: int, rounds: int) -> dict[str, np.ndarray]:
    """Median seconds (rounds,) of each function: in every round each one is called once to warm up, then
    ``repeats`` times back to back. On a shared machine whose speed drifts between seconds, rounds in turn give the
    limit and the planner the same conditions, and back-to-back calls keep the limit's caches warm."""
    medians = {name: np.empty(rounds) for name in functions}
    for i in range(rounds):
        for name, function in functions.items():
            function()
            times = np.empty(repeats)
            for k in range(repeats):
                start = time.perf_counter()
                function()
                times[k] = time.perf_counter() - start
            medians[name][i] = np.median(times)
    return medians


def bench(
    env_id: str,
    n_states: int,
    n_samples: int,
    horizon: int,
    n_threads: int,
    repeats: int,
    rounds: int,
    dynamics: str,
    max_model_copies: int | None = None,
    redraw_fraction: float = 1.0,
    env_kwargs: dict | None = None,
) -> dict:
    # An mpq_envs task plans on its model with these dynamics ("biased": a parameter draw per rollout, as MPQ does).
    task_kwargs = {"dynamics": dynamics, "redraw_fraction": redraw_fraction, **(env_kwargs or {})}
    env = gym.make(env_id, **(task_kwargs if env_id.startswith("MPQ/") else {}))
    env.reset(seed=0)
    is_task = hasattr(env.unwrapped, "make_model")  # an mpq_envs task: its own model (biased: a draw per rollout)
    model = env.unwrapped.make_model(seed=0) if is_task else ForwardProgressModel(env, n_threads)
    model.n_threads = n_threads
    if max_model_copies is not None and model.model_pool is not None:  # a task's parameter draws: how many copies per call
        model.model_pool.max_models = max_model_copies
    start = env.unwrapped._obs()["state"] if is_task else get_state(model.model, env.unwrapped.data)
    states = np.repeat(start[None], n_states, axis=0)  # (E, state_dim)
    n_rollouts, n_physics_steps = n_states * n_samples, horizon * model.frame_skip
    physics_per_call = n_rollouts * n_physics_steps

    flat_states = np.repeat(states, n_samples, axis=0)
    flat_physics = np.ascontiguousarray(flat_states[:, : model.physics_dim])
    # The planner's samples around a zero mean, so that both see the same contacts and solver work.
    action_dim = env.action_space.shape[0]
    noise = np.random.default_rng(0).normal(0.0, np.sqrt(NOISE_COV), (n_rollouts, horizon, action_dim))
    actions = np.clip(noise, env.action_space.low, env.action_space.high)
    if hasattr(model, "mocap_controls"):  # a mocap-driven task: the first step's mocap pose, held (one call)
        first = model.mocap_controls(model.sensors_at(flat_physics), actions[:, 0])  # (E * N, 7)
        controls = np.repeat(first[:, None], n_physics_steps, axis=1)
    else:
        controls = np.repeat(model.controls(actions), model.frame_skip, axis=1)  # (E * N, H * frame_skip, nu)
    out_states = np.empty((n_rollouts, n_physics_steps, model.physics_dim))
    datas = [mujoco.MjData(model.model) for _ in range(n_threads)]
    models = model.models_for(n_rollouts)  # the pool's copies (the timed draws below redraw their values in place)
    models = [models] * n_rollouts if isinstance(models, mujoco.MjModel) else models  # unchecked calls take lists

    def raw_rollout(skip_checks: bool = True):
        pool.rollout(
            models,
            datas,
            flat_physics,
            controls,
            control_spec=model.control_spec,
            skip_checks=skip_checks,
            nstep=n_physics_steps,
            state=out_states,
        )

    q_net = QNetwork(model.feature_dim, int(env.action_space.shape[0]), [100, 100], torch.nn.Tanh)
    scale = env.action_space.high.astype(np.float64)

    def terminal_cost(features, actions):
        with torch.no_grad():
            inputs = torch.as_tensor(features, dtype=torch.float32)
            return q_net(inputs, torch.as_tensor(actions / scale, dtype=torch.float32)).squeeze(-1).numpy()

    planner = MPPIPlanner(model, horizon, n_samples, NOISE_COV, temperature=0.05, step_size=0.5, gamma=0.99, seed=0)
    sample_features = np.zeros((n_rollouts, model.feature_dim))
    timed = {"physics_limit": raw_rollout, "planner": lambda: planner.plan(states, None, terminal_cost)}
    if is_task:
        timed["parameter_draws"] = lambda: model.models_for(n_rollouts)
    if is_task and model.dynamics == "biased":
        # The C part of the draws: the mj_setConst that a new mass or inertia needs, once per model redrawn in a call.
        distinct = list({id(m): m for m in models}.values())
        redrawn = distinct[: math.ceil(model.model_pool.redraw_fraction * len(distinct))]
        scratch = mujoco.MjData(model.model)
        timed["set_const"] = lambda: [mujoco.mj_setConst(m, scratch) for m in redrawn]
    timed["q_network"] = lambda: terminal_cost(sample_features, actions[:, -1])
    with rollout.Rollout(nthread=n_threads if n_threads > 1 else 0) as pool:
        raw_rollout(skip_checks=False)  # the arguments checked once, as the planner does for each batch shape
        seconds = interleaved_seconds(timed, repeats, rounds)
    raw, planned = np.median(seconds["physics_limit"]), np.median(seconds["planner"])
    draws = np.median(seconds["parameter_draws"]) if is_task else 0.0
    q_network = np.median(seconds["q_network"])

    clone_and_step = np.nan
    if not is_task:
        fallback = EnvStepModel(env_id, n_threads=n_threads)
        clone_and_step = median_seconds(lambda: fallback.rollout(flat_states, actions), max(3, repeats // 5), warmup=1)
    model.close()
    row = {
        "threads": n_threads,
        "physics_steps_per_call": physics_per_call,
        "raw_rollout_steps_per_s": physics_per_call / raw,
        "planner_steps_per_s": physics_per_call / planned,
        "planner_over_raw": float(np.median(seconds["physics_limit"] / seconds["planner"])),
        "planner_states_per_s": n_states / planned,
        "clone_and_step_steps_per_s": physics_per_call / clone_and_step,
        "ms_per_call": {
            "planner": 1e3 * planned,
            "physics_limit": 1e3 * raw,
            "parameter_draws": 1e3 * draws,
            "q_network": 1e3 * q_network,
            "rest": 1e3 * (planned - raw - draws - q_network),
        },
    }
    if "set_const" in seconds:
        row["ms_per_call"]["set_const"] = 1e3 * np.median(seconds["set_const"])
        # What the planner could reach with no Python at all, the draws' mj_setConst being work the physics limit lacks.
        row["ceiling_with_draws"] = float(
            np.median(seconds["physics_limit"] / (seconds["physics_limit"] + seconds["set_const"]))
        )
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--states", type=int, default=1, help="E, start states planned at once (64: a target batch)")
    parser.add_argument("--samples", type=int, default=36)
    parser.add_argument("--horizon", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=20, help="calls per round of each timing")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of the timings in turn; medians over them")
    parser.add_argument("--dynamics", default="biased", help="mpq_envs tasks: the model's dynamics (true: no draws)")
    parser.add_argument(
        "--torch-threads",
        type=int,
        default=1,
        help="threads of the Q-network (1: more slowed the rollouts beside them)",
    )
    parser.add_argument(
        "--max-model-copies",
        type=int,
        default=None,
        help="mpq_envs tasks: MjModel copies drawn per call (default: the task's)",
    )
    parser.add_argument(
        "--redraw-fraction",
        type=float,
        default=1.0,
        help="mpq_envs tasks: the share of each call's parameter draws that are new (1: all, the default)",
    )
    parser.add_argument(
        "--env-kwargs",
        type=json.loads,
        default={},
        help="mpq_envs tasks: a JSON dict of the env's arguments, e.g. FetchPushBlock's '{\"model_substeps\": 5}'",
    )
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    rows = [
        bench(
            args.env,
            args.states,
            args.samples,
            args.horizon,
            threads,
            args.repeats,
            args.rounds,
            args.dynamics,
            args.max_model_copies,
            args.redraw_fraction,
            args.env_kwargs,
        )
        for threads in sorted({1, default_thread_count()})
    ]
    batch = f"E={args.states} states x N={args.samples} samples x H={args.horizon} env steps"
    redraws = f", redraw fraction {args.redraw_fraction:g}" if args.redraw_fraction != 1 else ""
    env_kwargs = f", {args.env_kwargs}" if args.env_kwargs else ""
    print(f"{args.env} ({args.dynamics}{redraws}{env_kwargs}): {batch}, {platform.machine()}")
    for row in rows:
        fallback = row["clone_and_step_steps_per_s"]
        print(
            f"  {row['threads']} thread(s): physics limit {row['raw_rollout_steps_per_s']:,.0f} steps/s, planner "
            f"{row['planner_steps_per_s']:,.0f} steps/s ({100 * row['planner_over_raw']:.0f} % of the limit, "
            f"{row['planner_states_per_s']:,.1f} states/s)"
            + ("" if np.isnan(fallback) else f", clone-and-step fallback {fallback:,.0f} steps/s")
        )
        ms = row["ms_per_call"]
        print(
            f"    per call: planner {ms['planner']:.3f} ms = physics {ms['physics_limit']:.3f} + parameter draws "
            f"{ms['parameter_draws']:.3f} + Q-network {ms['q_network']:.3f} + rest {ms['rest']:.3f}"
        )
        if "set_const" in ms:
            print(
                f"    the draws' mj_setConst alone {ms['set_const']:.3f} ms: with no Python at all the planner would be at "
                f"{100 * row['ceiling_with_draws']:.0f} % of the limit"
            )
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
