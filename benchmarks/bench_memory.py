"""Resident memory of a default MPQ on Hopper-v5 as its replay buffer fills: SB3's default capacity (1,000,000) and
the replayed targets' plan store, which grows with the transitions held instead of being preallocated.

Trains ``MPQ("MlpPolicy", env)`` at the generic defaults (the torso mass uncertain, planning on the biased model) for
``--steps`` real steps, printing the process's resident set size (``/proc/self/status`` VmRSS, and its peak VmHWM)
every ``--every`` steps, with the plan store's bytes. The issue's bound: at most 2 GB resident after 20,000 steps.

    taskset -c 0 python benchmarks/bench_memory.py --steps 20000 --out results/archive/learn_cost/memory.json
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import torch  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402

import mpq_envs  # noqa: E402, F401
from sb3_mpq import MPQ  # noqa: E402

HOPPER_TORSO = {"torso_mass": {"field": "body_mass", "name": "torso", "range": [0.7, 1.3], "scale": True}}


def memory_mb() -> dict[str, float]:
    """The process's resident set size now and at its peak, in MB."""
    fields = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines() if ":" in line)
    return {key: int(fields[key].split()[0]) / 1024 for key in ("VmRSS", "VmHWM")}


class Recorder(BaseCallback):
    def __init__(self, every: int):
        super().__init__()
        self.every, self.rows = every, []

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every == 0:
            plans = sum(array.nbytes for array in self.model.replay_buffer.plan_arrays.values()) / 2**20
            self.rows.append({"steps": self.num_timesteps, **memory_mb(), "plan_store_mb": plans})
            print(self.rows[-1], flush=True)
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--every", type=int, default=1_000)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    env = gym.make("MPQ/GymMujoco-v0", env_id="Hopper-v5", uncertain=HOPPER_TORSO)
    model = MPQ("MlpPolicy", env, seed=0)
    recorder = Recorder(args.every)
    model.learn(args.steps, callback=recorder)
    result = {"buffer_size": model.buffer_size, "q_targets": model.q_targets, "rows": recorder.rows,
              "plan_bytes_per_transition": model.replay_buffer.plan_bytes_per_transition()}  # fmt: skip
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
