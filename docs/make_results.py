"""Writes docs/RESULTS.md from the committed result files under docs/results/: one section per experiment, with what
it shows, its command, the machine it ran on, and its table (the paper's numbers beside ours where it has them).

    .venv/bin/python docs/make_results.py          # rewrite docs/RESULTS.md
    .venv/bin/python docs/make_results.py --check  # exit 1 if docs/RESULTS.md is not what the files give

Numbers are computed here from the result files, never typed in: a section is its files plus the words around them.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

DOCS = Path(__file__).resolve().parent
RESULTS = DOCS / "results"
OUT = DOCS / "RESULTS.md"
README = DOCS.parent / "README.md"
README_MARKERS = ("<!-- results table: docs/make_results.py -->", "<!-- end of the results table -->")
XEON = "the 2-core Intel Xeon box (480 MiB L3 as `lscpu` reports, 23 GiB), one core per run (`taskset`)"
AMD = "the first 2-core AMD EPYC box (8 MB L3, 24 GiB)"
EPYC32 = "the 2-core AMD EPYC box with 32 MiB L3 (23 GiB), 2026-12-16/17"

AGENT_NAMES = {
    "mpq": "MPQ",
    "mpq_dr": "MPQ-DR",
    "mppi": "MPPI",
    "mppi_long": "MPPI, long H",
    "mppi_long_true": "MPPI, long H, true model",
    "softq": "soft Q",
    "sac": "SAC",
}


@dataclass
class Section:
    """One experiment: ``files`` are paper_experiments.py results (``results.json``); ``paper`` maps a row label
    (``"mpq H=4"``) to the paper's number for it."""

    title: str
    text: str
    machine: str
    commands: list[str]
    files: list[str] = field(default_factory=list)
    paper: dict[str, str] = field(default_factory=dict)
    table: str = "summary"  # summary (test results), curves (validation success per evaluation), or a renderer name
    figure: str | None = None
    # Per file ("*": all), the entries of JSON flags that were defaults when it ran (see command_of)
    then: dict[str, dict[str, dict]] = field(default_factory=dict)
    file_labels: dict[str, str] = field(default_factory=dict)  # a first column telling the files' rows apart
    wall_clock: bool = False  # a column of each run's seconds (the same machine and load only)


FLAGS = [  # paper_experiments.py's flags in the order a command gives them, and their defaults (None: always given)
    ("env", None), ("env_kwargs", {}), ("model_env_kwargs", {}), ("agents", None), ("horizons", None),
    ("long_horizon", 64), ("episodes", None), ("seeds", None), ("minibatches", 20), ("batch_size", 64),
    ("n_target_iters", None), ("eval_every", None), ("eval_episodes", None), ("test_episodes", None),
    ("test_seed", 2000), ("planner_kwargs", {}), ("sac_kwargs", {}), ("out", None),
]  # fmt: skip


def command_of(name: str, then: dict[str, dict]) -> str:
    """The paper_experiments.py command that wrote a result file, from the arguments it records, with ``then`` (JSON
    flags' entries that were defaults when it ran, e.g. ``{"planner_kwargs": {"clip_samples": True}}``) added, so
    that it reproduces the run today."""
    args = json.loads((RESULTS / name / "results.json").read_text())["args"]
    for flag, entries in then.items():
        args[flag] = {**entries, **(args.get(flag) or {})}
    words = [".venv/bin/python examples/paper_experiments.py", args["experiment"]]
    for flag, default in FLAGS:
        value = args.get(flag)
        if value is None or value == default:
            continue
        if isinstance(value, dict):
            value = "'" + json.dumps(value) + "'"
        elif isinstance(value, list):
            value = " ".join(map(str, value))
        words.append(f"--{flag.replace('_', '-')} {value}")
    return " ".join(words)


def row_name(label: str) -> str:
    agent, _, horizon = label.partition(" H=")
    name = AGENT_NAMES.get(agent, agent)
    return name if horizon in ("", "None") else f"{name}, H = {horizon}"


def mean(values: list[float]) -> float:
    return sum(values) / len(values)


def summary_table(section: Section) -> list[str]:
    """Test results per agent: success over all test episodes of all seeds (with its standard error), mean cost,
    and for BallInCupSparse the swing-up metrics."""
    rows, catches_any, success_any = [], False, False
    for name in section.files:
        results = json.loads((RESULTS / name / "results.json").read_text())
        reports_success = results.get("reports_success", True)  # files older than the flag: tasks with success
        success_any |= reports_success
        for label, summary in results["summary"].items():
            catches_any |= "catches" in summary
            rows.append((section.file_labels.get(name), label, summary, reports_success))
    header = (["run"] if section.file_labels else []) + ["agent", "seeds"]
    header += ["test success (± s.e.)"] if success_any else []
    header += ["mean test cost (per seed)"]
    header += ["wins first caught after 0.5 s", "success from below the rim"] if catches_any else []
    header += ["the paper"] if section.paper else []
    header += ["seconds per seed"] if section.wall_clock else []
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for file_label, label, summary, reports_success in rows:
        costs = summary["cost"]
        cells = ([file_label or ""] if section.file_labels else []) + [row_name(label), str(len(costs))]
        if success_any:
            cells.append(
                f"{summary['won'] / summary['test_episodes']:.2f} ± {summary['pooled_success_se']:.2f} "
                f"({summary['won']} / {summary['test_episodes']})"
                if reports_success
                else "-"
            )
        cells.append(f"{mean(costs):.1f} ({', '.join(f'{c:.1f}' for c in costs)})" if len(costs) > 1 else f"{costs[0]:.1f}")
        if catches_any:
            catches = summary.get("catches")
            cells += (
                [f"{catches['late_catch_wins']} of {catches['wins']}", f"{catches['success_below_rim']:.2f}"]
                if catches
                else ["-", "-"]
            )
        if section.paper:
            cells.append(section.paper.get(label, ""))
        if section.wall_clock:
            cells.append(f"{mean(summary['wall_s']):.0f}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def curves_table(section: Section) -> list[str]:
    """Validation success at each evaluation, per run (the fixed validation starts, never the test starts)."""
    lines = ["| run | validation success at each evaluation | final test |", "|---|---|---|"]
    for name in section.files:
        for run in json.loads((RESULTS / name / "results.json").read_text())["runs"]:
            label = f"{row_name(run['agent'] + ' H=' + str(run['horizon']))}, seed {run['seed']}"
            label = f"{section.file_labels[name]}: {label}" if name in section.file_labels else label
            curve = " / ".join(f"{point[1]:.2f}" for point in run["curve"]) if run["curve"] else "no learning"
            episodes = [point[0] for point in run["curve"]]
            span = f" (episodes {episodes[0]} to {episodes[-1]})" if episodes else ""
            lines.append(f"| {label} | {curve}{span} | {run['test_success']:.2f} |")
    return lines


def demo_table(section: Section) -> list[str]:
    results = json.loads((RESULTS / "demo" / "results.json").read_text())
    lines = ["| agent | mean episode cost (lower is better) |", "|---|---|"]
    for agent, costs in results["episode_costs"].items():
        lines.append(f"| {agent} | {mean(costs):.1f} |")
    train_s = [s for name, s in results["wall_s"].items() if name.startswith("MPQ train")]
    lines += ["", f"Training took {min(train_s):.0f} to {max(train_s):.0f} s per seed."]
    return lines


BENCH_LINE = re.compile(r"\s+(\d) thread\(s\): physics limit ([\d,]+) steps/s, planner ([\d,]+) steps/s \((\d+) %")


def bench_table(section: Section) -> list[str]:
    """The planner's rate against raw ``mujoco.rollout`` per benchmark line of ``make bench``."""
    lines = ["| benchmark | threads | physics limit (steps/s) | planner (steps/s) | share |", "|---|---|---|---|---|"]
    title = ""
    for line in (RESULTS / "bench_epyc32" / "bench_table.log").read_text().splitlines():
        if line.startswith("### "):
            title = line[4:].replace("--", "").strip() or "Hopper-v5"
        match = BENCH_LINE.match(line)
        if match:
            threads, limit, planner, share = match.groups()
            lines.append(f"| `{title}` | {threads} | {limit} | {planner} | {share} % |")
    return lines


def log_tail(section: Section) -> list[str]:
    text = (RESULTS / section.files[0]).read_text().strip().splitlines()
    return ["```", *text[-5:], "```"]


RENDERERS = {"summary": summary_table, "curves": curves_table, "demo": demo_table, "bench": bench_table, "log": log_tail}

# Defaults of earlier versions: FetchPushBlock's and FrankaDrawerOpen's biased ranges by Table 1's caption (until
# 2026-12-18), BallInCupSparse's clipped samples (until 01:00 on 2026-12-18).
CAPTION = {"*": {"env_kwargs": {"bias_convention": "caption"}, "model_env_kwargs": {"bias_convention": "caption"}}}
CLIPPED = {"planner_kwargs": {"clip_samples": True}}
SECTIONS = [
    Section(
        "The demo: PendulumSwingup, MPQ against MPPI",
        "`make demo`: MPQ at H = 8 on the biased model (m, l ~ U[0.9, 1.5] per rollout) trained for 4,000 steps (20 "
        "episodes) on the true pendulum, 3 seeds, against MPPI at the same H on the same model and MPPI at H = 32 on "
        "the true dynamics, on the same 10 seeded start states. MPPI alone at H = 8 never swings up; MPQ does.",
        XEON + ", 2026-12-18",
        ["make demo"],
        table="demo",
    ),
    Section(
        "PendulumSwingup: Fig. 2, all six agents",
        "20 training episodes, 3 seeds, 10 test starts each (mean episode cost; the pendulum reports no success). The "
        "paper's ordering shows: MPQ at a short horizon on the biased model far below MPPI at the same H and at H = 64 "
        "on the same model, and near MPPI at H = 64 on the true model; soft Q (H = 1) does not learn in 20 episodes.",
        EPYC32,
        [],
        files=["fig2_pendulum3"],
        figure="pendulum_fig2.png",
    ),
    Section(
        "BallInCupSparse: Table 2 at the defaults, MPQ-REAL (seeds 0 and 1 of 3) and MPPI",
        "MPQ at H = 4 at the task's defaults (0.05 s a step, unclipped samples) trained on the real system for the "
        "paper's 350 episodes, tested with its final model on 100 held-out starts per seed; MPPI at the same H on the "
        "same biased model, 3 planner seeds, on the same starts. About half of MPQ's wins are swing-up catches and it "
        "wins from below the cup's rim as often as from above; MPPI catches no ball that needs a swing. Seed 2, MPQ-DR "
        "and H = 1: in progress.",
        XEON + ", 2026-12-18",
        [],
        files=["t2_bic", "t2_bic_mppi"],
        file_labels={"t2_bic": "trained 350 episodes", "t2_bic_mppi": "nothing learned"},
        paper={"mpq H=4": "0.85 (MPQ-REAL, 350 episodes)"},
        figure="ballincup_t2.png",
    ),
    Section(
        "BallInCupSparse: the validation curves of those runs",
        "Success on the 40 validation starts (seeds 1000-1039) every 25 episodes: learned within 75 episodes and kept "
        "to episode 350 on both seeds, no collapse.",
        XEON + ", 2026-12-18",
        ["# the runs above"],
        files=["t2_bic"],
        table="curves",
    ),
    Section(
        "BallInCupSparse: Table 2 at 0.05 s, MPQ-REAL, the paper's equations (seed 0)",
        "MPQ at H = 4 trained on the real system for 300 of the paper's 350 episodes with clipped samples (the paper's "
        "equations; the task's default is now unclipped samples, below), tested on 100 held-out starts with its final "
        "model. Most wins are swing-up catches. The runs at the defaults are above.",
        XEON + ", 2026-12-17/18",
        [],
        files=["t2_bic_dt05"],
        paper={"mpq H=4": "0.85 (MPQ-REAL, 350 episodes)"},
        figure="ballincup_t2_dt05.png",
        then={"*": CLIPPED},
    ),
    Section(
        "BallInCupSparse: the validation curve of that run",
        "Success on the 40 validation starts (seeds 1000-1039) every 25 episodes: it does not collapse once learned.",
        XEON + ", 2026-12-17/18",
        ["# the run above"],
        files=["t2_bic_dt05"],
        table="curves",
    ),
    Section(
        "BallInCupSparse: the control step",
        "One seed, 100 episodes each, tested on the 40 validation starts only (`--test-seed 1000`). At 0.02 s a step "
        "(the old default) nothing learns; at 0.05 s MPQ at H = 4 learns swing-up catches while MPPI at H = 4 and soft "
        "Q (H = 1) do not: the three conditions for the default (0.05 s, 80 steps per 4 s episode).",
        XEON + ", 2026-12-17",
        [],
        files=["bic_timescale/dt0.02", "bic_timescale/dt0.04", "bic_timescale/dt0.05"],
        file_labels={f"bic_timescale/dt{dt}": f"{dt} s a step" for dt in ("0.02", "0.04", "0.05")},
        then={"*": CLIPPED},
    ),
    Section(
        "BallInCupSparse: the authors' MPPI details",
        "Each of the authors' MPPI details as a planner option (`--planner-kwargs`), one seed, tested on the 40 "
        "validation starts: MPPI alone at H = 4 and 16 (nothing learned), then MPQ at H = 4. Unclipped samples measured "
        "best and became this task's default; the noise filter adds nothing to them.",
        XEON + ", 2026-12-17/18",
        [],
        files=[
            "bic_mppi_options/paper",
            "bic_mppi_options/clip_samplesfalse",
            "bic_mppi_options/noise_filter",
            "bic_mppi_options/discount_control_costtrue",
            "bic_mpq_options/clip_samplesfalse",
            "bic_mpq_options/noise_filter",
        ],
        table="curves",
        then={
            name: CLIPPED
            for name in (
                "bic_mppi_options/" + option
                for option in ("paper", "clip_samplesfalse", "noise_filter", "discount_control_costtrue")
            )
        },
        file_labels={
            "bic_mppi_options/paper": "the paper's equations",
            "bic_mppi_options/clip_samplesfalse": "unclipped samples",
            "bic_mppi_options/noise_filter": "noise filter",
            "bic_mppi_options/discount_control_costtrue": "discounted control cost",
            "bic_mpq_options/clip_samplesfalse": "unclipped samples",
            "bic_mpq_options/noise_filter": "unclipped samples and noise filter",
        },
    ),
    Section(
        "FetchPushBlock: Fig. 2 at the paper's 30 episodes (caption convention)",
        "Two seeds, 10 test starts each, at a smaller target budget than the paper's, under the literal reading of "
        'Table 1\'s caption (`bias_convention="caption"`, the default until 2026-12-18, whose biased block falls on '
        "its floor in 12 % of draws). MPQ does not beat MPPI here; to be re-run under the authors' convention, now the "
        "default, at the paper's budget.",
        XEON + ", 2026-12-14",
        [],
        files=["fig2_fetch30"],
        paper={"mpq H=10": "above MPPI at H = 64 within 30 episodes"},
        figure="fetch_fig2_30.png",
        then=CAPTION,
    ),
    Section(
        "FetchPushBlock: a coarser planner model (`model_substeps`)",
        "MPPI at H = 10 on the true parameters, 10 validation starts, with the planner's model at gymnasium-robotics' "
        "20 physics steps per 0.04 s env step and at 10 and 5 longer ones (the env itself always runs 20). The same "
        "starts are won at 10 substeps and all but two at 5, at the same mean cost, in half and a third of the time "
        "(the last column): the option that can bring the paper's target budget within reach. The default stays 20 "
        "until a training run at the paper's budget is measured with it.",
        XEON + ", 2026-12-18, one core beside a training run",
        [],
        files=["fetch_substeps/s20", "fetch_substeps/s10", "fetch_substeps/s5"],
        file_labels={f"fetch_substeps/s{n}": f"{n} substeps" for n in (20, 10, 5)},
        wall_clock=True,
    ),
    Section(
        "FrankaDrawerOpen: Fig. 2 and Table 2 at H = 1 (caption convention)",
        "Fig. 2 after 10 episodes (3 seeds, 10 test starts each) and Table 2 at H = 1 after 100 episodes (3 seeds, 50 "
        "test starts each). MPPI at H = 10 already opens the drawer nearly every time: this drawer is easier than the "
        "paper's, so the paper's MPQ-over-MPPI claim cannot show on it yet.",
        f"Fig. 2: {EPYC32}; Table 2: {AMD}, 2026-12-13/14",
        [],
        files=["fig2_franka3", "t2_franka_h1"],
        file_labels={"fig2_franka3": "Fig. 2, 10 episodes", "t2_franka_h1": "Table 2, 100 episodes"},
        paper={"mpq H=1": "0.0 (MPQ-REAL, 200 episodes)", "mpq_dr H=1": "0.0 (MPQ-DR, 200 episodes)"},
        figure="franka_fig2.png",
        then=CAPTION,
    ),
    Section(
        "FrankaDrawerOpen: the control step",
        "BallInCupSparse's time-scale study on the drawer: MPPI at H = 10 on the biased model (nothing learned), 4 s "
        "episodes, on 10 validation starts, at the default 0.04 s a step and at 0.02 and 0.008 s, where the same H "
        "looks 0.2 and 0.08 s ahead. It still opens the drawer nearly every time: the dense cost leads a greedy planner "
        "to the handle and back, so a shorter time scale does not make this task the paper's, where MPPI at H = 10 "
        "fails often. The task stays as it is.",
        XEON + ", 2026-12-18",
        [],
        files=["franka_timescale/dt0.04", "franka_timescale/dt0.02", "franka_timescale/dt0.008"],
        file_labels={f"franka_timescale/dt{dt}": f"{dt} s a step" for dt in ("0.04", "0.02", "0.008")},
        paper={"mppi H=10": "under a fifth of MPQ at H = 10 (its text)"},
    ),
    Section(
        "Planner speed on MuJoCo: the planner against raw `mujoco.rollout`",
        "`make bench`: the planner's physics steps per second against `mujoco.rollout` alone on the same batch "
        "(argument checks excluded from both). BallInCupSparse's single planning command misses the 80 % aim: its 288 "
        "physics steps take less time than the parameter draws, Q-network and numpy around them. Its target batches "
        "do not.",
        EPYC32,
        ["make bench"],
        table="bench",
    ),
    Section(
        "Your own MuJoCo model: examples/custom_mujoco_task.py",
        "The recipe's MJCF pendulum with a biased mass and damping: the model at true parameters reproduces the env, "
        "then MPQ at H = 8 trains for 4,000 steps against MPPI at the same H, 3 seeds, 5 starts.",
        EPYC32,
        [".venv/bin/python examples/custom_mujoco_task.py --seeds 0 1 2"],
        files=["custom_mujoco_task/seeds012.log"],
        table="log",
    ),
]


# The README's one table: (task, what, result file or "demo", row label, the paper's claim or number).
README_ROWS = [
    ("PendulumSwingup", "MPQ, H = 8, biased model (cost)", "demo", "MPQ H=8 (biased model)", "below MPPI at the same H"),
    ("", "MPPI, H = 8, biased model (cost)", "demo", "MPPI H=8 (biased model)", ""),
    ("", "MPPI, H = 32, true model (cost)", "demo", "MPPI H=32 (true dynamics)", ""),
    ("BallInCupSparse", "MPQ-REAL, H = 4 (success; 350 episodes)", "t2_bic", "mpq H=4", "0.85"),
    ("", "MPPI, H = 4, biased model (success)", "t2_bic_mppi", "mppi H=4", ""),
    ("FetchPushBlock", "MPQ, H = 10 (success; caption convention)", "fig2_fetch30", "mpq H=10", "above MPPI at H = 64"),
    ("", "MPPI, H = 10 (success; caption convention)", "fig2_fetch30", "mppi H=10", ""),
    ("FrankaDrawerOpen", "MPPI, H = 10 (success; caption convention)", "fig2_franka3", "mppi H=10", "under a fifth of MPQ"),
    ("", "MPQ, H = 10, 10 episodes (success; caption convention)", "fig2_franka3", "mpq H=10", "0.53 after 200"),
]


def readme_table() -> str:
    lines = ["| task | agent | the paper | here |", "|---|---|---|---|"]
    for task, what, name, label, paper in README_ROWS:
        if name == "demo":
            value = f"{mean(json.loads((RESULTS / 'demo' / 'results.json').read_text())['episode_costs'][label]):.1f}"
        else:
            summary = json.loads((RESULTS / name / "results.json").read_text())["summary"][label]
            seeds = len(summary["cost"])
            value = (
                f"{summary['won'] / summary['test_episodes']:.2f} ({summary['won']} / {summary['test_episodes']}, "
                f"{seeds} seed{'s' if seeds > 1 else ''})"
            )
        lines.append(f"| {task} | {what} | {paper} | {value} |")
    return "\n".join(lines)


def with_readme_table(readme: str) -> str:
    start, end = README_MARKERS
    before, rest = readme.split(start)
    _, after = rest.split(end)
    return f"{before}{start}\n{readme_table()}\n{end}{after}"


def render() -> str:
    lines = [
        "# Measured results",
        "",
        "Generated by `docs/make_results.py` from the result files in `docs/results/`; each section gives the command "
        "that wrote them and the machine (2 cores, no GPU, Python 3.11.7, torch 2.13.0+cpu). Test starts (seeds 2000 "
        "and up) are fixed and never used to choose settings; studies that choose use the validation starts (seeds "
        "1000 and up). Success is the share of all test episodes of all seeds, with its standard error.",
    ]
    for section in SECTIONS:
        commands = section.commands or [
            command_of(name, section.then.get(name, section.then.get("*", {}))) for name in section.files
        ]
        lines += ["", f"## {section.title}", "", section.text, "", f"Machine: {section.machine}.", "", "```bash"]
        lines += [*commands, "```", ""]
        lines += RENDERERS[section.table](section)
        if section.figure:
            lines += ["", f"![{section.title}]({section.figure})"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if docs/RESULTS.md is out of date")
    args = parser.parse_args(argv)
    text, readme = render(), with_readme_table(README.read_text())
    if args.check:
        for path, expected in ((OUT, text), (README, readme)):
            if path.read_text() != expected:
                sys.exit(f"{path} is not what the result files give: run .venv/bin/python docs/make_results.py")
        return
    OUT.write_text(text)
    README.write_text(readme)
    print(f"wrote {OUT} ({len(text.encode()) / 1024:.1f} KB) and the table in {README}")


if __name__ == "__main__":
    main()
