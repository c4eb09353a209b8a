"""examples/pendulum_demo.py, the one pendulum script: the demo, a settings sweep, validation, SAC beside them."""

from __future__ import annotations

import json

import pytest
from example_scripts import load_example

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ


def test_a_sweep_with_validation_and_sac_tests_every_agent_on_the_same_starts(tmp_path, capsys):
    demo = load_example("pendulum_demo")
    configs = ['{"n_samples": 8}', '{"n_samples": 4, "learning_rate": "lin_1e-3"}']
    demo.main(["--timesteps", "200", "--seeds", "1", "--config", *configs, "--eval-freq", "100",
               "--validation-episodes", "1", "--eval-episodes", "2", "--horizon", "2", "--long-horizon", "4",
               "--sac-timesteps", "100", "--out", str(tmp_path)])  # fmt: skip
    printed = capsys.readouterr().out
    results = json.loads((tmp_path / "results.json").read_text())
    mpq = [f"MPQ H=2 (biased model) {config}" for config in configs]
    agents = [*mpq, *(f"{label}, its best validation" for label in mpq)]
    agents += ["MPPI H=2 (biased model)", "MPPI H=4 (true dynamics)", "SAC"]
    assert sorted(results["episode_costs"]) == sorted(agents)
    assert all(len(costs) == 2 for costs in results["episode_costs"].values())  # the same 2 test starts
    best_steps = results["summary"]["best_validation_steps"]
    assert sorted(best_steps) == sorted(f"{label}, seed {seed}" for label in mpq for seed in (1,))
    assert set(best_steps.values()) <= {0, 100, 200}
    assert MPQ.load(tmp_path / "best_1" / "best_model").num_timesteps == best_steps[f"{mpq[1]}, seed 1"]
    assert [steps for steps, _ in results["sac_curves"][0]] == list(range(0, 101, 10))
    assert f"{mpq[0]} / MPPI H=4 (true dynamics): " in printed
    assert (tmp_path / "learning_curve.png").stat().st_size > 0


def test_test_starts_that_overlap_the_validation_starts_are_refused(tmp_path, capsys):
    demo = load_example("pendulum_demo")
    with pytest.raises(SystemExit):
        demo.main(["--eval-freq", "100", "--test-seed", "3005", "--out", str(tmp_path)])
    assert "choose another --test-seed" in capsys.readouterr().err
    assert not (tmp_path / "results.json").exists()
