"""What the stock suite's final models do on their first test starts, step by step, where a return cannot tell:
does Hopper hop (steps with its foot off the floor, take-offs) or lunge and fall; does Pusher move the object (the
most it moved, how close the fingertip came); how far HalfCheetah runs, how long InvertedPendulum stays up, how close
Reacher's fingertip ends. Reads the checkpoints of run.sh's output folder; prints traces.log.

    .venv/bin/python docs/results/stock_suite/traces.py runs/stock_suite > docs/results/stock_suite/traces.log

Further arguments name some of the envs (``Hopper-v5 Pusher-v5``): runs side by side, their logs put together.
"""

import sys
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.wrappers import FilterObservation, FlattenObservation
from stable_baselines3 import SAC

import mpq_envs  # noqa: F401
from mpq_envs.stock_tasks import STOCK_TASKS
from sb3_mpq import MPQ

STARTS = [2000, 2001, 2002]


def touching(model, data, body: str) -> bool:
    """Whether any contact involves a geom of ``body`` (Hopper's foot on the floor)."""
    body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
    return any(body_id in (model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]) for c in data.contact[: data.ncon])


def play(agent, env, seed: int, env_id: str) -> str:
    obs, _ = env.reset(seed=seed)
    mj = env.unwrapped
    model, data = mj.model, mj.data
    body = lambda name: data.body(name).xpos.copy()  # noqa: E731
    start = {name: body(name) for name in ("object", "goal", "tips_arm") if env_id == "Pusher-v5"}
    x0, steps, done, ret, airborne, takeoffs, was_down, moved, closest = data.qpos[0], 0, False, 0.0, 0, 0, True, 0.0, np.inf
    state = None
    while not done:
        action, state = agent.predict(obs, state=state, episode_start=np.array([steps == 0]), deterministic=True)
        obs, reward, terminated, truncated, _ = env.step(action)
        ret, steps, done = ret + reward, steps + 1, terminated or truncated
        if env_id == "Hopper-v5":
            down = touching(model, data, "foot")
            airborne += not down
            takeoffs += was_down and not down
            was_down = down
        if env_id == "Pusher-v5":
            moved = max(moved, float(np.linalg.norm(body("object")[:2] - start["object"][:2])))
            closest = min(closest, float(np.linalg.norm(body("tips_arm") - body("object"))))
    said = f"return {ret:8.1f}, {steps:4d} steps ({'fell' if terminated else 'time limit'})"
    if env_id == "Hopper-v5":
        said += f", {data.qpos[0] - x0:5.2f} m forward, {airborne} steps foot off the floor, {takeoffs} take-offs"
    elif env_id == "HalfCheetah-v5":
        said += f", {data.qpos[0] - x0:5.2f} m forward"
    elif env_id == "Pusher-v5":
        to_goal = np.linalg.norm(body("object")[:2] - body("goal")[:2])
        said += (f", object moved at most {100 * moved:4.1f} cm, fingertip came within {100 * closest:4.1f} cm of it, "
                 f"ends {100 * to_goal:4.1f} cm from the goal")  # fmt: skip
    elif env_id == "Reacher-v5":
        said += f", fingertip ends {100 * np.linalg.norm(body('fingertip') - body('target')):4.1f} cm from the target"
    return said


def main(out: Path, env_ids: list[str]) -> None:
    for env_id in env_ids or list(STOCK_TASKS):
        task = STOCK_TASKS[env_id]
        name = env_id.removesuffix("-v5")
        for agent_name in ("mpq", "sac"):
            for seed in range(3):
                path = out / name / "checkpoints" / f"{agent_name}_seed{seed}" / f"model_{task.steps}_steps.zip"
                if not path.is_file():
                    continue
                env = gym.make("MPQ/GymMujoco-v0", env_id=env_id, uncertain=task.uncertain)
                if agent_name == "sac":
                    agent = SAC.load(path)
                    view = FlattenObservation(FilterObservation(env, ["observation"]))
                else:
                    agent, view = MPQ.load(path, env=env), env
                for start in STARTS:
                    print(f"{env_id} {agent_name} seed {seed} start {start}: {play(agent, view, start, env_id)}", flush=True)


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2:])
