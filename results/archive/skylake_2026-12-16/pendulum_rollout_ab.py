"""A/B of the pendulum model's rollout before (commit 4611ec9) and after (dcfdf32), alternating in one process.

    git show 4611ec9:envs/pendulum.py > /tmp/pendulum_old.py
    .venv/bin/python docs/results/skylake_2026-12-16/pendulum_rollout_ab.py /tmp/pendulum_old.py

Checks that both give the same bits, then times MPQ's target batch of 256 states (N = 24, H = 8, 3 iterations) with
each model in turn (15 rounds of 10 calls), and the rollout alone (30 pairs).
"""

from __future__ import annotations

import importlib.util
import sys
import time

import numpy as np
import torch

from mpq_envs.pendulum import PendulumModel
from sb3_mpq import MPQ


def load_old(path: str):
    spec = importlib.util.spec_from_file_location("pendulum_old", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main() -> None:
    torch.set_num_threads(1)
    old = load_old(sys.argv[1])
    model = MPQ("MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=8, seed=0)
    terminal_cost = model._terminal_cost()
    states = np.random.default_rng(0).uniform([-np.pi, -8.0], [np.pi, 8.0], size=(256, 2))
    models = {"old": old.PendulumModel("biased", seed=0), "new": model.planner.model}

    actions = np.random.default_rng(1).uniform(-2.5, 2.5, size=(6144, 8, 1))
    flat_states = np.repeat(states, 24, axis=0)
    new_out = PendulumModel("biased", seed=3).rollout(flat_states, actions)
    old_out = old.PendulumModel("biased", seed=3).rollout(flat_states, actions)
    print("bit-equal:", all(np.array_equal(a, b) for a, b in zip(new_out, old_out, strict=True)))

    batch_seconds = {"old": [], "new": []}
    for _ in range(15):
        for name, pendulum in models.items():
            model.planner.model = pendulum
            times = []
            for _ in range(10):
                start = time.perf_counter()
                model.planner.free_energy(states, terminal_cost, 3)
                times.append(time.perf_counter() - start)
            batch_seconds[name].append(np.median(times))
    for name, seconds in batch_seconds.items():
        print(name, "median of round medians (ms):", round(1e3 * np.median(seconds), 1))
    ratio = np.median(np.array(batch_seconds["new"]) / np.array(batch_seconds["old"]))
    print("ratio new/old per round, median:", round(float(ratio), 3))

    rollout_seconds = []
    for _ in range(30):
        pair = []
        for pendulum in models.values():
            start = time.perf_counter()
            pendulum.rollout(flat_states, actions)
            pair.append(time.perf_counter() - start)
        rollout_seconds.append(pair)
    print("rollout ms old/new:", np.round(1e3 * np.median(np.array(rollout_seconds), axis=0), 2))


if __name__ == "__main__":
    main()
