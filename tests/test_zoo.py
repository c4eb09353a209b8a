"""The rl-zoo3 CLI with mpq, mppi, softq and sac: train, checkpoints at --save-freq, enjoy, Ctrl-C."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch as th

from sb3_mpq import MPQ

ENV_ID = "MPQ/PendulumSwingup-v0"
RUN_FOLDER = "MPQ-PendulumSwingup-v0_1"
ZOO = [sys.executable, "-m", "sb3_mpq.zoo"]
# Small planner settings so that each run takes seconds; the rest comes from zoo_hyperparams/<algo>.yml (the default
# -conf of sb3_mpq.zoo).
SMALL_PARAMS = {
    "mpq": ["horizon:4", "n_samples:8", "learning_starts:50"],
    "mppi": ["horizon:4", "n_samples:8"],
    "softq": ["n_samples:8", "learning_starts:50"],
    "sac": ["learning_starts:50"],
}


def zoo_train(algo: str, folder: Path, *flags: str) -> list[str]:
    return [
        *ZOO, "train", "--algo", algo, "--env", ENV_ID, "-f", str(folder), "--seed", "0", *flags,
        "-params", *SMALL_PARAMS[algo],
    ]  # fmt: skip


def test_record_video_films_a_committed_agent(tmp_path):
    """rl-zoo3's record_video through sb3_mpq.zoo, headless (MUJOCO_GL=egl): the BallInCup agent's first steps."""
    command = [*ZOO, "record_video", "--algo", "mpq", "--env", "MPQ/BallInCupSparse-v0", "-f", "trained_agents",
               "--exp-id", "1", "-n", "10", "-o", str(tmp_path)]  # fmt: skip
    subprocess.run(command, check=True, timeout=300, cwd=Path(__file__).resolve().parents[1],
                   env={**os.environ, "MUJOCO_GL": "egl"})  # fmt: skip
    (video,) = tmp_path.glob("*.mp4")
    assert video.stat().st_size > 1000


@pytest.mark.parametrize("algo", ["mpq", "mppi", "softq", "sac"])
def test_zoo_train_checkpoints_and_enjoy(tmp_path, capsys, algo):
    # In this process (the command's own main, the same flags): the Ctrl-C and plot tests run the command itself.
    from sb3_mpq import zoo

    argv = list(sys.argv)
    flags = zoo_train(algo, tmp_path, "-n", "200", "--eval-freq", "100", "--eval-episodes", "1", "--save-freq", "100")
    zoo.main(flags[len(ZOO) :])
    assert sys.argv == argv  # rl-zoo3 parses sys.argv: the caller's is given back
    run = tmp_path / algo / RUN_FOLDER
    for name in ("MPQ-PendulumSwingup-v0.zip", "rl_model_100_steps.zip", "rl_model_200_steps.zip", "0.monitor.csv"):
        assert (run / name).is_file(), name
    evaluations = np.load(run / "evaluations.npz")
    assert evaluations["timesteps"].tolist() == [100, 200]
    assert np.isfinite(evaluations["results"]).all() and (evaluations["results"] < 0).all()
    capsys.readouterr()
    zoo.main(["enjoy", "--algo", algo, "--env", ENV_ID, "-f", str(tmp_path), "--no-render", "-n", "200"])
    mean_reward = float(capsys.readouterr().out.split("Mean reward:")[1].split()[0])
    assert np.isfinite(mean_reward) and mean_reward < 0


def test_ctrl_c_during_zoo_training_saves_the_model(tmp_path):
    # SIGINT's default action in the child, also where this test runs with SIGINT ignored (a background job).
    process = subprocess.Popen(
        zoo_train("mpq", tmp_path, "-n", "100000", "--save-freq", "100"),
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    run = tmp_path / "mpq" / RUN_FOLDER
    try:
        deadline = time.time() + 240
        while not (run / "rl_model_100_steps.zip").exists():
            assert time.time() < deadline and process.poll() is None, "no checkpoint was written"
            time.sleep(0.5)
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=120) == 0
    finally:
        process.kill()
    model = MPQ.load(run / "MPQ-PendulumSwingup-v0.zip")  # rl-zoo3 saves the model when interrupted
    assert 100 <= model.num_timesteps < 100000


def test_zoo_logs_success_rates_and_plots_curves(tmp_path):
    from sb3_mpq import zoo

    bic = "MPQ/BallInCupSparse-v1"
    zoo.main(  # two 80-step episodes, an evaluation after each (in this process; the plot runs as the command)
        ["train", "--algo", "mpq", "--env", bic, "-f", str(tmp_path), "--seed", "0", "-n", "160",
         "--eval-freq", "80", "--eval-episodes", "2", "-params", "n_samples:8", "gradient_steps:2", "batch_size:16"]
    )  # fmt: skip
    evaluations = np.load(tmp_path / "mpq" / "MPQ-BallInCupSparse-v1_1" / "evaluations.npz")
    assert evaluations["successes"].shape == (2, 2)  # info["is_success"] of each evaluation episode's end
    out = tmp_path / "curves.png"
    subprocess.run([*ZOO, "plot", "-f", str(tmp_path), "--env", bic, "--algos", "mpq", "-o", str(out)], check=True)
    assert out.stat().st_size > 10_000

    from sb3_mpq.zoo_plot import find_runs, read_run

    curve = read_run(find_runs(tmp_path, "mpq", bic)[0])
    assert curve.episodes.tolist() == [1, 2] and curve.success is not None and np.all(np.diff(curve.wall_s) > 0)
    np.testing.assert_allclose(curve.cost, -evaluations["results"].mean(axis=1))


def config_entries():
    import yaml

    for config in sorted((Path(__file__).resolve().parents[1] / "zoo_hyperparams").glob("*.yml")):
        for env_id in yaml.safe_load(config.read_text()):
            yield config.stem, env_id


@pytest.mark.parametrize("config, env_id", list(config_entries()))
def test_every_zoo_config_builds_its_algorithm(config, env_id):
    """Every entry of zoo_hyperparams/ names real constructor arguments, wrappers and env kwargs."""
    import gymnasium as gym
    import yaml
    from rl_zoo3.utils import ALGOS, get_wrapper_class

    import mpq_envs  # noqa: F401
    from sb3_mpq.zoo import register_algorithms

    register_algorithms()
    hyperparams = dict(
        yaml.safe_load((Path(__file__).resolve().parents[1] / "zoo_hyperparams" / f"{config}.yml").read_text())[env_id]
    )
    assert hyperparams.pop("n_timesteps") > 0
    wrapper = get_wrapper_class({"env_wrapper": hyperparams.pop("env_wrapper", None)})
    env = gym.make(env_id, **hyperparams.pop("env_kwargs", {}))
    env = wrapper(env) if wrapper else env
    if isinstance(hyperparams.get("train_freq"), list):
        hyperparams["train_freq"] = tuple(hyperparams["train_freq"])
    model = ALGOS[config.removesuffix("_dr")](env=env, seed=0, **hyperparams)
    assert model.action_space == env.action_space
    if config == "mpq_dr":  # domain randomization: the training env redraws its biased parameters every step
        assert env.unwrapped.dynamics == "biased" and env.unwrapped.resample == "step"
    if config != "sac":  # one home for the settings: the zoo builds what the constructor builds from the task alone
        from sb3_mpq.defaults import GENERIC_SETTINGS

        direct = ALGOS[config.removesuffix("_dr")]("MlpPolicy", env_id, seed=0)
        for name in GENERIC_SETTINGS:
            if hasattr(direct, name):
                np.testing.assert_equal(getattr(model, name), getattr(direct, name), err_msg=name)
        assert model.planner.horizon == direct.planner.horizon
        for name, tensor in direct.policy.state_dict().items():
            assert th.equal(model.policy.state_dict()[name], tensor), name


def experiment_entries():
    import yaml

    for config in sorted((Path(__file__).resolve().parents[1] / "results").glob("*/*.yml")):
        if config.parent.name == "archive":  # the archived runs' page data, not an experiment
            continue
        for env_id in yaml.safe_load(config.read_text()):
            yield f"{config.parent.name}/{config.name}", env_id


@pytest.mark.parametrize("config, env_id", list(experiment_entries()))
def test_every_experiment_file_names_real_arguments_callbacks_and_envs(config, env_id):
    """results/<experiment>/<algo>.yml: its env is registered, its callbacks build, the algorithm takes its keys."""
    import inspect

    import gymnasium as gym
    import yaml
    from rl_zoo3.utils import ALGOS, get_callback_list, get_wrapper_class

    import mpq_envs  # noqa: F401
    from sb3_mpq.zoo import register_algorithms

    register_algorithms()
    path = Path(__file__).resolve().parents[1] / "results" / config
    hyperparams = dict(yaml.safe_load(path.read_text())[env_id])
    assert hyperparams.pop("n_timesteps") >= 0 and gym.spec(env_id) is not None
    assert get_callback_list({"callback": hyperparams.pop("callback")})  # every experiment tests its agent
    get_wrapper_class({"env_wrapper": hyperparams.pop("env_wrapper", None)})
    assert isinstance(eval(hyperparams.pop("monitor_kwargs", "{}")), dict)
    taken = inspect.signature(ALGOS[path.stem].__init__).parameters
    accepts_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in taken.values())
    arguments = getattr(ALGOS[path.stem], "ARGUMENTS", None)  # MPPI's: the ones it passes on to MPQ
    assert all(key in taken or (accepts_any and (arguments is None or key in arguments)) for key in hyperparams)


def test_zoo_dr_config_trains_on_randomized_dynamics_and_evaluates_on_the_true_system(tmp_path, monkeypatch):
    from rl_zoo3.exp_manager import ExperimentManager

    from sb3_mpq import zoo

    made = []
    create_envs = ExperimentManager.create_envs

    def recording_create_envs(self, n_envs, eval_env=False, no_log=False):
        envs = create_envs(self, n_envs, eval_env=eval_env, no_log=no_log)
        made.append((eval_env, envs.get_attr("dynamics")[0], envs.get_attr("resample")[0]))
        return envs

    monkeypatch.setattr(ExperimentManager, "create_envs", recording_create_envs)
    dr_config = str(Path(__file__).resolve().parents[1] / "zoo_hyperparams" / "mpq_dr.yml")
    zoo.main(
        ["train", "--algo", "mpq", "--env", ENV_ID, "-f", str(tmp_path), "--seed", "0", "-n", "200", "-conf", dr_config,
         "--eval-freq", "100", "--eval-episodes", "1", "-params", *SMALL_PARAMS["mpq"]]
    )  # fmt: skip
    assert (False, "biased", "step") in made  # training: a fresh parameter draw every step
    assert (True, "true", "reset") in made  # evaluation: the true system
    assert np.load(tmp_path / "mpq" / RUN_FOLDER / "evaluations.npz")["timesteps"].tolist() == [100, 200]


@pytest.mark.slow
def test_the_zoo_trains_from_a_wheel_install_without_the_source_tree(tmp_path):
    """The built wheel carries the zoo's hyperparameters: ``python -m sb3_mpq.zoo train`` in a fresh venv that has
    only the wheel (its dependencies come from this venv's site-packages, on the path but with no editable install
    of the project), run outside the source tree."""
    root = Path(__file__).resolve().parents[1]
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(tmp_path / "dist"),
            str(root),
        ],
        check=True,
        timeout=300,
    )
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    (wheel,) = (tmp_path / "dist").glob("*.whl")
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", str(wheel)], check=True, timeout=300)
    site_packages = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], capture_output=True, text=True
    ).stdout.strip()
    # A plain path line, so this venv's own .pth files (the editable install's finder among them) are not run.
    dependencies = subprocess.run(
        [sys.executable, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], capture_output=True, text=True
    ).stdout.strip()
    (Path(site_packages) / "dependencies.pth").write_text(dependencies + "\n")
    work = tmp_path / "work"
    work.mkdir()
    located = subprocess.run(
        [str(python), "-c", "import sb3_mpq, mpq_envs, mpq_envs.ball_in_cup as b, mpq_envs.franka_drawer as f; "
         "b.build_model(); f.build_model(); print(sb3_mpq.__file__, mpq_envs.__file__)"],  # the MJCF assets are in it
        cwd=work, capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert str(root) not in located.stdout and str(venv) in located.stdout
    subprocess.run(
        [str(python), "-m", "sb3_mpq.zoo", "train", "--algo", "mpq", "--env", ENV_ID, "-n", "400", "-f", "logs"],
        cwd=work, check=True, timeout=600,
    )  # fmt: skip
    assert (work / "logs" / "mpq" / RUN_FOLDER / "MPQ-PendulumSwingup-v0.zip").is_file()
    config = (work / "logs" / "mpq" / RUN_FOLDER / "MPQ-PendulumSwingup-v0" / "config.yml").read_text()
    # The shipped zoo_hyperparams/mpq.yml was read: its budget (without it rl-zoo3 finds no hyperparameters at all).
    assert "n_timesteps" in config and "4000" in config


@pytest.mark.parametrize("algo", ["mpq", "mppi", "softq"])
def test_each_optuna_sampler_gives_arguments_its_algorithm_takes(algo):
    import optuna

    from sb3_mpq.zoo import ZOO_ALGOS
    from sb3_mpq.zoo_optimize import SAMPLERS

    study = optuna.create_study()
    for _ in range(3):
        params = SAMPLERS[algo](study.ask(), 1, 1, {})
        model = ZOO_ALGOS[algo]("MlpPolicy", ENV_ID, n_samples=4, **params)
        assert all(getattr(model, name) == value for name, value in params.items() if name != "learning_rate")
    assert ("horizon" in params) == (algo != "softq")  # SoftQ's H is 1 by definition


def test_zoo_optimize_records_trials_in_an_rdb_storage(tmp_path, monkeypatch, algo="mpq"):
    """rl-zoo3's --optimize (Optuna) samples MPQ's planner settings into a shared sqlite study."""
    import optuna

    from sb3_mpq import zoo

    monkeypatch.chdir(tmp_path)
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    zoo.main(
        ["train", "--algo", algo, "--env", ENV_ID, "-f", "logs", "--seed", "0", "-n", "60", "--optimize",
         "--n-trials", "2", "--n-jobs", "1", "--n-evaluations", "1", "--eval-episodes", "1", "--storage", storage,
         "--study-name", "pendulum", "-params", "n_samples:4"]
    )  # fmt: skip
    trials = optuna.load_study(study_name="pendulum", storage=storage).trials
    assert [trial.state for trial in trials] == [optuna.trial.TrialState.COMPLETE] * 2
    searched = {"temperature", "noise_cov", "step_size", "n_iters"} | ({"horizon"} if algo != "softq" else set())
    assert all(searched <= set(trial.params) for trial in trials)


# The paper's protocol as a zoo run: evaluations on fixed starts, a test at the end, resumable checkpoints; and a
# callback that kills the process at the step that $KILL_AT_STEP names (it is in every run's file, so the resumed run's
# hyperparameters are the killed one's).
PROTOCOL = f"""{ENV_ID}:
  n_timesteps: 400
  policy: MlpPolicy
  horizon: 4
  n_samples: 8
  learning_starts: 50
  callback:
    - sb3_mpq.callbacks.FixedStartEvalCallback: {{seeds: 1, eval_freq: 200}}
    - sb3_mpq.callbacks.FixedStartTest: {{seeds: 2}}
    - kill_at_step.KillAtStep
    - sb3_mpq.callbacks.ResumableCheckpoint: {{save_freq: 100}}
"""
KILL_AT_STEP = """import os
from stable_baselines3.common.callbacks import BaseCallback

class KillAtStep(BaseCallback):
    def _on_step(self):
        if self.num_timesteps == int(os.environ.get("KILL_AT_STEP", -1)):
            os._exit(3)
        return True
"""


class ZooProtocolRun:
    """``python -m sb3_mpq.zoo train`` of :data:`PROTOCOL` in a process of its own, started at once (runs side by side
    on two cores); :meth:`wait` returns its run folder once it has ended with ``returncode``."""

    def __init__(self, tmp_path: Path, logs: Path, *flags: str, kill_at: int | None = None, protocol: str = PROTOCOL):
        (tmp_path / f"protocol_{logs.name}.yml").write_text(protocol)
        (tmp_path / "kill_at_step.py").write_text(KILL_AT_STEP)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
        env.pop("KILL_AT_STEP", None)
        if kill_at is not None:
            env["KILL_AT_STEP"] = str(kill_at)
        command = [*ZOO, "train", "--algo", "mpq", "--env", ENV_ID, "-f", str(logs), "--seed", "0",
                   "-conf", str(tmp_path / f"protocol_{logs.name}.yml"), *flags]  # fmt: skip
        self.process = subprocess.Popen(command, env=env, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
        self.folder = logs / "mpq" / RUN_FOLDER

    def wait(self, returncode: int = 0) -> Path:
        _, self.stderr = self.process.communicate(timeout=300)
        assert self.process.returncode == returncode, self.stderr[-3000:]
        return self.folder


def monitor_rows(run: Path) -> list[list[str]]:
    """The monitor file's episodes, return and length (not their wall-clock times)."""
    return [row.split(",")[:2] for row in (run / "0.monitor.csv").read_text().splitlines()[2:]]


def test_a_zoo_run_keeps_the_papers_protocol_in_its_folder_and_resumes_bit_for_bit(tmp_path, monkeypatch):
    """The callbacks of sb3_mpq.callbacks declared in a hyperparameters file write into the zoo's run folder, in place
    of rl-zoo3's evaluation; a run killed mid-episode continues with --resume from its newest checkpoint and ends as
    the run straight through: the same episodes, evaluations, test and final model."""
    from sb3_mpq import zoo

    straight_run = ZooProtocolRun(tmp_path, tmp_path / "straight")
    killed = ZooProtocolRun(tmp_path, tmp_path / "resumed", kill_at=250).wait(returncode=3)  # past step 200's checkpoint
    assert not (killed / "test.json").exists() and len(monitor_rows(killed)) == 1
    conf = tmp_path / "protocol_resumed.yml"  # the killed run's file
    in_this_process = ["train", "--algo", "mpq", "--env", ENV_ID, "-f", str(tmp_path / "resumed"), "--seed", "0",
                       "--resume", "-conf", str(conf)]  # fmt: skip
    conf.write_text(PROTOCOL.replace("horizon: 4", "horizon: 5"))
    monkeypatch.syspath_prepend(tmp_path)
    with pytest.raises(SystemExit, match="other values of horizon"):  # the file's settings, or a new run
        zoo.main(in_this_process)
    conf.write_text(PROTOCOL)
    zoo.main([*in_this_process, "-params", "horizon:5", "-n", "1"])  # another command: not the killed run, a new one
    assert json.loads((killed.with_name("MPQ-PendulumSwingup-v0_2") / "test.json").read_text())["timesteps"] == 1
    resumed = ZooProtocolRun(tmp_path, tmp_path / "resumed", "--resume").wait()
    assert resumed == killed  # the same folder, not a new run

    straight = straight_run.wait()
    evaluations = np.load(straight / "evaluations.npz")
    assert evaluations["timesteps"].tolist() == [0, 200, 400]
    assert evaluations["seeds"].tolist() == [1000]  # the fixed starts, not rl-zoo3's evaluation's
    test = json.loads((straight / "test.json").read_text())
    assert test["timesteps"] == 400 and test["seeds"] == [2000, 2001] and len(test["episode_costs"]) == 2
    assert (straight / "rl_model_400_steps.zip").is_file() and (straight / "best_model.zip").is_file()
    assert len(monitor_rows(straight)) == 2
    assert monitor_rows(resumed) == monitor_rows(straight)
    assert json.loads((resumed / "test.json").read_text()) == test
    for key, value in np.load(resumed / "evaluations.npz").items():
        np.testing.assert_array_equal(value, evaluations[key], err_msg=key)
    final = [MPQ.load(run / "MPQ-PendulumSwingup-v0.zip").policy.state_dict() for run in (straight, resumed)]
    for name, tensor in final[0].items():
        assert th.equal(tensor, final[1][name]), name
    zoo.main(in_this_process)  # finished: nothing is trained or tested again
    assert json.loads((resumed / "test.json").read_text()) == test and monitor_rows(resumed) == monitor_rows(straight)
    planner_alone = tmp_path / "mppi.yml"  # no checkpoint: a run that saved its model is finished
    planner_alone.write_text(f"{ENV_ID}:\n  n_timesteps: 0\n  policy: MlpPolicy\n  horizon: 2\n  n_samples: 4\n  callback:\n"
                             "    - sb3_mpq.callbacks.FixedStartTest: {seeds: 1}\n")  # fmt: skip
    mppi = ["train", "--algo", "mppi", "--env", ENV_ID, "-f", str(tmp_path / "mppi"), "--seed", "0", "--resume",
            "-conf", str(planner_alone)]  # fmt: skip
    zoo.main(mppi)
    tested = (tmp_path / "mppi" / "mppi" / RUN_FOLDER / "test.json").stat().st_mtime_ns
    zoo.main(mppi)
    assert (tmp_path / "mppi" / "mppi" / RUN_FOLDER / "test.json").stat().st_mtime_ns == tested
    assert not (tmp_path / "mppi" / "mppi" / "MPQ-PendulumSwingup-v0_2").exists()

    from sb3_mpq.zoo_plot import test_table

    rows = test_table(tmp_path / "resumed", ENV_ID, ["mpq"]).splitlines()[2:]  # an agent a command, its seeds pooled
    assert [row.split(" | ")[:2] for row in rows] == [["| mpq", "0"], ["| mpq horizon=5", "0"]]
    assert rows[0].split(" | ")[4] == f"{sum(test['episode_successes'])}/2"


def test_the_fixed_start_evaluation_runs_from_a_zoo_hyperparameters_file(tmp_path):
    from sb3_mpq import zoo

    config = tmp_path / "mpq.yml"
    config.write_text(
        f"{ENV_ID}:\n  n_timesteps: 200\n  policy: MlpPolicy\n  horizon: 4\n  n_samples: 8\n  learning_starts: 50\n"
        "  callback:\n    - sb3_mpq.callbacks.FixedStartEvalCallback:\n"
        f"        env_id: {ENV_ID}\n        seeds: 1\n        eval_freq: 100\n        log_path: {tmp_path / 'fixed'}\n"
    )
    zoo.main(["train", "--algo", "mpq", "--env", ENV_ID, "-f", str(tmp_path / "logs"), "--seed", "0", "-conf", str(config)])
    assert np.load(tmp_path / "fixed" / "evaluations.npz")["timesteps"].tolist() == [0, 100, 200]


@pytest.mark.parametrize(
    "spelling",
    [
        ["--conf-file=MY"],
        ["--conf", "MY"],  # argparse's abbreviation of --conf-file
        ["-conf=MY"],
        ["--algo=mpq", "--conf-file", "MY"],
        ["--algo=mpq"],  # no file given: this project's zoo_hyperparams/mpq.yml, not rl-zoo3's (it has no mpq.yml)
        ["--gym-packages=mpq_envs.pendulum"],
    ],
)
def test_every_spelling_rl_zoo3_accepts_means_what_it_means_there(tmp_path, spelling):
    """The zoo's own defaults (its yml, mpq_envs) apply only where rl-zoo3's parser left the flag unset; once only
    the exact tokens -conf, --conf-file, --gym-packages and --algo followed by a value were seen."""
    import yaml

    from sb3_mpq import zoo

    mine = tmp_path / "my.yml"
    settings = "n_timesteps: 30\n  policy: MlpPolicy\n  horizon: 3\n  n_samples: 4\n  learning_starts: 10"
    mine.write_text(f"{ENV_ID}:\n  {settings}\n")
    flags = [flag.replace("MY", str(mine)) for flag in spelling]
    if not any(flag.startswith("--algo") for flag in flags):
        flags += ["--algo", "mpq"]
    small = [] if any(str(mine) in flag for flag in flags) else ["-n", "30", "-params", "horizon:3", "n_samples:4"]
    zoo.main(["train", *flags, "--env", ENV_ID, "-f", str(tmp_path / "logs"), "--seed", "0", *small])
    run = tmp_path / "logs" / "mpq" / RUN_FOLDER / ENV_ID.replace("/", "-")
    args = yaml.load((run / "args.yml").read_text(), Loader=yaml.UnsafeLoader)
    args = dict(args)
    expected_conf = str(mine) if small == [] else str(zoo.HYPERPARAMS_FOLDER / "mpq.yml")
    assert args["conf_file"] == expected_conf
    expected_packages = ["mpq_envs.pendulum"] if "--gym-packages=mpq_envs.pendulum" in flags else ["mpq_envs"]
    assert args["gym_packages"] == expected_packages
    config = dict(yaml.load((run / "config.yml").read_text(), Loader=yaml.UnsafeLoader))
    assert config["horizon"] == 3
