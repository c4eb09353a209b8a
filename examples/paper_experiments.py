"""The paper's experiments at a scale of your choosing: Fig. 2 (training curves), Table 2 (MPQ-REAL vs MPQ-DR) and
Fig. 3 (the horizon ablation), on any of the MPQ tasks; and ``calibration``, the biased model refit to the real
data online (``MPQ(calibrate_model=True)``), beyond the paper.

Every agent plans on the task's biased model (Table 1) unless it says ``true``; every learning agent trains on the
real system (true parameters), except MPQ-DR, which learns from an env whose biased parameters are redrawn at every
step and is then tested on the real system. Training follows the paper's Algorithm 1: after every episode,
``--minibatches`` gradient steps on minibatches of ``--batch-size``. Agents are evaluated every ``--eval-every``
episodes on the same ``--eval-episodes`` seeded start states (seeds 1000, ...) and, at the end, on
``--test-episodes`` other ones (seeds 2000, ...): success rate (``info["is_success"]`` at the episode's end; tables
and plots leave it out for a task that reports none, PendulumSwingup) and mean episode cost.

    python examples/paper_experiments.py fig2 --env MPQ/BallInCupSparse-v0 --episodes 30 --seeds 0 1
    python examples/paper_experiments.py table2 --env MPQ/BallInCupSparse-v0 --horizons 4 1 --episodes 30
    python examples/paper_experiments.py fig3 --env MPQ/BallInCupSparse-v0 --horizons 1 2 4 8 --episodes 30

Agents of fig2: ``mpq`` (the paper's H for the task), ``mppi`` (same H), ``mppi_long`` (H = ``--long-horizon``),
``mppi_long_true`` (H = ``--long-horizon``, true dynamics), ``softq`` (H = 1, target network), ``sac`` (SB3, observing
the Q-features), and, only where ``--agents`` names them, ``mppi_true`` (the task's H, true dynamics) and ``zero``
(the zero action every step: the starts a task gives away); of table2: ``mpq`` and ``mpq_dr``; of fig3: ``mpq`` and
``mppi``; of calibration (at the task's H): ``mpq``, ``mpq_cal`` (MPQ calibrating its model after every episode,
``--calibration-kwargs``; its result file keeps every update's ranges and the test of MPPI at the same H on its final
calibrated model), ``mppi`` and ``mppi_true`` (MPPI on the biased and on the true model); its ``results.json`` also
scores each calibrating run's ranges after 10 episodes on ``--calibration-validation-episodes`` fresh real episodes
(:func:`validate_calibration`). ``--agents`` runs only some of them, e.g. two commands side by side that write into
one ``--out``; a last command without it gathers them, and ``--gather`` makes the table and plot of the runs finished
so far without training the others.

``--env-kwargs`` (a JSON dict) goes to the real system's env, for training and tests, e.g. FrankaDrawerOpen's
``start_noise``; the planner's model is the task's own (``--model-env-kwargs``), except for what names the env: a
stock env's ``env_id`` and ``uncertain`` parameters go to both, e.g. ``--env MPQ/GymMujoco-v0 --env-kwargs
'{"env_id": "InvertedPendulum-v5"}' --model-env-kwargs '{"dynamics": "true"}'``.

SAC trains with SB3's defaults (one gradient step per env step, minibatches of 256) unless ``--sac-kwargs`` (a JSON
dict of SAC arguments) says otherwise, e.g. MPQ's schedule for a comparison at equal gradient steps:
``'{"train_freq": [1, "episode"], "gradient_steps": 20, "batch_size": 64}'``.

The paper's Algorithm 1 returns "theta_N or the best theta on validation": each learning run is tested twice, with
its final model (``test_success``, the tables' numbers) and with the model of its best evaluation on the fixed
starts (highest success, then lowest cost; saved when it is reached): ``best_validation`` in its result file.

``--jobs N`` trains N runs at once, each in its own process pinned to its share of the cores this process may use
(Linux; its planner's rollout threads use those cores, torch one thread), e.g. the six runs of a three-seed Table 2
at one command on a six-core machine. Results are those of the runs made one after the other (seeded; the same
numbers, ``tests/test_paper_experiments.py``); progress bars give way to each run's evaluation lines.

Runs are resumable: each (agent, seed) is saved under ``--out`` when done and checkpointed every
``--checkpoint-every`` episodes and at its end (model, replay buffer, evaluations and best model:
``sb3_mpq.callbacks.ResumableCheckpoint``, SB3's ``CheckpointCallback`` made resumable); a rerun of the same command
skips finished runs and continues interrupted ones, and a rerun with more ``--episodes`` trains finished runs on from
their end (refusing those whose checkpoint is gone, e.g. result files copied in). Writes ``results.json`` and
``<experiment>.png`` to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from gymnasium.wrappers import FilterObservation, FlattenObservation  # noqa: E402
from stable_baselines3 import SAC  # noqa: E402

import mpq_envs  # noqa: E402, F401
from sb3_mpq import MPPI, MPQ, SoftQ  # noqa: E402
from sb3_mpq.calibration import ModelCalibration, Windows  # noqa: E402
from sb3_mpq.callbacks import TEST_SEED, FixedStartEvalCallback, ResumableCheckpoint  # noqa: E402
from sb3_mpq.callbacks import VALIDATION_SEED as EVAL_SEED  # noqa: E402
from sb3_mpq.defaults import task_settings  # noqa: E402
from sb3_mpq.evaluation import EpisodeRecords, evaluate_records  # noqa: E402

LEARNER_CLASSES = {"sac": SAC, "mpq": MPQ, "mpq_dr": MPQ, "mpq_cal": MPQ, "softq": SoftQ}


class ZeroAction:
    """The agent ``zero``: the zero action every step (clipped into the action space), what a start wins unaided."""

    def __init__(self, action_space: gym.spaces.Box):
        self.action = np.clip(np.zeros(action_space.shape, action_space.dtype), action_space.low, action_space.high)

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        return self.action.copy(), None


def features_only(env: gym.Env) -> gym.Env:
    """What SAC observes: the Q-features, not the simulator state."""
    return FlattenObservation(FilterObservation(env, ["observation"]))


class RunEvaluations(FixedStartEvalCallback):
    """One run's evaluations on the fixed validation starts, with its best model kept (the library's callback), and
    what its result file keeps besides: each training episode's ``info["is_success"]`` at its end (NaN where the env
    reports none; on a sparse task a handful of fixed starts can stay flat while the training episodes show the
    learning) and the training wall clock at each evaluation. The evaluation at episode k comes before the gradient
    steps that follow episode k; the final test, after the last ones."""

    def __init__(self, run: Run):
        every = run.args.eval_every * run.episode_steps
        super().__init__(run.eval_env, run.eval_seeds, every, best_model_save_path=run.checkpoint_dir / "best")
        self.run = run
        self.train_success: list[float] = []
        self.train_returns: list[tuple[int, float, int]] = []  # (real steps at its end, return, length) per episode
        self.eval_wall_s: list[float] = []  # training wall clock at each evaluation
        self.wall_offset, self.start = 0.0, time.perf_counter()

    def wall_s(self) -> float:
        return self.wall_offset + time.perf_counter() - self.start

    def evaluate(self) -> EpisodeRecords:
        records = super().evaluate()
        self.eval_wall_s.append(self.wall_s())
        episode = self.num_timesteps // self.run.episode_steps
        print(f"  {self.run.name}: episode {episode}: success {records.successes.mean():.2f}, "
              f"cost {records.costs.mean():.2f}", flush=True)  # fmt: skip
        return records

    def curve(self) -> list[tuple[int, float, float, float]]:
        """(episodes, success rate, mean cost, training wall-clock seconds) per evaluation."""
        return [
            (steps // self.run.episode_steps, float(records.successes.mean()), float(records.costs.mean()), wall_s)
            for (steps, records), wall_s in zip(self.history, self.eval_wall_s, strict=True)
        ]

    def state_dict(self) -> dict[str, Any]:
        return super().state_dict() | {"train_success": self.train_success, "train_returns": self.train_returns,
                                       "eval_wall_s": self.eval_wall_s, "wall_s": self.wall_s()}  # fmt: skip

    def load_state_dict(self, state: dict[str, Any]) -> None:
        super().load_state_dict(state)
        self.train_success, self.eval_wall_s, self.wall_offset = state["train_success"], state["eval_wall_s"], state["wall_s"]
        self.train_returns = [tuple(row) for row in state["train_returns"]]

    def _on_training_start(self) -> None:
        self.start = time.perf_counter()
        super()._on_training_start()

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
            if done:
                self.train_success.append(float(info.get("is_success", np.nan)))
                episode = info["episode"]  # SB3's Monitor, which every learner wraps its env in
                self.train_returns.append((int(self.num_timesteps), float(episode["r"]), int(episode["l"])))
        return super()._on_step()


# --env-kwargs that say which env the model is of, not how the real system differs from it: a stock env's id and its
# uncertain parameters (MPQ/GymMujoco-v0). The planner's model env takes them too.
MODEL_ENV_SHARES = ("env_id", "uncertain")


class Run:
    """One agent and seed: build, train (resuming a checkpoint), evaluate, save."""

    def __init__(self, args: argparse.Namespace, agent: str, horizon: int | None, seed: int):
        self.args, self.agent, self.horizon, self.seed = args, agent, horizon, seed
        self.name = self.name_of(agent, horizon, seed)
        self.true_env = gym.make(args.env, **args.env_kwargs)
        # BallInCupSparse truncates its own 4 s episodes, at any control step; the others have a registered limit.
        self.episode_steps = self.true_env.spec.max_episode_steps or self.true_env.unwrapped.episode_steps
        self.eval_seeds = range(EVAL_SEED, EVAL_SEED + args.eval_episodes)
        self.test_seeds = range(args.test_seed, args.test_seed + args.test_episodes)
        self.result_path = args.out / "runs" / f"{self.name}.json"
        self.checkpoint_dir = args.out / "checkpoints" / self.name
        self.eval_env = features_only(self.true_env) if agent == "sac" else self.true_env  # what the agent observes

    @staticmethod
    def name_of(agent: str, horizon: int | None, seed: int) -> str:
        return f"{agent}" + ("" if horizon is None else f"_h{horizon}") + f"_seed{seed}"

    def evaluate(self, agent: Any, seeds) -> EpisodeRecords:
        return evaluate_records(agent, self.eval_env, seeds)

    def planner_kwargs(self) -> dict[str, Any]:
        kwargs: dict[str, Any] = {} if self.horizon is None else {"horizon": self.horizon}
        shared = {key: value for key, value in self.args.env_kwargs.items() if key in MODEL_ENV_SHARES}
        if self.agent.endswith("_true") or self.args.model_env_kwargs or shared:
            dynamics = "true" if self.agent.endswith("_true") else "biased"
            kwargs["model_env_kwargs"] = {"dynamics": dynamics, **shared, **self.args.model_env_kwargs}
        if self.args.planner_kwargs:
            kwargs["planner_kwargs"] = self.args.planner_kwargs
        clash = sorted(set(kwargs) & set(self.args.algo_kwargs))
        if clash:
            raise SystemExit(f"--algo-kwargs {clash}: give these with their own flags (--horizons, --model-env-kwargs, "
                             "--planner-kwargs)")  # fmt: skip
        kwargs |= self.args.algo_kwargs
        if self.args.n_target_iters is not None and self.agent in ("mpq", "mpq_dr", "mpq_cal", "softq"):
            kwargs["n_target_iters"] = self.args.n_target_iters
        return kwargs

    def training_env(self) -> gym.Env:
        """The env a learner trains on: the real system, MPQ-DR's per-step randomized one, SAC's feature view."""
        if self.agent == "mpq_dr":
            return gym.make(self.args.env, **self.args.env_kwargs, dynamics="biased", resample="step")
        env = gym.make(self.args.env, **self.args.env_kwargs)
        return features_only(env) if self.agent == "sac" else env

    def build(self):
        args = self.args
        schedule = dict(
            # Algorithm 1 on every task, the pendulum's too, unless --train-freq asks for SB3's every-n-steps schedule
            train_freq=args.train_freq or (1, "episode"),
            gradient_steps=args.minibatches,
            batch_size=args.batch_size,
            learning_starts=self.episode_steps,
            seed=self.seed,
        )
        if self.agent == "sac":  # SB3's defaults (one gradient step per env step) unless --sac-kwargs says otherwise
            sac_kwargs = {"learning_starts": self.episode_steps} | args.sac_kwargs
            if isinstance(sac_kwargs.get("train_freq"), list):  # JSON has no tuples; SB3 takes (n, unit) as one only
                sac_kwargs["train_freq"] = tuple(sac_kwargs["train_freq"])
            return SAC("MlpPolicy", self.training_env(), seed=self.seed, **sac_kwargs)
        learner_kwargs = dict(policy_kwargs=args.policy_kwargs, **schedule, **self.planner_kwargs())
        if self.agent in ("mpq", "mpq_dr", "mpq_cal"):
            if self.agent == "mpq_cal":
                learner_kwargs |= {"calibrate_model": True, "calibration_kwargs": args.calibration_kwargs}
            # The model env is named: MPQ-DR's training env is not the real system it is tested on.
            return MPQ("MlpPolicy", self.training_env(), model_env=args.env, **learner_kwargs)
        if self.agent == "softq":
            return SoftQ("MlpPolicy", self.training_env(), **learner_kwargs)
        if self.agent == "zero":
            return ZeroAction(self.true_env.action_space)
        # The real system's env (its control step checked against the model's), the task's model env.
        return MPPI("MlpPolicy", self.true_env, model_env=args.env, seed=self.seed, **self.planner_kwargs())

    def checkpoints(self, protocol: RunEvaluations | None = None) -> ResumableCheckpoint:
        """Every ``--checkpoint-every`` episodes: the model, its replay buffer and ``protocol``'s evaluations."""
        every = self.args.checkpoint_every * self.episode_steps
        return ResumableCheckpoint(every, self.checkpoint_dir, "model", [protocol] if protocol else [])

    def test_best(self, protocol: RunEvaluations) -> dict[str, Any]:
        """The test of the model saved at the run's best evaluation (the paper's "best theta on validation")."""
        steps, eval_success, eval_cost = protocol.best
        model = LEARNER_CLASSES[self.agent].load(protocol.best_model_path, env=self.training_env())
        records = self.evaluate(model, self.test_seeds)
        episode = steps // self.episode_steps
        print(f"  {self.name}: best evaluation at episode {episode}: test success {records.successes.mean():.2f}", flush=True)
        return {
            "episode": episode,
            "eval_success": eval_success,
            "eval_cost": eval_cost,
            "test_success": float(records.successes.mean()),
            "test_cost": float(records.costs.mean()),
            **records.fields("test_"),
        }

    def test_calibrated(self, model: MPQ) -> dict[str, Any]:
        """The calibration's record: the prior, the real system's values, every update, and the test of MPPI at the
        run's H on the final calibrated model (beside ``mppi`` on the biased one and ``mppi_true``)."""
        mppi = MPPI("MlpPolicy", self.true_env, model_env=self.args.env, seed=self.seed, **self.planner_kwargs())
        mppi.planner.model.set_parameter_ranges(model.calibrated_ranges)
        records = self.evaluate(mppi, self.test_seeds)
        print(f"  {self.name}: MPPI on the calibrated model: test success {records.successes.mean():.2f}", flush=True)
        return {
            "prior": model.calibration.prior,
            "true": self.true_env.unwrapped.true_parameters(),
            "history": model.calibration.history,
            "mppi_test_success": float(records.successes.mean()),
            "mppi_test_cost": float(records.costs.mean()),
            **records.fields("mppi_test_"),
        }

    def learn(self) -> tuple[Any, RunEvaluations]:
        """Train to ``--episodes``, from the newest checkpoint if there is one."""
        protocol = RunEvaluations(self)
        checkpoints = self.checkpoints(protocol)
        model = checkpoints.resume(LEARNER_CLASSES[self.agent], self.training_env())
        if model is None:
            model = self.build()
        else:
            print(f"  {self.name}: resuming at {model.num_timesteps} steps", flush=True)
        total = self.args.episodes * self.episode_steps
        progress_bar = self.args.jobs == 1  # bars of runs side by side would overwrite each other
        model.learn(total - model.num_timesteps, callback=[protocol, checkpoints], reset_num_timesteps=False,
                    progress_bar=progress_bar)  # fmt: skip
        if protocol.history[-1][0] != model.num_timesteps:  # --episodes not a multiple of --eval-every
            protocol.evaluate()
            checkpoints.save()
        return model, protocol

    def run(self) -> dict[str, Any]:
        if self.result_path.is_file():
            result = json.loads(self.result_path.read_text())
            trained = len(result["train_success"])
            if self.agent not in LEARNER_CLASSES or trained >= self.args.episodes:
                return result
            if self.checkpoints().latest() is None:
                raise SystemExit(
                    f"{self.result_path} has {trained} training episodes and no checkpoint in {self.checkpoint_dir} "
                    f"to train on from: ask for --episodes {trained}, or delete it to train anew"
                )
        print(f"{self.name}", flush=True)
        result = {"agent": self.agent, "seed": self.seed, "dt": getattr(self.true_env.unwrapped, "dt", None)}
        if self.agent not in LEARNER_CLASSES:  # nothing learned: one evaluation
            start = time.perf_counter()
            model = self.build()
            records = self.evaluate(model, self.test_seeds)
            result |= {"curve": [], "train_success": [], "evaluations": []}
        else:
            model, protocol = self.learn()
            result["train_wall_s"] = protocol.wall_s()  # training and its evaluations, resumed parts summed
            start = time.perf_counter() - protocol.wall_s()
            records = self.evaluate(model, self.test_seeds)
            evaluations = [{"episode": steps // self.episode_steps, **saved.fields()} for steps, saved in protocol.history]
            result |= {"curve": protocol.curve(), "train_success": protocol.train_success,
                       "train_returns": protocol.train_returns, "evaluations": evaluations}  # fmt: skip
        wall_s = time.perf_counter() - start  # training, evaluations and the final model's test
        result |= {
            "horizon": self.horizon if self.horizon is not None else getattr(model, "horizon", None),
            "test_success": float(np.mean(records.successes)) if self.test_seeds else float("nan"),
            "test_cost": float(np.mean(records.costs)) if self.test_seeds else float("nan"),
            "test_episodes": len(records.successes),
            **records.fields("test_"),  # per start state, in the order of the test seeds
            "gradient_steps": getattr(model, "_n_updates", 0),
            "wall_s": wall_s,
        }
        if self.agent in LEARNER_CLASSES and self.test_seeds and self.args.best_test:
            result["best_validation"] = self.test_best(protocol)
        if self.agent == "mpq_cal":
            result["calibration"] = self.test_calibrated(model)
        self.result_path.parent.mkdir(parents=True, exist_ok=True)
        self.result_path.write_text(json.dumps(result))
        print(f"  {self.name}: test success {result['test_success']:.2f}, cost {result['test_cost']:.2f}", flush=True)
        return result


def catch_report(episodes: dict[str, list], dt: float, prefix: str = "", late_s: float = 0.5) -> dict[str, float] | None:
    """BallInCupSparse's swing-up metrics of one set of episodes (``EpisodeRecords.fields``), None for other tasks:
    the share of wins whose first catch comes after ``late_s`` seconds (a swing up, not a ball nudged in as it falls),
    the share of wins from starts with the ball below the cup's rim, and the success rate on those "swing" starts and
    on the others."""
    below = episodes.get(f"{prefix}start_ball_below_rim")
    if below is None or not below:
        return None
    won = np.array(episodes[f"{prefix}episode_successes"], dtype=bool)
    first = np.array(episodes[f"{prefix}first_success_steps"])
    below = np.array(below, dtype=bool)
    late = won & (first * dt > late_s)

    def share(mask: np.ndarray, of: np.ndarray) -> float:
        return float(mask[of].mean()) if of.any() else float("nan")

    return {
        "wins": int(won.sum()),
        "late_catch_wins": int(late.sum()),
        "late_catch_share_of_wins": share(late, won),
        "below_rim_share_of_wins": share(below, won),
        "success_below_rim": share(won, below),
        "success_above_rim": share(won, ~below),
        "n_below_rim": int(below.sum()),
    }


EXPERIMENT_AGENTS = {
    "fig2": ("mpq", "mppi", "mppi_long", "mppi_long_true", "softq", "sac", "mppi_true", "zero"),
    "table2": ("mpq", "mpq_dr"),
    "fig3": ("mpq", "mppi"),
    "calibration": ("mpq", "mpq_cal", "mppi", "mppi_true"),
}
OPTIONAL_AGENTS = {"fig2": ("mppi_true", "zero")}  # run only when --agents names them: the paper's Fig. 2 has six


def runs_of(args: argparse.Namespace) -> list[tuple[str, int | None]]:
    """(agent, horizon) pairs of the experiment, restricted to ``--agents`` when given."""
    optional = OPTIONAL_AGENTS.get(args.experiment, ())
    agents = args.agents or [agent for agent in EXPERIMENT_AGENTS[args.experiment] if agent not in optional]
    unknown = sorted(set(agents) - set(EXPERIMENT_AGENTS[args.experiment]))
    if unknown:
        raise SystemExit(f"{args.experiment} has no agent {unknown}; choose from {EXPERIMENT_AGENTS[args.experiment]}")
    if args.experiment in ("table2", "fig3", "calibration"):
        return [(agent, h) for h in args.horizons for agent in agents]
    long_horizon = {"mppi_long": args.long_horizon, "mppi_long_true": args.long_horizon}
    return [(agent, long_horizon.get(agent)) for agent in agents]


def usable_cores() -> list[int]:
    """The cores this process may run on (its affinity where the OS has one, e.g. after ``taskset``)."""
    return sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else list(range(os.cpu_count() or 1))


def _pin_worker(core_groups: multiprocessing.Queue) -> None:
    """A worker process takes a share of the cores: its model's rollout threads default to the cores it may use."""
    cores = core_groups.get()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, cores)
    torch.set_num_threads(1)  # the rollouts use the cores; a second torch thread slowed them


def _run_in_worker(args: argparse.Namespace, agent: str, horizon: int | None, seed: int) -> dict[str, Any]:
    return Run(args, agent, horizon, seed).run()


def run_all(args: argparse.Namespace) -> list[dict[str, Any]]:
    """Every (agent, horizon, seed) of the command: one after the other, or ``--jobs`` at once in worker processes.
    Results in the same order either way."""
    runs = [(agent, horizon, seed) for agent, horizon in runs_of(args) for seed in args.seeds]
    if args.gather:  # the finished runs only, e.g. while others of the same experiment still train
        finished = [run for run in runs if (args.out / "runs" / f"{Run.name_of(*run)}.json").is_file()]
        if not finished:
            raise SystemExit(f"--gather: no finished run of this command under {args.out / 'runs'}")
        return [json.loads((args.out / "runs" / f"{Run.name_of(*run)}.json").read_text()) for run in finished]
    if args.jobs == 1:
        return [Run(args, *run).run() for run in runs]
    cores = usable_cores()
    if args.jobs > len(cores):
        raise SystemExit(f"--jobs {args.jobs} needs as many cores, this process may use {len(cores)}: ask for at most that")
    n_workers = min(args.jobs, len(runs))
    context = multiprocessing.get_context("spawn")  # a fork of a process with torch and MuJoCo thread pools can hang
    core_groups = context.Queue()
    for group in np.array_split(np.array(cores), n_workers):
        core_groups.put([int(core) for core in group])
    with ProcessPoolExecutor(n_workers, mp_context=context, initializer=_pin_worker, initargs=(core_groups,)) as pool:
        futures = [pool.submit(_run_in_worker, args, *run) for run in runs]
        errors = [future.exception() for future in futures]  # waits for all: one failure stops no other
    failed = [f"{Run.name_of(*run)}: {error!r}" for run, error in zip(runs, errors, strict=True) if error]
    if failed:
        raise SystemExit(
            f"{len(failed)} of {len(runs)} runs failed (the others are saved; rerun the same command to resume):\n"
            + "\n".join(failed)
        )
    return [future.result() for future in futures]


def env_reports_success(env_id: str, env_kwargs: dict[str, Any]) -> bool:
    """Whether the env says ``info["is_success"]`` (at its reset or first step): PendulumSwingup, like the paper,
    has no success criterion, and its tables and plots show costs only instead of a success rate of zero."""
    env = gym.make(env_id, **env_kwargs)
    _, info = env.reset(seed=0)
    if "is_success" not in info:
        _, _, _, _, info = env.step((env.action_space.low + env.action_space.high) / 2)
    env.close()
    return "is_success" in info


def summarize(results: list[dict], args: argparse.Namespace, reports_success: bool = True) -> dict[str, dict[str, Any]]:
    """Per agent and horizon: the seeds' test success and cost, and the test episodes won over all seeds with the
    standard error of that pooled rate (the binomial sqrt(p (1 - p) / n)), which says what a difference can resolve.
    Where the env reports no success (``reports_success`` False) the printed table has the costs only."""
    summary: dict[str, dict[str, Any]] = {}
    for result in results:
        label = f"{result['agent']} H={result['horizon']}"
        entry = summary.setdefault(label, {"success": [], "cost": [], "wall_s": [], "won": 0, "test_episodes": 0})
        entry["success"].append(result["test_success"])
        entry["cost"].append(result["test_cost"])
        entry["wall_s"].append(result["wall_s"])
        pooled_episodes = entry.setdefault("test_episodes_pooled", {})
        for key, values in result.items():
            if key.startswith("test_") and isinstance(values, list):
                pooled_episodes.setdefault(key, []).extend(values)
        entry["dt"] = result.get("dt")
        n_test = result.get("test_episodes", args.test_episodes)  # results of older versions: the command's
        entry["won"] += round(result["test_success"] * n_test)
        entry["test_episodes"] += n_test
        if "calibration" in result:  # mpq_cal: MPPI on its calibrated model, tested too
            calibrated = entry.setdefault("calibrated_mppi", {"won": 0, "test_episodes": 0, "cost": []})
            calibrated["won"] += round(result["calibration"]["mppi_test_success"] * n_test)
            calibrated["test_episodes"] += n_test
            calibrated["cost"].append(result["calibration"]["mppi_test_cost"])
        if "best_validation" in result:  # learners of this version: their best evaluation's model, tested too
            best = entry.setdefault("best_validation", {"won": 0, "test_episodes": 0, "cost": [], "episode": []})
            best["won"] += round(result["best_validation"]["test_success"] * n_test)
            best["test_episodes"] += n_test
            best["cost"].append(result["best_validation"]["test_cost"])
            best["episode"].append(result["best_validation"]["episode"])
    print(f"\n{args.env}, {args.episodes} training episodes, {args.test_episodes} test episodes, seeds {args.seeds}:")
    if reports_success:
        print(f"  {'agent':<24} {'success (mean, min-max)':<26} {'won (pooled, s.e.)':<24} {'cost':<10} wall-clock s")
    else:
        print("  (the env reports no info['is_success']: costs only)")
        print(f"  {'agent':<24} {'cost (mean, min-max)':<26} wall-clock s")
    for label, entry in summary.items():
        success, cost = np.array(entry["success"]), np.array(entry["cost"])
        for pooled_entry in (entry, entry.get("calibrated_mppi")):
            if pooled_entry is not None:
                rate = pooled_entry["won"] / pooled_entry["test_episodes"]
                pooled_entry["pooled_success_se"] = float(np.sqrt(rate * (1 - rate) / pooled_entry["test_episodes"]))
        pooled = entry["won"] / entry["test_episodes"]
        won = f"{entry['won']}/{entry['test_episodes']} ({pooled:.2f}, {entry['pooled_success_se']:.2f})"
        if reports_success:
            print(
                f"  {label:<24} {success.mean():.2f} ({success.min():.2f}-{success.max():.2f}){'':<11} {won:<24} "
                f"{cost.mean():<10.2f} {np.mean(entry['wall_s']):.0f}"
            )
        else:
            costs = f"{cost.mean():.2f} ({cost.min():.2f}-{cost.max():.2f})"
            print(f"  {label:<24} {costs:<26} {np.mean(entry['wall_s']):.0f}")
        catches = catch_report(entry.pop("test_episodes_pooled"), entry["dt"] or 0.0, "test_")
        if catches is not None:
            entry["catches"] = catches
            print(
                f"  {'':<4}swing-up catches (first catch after 0.5 s): {catches['late_catch_wins']} of {catches['wins']} "
                "wins; "
                f"success from below the rim {catches['success_below_rim']:.2f} ({catches['n_below_rim']} starts), "
                f"from above {catches['success_above_rim']:.2f}"
            )
        if "best_validation" in entry:
            best = entry["best_validation"]
            won = f"won {best['won']}/{best['test_episodes']} ({best['won'] / best['test_episodes']:.2f}), "
            print(
                f"  {'':<4}its best evaluations' models (episodes {best['episode']}): "
                f"{won if reports_success else ''}cost {np.mean(best['cost']):.2f}"
            )
        if "calibrated_mppi" in entry:
            calibrated = entry["calibrated_mppi"]
            won = f"won {calibrated['won']}/{calibrated['test_episodes']}, " if reports_success else ""
            cost = np.mean(calibrated["cost"])
            print(f"  {'':<4}MPPI at H={label.split('H=')[1]} on its calibrated models: {won}cost {cost:.2f}")
    return summary


class StateRecorder(gym.Wrapper):
    """Keeps each episode's states (the observations' ``"state"``) and actions: real data to validate a calibration on."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.episodes: list[tuple[list, list]] = []

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.episodes.append(([obs["state"]], []))
        return obs, info

    def step(self, action):
        obs, *rest = self.env.step(action)
        states, actions = self.episodes[-1]
        states.append(obs["state"])
        actions.append(np.asarray(action))
        return obs, *rest


def validate_calibration(results: list[dict], args: argparse.Namespace, after: int = 10) -> dict[str, Any] | None:
    """Each calibrating run's ranges after ``after`` episodes, scored on ``--calibration-validation-episodes`` fresh
    real episodes (the evaluation starts, with MPPI at the run's H on the biased model acting, the same data for
    every run): the median k-step prediction error of 128 draws from them (the same uniform draws, mapped into each
    run's ranges) on 256 windows, as a share of the prior's; the true parameters' share too (above 0 where the
    model's physics is not the real system's, e.g. fewer substeps). Pooled over episodes, unlike the logged error
    on the newest episode alone (32 windows), which swings several-fold from one episode to the next."""
    calibrated = sorted((r for r in results if "calibration" in r), key=lambda r: r["seed"])
    n_episodes = args.calibration_validation_episodes
    if not calibrated or n_episodes == 0:
        return None
    behaviour = Run(args, "mppi", calibrated[0]["horizon"], seed=0)
    recorder = StateRecorder(behaviour.true_env)
    mppi = behaviour.build()
    evaluate_records(mppi, recorder, range(EVAL_SEED, EVAL_SEED + n_episodes))
    episodes = [(np.array(states), np.array(actions)) for states, actions in recorder.episodes]

    def scorer() -> ModelCalibration:
        # a fresh generator for every distribution scored: the same draws for each, so that a run's share depends
        # neither on the runs gathered beside it nor on their order
        return ModelCalibration(**(args.calibration_kwargs | {"population": 128, "seed": 0}))

    k_steps = scorer().k_steps
    windows = Windows.of_episodes(episodes, k_steps, 256, np.random.default_rng(0))
    model = mppi.planner.model

    def error_of(ranges: dict[str, tuple[float, float]]) -> float:
        return scorer().prediction_error(model, ranges, windows)

    prior, true = calibrated[0]["calibration"]["prior"], calibrated[0]["calibration"]["true"]
    prior_error = error_of(prior)
    shares = {}
    for result in calibrated:
        fitted = result["calibration"]["history"][min(after, len(result["calibration"]["history"])) - 1]
        ranges = {name: (fitted[f"{name}_mean"] - np.sqrt(3) * fitted[f"{name}_std"],
                         fitted[f"{name}_mean"] + np.sqrt(3) * fitted[f"{name}_std"]) for name in prior}  # fmt: skip
        shares[Run.name_of(result["agent"], result["horizon"], result["seed"])] = error_of(ranges) / prior_error
    true_share = error_of({name: (value, value) for name, value in true.items()})
    validation = {"after_episode": after, "episodes": n_episodes, "windows": len(windows.states),
                  "k_steps": k_steps, "prior_error": prior_error, "true_share": true_share / prior_error,
                  "shares": shares}  # fmt: skip
    print(f"  k-step error on {n_episodes} fresh real episodes after {after} episodes, a share of the "
          f"prior's: {', '.join(f'{share:.2g}' for share in shares.values())} (the true parameters: "
          f"{validation['true_share']:.2g})")  # fmt: skip
    return validation


def plot_calibration(results: list[dict], path: Path) -> Path | None:
    """The calibrated ranges over the training episodes, a panel per parameter: each seed's mean and range as a
    fraction of its prior's (0: the prior's low end, 1: its high end; episode 0 is the prior), with the real system's
    value dashed; and a last panel of each refit's prediction error on the episode just ended (before the refit),
    against the prior's on the same windows."""
    calibrated = [r for r in results if "calibration" in r]
    if not calibrated:
        return None
    names = list(calibrated[0]["calibration"]["prior"])
    fig, axes = plt.subplots(1, len(names) + 1, figsize=(3.2 * (len(names) + 1), 3), squeeze=False)
    for ax, name in zip(axes[0], names, strict=False):
        for index, result in enumerate(calibrated):
            low, high = result["calibration"]["prior"][name]
            history = result["calibration"]["history"]
            episodes = np.arange(len(history) + 1)
            mean = (np.array([(low + high) / 2] + [h[f"{name}_mean"] for h in history]) - low) / (high - low)
            half = np.sqrt(3) * np.array([(high - low) / np.sqrt(12)] + [h[f"{name}_std"] for h in history]) / (high - low)
            ax.plot(episodes, mean, color=f"C{index}", label=f"seed {result['seed']}")
            ax.fill_between(episodes, mean - half, mean + half, color=f"C{index}", alpha=0.2)
            ax.axhline((result["calibration"]["true"][name] - low) / (high - low), color="k", ls="--", lw=1)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("real episodes")
        ax.set_ylim(-0.05, 1.05)
    axes[0][0].set_ylabel("within the prior range (dashed: true)")
    axes[0][0].legend(fontsize=7)
    ax = axes[0][-1]
    for index, result in enumerate(calibrated):
        history = [h for h in result["calibration"]["history"] if "heldout_error" in h]  # some archived files lack it
        episodes = np.arange(1, len(history) + 1)
        ax.plot(episodes, [h["heldout_error"] for h in history], color=f"C{index}")
        ax.plot(episodes, [h["prior_heldout_error"] for h in history], color=f"C{index}", ls=":")
    ax.set_yscale("log")
    ax.set_title("k-step error on the newest episode", fontsize=9)
    ax.set_xlabel("real episodes (dotted: the prior)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def plot_training_success(ax, results: list[dict], agent: str, horizon: str, window: int, label: str, color: str) -> None:
    """The success rate of the last ``window`` training episodes (mean over seeds), dotted, where the env reports it."""
    runs = [
        np.array(r.get("train_success", []), dtype=float)
        for r in results
        if r["agent"] == agent and str(r["horizon"]) == horizon
    ]
    runs = [successes for successes in runs if len(successes) >= window and not np.isnan(successes).any()]
    if not runs:
        return
    n = min(len(successes) for successes in runs)
    trailing = [np.convolve(successes[:n], np.ones(window) / window, mode="valid") for successes in runs]  # (n - window + 1,)
    episodes = np.arange(window, n + 1)
    ax.plot(episodes, np.mean(trailing, axis=0), ls=":", color=color, label=f"{label}, last {window} training episodes")


def plot_curves(
    panels: dict[int, Any],
    results: list[dict],
    summary: dict,
    eval_every: int,
    color_by_horizon: bool = False,
    training_success: bool = True,
) -> None:
    """Evaluation success (panel 1) and cost (panel 2) against training episodes: one color per summary label (per H
    with ``color_by_horizon``), the mean over seeds with their min-max, and with ``training_success`` the training
    episodes' success dotted; a dashed line at its test result for an agent that does not train."""
    measured = {1: "success", 2: "cost"}
    horizons = list(dict.fromkeys(label.split(" H=")[1] for label in summary))  # in their first label's order
    for index, label in enumerate(summary):
        agent, horizon = label.split(" H=")
        color = f"C{horizons.index(horizon) if color_by_horizon else index}"  # the same in every panel
        curves = [np.array(r["curve"]) for r in results if r["agent"] == agent and str(r["horizon"]) == horizon]
        curves = [c for c in curves if len(c)]
        if curves:
            n = min(len(c) for c in curves)
            stacked = np.stack([c[:n] for c in curves])  # (seeds, points, 4)
            for column, ax in panels.items():
                mean = stacked[:, :, column].mean(0)
                ax.plot(stacked[0, :, 0], mean, marker="o", label=label, color=color)
                low, high = stacked[:, :, column].min(0), stacked[:, :, column].max(0)
                ax.fill_between(stacked[0, :, 0], low, high, alpha=0.2, color=color)
            if 1 in panels and training_success:
                plot_training_success(panels[1], results, agent, horizon, eval_every, label, color)
        else:  # MPPI: no training, its test result as a line
            for column, ax in panels.items():
                ax.axhline(np.mean(summary[label][measured[column]]), ls="--", label=label, color=color)
    for ax in panels.values():
        ax.set_xlabel("training episodes")
    next(iter(panels.values())).legend(fontsize=7)


def plot(results: list[dict], summary: dict, args: argparse.Namespace, reports_success: bool = True) -> Path:
    """Fig. 3: the paper's evaluation curves, one per H, beside test success (test cost where the env reports no
    success) against H; otherwise evaluation success and cost against training episodes (the cost panel alone where
    the env reports no success)."""
    path = args.out / f"{args.experiment}.png"
    column = 1 if reports_success else 2
    measure = "success rate" if reports_success else "mean episode cost"
    if args.experiment == "fig3":
        fig, (ax_curves, ax) = plt.subplots(1, 2, figsize=(11, 4))
        # Four H and two agents: the training dots would double an already full panel
        plot_curves({column: ax_curves}, results, summary, args.eval_every, color_by_horizon=True, training_success=False)
        ax_curves.set_ylabel(f"{measure}, {args.eval_episodes} fixed starts (dashed: test)")
        horizons = sorted({r["horizon"] for r in results})  # those run: --gather may find some of --horizons only
        test_measure = "test_success" if reports_success else "test_cost"
        # Black and grey, apart from the curves' colors (one per H)
        styles = [{"color": "k"}, {"color": "0.55", "ls": "--"}, {"color": "0.3", "ls": ":"}]
        for index, agent in enumerate(dict.fromkeys(r["agent"] for r in results)):  # the agents run, in their order
            per_horizon: dict[int, list[float]] = {}
            for r in results:
                if r["agent"] == agent:
                    per_horizon.setdefault(r["horizon"], []).append(r[test_measure])
            per_horizon = dict(sorted(per_horizon.items()))
            means = np.array([np.mean(values) for values in per_horizon.values()])
            spread = np.array([means - [min(v) for v in per_horizon.values()], [max(v) for v in per_horizon.values()] - means])
            ax.errorbar(
                list(per_horizon),
                means,
                yerr=spread,
                marker="o",
                capsize=3,
                label=agent.upper(),
                **styles[index % len(styles)],
            )
        ax.set_xscale("log", base=2)
        ax.set_xticks(horizons, [str(h) for h in horizons])
        ax.set_xlabel("horizon H")
        ax.set_ylabel(f"test {'success' if reports_success else 'mean episode cost'}, {args.test_episodes} episodes")
        ax.legend()
    else:
        # Panels by the curve column they show: 1 success (where the env reports it), 2 cost.
        if reports_success:
            fig, (ax_success, ax_cost) = plt.subplots(1, 2, figsize=(11, 4))
            panels = {1: ax_success, 2: ax_cost}
            ax_success.set_ylabel(f"success rate, {args.eval_episodes} fixed starts (dotted: training episodes)")
        else:
            fig, ax_cost = plt.subplots(figsize=(6.5, 4))
            panels = {2: ax_cost}
        plot_curves(panels, results, summary, args.eval_every)
        ax_cost.set_ylabel(f"mean episode cost, {args.eval_episodes} fixed starts (dashed: test)")
    env = args.env + (f" {args.env_kwargs}" if args.env_kwargs else "")
    fig.suptitle(f"{args.experiment}: {env}, biased model, seeds {args.seeds} (mean, min-max)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def main(argv: list[str] | None = None) -> None:
    """The command line (``argv``: its arguments, default ``sys.argv[1:]``)."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment", choices=list(EXPERIMENT_AGENTS))
    parser.add_argument("--env", default="MPQ/BallInCupSparse-v0")
    parser.add_argument("--env-kwargs", type=json.loads, default={}, help="JSON dict for the real system's env (training "
                        "and tests; the planner's model is the task's), e.g. '{\"start_noise\": 1.0}'")  # fmt: skip
    parser.add_argument("--model-env-kwargs", type=json.loads, default={}, help="JSON dict added to the planner's "
                        "model env kwargs (dynamics biased; true for *_true), e.g. '{\"redraw_fraction\": 0.1}'")  # fmt: skip
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--episodes", type=int, default=30, help="training episodes")
    parser.add_argument("--agents", nargs="+", default=None, help="some of the experiment's agents (default: all)")
    parser.add_argument("--horizons", type=int, nargs="+", default=None, help="table2 / fig3 (default: the paper's H, 1)")
    parser.add_argument("--long-horizon", type=int, default=64)
    parser.add_argument("--minibatches", type=int, default=20,
                        help="gradient steps after every episode (M)")  # fmt: skip
    parser.add_argument("--batch-size", type=int, default=64, help="minibatch size (K)")
    parser.add_argument("--train-freq", type=int, default=None, help="MPQ's and SoftQ's --minibatches every this "
                        "many env steps, not after every episode (SB3: --train-freq 1 --minibatches 1)")  # fmt: skip
    parser.add_argument("--n-target-iters", type=int, default=None, help="default: the paper's for the task")
    parser.add_argument("--eval-every", type=int, default=5)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--test-episodes", type=int, default=20)
    parser.add_argument("--test-seed", type=int, default=TEST_SEED, help="first test start's seed; a study choosing "
                        f"settings tests on the evaluation starts ({EVAL_SEED}), never the test starts")  # fmt: skip
    parser.add_argument("--checkpoint-every", type=int, default=5)
    parser.add_argument("--best-test", action=argparse.BooleanOptionalAction, default=True, help="also test each "
                        "learning run's model of its best evaluation (--no-best-test: the final model only)")  # fmt: skip
    parser.add_argument("--planner-kwargs", type=json.loads, default={}, help="JSON dict of the planners' options (every "
                        "agent but SAC), the authors' MPPI details, e.g. '{\"noise_filter\": [0.25, 0.8, 0]}'")  # fmt: skip
    parser.add_argument("--algo-kwargs", type=json.loads, default={}, help="JSON dict for the MPQ, MPPI and SoftQ "
                        "constructors (not SAC): settings a task would declare, e.g. '{\"noise_cov\": 0.25}'")  # fmt: skip
    parser.add_argument("--policy-kwargs", type=json.loads, default=None, help="JSON dict for MPQ's and SoftQ's policy")
    parser.add_argument("--sac-kwargs", type=json.loads, default={}, help="JSON dict for SAC, e.g. MPQ's schedule: "
                        "'{\"train_freq\": [1, \"episode\"], \"gradient_steps\": 20, \"batch_size\": 64}'")  # fmt: skip
    parser.add_argument("--calibration-kwargs", type=json.loads, default={}, help="JSON dict for mpq_cal's "
                        "ModelCalibration, e.g. '{\"population\": 32, \"k_steps\": 10}'")  # fmt: skip
    parser.add_argument("--calibration-validation-episodes", type=int, default=5, help="calibration: fresh real "
                        "episodes to score the calibrated ranges on (0: none)")  # fmt: skip
    parser.add_argument("--out", type=Path, default=None, help="default: runs/<experiment>_<task>")
    parser.add_argument("--jobs", type=int, default=1, help="runs at once, each in a process on its share of the cores")
    parser.add_argument("--gather", action="store_true", help="train nothing: the table and plot of the runs finished")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs must be >= 1, got {args.jobs}")
    if args.calibration_validation_episodes < 0:
        parser.error(f"--calibration-validation-episodes must be >= 0, got {args.calibration_validation_episodes}")
    paper_horizon = task_settings(args.env)["horizon"]
    args.horizons = args.horizons or ([paper_horizon] if args.experiment == "calibration" else [paper_horizon, 1])
    args.out = args.out or Path("runs") / f"{args.experiment}_{args.env.split('/')[-1].split('-')[0]}"
    args.out.mkdir(parents=True, exist_ok=True)

    results = run_all(args)
    reports_success = env_reports_success(args.env, args.env_kwargs)
    summary = summarize(results, args, reports_success)
    path = plot(results, summary, args, reports_success)
    plot_calibration(results, args.out / "calibration_params.png")
    validation = validate_calibration(results, args)
    machine = f"{platform.machine()}, {platform.python_version()}"
    (args.out / "results.json").write_text(json.dumps({"args": vars(args) | {"out": str(args.out)}, "machine": machine,
                                                        "reports_success": reports_success, "summary": summary,
                                                        "calibration_validation": validation, "runs": results},
                                                       indent=2))  # fmt: skip
    print(f"Wrote {args.out / 'results.json'} and {path}")


if __name__ == "__main__":
    main()
