"""What tests/test_reliability.py runs in a fresh Python process (nothing imported or registered beforehand).

python tests/fresh_process.py load ALGO MODEL.zip BUFFER.pkl OUT.npz   load, dump parameters, buffer, plans, resume
python tests/fresh_process.py train ALGO SEED OUT.npz                   train, dump actions, losses, evaluation
python tests/fresh_process.py interrupt ALGO MODEL.zip                  train until SIGINT, then save
python tests/fresh_process.py checkpointed RUN_DIR STOP_AT OUT.npz      train with checkpoints (resuming one), die at
                                                                        STOP_AT (0: never), dump what the run made
"""

from __future__ import annotations

import os
import sys

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

import sb3_mpq

ENV_ID = "MPQ/PendulumSwingup-v0"
OBS_STATES = np.array([[0.3, -1.0], [3.0, 0.5], [-2.0, 2.0]])  # (3, state_dim), the start states of the probes


def probe_actions(model) -> np.ndarray:
    """Planned first actions (3, 1) from fixed states after the same reseed."""
    model.set_random_seed(5)
    return model.predict({"state": OBS_STATES}, episode_start=np.ones(3, dtype=bool))[0]


def load(algo: str, model_path: str, buffer_path: str, out: str) -> None:
    import gymnasium as gym

    model_class = getattr(sb3_mpq, algo)
    model = model_class.load(model_path)  # without an env, before mpq_envs registers anything: the saved spec only
    model.load_replay_buffer(buffer_path)
    buffer = model.replay_buffer
    size = buffer.buffer_size if buffer.full else buffer.pos
    result = {f"param/{k}": v.numpy().copy() for k, v in model.policy.state_dict().items()}
    optimizer_state = model.policy.optimizer.state_dict()["state"] if hasattr(model.policy, "optimizer") else {}
    for group_index, group in optimizer_state.items():
        for key, value in group.items():
            result[f"optim/{group_index}/{key}"] = np.array(value, copy=True)
    result["buffer/state"] = buffer.observations["state"][:size].copy()
    result["buffer/next_state"] = buffer.next_observations["state"][:size].copy()
    result["buffer/actions"] = buffer.actions[:size].copy()
    result["buffer/rewards"] = buffer.rewards[:size].copy()
    result["actions"] = probe_actions(model)
    result["model_dynamics"] = np.array(str(model.planner.model.dynamics))
    import mpq_envs  # noqa: F401  (registers the env the model resumes on)

    model.set_env(gym.make(ENV_ID))
    loaded_timesteps = model.num_timesteps
    model.learn(60, reset_num_timesteps=False)
    result["timesteps"] = np.array([loaded_timesteps, model.num_timesteps])
    np.savez(out, **result)


class LossRecorder(BaseCallback):
    """The Q loss after every env step, as logged (NaN before the first update), and every action taken."""

    def __init__(self):
        super().__init__()
        self.losses: list[float] = []
        self.actions: list[np.ndarray] = []

    def _on_step(self) -> bool:
        self.losses.append(self.logger.name_to_value.get("train/q_loss", np.nan))
        self.actions.append(np.array(self.locals["actions"]))
        return True


def train(algo: str, seed: str, out: str) -> None:
    import gymnasium as gym

    import mpq_envs  # noqa: F401
    from sb3_mpq.evaluation import evaluate_records

    model = getattr(sb3_mpq, algo)("MlpPolicy", ENV_ID, seed=int(seed), horizon=4, n_samples=8, learning_starts=40)
    recorder = LossRecorder()
    model.learn(100, callback=recorder)
    costs = evaluate_records(model, gym.make(ENV_ID, max_episode_steps=30), [100, 101]).costs
    np.savez(out, losses=np.array(recorder.losses), actions=np.array(recorder.actions), costs=costs)


class AnnounceSteps(BaseCallback):
    def _on_step(self) -> bool:
        if self.num_timesteps == 150:
            print("training", flush=True)
        return True


def interrupt(algo: str, model_path: str) -> None:
    import mpq_envs  # noqa: F401

    model_class = getattr(sb3_mpq, algo)
    kwargs = {} if model_class is sb3_mpq.MPPI else dict(learning_starts=50)
    model = model_class("MlpPolicy", ENV_ID, seed=0, horizon=4, n_samples=8, **kwargs)
    try:
        model.learn(1_000_000, callback=AnnounceSteps())
    except KeyboardInterrupt:
        model.save(model_path)
        model.save_replay_buffer(model_path + ".buffer")
        print(f"saved at {model.num_timesteps}", flush=True)


class DieAt(BaseCallback):
    """Kills the process at a step, as a session's end does: no callback, no saving."""

    def __init__(self, step: int):
        super().__init__()
        self.step = step

    def _on_step(self) -> bool:
        if self.num_timesteps == self.step:
            os._exit(3)
        return True


CHECKPOINTED_STEPS, CHECKPOINT_EVERY = 400, 150  # two pendulum episodes: a calibration after each


def checkpointed(run_dir: str, stop_at: str, out: str) -> None:
    import gymnasium as gym

    import mpq_envs  # noqa: F401
    from sb3_mpq.callbacks import FixedStartEvalCallback, ResumableCheckpoint

    evaluation = FixedStartEvalCallback(gym.make(ENV_ID, max_episode_steps=20), seeds=[7], eval_freq=100)
    checkpoint = ResumableCheckpoint(CHECKPOINT_EVERY, run_dir, callbacks=[evaluation])
    model = checkpoint.resume(sb3_mpq.MPQ, ENV_ID) or sb3_mpq.MPQ(
        "MlpPolicy", ENV_ID, seed=0, n_samples=8, batch_size=16, learning_starts=50, calibrate_model=True,
        calibration_kwargs={"population": 8, "n_iters": 1, "n_windows": 8},
    )  # fmt: skip
    callbacks = [evaluation, checkpoint] + ([DieAt(int(stop_at))] if int(stop_at) else [])
    model.learn(CHECKPOINTED_STEPS - model.num_timesteps, callback=callbacks, reset_num_timesteps=False)
    result = {f"param/{k}": v.numpy().copy() for k, v in model.policy.state_dict().items()}
    buffer = model.replay_buffer
    for name in ("observations", "next_observations"):
        for key, values in getattr(buffer, name).items():
            result[f"buffer/{name}/{key}"] = values[: buffer.pos].copy()
    for name in ("actions", "rewards", "dones"):
        result[f"buffer/{name}"] = getattr(buffer, name)[: buffer.pos].copy()
    for name, values in buffer.plan_arrays.items():  # the acting plans the targets are computed from
        result[f"buffer/plans/{name}"] = values[: buffer.pos].copy()
    result["calibration"] = np.array(str(model.calibration.history))
    result["evaluations"] = np.array([records.costs for _, records in evaluation.history])
    model.learn(20, reset_num_timesteps=False)  # the next 20 real steps' planned actions
    result["next_actions"] = buffer.actions[CHECKPOINTED_STEPS : CHECKPOINTED_STEPS + 20].copy()
    np.savez(out, **result)


if __name__ == "__main__":
    modes = {"load": load, "train": train, "interrupt": interrupt, "checkpointed": checkpointed}
    modes[sys.argv[1]](*sys.argv[2:])
