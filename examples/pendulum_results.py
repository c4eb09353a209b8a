"""PendulumSwingup: MPQ vs MPPI (same and long horizon) vs SAC, several seeds (the measurements of the results log,
``git show e71174f:docs/RESULTS.md``).

For every seed: MPQ (H = 8, biased model) is trained for ``--timesteps`` steps and evaluated every ``--eval-freq``
steps on the same seeded start states (seeds 1000, 1001, ...) of the real pendulum; MPPI with H = 8 on the biased
model and MPPI with H = 32 on the true dynamics are evaluated on the same start states; SAC (SB3, default settings,
observing the Q-features [cos, sin, theta_dot] only) is trained for ``--sac-timesteps`` steps with the same evaluation.

Besides the episode cost (the undiscounted sum the issue's aim is stated in) it reports, for the final MPQ and the
MPPI agents, the discounted episode cost at the planners' gamma (the objective they optimize) and, start by start,
how many of MPQ's episodes cost more than 50 above MPPI H = 32's on the same start (an extra swing costs about 125),
and for those episodes how much higher MPQ's discounted cost is from the step where the two trajectories part.
Writes ``results.json`` and ``pendulum_results.png`` to ``--out``.

    python examples/pendulum_results.py --seeds 0 1 2 --out runs/pendulum_results
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from gymnasium.wrappers import FilterObservation, FlattenObservation  # noqa: E402
from stable_baselines3 import SAC  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402

import mpq_envs  # noqa: E402, F401
from sb3_mpq import MPPI, MPQ  # noqa: E402
from sb3_mpq.evaluation import discounted_costs, evaluate_records  # noqa: E402

ENV_ID = "MPQ/PendulumSwingup-v0"
GAMMA = 0.9  # the planners' discount (the paper's Table 3), for the discounted episode costs
EXTRA_SWING = 50.0  # an episode this much above the reference's on the same start took at least one more swing


def features_only(env: gym.Env) -> gym.Env:
    """What SAC observes: the Q-features, not the simulator state."""
    return FlattenObservation(FilterObservation(env, ["observation"]))


class SeededEvalCallback(BaseCallback):
    """Evaluates every ``eval_freq`` steps on fixed start states; records (timesteps, mean cost, wall-clock)."""

    def __init__(self, make_eval_env, eval_seeds, eval_freq: int):
        super().__init__()
        self.eval_env, self.eval_seeds, self.eval_freq = make_eval_env(), list(eval_seeds), eval_freq
        self.curve: list[tuple[int, float, float]] = []
        self.last_traces: np.ndarray | None = None  # (n_episodes, T) per-step costs of the latest evaluation
        self.start = time.perf_counter()

    def evaluate(self) -> None:
        self.last_traces = evaluate_records(self.model, self.eval_env, self.eval_seeds).traces
        self.curve.append((self.num_timesteps, float(self.last_traces.sum(1).mean()), time.perf_counter() - self.start))

    def _on_training_start(self) -> None:
        self.start = time.perf_counter()
        self.evaluate()

    def _on_step(self) -> bool:
        if self.num_timesteps % self.eval_freq == 0:
            self.evaluate()
        return True


def gap_from_parting_step(mpq_costs: np.ndarray, reference_costs: np.ndarray, gamma: float) -> float:
    """Relative excess of MPQ's discounted cost over the reference's, both counted from the first step where their
    summed costs differ by more than 1 (where the trajectories part), for one episode's per-step costs (T,). Costs
    part a little after the actions do, so a late-found parting step can overstate the excess."""
    parting = int(np.argmax(np.abs(np.cumsum(mpq_costs) - np.cumsum(reference_costs)) > 1.0))
    weights = gamma ** np.arange(len(mpq_costs) - parting)
    return float(mpq_costs[parting:] @ weights / (reference_costs[parting:] @ weights) - 1.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--timesteps", type=int, default=4000)
    parser.add_argument("--eval-freq", type=int, default=400)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--sac-timesteps", type=int, default=20000, help="0: no SAC")
    parser.add_argument("--sac-eval-freq", type=int, default=1000)
    parser.add_argument("--out", type=Path, default=Path("runs/pendulum_results"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    eval_seeds = range(1000, 1000 + args.eval_episodes)

    runs: dict[str, dict] = {"mpq": {}, "sac": {}, "mppi_h8_biased": {}, "mppi_h32_true": {}}
    final_traces: dict[str, list[np.ndarray]] = {"mpq": [], "mppi_h8_biased": [], "mppi_h32_true": []}  # per seed
    for seed in args.seeds:
        mpq_eval = SeededEvalCallback(lambda: gym.make(ENV_ID), eval_seeds, args.eval_freq)
        start = time.perf_counter()
        MPQ("MlpPolicy", ENV_ID, horizon=8, seed=seed).learn(args.timesteps, callback=mpq_eval, progress_bar=True)
        runs["mpq"][seed] = {"curve": mpq_eval.curve, "wall_s": time.perf_counter() - start}
        final_traces["mpq"].append(mpq_eval.last_traces)

        for name, kwargs in [
            ("mppi_h8_biased", dict(horizon=8)),
            ("mppi_h32_true", dict(horizon=32, model_env_kwargs={"dynamics": "true"})),
        ]:
            agent = MPPI("MlpPolicy", ENV_ID, seed=seed, **kwargs)
            traces = evaluate_records(agent, gym.make(ENV_ID), eval_seeds).traces
            runs[name][seed] = float(traces.sum(1).mean())
            final_traces[name].append(traces)

        if args.sac_timesteps > 0:
            sac_eval = SeededEvalCallback(lambda: features_only(gym.make(ENV_ID)), eval_seeds, args.sac_eval_freq)
            start = time.perf_counter()
            SAC("MlpPolicy", features_only(gym.make(ENV_ID)), seed=seed).learn(
                args.sac_timesteps, callback=sac_eval, progress_bar=True
            )
            runs["sac"][seed] = {"curve": sac_eval.curve, "wall_s": time.perf_counter() - start}

    mpq_final = np.array([runs["mpq"][s]["curve"][-1][1] for s in args.seeds])
    mppi8 = np.array([runs["mppi_h8_biased"][s] for s in args.seeds])
    mppi32 = np.array([runs["mppi_h32_true"][s] for s in args.seeds])
    sac_steps = []
    for seed in runs["sac"]:
        reached = [steps for steps, cost, _ in runs["sac"][seed]["curve"] if cost <= np.mean(mpq_final)]
        sac_steps.append(reached[0] if reached else None)
    discounted = {  # (n_seeds,) mean discounted episode cost per agent
        name: np.array([discounted_costs(traces, GAMMA).mean() for traces in per_seed])
        for name, per_seed in final_traces.items()
    }
    # Start by start, same seed: MPQ's episode cost minus the long-horizon reference's.
    excess = np.array([m.sum(1) - r.sum(1) for m, r in zip(final_traces["mpq"], final_traces["mppi_h32_true"], strict=True)])
    parting_gaps = [
        gap_from_parting_step(m[episode], r[episode], GAMMA)
        for m, r, e in zip(final_traces["mpq"], final_traces["mppi_h32_true"], excess, strict=True)
        for episode in np.flatnonzero(e > EXTRA_SWING)
    ]
    summary = {
        "machine": f"{platform.machine()}, {platform.python_version()}",
        "eval_episodes": args.eval_episodes,
        "mpq_final_mean": float(mpq_final.mean()),
        "mpq_final_std": float(mpq_final.std()),
        "mppi_h8_biased_mean": float(mppi8.mean()),
        "mppi_h8_biased_std": float(mppi8.std()),
        "mppi_h32_true_mean": float(mppi32.mean()),
        "mppi_h32_true_std": float(mppi32.std()),
        "mpq_over_mppi_h32_true": float(mpq_final.mean() / mppi32.mean()),
        "discounted_gamma": GAMMA,
        "discounted_mean": {name: float(d.mean()) for name, d in discounted.items()},
        "discounted_std": {name: float(d.std()) for name, d in discounted.items()},
        "mpq_over_mppi_h32_true_discounted": float(discounted["mpq"].mean() / discounted["mppi_h32_true"].mean()),
        "mpq_episodes_above_mppi_h32_true_by_50": [int(n) for n in (excess > EXTRA_SWING).sum(1)],
        "mpq_minus_mppi_h32_true_median": float(np.median(excess)),
        "extra_swing_discounted_gap_from_parting_step": parting_gaps,
        "sac_steps_to_reach_mpq": sac_steps,
        "mpq_train_wall_s": [runs["mpq"][s]["wall_s"] for s in args.seeds],
        "sac_train_wall_s": [run["wall_s"] for run in runs["sac"].values()],
    }
    (args.out / "results.json").write_text(json.dumps({"summary": summary, "runs": runs}, indent=2))

    print(f"\nMean episode cost over {args.eval_episodes} seeded start states, mean (std) over seeds {args.seeds}")
    print(f"  MPQ H=8, biased model, after {args.timesteps} steps: {mpq_final.mean():7.1f} ({mpq_final.std():.1f})")
    print(f"  MPPI H=8, biased model:                 {mppi8.mean():7.1f} ({mppi8.std():.1f})")
    print(f"  MPPI H=32, true dynamics:               {mppi32.mean():7.1f} ({mppi32.std():.1f})")
    print(f"  MPQ / MPPI H=32 true:                   {mpq_final.mean() / mppi32.mean():7.2f}")
    print(f"Discounted episode cost (gamma = {GAMMA}, the planners' objective), mean (std) over seeds")
    for name, label in [("mpq", "MPQ H=8"), ("mppi_h8_biased", "MPPI H=8"), ("mppi_h32_true", "MPPI H=32 true")]:
        print(f"  {label:<39} {discounted[name].mean():7.2f} ({discounted[name].std():.2f})")
    print(f"  MPQ / MPPI H=32 true:                   {summary['mpq_over_mppi_h32_true_discounted']:7.3f}")
    print(
        f"MPQ episodes more than {EXTRA_SWING:.0f} above MPPI H=32 true on the same start, per seed: "
        f"{summary['mpq_episodes_above_mppi_h32_true_by_50']} of {args.eval_episodes}; median difference "
        f"{summary['mpq_minus_mppi_h32_true_median']:.1f}"
    )
    if parting_gaps:
        low, median, high = 100 * np.percentile(parting_gaps, [25, 50, 75])
        print(
            "  in those episodes, discounted cost from the step where the trajectories part: MPQ above by "
            f"{median:.1f} % (median; quartiles {low:.1f} to {high:.1f} %)"
        )
    print(f"  SAC steps to reach MPQ's cost:          {sac_steps}")

    panels = [("mpq", "MPQ H=8 (biased model)")] + ([("sac", "SAC")] if runs["sac"] else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.5), sharey=True, squeeze=False)
    ax_mpq = axes[0, 0]
    for ax, (key, label) in zip(axes[0], panels, strict=True):
        curves = np.array([[cost for _, cost, _ in runs[key][s]["curve"]] for s in args.seeds])
        steps = np.array([steps for steps, _, _ in runs[key][args.seeds[0]]["curve"]])
        ax.plot(steps, curves.mean(0), color="tab:green" if key == "mpq" else "tab:purple", label=f"{label}, mean")
        ax.fill_between(steps, curves.min(0), curves.max(0), alpha=0.2, color="tab:green" if key == "mpq" else "tab:purple")
        ax.axhline(mppi8.mean(), color="tab:red", ls="--", label="MPPI H=8 (biased model)")
        ax.axhline(mppi32.mean(), color="tab:gray", ls="--", label="MPPI H=32 (true dynamics)")
        ax.set_xlabel("env steps on the real system")
        ax.set_title(label)
        ax.legend(fontsize=8)
    ax_mpq.set_ylabel(f"mean episode cost, {args.eval_episodes} fixed starts (lower is better)")
    fig.suptitle(f"PendulumSwingup, seeds {args.seeds} (band: min to max over seeds)")
    fig.tight_layout()
    fig.savefig(args.out / "pendulum_results.png", dpi=120)
    print(f"Wrote {args.out / 'results.json'} and {args.out / 'pendulum_results.png'}")


if __name__ == "__main__":
    main()
