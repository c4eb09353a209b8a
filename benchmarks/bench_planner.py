"""Planner speed on PendulumSwingup, one thread: sb3-mpq's MPPIPlanner against pytorch_mppi, and MPQ target batches.

1. One planner command (one MPPI iteration from one state, N = 24, H = 32, true dynamics, no terminal value) in
   sb3-mpq and in pytorch_mppi 0.9.1 with the same pendulum equations, samples, horizon, Sigma and lambda.
2. One batch of MPQ free-energy targets: 256 next states, N = 24, H = 8, 3 cold-started iterations, the 2 x 100
   tanh Q-network as terminal cost, biased model.

Each timing is the median over ``--repeats`` calls, all measured in this one run.

    python benchmarks/bench_planner.py --repeats 200
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np
import torch

import mpq_envs  # noqa: F401
from mpq_envs.pendulum import DT, GRAVITY, MAX_SPEED, MAX_TORQUE, PendulumModel, angle_normalize
from sb3_mpq import MPQ, MPPIPlanner

N_SAMPLES, HORIZON, NOISE_COV, TEMPERATURE = 24, 32, 4.0, 0.15


def median_seconds(function, repeats: int, warmup: int = 10) -> float:
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def bench_sb3_mpq(repeats: int) -> float:
    planner = MPPIPlanner(PendulumModel("true"), HORIZON, N_SAMPLES, NOISE_COV, TEMPERATURE, step_size=1.0, gamma=1.0, seed=0)
    state = np.array([[np.pi, 0.0]])
    mean = planner.initial_mean(1)

    def command():
        nonlocal mean
        mean = planner.shift(planner.plan(state, mean).mean)

    return median_seconds(command, repeats)


def bench_pytorch_mppi(repeats: int) -> float:
    from pytorch_mppi import MPPI as TorchMPPI

    def dynamics(state, action):  # the same equations as mpq_envs.pendulum.pendulum_step, m = l = 1
        theta, theta_dot = state[:, 0:1], state[:, 1:2]
        torque = torch.clamp(action, -MAX_TORQUE, MAX_TORQUE)
        new_theta_dot = theta_dot + (3 * GRAVITY / 2 * torch.sin(theta) + 3.0 * torque) * DT
        new_theta_dot = torch.clamp(new_theta_dot, -MAX_SPEED, MAX_SPEED)
        return torch.cat([theta + new_theta_dot * DT, new_theta_dot], dim=1)

    def running_cost(state, action):
        return angle_normalize(state[:, 0]) ** 2 + 0.1 * state[:, 1] ** 2

    controller = TorchMPPI(
        dynamics,
        running_cost,
        nx=2,
        noise_sigma=torch.tensor([[NOISE_COV]], dtype=torch.double),
        num_samples=N_SAMPLES,
        horizon=HORIZON,
        lambda_=TEMPERATURE,
        u_min=torch.tensor([-MAX_TORQUE], dtype=torch.double),
        u_max=torch.tensor([MAX_TORQUE], dtype=torch.double),
        device="cpu",
    )
    state = torch.tensor([np.pi, 0.0], dtype=torch.double)
    return median_seconds(lambda: controller.command(state), repeats)


def bench_targets(repeats: int, batch: int = 256) -> float:
    model = MPQ("MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=8, seed=0)
    states = np.random.default_rng(0).uniform([-np.pi, -8.0], [np.pi, 8.0], size=(batch, 2))
    terminal_cost = model.policy.terminal_cost()
    return median_seconds(lambda: model.planner.free_energy(states, terminal_cost, model.n_target_iters), repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--json", type=str, default=None, help="also write the results to this file")
    args = parser.parse_args()
    torch.set_num_threads(1)

    ours = bench_sb3_mpq(args.repeats)
    theirs = bench_pytorch_mppi(args.repeats)
    targets = bench_targets(max(args.repeats // 4, 20))
    results = {
        "machine": f"{platform.machine()}, {torch.get_num_threads()} torch thread, numpy {np.__version__}",
        "sb3_mpq_command_ms": ours * 1e3,
        "pytorch_mppi_command_ms": theirs * 1e3,
        "speedup": theirs / ours,
        "target_batch_256_ms": targets * 1e3,
    }
    print(f"one planner command, N={N_SAMPLES}, H={HORIZON}, 1 thread (median of {args.repeats})")
    print(f"  sb3-mpq MPPIPlanner   {ours * 1e3:8.3f} ms")
    print(f"  pytorch_mppi 0.9.1    {theirs * 1e3:8.3f} ms")
    print(f"  speed-up              {theirs / ours:8.1f} x")
    print(f"MPQ free-energy targets, 256 states, N=24, H=8, 3 iterations: {targets * 1e3:.1f} ms")
    if args.json:
        with open(args.json, "w") as file:
            json.dump(results, file, indent=2)


if __name__ == "__main__":
    main()
