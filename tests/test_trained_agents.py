"""trained_agents/: the committed headline models load as rl-zoo3's enjoy loads them, with the settings their config
records, and plan on the env they were trained on; enjoy plays one."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import mpq_envs  # noqa: F401  (the MPQ/... ids)
from sb3_mpq import MPQ

AGENTS = Path(__file__).resolve().parent.parent / "trained_agents"
RUNS = sorted(AGENTS.glob("mpq/*_[0-9]*"))


def test_every_headline_task_has_a_committed_model():
    env_ids = {json.loads((run / "result.json").read_text())["command_args"]["env"] for run in RUNS}
    assert {"MPQ/BallInCupSparse-v0", "MPQ/FetchPushBlock-v0", "MPQ/FrankaDrawerOpen-v0"} <= env_ids


@pytest.mark.parametrize("run", RUNS, ids=[run.name for run in RUNS])
def test_a_committed_model_loads_with_its_recorded_settings_and_plans(run):
    env_id = run.name.rpartition("_")[0].replace("-", "/", 1)
    config = yaml.safe_load((run / env_id.replace("/", "-") / "config.yml").read_text())
    args = yaml.safe_load((run / env_id.replace("/", "-") / "args.yml").read_text())
    result = json.loads((run / "result.json").read_text())
    assert args["env"] == env_id == result["command_args"]["env"]
    model = MPQ.load(run / f"{env_id.replace('/', '-')}.zip")
    for setting in ("horizon", "n_samples", "gradient_steps", "batch_size", "n_target_iters", "model_env_kwargs"):
        assert getattr(model, setting) == config[setting], setting
    obs, _ = gym.make(env_id, **args["env_kwargs"]).reset(seed=2000)  # the first test start
    action, _ = model.predict(obs, episode_start=np.ones(1, dtype=bool))
    assert model.action_space.contains(action.astype(model.action_space.dtype))
    assert 0 <= result["test_success"] <= 1 and result["test_episodes"] >= 10


def test_enjoy_plays_a_committed_agent_on_the_env_it_was_trained_on(capsys):
    from sb3_mpq import zoo

    capsys.readouterr()
    zoo.main(["enjoy", "--algo", "mpq", "--env", "MPQ/BallInCupSparse-v0", "-f", str(AGENTS), "--exp-id", "1",
              "--no-render", "-n", "81"])  # fmt: skip
    assert "Episode Length 80" in capsys.readouterr().out  # 4 s of 0.05 s steps
