"""PendulumSwingup: MPQ on a biased model against MPPI at the same and at a long horizon (and SAC, and settings).

Trains MPQ (H = 8, the paper's Table 3 settings) on the real pendulum (m = l = 1) while planning on a biased model
(m, l ~ U[0.9, 1.5] per rollout), one run per ``--seeds`` seed and ``--config`` (JSON dicts of MPQ keyword
arguments, a settings sweep; ``"lin_1e-3"`` as a learning rate decays linearly to 0, as in rl-zoo3's configs), then
tests on the same ``--eval-episodes`` seeded start states (seeds 1000, ... or from ``--test-seed``):

- MPQ, H = 8, biased model, the learned Q as terminal cost (its final model; with ``--eval-freq`` also the model of
  its best validation, on other starts: seeds 3000, ..., as the paper's Algorithm 1 returns "the best theta on
  validation");
- MPPI, H = 8, biased model (no terminal value), and MPPI, H = ``--long-horizon``, true dynamics (the paper's dashed
  upper line), each with the planner seeded as MPQ's run;
- SAC (SB3's defaults, observing the Q-features [cos, sin, theta_dot] only) for ``--sac-timesteps`` steps, if any.

Prints, per agent, the episode cost (mean, std, median; lower is better) and the discounted cost at the planners'
gamma (the objective they optimize), MPQ's cost over the long-horizon reference's, and, start by start, MPQ's
episodes that cost more than 50 above the reference's on the same start (an extra swing costs about 125). Writes
``results.json`` and ``learning_curve.png`` (training episode costs per run, the baselines' test means) to ``--out``.

    python examples/pendulum_demo.py --timesteps 4000 --seeds 0 1 2 --out runs/demo   # make demo
    python examples/pendulum_demo.py --seeds 0 1 --config '{}' '{"n_samples": 48}' --eval-freq 400 --out runs/sweep
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from gymnasium.wrappers import FilterObservation, FlattenObservation  # noqa: E402
from stable_baselines3 import SAC  # noqa: E402
from stable_baselines3.common.monitor import Monitor  # noqa: E402
from stable_baselines3.common.utils import LinearSchedule  # noqa: E402

import mpq_envs  # noqa: E402, F401  (registers MPQ/PendulumSwingup-v0)
from sb3_mpq import MPPI, MPQ  # noqa: E402
from sb3_mpq.callbacks import FixedStartEvalCallback  # noqa: E402
from sb3_mpq.evaluation import discounted_costs, evaluate_records  # noqa: E402

ENV_ID = "MPQ/PendulumSwingup-v0"
VALIDATION_SEED = 3000
GAMMA = 0.9  # the planners' discount (the paper's Table 3), for the discounted episode costs
EXTRA_SWING = 50.0  # an episode this much above the reference's on the same start took at least one more swing


def features_only(env: gym.Env) -> gym.Env:
    """What SAC observes: the Q-features, not the simulator state."""
    return FlattenObservation(FilterObservation(env, ["observation"]))


def mpq_kwargs(config: str) -> dict:
    kwargs = json.loads(config)
    if str(kwargs.get("learning_rate", "")).startswith("lin_"):
        kwargs["learning_rate"] = LinearSchedule(float(kwargs["learning_rate"][4:]), 0.0, 1.0)
    return kwargs


def gap_from_parting_step(mpq_costs: np.ndarray, reference_costs: np.ndarray, gamma: float) -> float:
    """Relative excess of MPQ's discounted cost over the reference's, both counted from the first step where their
    summed costs differ by more than 1 (where the trajectories part), for one episode's per-step costs (T,). Costs
    part a little after the actions do, so a late-found parting step can overstate the excess."""
    parting = int(np.argmax(np.abs(np.cumsum(mpq_costs) - np.cumsum(reference_costs)) > 1.0))
    weights = gamma ** np.arange(len(mpq_costs) - parting)
    return float(mpq_costs[parting:] @ weights / (reference_costs[parting:] @ weights) - 1.0)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=4000, help="MPQ training steps (200 per episode)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="training seeds of MPQ")
    parser.add_argument("--config", nargs="+", default=["{}"], help="JSON dicts of MPQ keyword arguments")
    parser.add_argument("--eval-episodes", type=int, default=10, help="test starts: seeds --test-seed, ...")
    parser.add_argument("--test-seed", type=int, default=1000, help="the first test start's seed")
    parser.add_argument("--eval-freq", type=int, default=0, help="steps between validations (0: none)")
    parser.add_argument("--validation-episodes", type=int, default=10, help="validation starts: seeds 3000, ...")
    parser.add_argument("--horizon", type=int, default=8)
    parser.add_argument("--long-horizon", type=int, default=32)
    parser.add_argument("--sac-timesteps", type=int, default=0, help="0: no SAC")
    parser.add_argument("--out", type=Path, default=Path("runs/demo"))
    args = parser.parse_args(argv)
    test_seeds = range(args.test_seed, args.test_seed + args.eval_episodes)
    validation_seeds = range(VALIDATION_SEED, VALIDATION_SEED + args.validation_episodes)
    if args.eval_freq and set(test_seeds) & set(validation_seeds):
        parser.error(
            f"the test starts (seeds {test_seeds.start}-{test_seeds.stop - 1}) must not include validation starts "
            f"(seeds {validation_seeds.start}-{validation_seeds.stop - 1}): choose another --test-seed"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    test_env = gym.make(ENV_ID)
    mpq_label = f"MPQ H={args.horizon} (biased model)"
    baselines = {
        f"MPPI H={args.horizon} (biased model)": dict(horizon=args.horizon),
        f"MPPI H={args.long_horizon} (true dynamics)": dict(horizon=args.long_horizon, model_env_kwargs={"dynamics": "true"}),
    }
    reference = f"MPPI H={args.long_horizon} (true dynamics)"

    traces: dict[str, list[np.ndarray]] = {}  # per agent, one (episodes, T) array of per-step costs per seed
    curves: dict[str, np.ndarray] = {}  # training episode costs per run
    wall: dict[str, float] = {}
    best_steps: dict[str, int] = {}
    for config in args.config:
        label = mpq_label if config == "{}" else f"{mpq_label} {config}"
        for seed in args.seeds:
            env = Monitor(gym.make(ENV_ID))
            model = MPQ("MlpPolicy", env, horizon=args.horizon, seed=seed, **mpq_kwargs(config))
            validation = None
            if args.eval_freq:
                validation = FixedStartEvalCallback(
                    gym.make(ENV_ID), validation_seeds,
                    args.eval_freq, best_model_save_path=args.out / f"best_{len(curves)}",
                )  # fmt: skip
            start = time.perf_counter()
            model.learn(args.timesteps, callback=validation, progress_bar=True)
            wall[f"MPQ train seed {seed}" + ("" if config == "{}" else f" {config}")] = time.perf_counter() - start
            curves[f"{label}, seed {seed}"] = -np.array(env.get_episode_rewards())
            traces.setdefault(label, []).append(evaluate_records(model, test_env, test_seeds, progress=True).traces)
            if validation is not None:
                best = MPQ.load(validation.best_model_path)
                best_steps[f"{label}, seed {seed}"] = validation.best[0]
                traces.setdefault(f"{label}, its best validation", []).append(
                    evaluate_records(best, test_env, test_seeds).traces
                )
    for name, kwargs in baselines.items():
        start = time.perf_counter()
        for seed in args.seeds:
            agent = MPPI("MlpPolicy", ENV_ID, seed=seed, **kwargs)
            traces.setdefault(name, []).append(evaluate_records(agent, test_env, test_seeds, progress=True).traces)
        wall[f"{name} eval"] = time.perf_counter() - start
    sac_curves = []
    for seed in args.seeds if args.sac_timesteps else []:
        evaluation = FixedStartEvalCallback(features_only(gym.make(ENV_ID)), test_seeds, max(args.sac_timesteps // 10, 1))
        start = time.perf_counter()
        SAC("MlpPolicy", features_only(gym.make(ENV_ID)), seed=seed).learn(args.sac_timesteps, callback=evaluation)
        wall[f"SAC train seed {seed}"] = time.perf_counter() - start
        sac_curves.append([(steps, float(records.costs.mean())) for steps, records in evaluation.history])
        traces.setdefault("SAC", []).append(evaluation.history[-1][1].traces)

    costs = {name: np.concatenate([t.sum(1) for t in per_seed]) for name, per_seed in traces.items()}
    discounted = {name: np.concatenate([discounted_costs(t, GAMMA) for t in per_seed]) for name, per_seed in traces.items()}
    first = mpq_label if args.config[0] == "{}" else f"{mpq_label} {args.config[0]}"  # the first config's MPQ
    pairs = list(zip(traces[first], traces[reference], strict=True))  # seed by seed, start by start
    excess = np.concatenate([m.sum(1) - r.sum(1) for m, r in pairs])
    parting_gaps = [
        gap_from_parting_step(m[episode], r[episode], GAMMA)
        for m, r in pairs
        for episode in np.flatnonzero(m.sum(1) - r.sum(1) > EXTRA_SWING)
    ]
    print(f"\nEpisode cost on the real pendulum from {args.eval_episodes} seeded start states (lower is better), over")
    print(f"seeds {args.seeds} ({len(args.seeds) * args.eval_episodes} episodes); discounted at gamma = {GAMMA}:")
    print(f"{'agent':<52} {'mean':>9} {'std':>8} {'median':>9} {'discounted':>11}")
    for name in costs:
        c = costs[name]
        print(f"{name:<52} {c.mean():9.1f} {c.std():8.1f} {np.median(c):9.1f} {discounted[name].mean():11.2f}")
    ratio = costs[first].mean() / costs[reference].mean()
    print(f"{first} / {reference}: {ratio:.3f} (discounted {discounted[first].mean() / discounted[reference].mean():.3f})")
    print(f"MPQ episodes more than {EXTRA_SWING:.0f} above it on the same start: {int((excess > EXTRA_SWING).sum())}")
    if best_steps:
        print(f"best validations at steps {best_steps}")
    summary = {
        "mpq_over_reference": float(ratio),
        "mpq_episodes_above_reference_by_50": int((excess > EXTRA_SWING).sum()),
        "extra_swing_discounted_gap_from_parting_step": parting_gaps,
        "discounted_mean": {name: float(d.mean()) for name, d in discounted.items()},
        "best_validation_steps": best_steps,
    }
    results = {"args": vars(args) | {"out": str(args.out)}, "episode_costs": {k: v.tolist() for k, v in costs.items()},
               "wall_s": wall, "summary": summary, "sac_curves": sac_curves}  # fmt: skip
    (args.out / "results.json").write_text(json.dumps(results, indent=2))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, curve in curves.items():
        ax.plot(np.arange(1, len(curve) + 1), curve, marker="o", ms=3, label=f"{name}, training")
    for name, color in zip(baselines, ["tab:red", "tab:gray"], strict=True):
        ax.axhline(costs[name].mean(), color=color, ls="--", label=f"{name}, test mean")
    ax.axhline(costs[first].mean(), color="tab:green", ls=":", label=f"{first} after training, test mean")
    ax.set_xlabel("training episode (200 steps, 10 s)")
    ax.set_ylabel("episode cost (lower is better)")
    ax.set_title("PendulumSwingup: MPQ on a biased model vs MPPI")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out / "learning_curve.png", dpi=120)
    print(f"\nWrote {args.out / 'learning_curve.png'} and {args.out / 'results.json'}")


if __name__ == "__main__":
    main()
