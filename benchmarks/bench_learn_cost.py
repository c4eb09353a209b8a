"""What a whole ``learn()`` costs per real step, against acting alone, for each Q-target scheme side by side.

For each case (a task at its defaults) and each ``--agents`` entry (MPQ with each Q-target scheme, MPPI alone and
SAC at SB3's defaults), one run of the case's real steps or ``--steps`` (rounded up to the end of the episode under
a per-episode schedule), torch on one thread and the model on the cores this process may use (one under
``taskset -c 0``, the issue's "one core"). Read from MPQ's logger: ``time/acting_ms_per_step`` (planning each real
step) and ``time/update_ms_per_step`` (Q targets, gradient steps, calibration); for every agent the whole run's wall
time per real step (the real env's steps and SB3's bookkeeping included). The ratio is the whole run's ms per step
over acting's. The learners update from the first step (``learning_starts=0``), so that every step of a short run
pays its share of updates, as in a long one. The agents run one after the other within each case, in one process.

    taskset -c 0 python benchmarks/bench_learn_cost.py --cases pendulum ballincup fetch franka \
        --out results/archive/learn_cost/learn_cost.json
    taskset -c 0 python benchmarks/bench_learn_cost.py --cases invpend hopper --target-steps 20 \
        --out results/archive/learn_cost/learn_cost_stock.json

Cases (400 real steps, 100 for the slowest two): ``pendulum`` (the demo's task), ``ballincup``, ``fetch`` and
``franka`` (the paper's MuJoCo tasks at their Table 3 settings; Fetch with Fig. 2's cheaper model and 8 minibatches
an episode); ``hopper`` and ``invpend`` (Hopper-v5 and InvertedPendulum-v5 at the generic settings, the torso's or
the pole's mass uncertain in [0.7, 1.3] x, planning on the biased model). The pendulum and the stock envs train on
SB3's per-step schedule, where ``replan`` and ``warm`` plan a whole minibatch of targets every real step: hence
``--target-steps``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import torch  # noqa: E402
from gymnasium.wrappers import FilterObservation, FlattenObservation  # noqa: E402
from stable_baselines3 import SAC  # noqa: E402

import mpq_envs  # noqa: E402, F401
from sb3_mpq import MPPI, MPQ  # noqa: E402

HOPPER_TORSO = {"torso_mass": {"field": "body_mass", "name": "torso", "range": [0.7, 1.3], "scale": True}}
POLE_MASS = {"pole_mass": {"field": "body_mass", "name": "pole", "range": [0.7, 1.3], "scale": True}}
# case: (env id, env kwargs, MPQ and MPPI kwargs beyond the task's defaults, real steps)
CASES = {
    "hopper": ("MPQ/GymMujoco-v0", {"env_id": "Hopper-v5", "uncertain": HOPPER_TORSO}, {}, 400),
    "invpend": ("MPQ/GymMujoco-v0", {"env_id": "InvertedPendulum-v5", "uncertain": POLE_MASS}, {}, 400),
    "pendulum": ("MPQ/PendulumSwingup-v0", {}, {}, 400),
    "ballincup": ("MPQ/BallInCupSparse-v1", {}, {}, 400),
    # Fig. 2's settings (docs/RESULTS.md): the 5-substep model and 8 minibatches an episode; one episode each
    "fetch": ("MPQ/FetchPushBlock-v0", {"model_substeps": 5}, {"gradient_steps": 8}, 100),
    "franka": ("MPQ/FrankaDrawerOpen-v1", {}, {}, 100),
}


def build(case: str, agent: str, seed: int):
    """MPQ with the Q-target scheme ``agent`` names, MPPI (acting alone) or SAC (SB3's defaults, observing the
    Q-features), on the case's real env; the planners on its biased model."""
    env_id, kwargs, algo_kwargs, _ = CASES[case]
    real = gym.make(env_id, **kwargs)
    if agent == "sac":
        features = FlattenObservation(FilterObservation(real, ["observation"]))
        return SAC("MlpPolicy", features, learning_starts=0, seed=seed)
    if agent == "mppi":
        return MPPI("MlpPolicy", real, model_env_kwargs={"dynamics": "biased"}, seed=seed)
    return MPQ("MlpPolicy", real, model_env_kwargs={"dynamics": "biased"}, q_targets=agent, learning_starts=0, seed=seed,
               **algo_kwargs)  # fmt: skip


def run(case: str, agent: str, steps: int | None, seed: int) -> dict:
    steps = CASES[case][3] if steps is None else steps
    model = build(case, agent, seed)
    started = time.perf_counter()
    model.learn(steps)
    wall = time.perf_counter() - started
    logged = model.logger.name_to_value
    row = {
        "case": case,
        "agent": agent,
        "steps": model.num_timesteps,
        "gradient_steps": model._n_updates,
        "wall_s": wall,
        "ms_per_step": 1000 * wall / model.num_timesteps,
    }
    if isinstance(model, MPQ):  # MPPI's update time is zero: it learns nothing
        row["acting_ms_per_step"] = logged["time/acting_ms_per_step"]
        row["update_ms_per_step"] = logged["time/update_ms_per_step"]
        row["ratio_to_acting"] = row["ms_per_step"] / row["acting_ms_per_step"]
        model.close()
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", nargs="+", choices=list(CASES), default=["hopper"])
    parser.add_argument("--agents", nargs="+", default=["replan", "warm", "replay", "mppi", "sac"],
                        help="MPQ Q-target schemes (replan, warm, replay), mppi (acting alone) and sac")  # fmt: skip
    parser.add_argument("--steps", type=int, default=None, help="real steps of every run (default: the case's own)")
    parser.add_argument("--target-steps", type=int, default=None,
                        help="real steps of the replan and warm runs (default: --steps): under a per-step schedule "
                        "they plan a whole minibatch of targets every step")  # fmt: skip
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = []
    for case in args.cases:
        for agent in args.agents:
            steps = args.target_steps if agent in ("replan", "warm") and args.target_steps else args.steps
            rows.append(run(case, agent, steps, args.seed))
            r = rows[-1]
            parts = "" if "ratio_to_acting" not in r else (
                f": acting {r['acting_ms_per_step']:7.1f}, update {r['update_ms_per_step']:8.1f}, "
                f"ratio {r['ratio_to_acting']:5.2f}")  # fmt: skip
            print(f"{case:10s} {agent:7s} {r['steps']:6d} steps {r['ms_per_step']:8.1f} ms/step{parts}", flush=True)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        machine = {"processor": platform.processor() or platform.machine(), "cores": os.sched_getaffinity(0).__len__()}
        args.out.write_text(json.dumps({"command": vars(args) | {"out": str(args.out)}, "machine": machine, "runs": rows},
                                       indent=1, default=str) + "\n")  # fmt: skip


if __name__ == "__main__":
    main()
