"""examples/paper_experiments.py: runs split over commands with --agents, gathered and resumed from one folder.

Two tests run the example as a command in its own process, as its ``--jobs`` workers need; the others call its
``main`` with the same arguments in this process, which saves the seconds of importing torch and Stable-Baselines3
for each of their commands.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys

import matplotlib.pyplot as plt
import numpy as np
import pytest
import torch
from example_scripts import EXAMPLES, load_example

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ
from sb3_mpq.callbacks import ResumableCheckpoint

SCRIPT = EXAMPLES / "paper_experiments.py"
# One training episode of H = 1 with two tiny minibatches: seconds per run.
TINY = [
    "--env", "MPQ/BallInCupSparse-v0", "--horizons", "1", "--episodes", "1", "--seeds", "0", "--minibatches", "2",
    "--batch-size", "8", "--eval-every", "1", "--eval-episodes", "1", "--test-episodes", "1", "--checkpoint-every", "1",
]  # fmt: skip


def paper_experiments_command(*args: str) -> subprocess.CompletedProcess:
    env = os.environ | {"OMP_NUM_THREADS": "1"}  # as the docs run it
    return subprocess.run([sys.executable, str(SCRIPT), *args], timeout=300, capture_output=True, text=True, env=env)


@pytest.fixture
def paper_experiments(capsys):
    """``paper_experiments(*args)`` runs the command's ``main`` and returns what it printed."""
    example = load_example("paper_experiments")

    def run(*args: str) -> str:
        capsys.readouterr()  # what earlier commands printed
        example.main(list(args))
        return capsys.readouterr().out

    return run


def tiny_with(**options: str) -> list[str]:
    """TINY with some of its options changed, e.g. ``tiny_with(episodes="3")`` for ``--episodes 3``."""
    args = list(TINY)
    for name, value in options.items():
        args[args.index("--" + name.replace("_", "-")) + 1] = value
    return args


def final_model(out, name: str) -> MPQ:
    """A learning run's final model: its last checkpoint's."""
    checkpoints = ResumableCheckpoint(1, out / "checkpoints" / name, "model")
    return MPQ.load(checkpoints.model_path(checkpoints.latest()))


def best_episode(curve: list) -> int:
    """The episode of a curve's best evaluation: highest success, then lowest cost, the earliest of ties."""
    return max(curve, key=lambda point: (point[1], -point[2]))[0]


@pytest.fixture
def one_torch_thread():
    """Torch on one thread, as the docs run the example and as its --jobs workers do, so that runs match bit for bit."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def test_table2_runs_real_and_dr_apart_then_gathers_them(paper_experiments, tmp_path):
    with pytest.raises(SystemExit, match="--gather: no finished run"):
        paper_experiments("table2", *TINY, "--gather", "--out", str(tmp_path))
    for agent in ("mpq", "mpq_dr"):
        paper_experiments("table2", *TINY, "--agents", agent, "--out", str(tmp_path))
        assert (tmp_path / "runs" / f"{agent}_h1_seed0.json").is_file()
        if agent == "mpq":  # the finished run's table while the other has not trained
            paper_experiments("table2", *TINY, "--gather", "--out", str(tmp_path))
            assert list(json.loads((tmp_path / "results.json").read_text())["summary"]) == ["mpq H=1"]
            assert not (tmp_path / "runs" / "mpq_dr_h1_seed0.json").exists()
    gathered = paper_experiments("table2", *TINY, "--out", str(tmp_path))
    assert "episode 0" not in gathered  # finished runs are read back, not trained again
    results = json.loads((tmp_path / "results.json").read_text())
    assert sorted(results["summary"]) == ["mpq H=1", "mpq_dr H=1"]
    for run in results["runs"]:
        assert 0.0 <= run["test_success"] <= 1.0 and run["curve"]
        assert len(run["train_success"]) == 1 and run["train_success"][0] in (0.0, 1.0)  # one training episode
    assert (tmp_path / "table2.png").stat().st_size > 0


CLOCKS = ("wall_s", "train_wall_s", "curve")  # what holds wall clocks, which depend on what runs beside

needs_two_cores = pytest.mark.skipif(len(load_example("paper_experiments").usable_cores()) < 2, reason="--jobs 2: 2 cores")


@needs_two_cores
def test_jobs_reproduce_the_runs_made_one_after_the_other(paper_experiments, one_torch_thread, tmp_path):
    paper_experiments("table2", *TINY, "--out", str(tmp_path / "serial"))
    # As a user types it: one command, the two runs at once, each in its own process.
    at_once = paper_experiments_command("table2", *TINY, "--jobs", "2", "--out", str(tmp_path / "jobs"))
    assert at_once.returncode == 0, at_once.stderr
    assert "mpq_h1_seed0: test success" in at_once.stdout and "mpq_dr_h1_seed0: test success" in at_once.stdout
    for name in ("mpq_h1_seed0", "mpq_dr_h1_seed0"):
        serial, parallel = (json.loads((tmp_path / out / "runs" / f"{name}.json").read_text()) for out in ("serial", "jobs"))
        without_clock = {key: value for key, value in serial.items() if key not in CLOCKS}
        assert without_clock == {key: value for key, value in parallel.items() if key not in CLOCKS}
        assert [point[:3] for point in serial["curve"]] == [point[:3] for point in parallel["curve"]]
        weights = [final_model(tmp_path / out, name).policy.state_dict() for out in ("serial", "jobs")]
        assert all(torch.equal(weights[0][key], weights[1][key]) for key in weights[0])


@needs_two_cores
def test_a_failed_run_among_jobs_stops_no_other(paper_experiments, tmp_path):
    paper_experiments("table2", *TINY, "--agents", "mpq", "--out", str(tmp_path))
    shutil.rmtree(tmp_path / "checkpoints" / "mpq_h1_seed0")  # mpq cannot be trained on to 2 episodes: refused in its worker
    ran = paper_experiments_command("table2", *tiny_with(episodes="2"), "--jobs", "2", "--out", str(tmp_path))
    assert ran.returncode != 0
    assert "1 of 2 runs failed" in ran.stderr and "mpq_h1_seed0: SystemExit" in ran.stderr
    assert "ask for --episodes 1" in ran.stderr
    assert len(json.loads((tmp_path / "runs" / "mpq_dr_h1_seed0.json").read_text())["train_success"]) == 2


def test_more_jobs_than_cores_is_refused(paper_experiments, tmp_path):
    with pytest.raises(SystemExit, match=r"--jobs 10000 needs as many cores, this process may use \d+"):
        paper_experiments("table2", *TINY, "--jobs", "10000", "--out", str(tmp_path))
    with pytest.raises(SystemExit):
        paper_experiments("table2", *TINY, "--jobs", "0", "--out", str(tmp_path))


def test_an_agent_the_experiment_does_not_have_is_refused(paper_experiments, tmp_path):
    with pytest.raises(SystemExit, match=r"fig3 has no agent \['sac'\]; choose from \('mpq', 'mppi'\)"):
        paper_experiments("fig3", *TINY, "--agents", "sac", "--out", str(tmp_path))


def test_fig2_runs_mppi_on_the_true_model_at_the_tasks_h_only_when_asked():
    runs_of = load_example("paper_experiments").runs_of
    fig2 = dict(experiment="fig2", horizons=[10], long_horizon=64)
    assert [agent for agent, _ in runs_of(argparse.Namespace(**fig2, agents=None))] == [
        "mpq", "mppi", "mppi_long", "mppi_long_true", "softq", "sac"
    ]  # fmt: skip
    asked = argparse.Namespace(**fig2, agents=["mppi_true", "mppi_long_true"])
    assert runs_of(asked) == [("mppi_true", None), ("mppi_long_true", 64)]  # None: the task's H


def test_the_zero_agent_wins_exactly_the_starts_the_task_gives_away(paper_experiments, tmp_path):
    """``--agents zero`` plays the zero action on the test starts: its per-start record is the env's own unaided
    episodes (on BallInCupSparse, the balls that start in the cup or fall in), beside the agents' rows, nothing trained."""
    import gymnasium as gym

    paper_experiments("fig2", *tiny_with(test_episodes="30"), "--agents", "zero", "--out", str(tmp_path))
    (run,) = json.loads((tmp_path / "results.json").read_text())["runs"]
    env, unaided = gym.make("MPQ/BallInCupSparse-v0"), []
    for seed in range(2000, 2030):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
            done = terminated or truncated
        unaided.append(info["is_success"])
    assert run["test_episode_successes"] == unaided and 0 < sum(unaided) < 30
    assert run["agent"] == "zero" and run["curve"] == [] and run["gradient_steps"] == 0 and "best_validation" not in run


def test_fig3_of_mppi_alone_writes_its_table_and_plot(paper_experiments, tmp_path):
    paper_experiments("fig3", *TINY, "--agents", "mppi", "--seeds", "0", "1", "--test-episodes", "2", "--out", str(tmp_path))
    results = json.loads((tmp_path / "results.json").read_text())
    assert list(results["summary"]) == ["mppi H=1"]
    # The seeds' test episodes pooled: 2 seeds x 2 episodes, each episode's success counted once.
    summary = results["summary"]["mppi H=1"]
    assert summary["test_episodes"] == 4 and [run["test_episodes"] for run in results["runs"]] == [2, 2]
    assert summary["won"] == round(2 * sum(run["test_success"] for run in results["runs"]))
    assert 0.0 <= summary["pooled_success_se"] <= 0.25
    assert (tmp_path / "fig3.png").stat().st_size > 0
    assert results["reports_success"]


def test_the_calibration_run_records_every_update_and_tests_mppi_on_its_calibrated_model(paper_experiments, tmp_path):
    printed = paper_experiments(
        "calibration", *TINY, "--agents", "mpq_cal", "--calibration-kwargs", '{"population": 16}',
        "--calibration-validation-episodes", "1", "--out", str(tmp_path),
    )  # fmt: skip
    calibration = json.loads((tmp_path / "runs" / "mpq_cal_h1_seed0.json").read_text())["calibration"]
    assert len(calibration["history"]) == 1  # one update after the real episode
    assert set(calibration["prior"]) == set(calibration["true"]) == {"ball_mass", "ball_inertia", "string_stiffness"}
    assert len(calibration["mppi_test_episode_costs"]) == 1 and "on its calibrated models" in printed
    assert (tmp_path / "calibration_params.png").stat().st_size > 10_000
    validation = json.loads((tmp_path / "results.json").read_text())["calibration_validation"]  # one fresh real episode
    assert validation["episodes"] == 1 and validation["windows"] == 80 - 5 + 1  # all of its 5-step windows
    assert list(validation["shares"]) == ["mpq_cal_h1_seed0"] and validation["shares"]["mpq_cal_h1_seed0"] > 0
    assert validation["true_share"] < 1e-6  # the model's physics is the real system's

    # A run's share is the same gathered beside other runs: the same draws score every run.
    twin = json.loads((tmp_path / "runs" / "mpq_cal_h1_seed0.json").read_text()) | {"seed": 1}
    (tmp_path / "runs" / "mpq_cal_h1_seed1.json").write_text(json.dumps(twin))
    paper_experiments(
        "calibration", *TINY, "--seeds", "0", "1", "--agents", "mpq_cal",
        "--calibration-kwargs", '{"population": 16}', "--calibration-validation-episodes", "1", "--gather",
        "--out", str(tmp_path),
    )  # fmt: skip
    shares = json.loads((tmp_path / "results.json").read_text())["calibration_validation"]["shares"]
    assert shares["mpq_cal_h1_seed0"] == validation["shares"]["mpq_cal_h1_seed0"] == shares["mpq_cal_h1_seed1"]


def test_a_task_without_success_flag_gets_costs_only(paper_experiments, tmp_path):
    """PendulumSwingup says no ``info["is_success"]``: no success column of zeros, and the plot is the cost panel."""
    printed = paper_experiments("fig2", "--env", "MPQ/PendulumSwingup-v0", "--agents", "mppi", "--seeds", "0",
                                "--test-episodes", "1", "--out", str(tmp_path))  # fmt: skip
    results = json.loads((tmp_path / "results.json").read_text())
    assert not results["reports_success"]
    assert "costs only" in printed and "won" not in printed
    assert f"{results['summary']['mppi H=8']['cost'][0]:.2f}" in printed
    height, width = plt.imread(tmp_path / "fig2.png").shape[:2]
    assert width < 2 * height  # one panel (6.5 x 4 inches); with the success panel the figure is 11 x 4


def test_env_kwargs_reach_the_real_system(paper_experiments, tmp_path):
    paper_experiments("fig3", *TINY, "--agents", "mppi", "--env-kwargs", '{"dynamics": {"ball_mass": 0.1}}',
                      "--out", str(tmp_path))  # fmt: skip
    assert json.loads((tmp_path / "results.json").read_text())["args"]["env_kwargs"] == {"dynamics": {"ball_mass": 0.1}}
    with pytest.raises(ValueError, match=r"Unknown parameters \['cup_mass'\]"):
        paper_experiments("fig3", *TINY, "--agents", "mppi", "--env-kwargs", '{"dynamics": {"cup_mass": 1}}',
                          "--out", str(tmp_path / "wrong"))  # fmt: skip


def test_a_stock_env_is_the_model_env_too_with_its_uncertain_parameters(paper_experiments, tmp_path):
    uncertain = {"pole_mass": {"field": "body_mass", "name": "pole", "range": [0.5, 2.0], "scale": True}}
    stock = json.dumps({"env_id": "InvertedPendulum-v5", "uncertain": uncertain})
    paper_experiments("fig3", "--env", "MPQ/GymMujoco-v0", "--env-kwargs", stock, "--agents", "mppi", "--horizons", "2",
                      "--seeds", "0", "--test-episodes", "1", "--out", str(tmp_path))  # fmt: skip
    # The planner's model is of that env, biased: without the uncertain parameters it would be refused as such.
    run = json.loads((tmp_path / "runs" / "mppi_h2_seed0.json").read_text())
    assert run["test_episodes"] == 1 and run["test_cost"] < 0  # minus the steps the pole stayed up


def test_algo_kwargs_reach_the_planner_and_flags_of_their_own_are_refused_there(paper_experiments, tmp_path):
    for out, extra in (("default", []), ("narrow", ["--algo-kwargs", '{"noise_cov": 1e-4}'])):
        paper_experiments(
            "fig3", *tiny_with(env="MPQ/PendulumSwingup-v0"), "--agents", "mppi", *extra, "--out", str(tmp_path / out)
        )
    costs = [json.loads((tmp_path / out / "runs" / "mppi_h1_seed0.json").read_text())["test_episode_costs"]
             for out in ("default", "narrow")]  # fmt: skip
    assert costs[0] != costs[1]  # the same seeds and starts: only Sigma differs
    with pytest.raises(SystemExit, match=r"--algo-kwargs \['horizon'\]: give these with their own flags"):
        paper_experiments("fig3", *TINY, "--agents", "mppi", "--algo-kwargs", '{"horizon": 3}',
                          "--out", str(tmp_path / "clash"))  # fmt: skip


def test_sac_kwargs_give_sac_algorithm_1s_schedule(paper_experiments, tmp_path):
    schedule = '{"train_freq": [1, "episode"], "gradient_steps": 3, "batch_size": 16}'
    paper_experiments("fig2", *tiny_with(episodes="2"), "--agents", "sac", "--sac-kwargs", schedule,
                      "--out", str(tmp_path / "algorithm1"))  # fmt: skip
    paper_experiments("fig2", *tiny_with(episodes="2"), "--agents", "sac", "--out", str(tmp_path / "default"))
    steps = {out: json.loads((tmp_path / out / "runs" / "sac_seed0.json").read_text())["gradient_steps"]
             for out in ("algorithm1", "default")}  # fmt: skip
    # Learning starts after episode 1: then 3 steps after episode 2, against SB3's one per env step of episode 2.
    assert steps == {"algorithm1": 3, "default": 80}
    with pytest.raises(TypeError, match="gradient_step"):
        paper_experiments("fig2", *TINY, "--agents", "sac", "--sac-kwargs", '{"gradient_step": 3}',
                          "--out", str(tmp_path / "wrong"))  # fmt: skip


def test_an_interrupted_run_resumes_from_its_checkpoint(paper_experiments, tmp_path):
    paper_experiments("table2", *TINY, "--agents", "mpq", "--out", str(tmp_path))
    (tmp_path / "runs" / "mpq_h1_seed0.json").unlink()  # as if stopped after its last checkpoint (episode 1)
    resumed = paper_experiments("table2", *tiny_with(episodes="2"), "--agents", "mpq", "--out", str(tmp_path))
    assert "mpq_h1_seed0: resuming at 80 steps" in resumed
    run = json.loads((tmp_path / "runs" / "mpq_h1_seed0.json").read_text())
    assert [point[0] for point in run["curve"]] == [0, 1, 2] and len(run["train_success"]) == 2
    assert run["best_validation"]["episode"] == best_episode(run["curve"])  # over the evaluations of both commands


def test_a_run_trained_on_in_two_commands_takes_the_gradient_steps_of_one_straight_run(paper_experiments, tmp_path):
    paper_experiments("table2", *tiny_with(episodes="3"), "--agents", "mpq", "--out", str(tmp_path / "straight"))
    for episodes in (2, 3):  # the second command trains the finished 2-episode run on from its end
        split = paper_experiments(
            "table2", *tiny_with(episodes=str(episodes)), "--agents", "mpq", "--out", str(tmp_path / "split")
        )
    assert "mpq_h1_seed0: resuming at 160 steps" in split
    runs = [json.loads((tmp_path / out / "runs" / "mpq_h1_seed0.json").read_text()) for out in ("straight", "split")]
    assert runs[0]["gradient_steps"] == runs[1]["gradient_steps"] == 2 * 2  # after episodes 2 and 3: learning starts after 1
    assert [point[0] for point in runs[1]["curve"]] == [0, 1, 2, 3] and len(runs[1]["train_success"]) == 3
    best = runs[1]["best_validation"]  # chosen over both commands' evaluations
    assert best["episode"] == best_episode(runs[1]["curve"])
    assert np.mean(runs[1]["test_episode_successes"]) == runs[1]["test_success"]
    assert np.mean(runs[1]["test_episode_costs"]) == runs[1]["test_cost"]


def test_a_finished_run_without_its_checkpoint_is_not_trained_anew_for_more_episodes(paper_experiments, tmp_path):
    paper_experiments("table2", *TINY, "--agents", "mpq", "--out", str(tmp_path))
    shutil.rmtree(tmp_path / "checkpoints" / "mpq_h1_seed0")  # as for a result file copied from another folder
    with pytest.raises(SystemExit, match="ask for --episodes 1, or delete it to train anew"):
        paper_experiments("table2", *tiny_with(episodes="2"), "--agents", "mpq", "--out", str(tmp_path))
    assert json.loads((tmp_path / "runs" / "mpq_h1_seed0.json").read_text())["test_episodes"] == 1  # kept


def test_a_learning_run_is_tested_with_its_best_evaluations_model_too(paper_experiments, tmp_path):
    longer = tiny_with(episodes="3", eval_episodes="2")  # two starts: success 0, 0.5 or 1, and a cost to break ties
    printed = paper_experiments("table2", *longer, "--agents", "mpq", "--out", str(tmp_path))
    run = json.loads((tmp_path / "runs" / "mpq_h1_seed0.json").read_text())
    best = run["best_validation"]
    assert best["episode"] == best_episode(run["curve"])
    point = next(point for point in run["curve"] if point[0] == best["episode"])
    assert (best["eval_success"], best["eval_cost"]) == (point[1], point[2])
    assert len(best["test_episode_costs"]) == run["test_episodes"] == 1
    assert np.isfinite(best["test_cost"]) and np.mean(best["test_episode_costs"]) == best["test_cost"]
    best_model = tmp_path / "checkpoints" / "mpq_h1_seed0" / "best" / "best_model.zip"
    assert MPQ.load(best_model).num_timesteps == best["episode"] * 80  # the model as it was at that evaluation
    assert "its best evaluations' models (episodes [" in printed


def test_every_episode_is_kept_with_its_first_success_and_ball_in_cup_reports_swing_up_catches(paper_experiments, tmp_path):
    out = paper_experiments("fig3", *tiny_with(test_episodes="6", eval_episodes="3"), "--agents", "mpq", "mppi",
                            "--out", str(tmp_path))  # fmt: skip
    assert "swing-up catches (first catch after 0.5 s)" in out
    results = json.loads((tmp_path / "results.json").read_text())
    for run in results["runs"]:
        first, won = np.array(run["test_first_success_steps"]), np.array(run["test_episode_successes"])
        assert len(first) == len(won) == len(run["test_episode_costs"]) == len(run["test_start_ball_below_rim"]) == 6
        assert np.all(first[won] >= 1) and run["dt"] == 0.05  # a win was in the cup at some step
    mpq = next(run for run in results["runs"] if run["agent"] == "mpq")
    assert [e["episode"] for e in mpq["evaluations"]] == [point[0] for point in mpq["curve"]]
    assert all(len(e["first_success_steps"]) == 3 and len(e["start_ball_below_rim"]) == 3 for e in mpq["evaluations"])
    assert set(results["summary"]["mppi H=1"]["catches"]) >= {"late_catch_wins", "success_below_rim", "success_above_rim"}


def test_the_catch_report_counts_late_catches_and_swing_starts():
    example = load_example("paper_experiments")
    episodes = {  # 5 episodes of 0.05 s steps: wins at steps 3 (0.15 s) and 20 (1 s) and 11 (0.55 s); 2 losses
        "episode_successes": [True, True, True, False, False],
        "first_success_steps": [3, 20, 11, 5, -1],  # the 4th was in the cup once, and lost it
        "start_ball_below_rim": [False, True, True, True, False],
    }
    report = example.catch_report(episodes, 0.05)
    assert report["wins"] == 3 and report["late_catch_wins"] == 2
    assert report["late_catch_share_of_wins"] == pytest.approx(2 / 3)
    assert report["below_rim_share_of_wins"] == pytest.approx(2 / 3)
    assert report["success_below_rim"] == pytest.approx(2 / 3) and report["success_above_rim"] == pytest.approx(1 / 2)
    assert example.catch_report({"episode_successes": [True], "first_success_steps": [1]}, 0.05) is None  # other tasks
