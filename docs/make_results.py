"""Writes docs/RESULTS.md from the committed result files under docs/results/: one section per experiment, with what
it shows, its command, the machine it ran on, and its table (the paper's numbers beside ours where it has them). The
sections' words, files and settings are data: docs/results/sections.yml.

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
from statistics import median, stdev

import yaml

from mpq_envs.stock_tasks import STOCK_TASKS
from sb3_mpq.evaluation import paired_gain

DOCS = Path(__file__).resolve().parent
RESULTS = DOCS / "results"
OUT = DOCS / "RESULTS.md"
README = DOCS.parent / "README.md"
README_MARKERS = ("<!-- results table: docs/make_results.py -->", "<!-- end of the results table -->")
README_COST_MARKERS = ("<!-- cost table: docs/make_results.py -->", "<!-- end of the cost table -->")

AGENT_NAMES = {
    "mpq": "MPQ",
    "mpq_dr": "MPQ-DR",
    "mpq_cal": "MPQ, calibrating its model",
    "mppi": "MPPI",
    "mppi_true": "MPPI, true model",
    "mppi_calibrated": "MPPI, the calibrated models",
    "mppi_long": "MPPI, long H",
    "mppi_long_true": "MPPI, long H, true model",
    "softq": "soft Q",
    "sac": "SAC",
    "zero": "the zero action",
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
    leave_out: list[str] = field(default_factory=list)  # row labels (``"mppi H=1"``) the table does not show
    reached: bool = False  # a column: test episodes successful at some step, and those of them not at the end
    # calibration: a file of MPQ calibrating -> the file of MPQ without, for the table of gains (its commands shown)
    compare: dict[str, str] = field(default_factory=dict)
    parameters: bool = True  # calibration: the table of each parameter's calibrated mean per seed


FLAGS = [  # paper_experiments.py's flags in the order a command gives them, and their defaults (None: always given)
    ("env", None), ("env_kwargs", {}), ("model_env_kwargs", {}), ("agents", None), ("horizons", None),
    ("long_horizon", 64), ("episodes", None), ("seeds", None), ("minibatches", 20), ("batch_size", 64),
    ("n_target_iters", None), ("eval_every", None), ("eval_episodes", None), ("test_episodes", None),
    ("test_seed", 2000), ("planner_kwargs", {}), ("algo_kwargs", {}), ("policy_kwargs", None), ("sac_kwargs", {}),
    ("calibration_kwargs", {}), ("calibration_validation_episodes", 5), ("out", None),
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


PLANNER_RUN = re.compile(
    r"^(?P<rest>.*) --planner-kwargs '(?P<kwargs>[^']*)'(?P<tail>.*) --out (?P<parent>\S+)/(?P<name>[^/\s]+)$"
)


def as_loops(commands: list[str]) -> list[str]:
    """Commands that differ only in ``--planner-kwargs`` and the last part of ``--out``, one after the other, as one
    shell loop over (name, kwargs) pairs: the same runs in a fraction of the text."""
    lines: list[str] = []
    group: list[re.Match] = []

    def flush() -> None:
        if len(group) > 1:
            first = group[0]
            runs = " ".join(f"'{m['name']}|{m['kwargs']}'" for m in group)
            lines.append(
                f'for run in {runs}; do {first["rest"]} --planner-kwargs "${{run#*|}}"{first["tail"]} '
                f'--out "{first["parent"]}/${{run%%|*}}"; done'
            )
        else:
            lines.extend(m.string for m in group)
        group.clear()

    for command in commands:
        match = PLANNER_RUN.match(command)
        same = match and group and (match["rest"], match["tail"], match["parent"]) == (
            group[0]["rest"], group[0]["tail"], group[0]["parent"]
        )  # fmt: skip
        if group and not same:
            flush()
        if match:
            group.append(match)
        else:
            lines.append(command)
    flush()
    return lines


NUMBER = re.compile(r"(?<![\d.])\d+(?:\.\d+)?(?![\d.])")  # also inside names: dt0.05, s20_task


def loop_template(first: str, other: str) -> tuple[str, str, str] | None:
    """``(template, first's value, other's value)`` when the two commands differ only in numbers, and where they
    differ ``first`` has one value and ``other`` another: the template has ``$value`` there (``${value}`` before
    a letter; inside single quotes, the quotes close around it)."""
    first_parts = NUMBER.split(first)
    if NUMBER.split(other) != first_parts:  # the same text between the numbers, so as many numbers
        return None
    numbers_first, numbers_other = NUMBER.findall(first), NUMBER.findall(other)
    differ = [i for i, (a, b) in enumerate(zip(numbers_first, numbers_other, strict=True)) if a != b]
    if not differ or len({numbers_first[i] for i in differ}) > 1 or len({numbers_other[i] for i in differ}) > 1:
        return None
    out = [first_parts[0]]
    for i, number in enumerate(numbers_first):
        quoted = "".join(out).count("'") % 2 == 1
        after = first_parts[i + 1]
        variable = "${value}" if after[:1].isalnum() or after[:1] == "_" else "$value"
        out += [f"'{variable}'" if quoted else variable, after] if i in differ else [number, after]
    return "".join(out), numbers_first[differ[0]], numbers_other[differ[0]]


def as_value_loops(commands: list[str]) -> list[str]:
    """Consecutive commands that differ only in one number, wherever it appears (a control step in both kwargs and
    in ``--out``), as one shell loop over its values."""
    lines: list[str] = []
    index = 0
    while index < len(commands):
        first, template, values = commands[index], None, []
        for other in commands[index + 1 :]:
            found = loop_template(first, other)
            if found is None or (template is not None and found[0] != template):
                break
            template, values = found[0], values or [found[1]]
            values.append(found[2])
        lines.append(f"for value in {' '.join(values)}; do {template}; done" if template else first)
        index += max(len(values), 1)
    return lines


def row_name(label: str) -> str:
    agent, _, horizon = label.partition(" H=")
    name = AGENT_NAMES.get(agent, agent)
    return name if horizon in ("", "None") else f"{name}, H = {horizon}"


def mean(values: list[float]) -> float:
    return sum(values) / len(values)


def pooled_success(summary: dict) -> str:
    """Success over all test episodes of all seeds, with its standard error."""
    return f"{summary['won'] / summary['test_episodes']:.2f} ± {summary['pooled_success_se']:.2f}"


def reached_and_lost(name: str) -> dict[str, list[int]]:
    """Per row label of a result file: its test episodes successful at some step and, of those, the ones that end
    unsuccessful (tasks judged at the last step, as FrankaDrawerOpen); runs too old to keep both are left out."""
    counts: dict[str, list[int]] = {}
    for path in sorted((RESULTS / name / "runs").glob("*.json")):
        run = json.loads(path.read_text())
        if "test_first_success_steps" not in run or "test_episode_successes" not in run:
            continue
        reached = [step >= 0 for step in run["test_first_success_steps"]]
        entry = counts.setdefault(f"{run['agent']} H={run['horizon']}", [0, 0])
        entry[0] += sum(reached)
        entry[1] += sum(r and not won for r, won in zip(reached, run["test_episode_successes"], strict=True))
    return counts


def summary_table(section: Section) -> list[str]:
    """Test results per agent: success over all test episodes of all seeds (with its standard error), mean cost,
    and for BallInCupSparse the swing-up metrics."""
    rows, catches_any, success_any = [], False, False
    for name in section.files:
        results = json.loads((RESULTS / name / "results.json").read_text())
        reached = reached_and_lost(name) if section.reached else {}
        reports_success = results.get("reports_success", True)  # files older than the flag: tasks with success
        success_any |= reports_success
        for label, summary in results["summary"].items():
            if label in section.leave_out:
                continue
            catches_any |= "catches" in summary
            rows.append((section.file_labels.get(name), label, summary, reports_success, reached.get(label)))
            if "calibrated_mppi" in summary:  # the calibration experiment's MPPI on each calibrated model: its own row
                label = f"mppi_calibrated H={label.partition(' H=')[2]}"
                rows.append((section.file_labels.get(name), label, summary["calibrated_mppi"], reports_success, None))
    header = (["run"] if section.file_labels else []) + ["agent", "seeds"]
    header += ["test success (± s.e.)"] if success_any else []
    header += ["mean test cost (per seed)"]
    header += ["wins first caught after 0.5 s", "success from below the rim"] if catches_any else []
    header += ["successful at some step (not at the end)"] if section.reached else []
    header += ["the paper"] if section.paper else []
    header += ["seconds per seed"] if section.wall_clock else []
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for file_label, label, summary, reports_success, reached_lost in rows:
        costs = summary["cost"]
        cells = ([file_label or ""] if section.file_labels else []) + [row_name(label), str(len(costs))]
        if success_any:
            cells.append(
                f"{pooled_success(summary)} ({summary['won']} / {summary['test_episodes']})" if reports_success else "-"
            )
        cells.append(f"{mean(costs):.1f} ({', '.join(f'{c:.1f}' for c in costs)})" if len(costs) > 1 else f"{costs[0]:.1f}")
        if catches_any:
            catches = summary.get("catches")
            cells += (
                [f"{catches['late_catch_wins']} of {catches['wins']}", f"{catches['success_below_rim']:.2f}"]
                if catches
                else ["-", "-"]
            )
        if section.reached:
            cells.append(f"{reached_lost[0]} ({reached_lost[1]})" if reached_lost else "-")
        if section.paper:
            cells.append(section.paper.get(label, ""))
        if section.wall_clock:
            cells.append(f"{mean(summary['wall_s']):.0f}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


CURVE_POINTS = 8  # the most evaluations a curve row shows


def curves_table(section: Section) -> list[str]:
    """Validation success at each evaluation, per run (the fixed validation starts, never the test starts); the seed
    and the evaluations' episodes in the header where every run has the same."""
    runs = [(name, run) for name in section.files for run in json.loads((RESULTS / name / "results.json").read_text())["runs"]]
    one_seed = len({run["seed"] for _, run in runs}) == 1
    rows = []
    for name, run in runs:
        label = row_name(run["agent"] + " H=" + str(run["horizon"])) + ("" if one_seed else f", seed {run['seed']}")
        label = f"{section.file_labels[name]}: {label}" if name in section.file_labels else label
        points = run["curve"]
        stride = max(1, -(-len(points) // CURVE_POINTS))  # long curves: every stride-th evaluation, the last kept
        points = points[::stride] + ([points[-1]] if (len(points) - 1) % stride else [])
        curve = " / ".join(f"{point[1]:.2f}" for point in points) if points else "-"  # nothing learned: no curve
        every = f", every {points[1][0] - points[0][0]}" if len(points) > 1 else ""
        span = f"episodes {points[0][0]} to {points[-1][0]}{every}" if points else ""
        rows.append((label, curve, span, run["test_success"]))
    spans = {span for _, _, span, _ in rows if span}
    shared = spans.pop() if len(spans) == 1 else None
    notes = ([f"seed {runs[0][1]['seed']}"] if one_seed else []) + ([shared] if shared else [])
    header = "validation success at each evaluation" + (f" ({'; '.join(notes)})" if notes else "")
    lines = [f"| run | {header} | final test |", "|---|---|---|"]
    for label, curve, span, test_success in rows:
        lines.append(f"| {label} | {curve}{'' if shared or not span else f' ({span})'} | {test_success:.2f} |")
    return lines


def demo_table(section: Section) -> list[str]:
    """examples/pendulum_demo.py's mean episode costs (``make demo``'s unless the section names other files), a
    column per file."""
    names = section.files or ["demo"]
    results = [json.loads((RESULTS / name / "results.json").read_text()) for name in names]
    agents = [a for a in dict.fromkeys(a for r in results for a in r["episode_costs"]) if a not in section.leave_out]
    columns = [section.file_labels.get(name, "mean episode cost (lower is better)") for name in names]
    lines = ["| agent | " + " | ".join(columns) + " |", "|---" * (len(names) + 1) + "|"]
    for agent in agents:
        cells = [f"{mean(r['episode_costs'][agent]):.1f}" if agent in r["episode_costs"] else "" for r in results]
        lines.append(f"| {agent} | " + " | ".join(cells) + " |")
    ratios = ", ".join(f"{r['summary']['mpq_over_reference']:.2f}" for r in results)
    long_horizon = results[0]["args"]["long_horizon"]
    reference = f"MPPI H={long_horizon} (true dynamics)"
    discounted = ", ".join(f"{d[agents[0]] / d[reference]:.2f}" for d in (r["summary"]["discounted_mean"] for r in results))
    lines += ["", f"MPQ's cost (the first row) over MPPI's at H = {long_horizon} on the true dynamics: {ratios};"
                  f" discounted as the planners discount it: {discounted}."]  # fmt: skip
    if section.files:  # a study: where MPQ's excess comes from
        summaries = [r["summary"] for r in results]
        extra = " and ".join(str(s["mpq_episodes_above_reference_by_50"]) for s in summaries)
        gaps = " and ".join(f"{median(s['extra_swing_discounted_gap_from_parting_step']):.0%}" for s in summaries)
        lines[-1] += (
            f" The excess is extra swings: {extra} of {len(results[0]['episode_costs'][agents[0]])} MPQ episodes cost"
            f" over 50 more than that MPPI's from the same start, yet a median of only {gaps} more, discounted from"
            " the step where the two trajectories part."
        )
    if len(results) == 1:  # one machine's seconds
        train_s = [s for name, s in results[0]["wall_s"].items() if name.startswith("MPQ train")]
        lines[-1] += f" Training took {min(train_s):.0f} to {max(train_s):.0f} s per seed."
    return lines


BENCH_LINE = re.compile(r"\s+(\d) thread\(s\): physics limit ([\d,]+) steps/s, planner ([\d,]+) steps/s \((\d+) %")
BENCH_CASE = re.compile(r"(?:MPQ/)?(\S+?)(?:-v0)? \(([^)]+)\): E=(\d+) states x N=(\d+) samples x H=(\d+) env steps")
BENCH_SHOWN_ELSEWHERE = re.compile(r"--(env|samples|horizon|states|dynamics|repeats|rounds|redraw-fraction) \S+")


def bench_table(section: Section) -> list[str]:
    """The planner's rate against raw ``mujoco.rollout`` per benchmark case of ``make bench`` (the env and its
    dynamics, E start states x N samples x H steps per call, and the benchmark's other flags), a row each with its
    thread counts side by side."""
    rows: dict[str, list[tuple[str, str, str, str]]] = {}
    flags, title = "", ""
    for line in (RESULTS / "bench_epyc32" / "bench_table.log").read_text().splitlines():
        if line.startswith("### "):
            flags = " ".join(BENCH_SHOWN_ELSEWHERE.sub("", line[4:]).replace("--", "").split())
        case = BENCH_CASE.match(line)
        if case:
            env, dynamics, states, samples, horizon = case.groups()
            title = f"{env} ({dynamics}), {states} x {samples} x H {horizon}" + (f", {flags}" if flags else "")
        match = BENCH_LINE.match(line)
        if match:
            rows.setdefault(title, []).append(match.groups())
    thread_counts = {tuple(run[0] for run in runs) for runs in rows.values()}
    assert len(thread_counts) == 1, f"bench cases ran at different thread counts: {thread_counts}"
    threads = " / ".join(thread_counts.pop())
    lines = [f"| model, start states x samples x H | physics limit (steps/s), {threads} threads | planner (steps/s) "
             "| share |", "|---|---|---|---|"]  # fmt: skip
    for title, runs in rows.items():
        _, limits, planners, shares = (" / ".join(column) for column in zip(*runs, strict=True))
        lines.append(f"| {title} | {limits} | {planners} | {shares} % |")
    return lines


def log_whole(section: Section) -> list[str]:
    """A result file that a committed script printed from the committed result files (its command is the section's)."""
    return ["```", *(RESULTS / section.files[0]).read_text().strip().splitlines(), "```"]


def log_tail(section: Section) -> list[str]:
    text = (RESULTS / section.files[0]).read_text().strip().splitlines()
    return ["```", *text[-3:], "```"]  # the summary: the per-seed lines above it say the same


CALIBRATION_COLUMNS = (  # (the agent's summary label before " H=", the column)
    ("mpq_cal", "MPQ, calibrating"),
    ("calibrated_mppi", "MPPI, the calibrated models"),
    ("mppi", "MPPI, biased model"),
    ("mppi_true", "MPPI, true model"),
)


def calibration_cell(summary: dict | None, reports_success: bool) -> str:
    """Test success (± s.e.) and mean cost, or the cost alone where the env reports no success; swing-ups if any."""
    if summary is None:
        return "-"
    cost = f"{mean(summary['cost']):.1f}"
    if not reports_success:
        return cost
    cell = f"{pooled_success(summary)}, {cost}"
    catches = summary.get("catches")
    return cell + (f", {catches['late_catch_wins']} of {catches['wins']} swung up" if catches else "")


def pooled_summary(runs: list[dict]) -> dict:
    """The summary entry ``calibration_cell`` reads, pooled over ``runs`` alone (a file's summary pools all its
    seeds): the test episodes won with the binomial standard error, and each run's test cost."""
    won = sum(sum(run["test_episode_successes"]) for run in runs)
    episodes = sum(len(run["test_episode_successes"]) for run in runs)
    rate = won / episodes
    return {"won": won, "test_episodes": episodes, "pooled_success_se": (rate * (1 - rate) / episodes) ** 0.5,
            "cost": [run["test_cost"] for run in runs]}  # fmt: skip


def paired_runs(calibrating: list[dict], plain: list[dict]) -> list[tuple[dict, dict]]:
    """MPQ calibrating and MPQ not, seed by seed, on the calibrating runs' seeds (the other file may hold more)."""
    plain_by_seed = {run["seed"]: run for run in plain}
    missing = sorted(run["seed"] for run in calibrating if run["seed"] not in plain_by_seed)
    if missing:
        raise SystemExit(f"calibration_gains: seeds {missing} calibrated but not run without; it has {sorted(plain_by_seed)}")
    return [(run, plain_by_seed[run["seed"]]) for run in sorted(calibrating, key=lambda r: r["seed"])]


def calibration_gains(section: Section) -> list[str]:
    """MPQ calibrating against MPQ on the biased model alone, from another file where they ran apart, on the same
    seeds and test starts: success (or cost) each, and the gain paired by start with its standard error."""
    header = ["task, training episodes (seeds)", "MPQ, calibrating", "MPQ, not calibrating", "gain, paired by start"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, plain_name in section.compare.items():
        results, plain_results = (json.loads((RESULTS / n / "results.json").read_text()) for n in (name, plain_name))
        calibrating = [r for r in results["runs"] if r["agent"] == "mpq_cal"]
        horizon = calibrating[0]["horizon"]
        plain = [r for r in plain_results["runs"] if r["agent"] == "mpq" and r["horizon"] == horizon]
        pairs = paired_runs(calibrating, plain)
        reports_success = results.get("reports_success", True)
        key, sign = ("test_episode_successes", 1) if reports_success else ("test_episode_costs", -1)
        gains = [sign * (float(a) - float(b)) for run, plain_run in pairs
                 for a, b in zip(run[key], plain_run[key], strict=True)]  # fmt: skip
        se = stdev(gains) / len(gains) ** 0.5
        cells = [calibration_cell(pooled_summary(list(side)), reports_success) for side in zip(*pairs, strict=True)]
        episodes = len(calibrating[0]["train_success"])
        digits = 2 if reports_success else 1
        gain = f"{mean(gains):+.{digits}f} ± {se:.{digits}f} ({mean(gains) / se:+.1f} s.e., {len(gains)} starts)"
        seeds = ("seeds " if len(pairs) > 1 else "seed ") + ", ".join(str(run["seed"]) for run, _ in pairs)
        lines.append(f"| {section.file_labels[name]}, {episodes} ({seeds}) | {cells[0]} | {cells[1]} | "
                     f"{gain} |")  # fmt: skip
    return lines


def calibration_table(section: Section, checked_episode: int = 10) -> list[str]:
    """The calibration experiment: a row per task, a column per agent (MPPI on each calibrated model as one of its
    own), and per run file the calibrated ranges' means against the real values and the prior after
    ``checked_episode`` episodes, with their k-step prediction error on fresh real episodes as a share of the
    prior's (``paper_experiments.validate_calibration``)."""
    header = ["task, H (seeds)"] + [column for _, column in CALIBRATION_COLUMNS]
    lines = ["Success ± s.e., mean cost (or the cost alone):", "", "| " + " | ".join(header) + " |",
             "|" + "---|" * len(header)]  # fmt: skip
    for name in section.files:
        results = json.loads((RESULTS / name / "results.json").read_text())
        by_agent = {label.partition(" H=")[0]: summary for label, summary in results["summary"].items()}
        by_agent["calibrated_mppi"] = by_agent["mpq_cal"]["calibrated_mppi"]
        horizon = next(label for label in results["summary"] if label.startswith("mpq_cal")).partition(" H=")[2]
        seeds = len(by_agent["mpq_cal"]["cost"])
        reports_success = results.get("reports_success", True)
        cells = [calibration_cell(by_agent.get(agent), reports_success) for agent, _ in CALIBRATION_COLUMNS]
        lines.append(f"| {section.file_labels[name]}, H = {horizon} ({seeds}) | " + " | ".join(cells) + " |")
    if not section.parameters:
        return lines + (["", *calibration_gains(section)] if section.compare else [])
    lines += ["", f"| run | parameter | real | prior | after {checked_episode} episodes (per seed) |", "|---|---|---|---|---|"]
    for name in section.files:
        results = json.loads((RESULTS / name / "results.json").read_text())
        runs = [r for r in results["runs"] if "calibration" in r]
        run_label = section.file_labels.get(name, results["args"]["env"].removeprefix("MPQ/").removesuffix("-v0"))
        after = [r["calibration"]["history"][min(checked_episode, len(r["calibration"]["history"])) - 1] for r in runs]
        for parameter, (low, high) in runs[0]["calibration"]["prior"].items():
            values = ", ".join(f"{entry[parameter + '_mean']:.3g}" for entry in after)
            lines.append(f"| {run_label} | {parameter} | {runs[0]['calibration']['true'][parameter]:.3g} | {low:.3g} "
                         f"to {high:.3g} | {values} |")  # fmt: skip
        validation = results.get("calibration_validation")
        if validation:  # some archived files have none
            shares = ", ".join(f"{share:.2g}" for share in validation["shares"].values())
            true_share = validation["true_share"] if validation["true_share"] > 1e-9 else 0  # 1e-30: rounding
            lines.append(f"| {run_label} | {validation['episodes']} fresh episodes' error / prior's | {true_share:.2g} | "
                         f"1 | {shares} |")  # fmt: skip
    return lines + (["", *calibration_gains(section)] if section.compare else [])


COST_CASES = {  # bench_learn_cost.py's cases, as the tables name them
    "pendulum": "PendulumSwingup",
    "ballincup": "BallInCupSparse",
    "fetch": "FetchPushBlock",
    "franka": "FrankaDrawerOpen",
    "invpend": "InvertedPendulum-v5",
    "hopper": "Hopper-v5",
}
COST_AGENTS = (("replay", "MPQ, replayed targets"), ("replan", "MPQ, re-planned (the paper's)"), ("mppi", "MPPI"),
               ("sac", "SAC"))  # fmt: skip


COST_FILES = ("learn_cost.json", "learn_cost_stock.json")  # the paper's tasks, the stock envs (results/learn_cost/)


def cost_table() -> list[str]:
    """ms per real step of a whole learn() (benchmarks/bench_learn_cost.py), and MPQ's over acting's in brackets."""
    runs = [run for name in COST_FILES for run in json.loads((RESULTS / "learn_cost" / name).read_text())["runs"]]
    cell = {(run["case"], run["agent"]): run for run in runs}
    agents = [(agent, name) for agent, name in COST_AGENTS if any(a == agent for _, a in cell)]
    lines = ["| task | " + " | ".join(name for _, name in agents) + " |", "|---" * (len(agents) + 1) + "|"]
    for case in dict.fromkeys(run["case"] for run in runs):
        cells = []
        for agent, _ in agents:
            run = cell.get((case, agent))
            ratio = f" ({run['ratio_to_acting']:.1f}x)" if run and agent in ("replay", "replan") else ""
            cells.append(f"{run['ms_per_step']:.0f}{ratio}" if run else "")
        lines.append(f"| {COST_CASES.get(case, case)} | " + " | ".join(cells) + " |")
    return lines


def learn_cost_readme(section: Section) -> list[str]:
    """The cost table is the README's (:func:`cost_table`); the section gives its command and machine."""
    return ["The table: [README.md](../README.md), \"What it costs\"."]


STOCK_ENVS = ["InvertedPendulum", "Reacher", "Pusher", "Hopper", "HalfCheetah"]  # stock_suite/<env>/results.json


def what_it_did(runs: list[dict]) -> str:
    """The test episodes' median length, and how far they went (x_position) or where the object or fingertip ended
    (Pusher's and Reacher's ``reward_dist``: minus its distance to the goal, first step -> last)."""
    lengths = [length for run in runs for length in run["test_episode_lengths"]]
    said = [f"{median(lengths):.0f} steps"]
    if "test_last_step_x_position" in runs[0]:
        starts_ends = [zip(run["test_first_step_x_position"], run["test_last_step_x_position"], strict=True) for run in runs]
        moved = [end - start for pairs in starts_ends for start, end in pairs]
        said.append(f"{median(moved):.2f} m forward")
    if "test_last_step_reward_dist" in runs[0]:
        first = median(-d for run in runs for d in run["test_first_step_reward_dist"])
        last = median(-d for run in runs for d in run["test_last_step_reward_dist"])
        said.append(f"{first:.2f} -> {last:.2f} m to the goal")
    return ", ".join(said)


def stock_runs(env: str) -> dict[str, list[dict]]:
    """The suite's runs of one env by agent, in seed order."""
    runs = json.loads((RESULTS / "stock_suite" / env / "results.json").read_text())["runs"]
    by_seed = sorted(runs, key=lambda run: run["seed"])
    return {agent: [run for run in by_seed if run["agent"] == agent] for agent in ("mpq", "sac", "mppi")}


def gain_over_sac(runs: dict[str, list[dict]], agent: str) -> tuple[float, float, int]:
    """An agent's test return minus SAC's, paired by seed and start (the seeds both ran): (mean, s.e., pairs)."""
    seeds = {r["seed"] for r in runs[agent]} & {r["seed"] for r in runs["sac"]}
    returns = {
        name: [[-cost for cost in run["test_episode_costs"]] for run in runs[name] if run["seed"] in seeds]
        for name in (agent, "sac")
    }
    return paired_gain(returns[agent], returns["sac"])


def stock_wins() -> str:
    """The README's cell: on how many of the suite's envs MPQ beats SAC by more than 2 standard errors."""
    gains = [gain_over_sac(stock_runs(env), "mpq") for env in STOCK_ENVS]
    wins = [env for env, (gain, se, _) in zip(STOCK_ENVS, gains, strict=True) if gain > 2 * se]
    seeds = min(len(stock_runs(env)["mpq"]) for env in STOCK_ENVS)
    return f"above SAC on {len(wins)} of {len(STOCK_ENVS)} by > 2 s.e. ({seeds} seeds)"


def stock_table(section: Section) -> list[str]:
    """Per stock env and agent: test return (minus the cost) over seeds, MPQ's and MPPI's gain over SAC paired by
    seed and start (± its standard error), what the test episodes did, seconds per seed, ms per real step of
    training (its two validation episodes in it)."""
    header = ["env, real steps", "agent", "test return (per seed)", "over SAC (± s.e.)", "test episodes (medians)",
              "s per seed", "ms per real step"]  # fmt: skip
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for env in STOCK_ENVS:
        by_agent = stock_runs(env)
        steps = STOCK_TASKS[f"{env}-v5"].steps
        for agent, agent_runs in by_agent.items():
            returns = [-r["test_cost"] for r in agent_runs]
            gain = "-"
            if agent != "sac":
                value, se, _ = gain_over_sac(by_agent, agent)
                gain = f"{value:+.1f} ± {se:.1f}"
            train_s = [r["train_wall_s"] for r in agent_runs if "train_wall_s" in r]
            per_seed = ", ".join(f"{v:.0f}" for v in returns)
            first = agent == next(iter(by_agent))
            cells = [f"{env}-v5, {steps:,}" if first else "", AGENT_NAMES[agent], f"{mean(returns):.1f} ({per_seed})", gain,
                     what_it_did(agent_runs), f"{median(r['wall_s'] for r in agent_runs):.0f}",
                     f"{1000 * median(train_s) / steps:.1f}" if train_s else "-"]  # fmt: skip
            lines.append("| " + " | ".join(cells) + " |")
    return lines


RENDERERS = {
    "stock": stock_table,
    "learn_cost_readme": learn_cost_readme,
    "calibration": calibration_table,
    "summary": summary_table,
    "curves": curves_table,
    "demo": demo_table,
    "bench": bench_table,
    "log": log_tail,
    "log_whole": log_whole,
}


def load_sections(path: Path = RESULTS / "sections.yml") -> tuple[list[Section], list[tuple[str, ...]]]:
    """The sections (their words, files and settings) and the README's rows, from the data file beside the results."""
    declared = yaml.safe_load(path.read_text())
    sections = []
    for entry in declared["sections"]:
        entry = dict(entry, machine=entry["machine"].format(**declared["machines"]))
        sections.append(Section(**{"commands": [], **entry}))
    return sections, [tuple(row) for row in declared["readme_rows"]]


SECTIONS, README_ROWS = load_sections()


def readme_table() -> str:
    lines = ["| task | agent | the paper | here |", "|---|---|---|---|"]
    for task, what, name, label, paper in README_ROWS:
        if name == "stock_suite":  # the suite's own table (docs/results/stock_suite/<env>/results.json)
            value = stock_wins()
        elif name == "demo":
            value = f"{mean(json.loads((RESULTS / 'demo' / 'results.json').read_text())['episode_costs'][label]):.1f}"
        else:
            results = json.loads((RESULTS / name / "results.json").read_text())
            summary = results["summary"][label]
            seeds = f"{len(summary['cost'])} seed{'s' if len(summary['cost']) > 1 else ''}"
            value = (
                f"{summary['won'] / summary['test_episodes']:.2f} ({summary['won']} / {summary['test_episodes']}, {seeds})"
                if results.get("reports_success", True)
                else f"{mean(summary['cost']):.1f} ({seeds})"  # an env with no info["is_success"]: its cost
            )
        lines.append(f"| {task} | {what} | {paper} | {value} |")
    return "\n".join(lines)


def with_readme_table(readme: str) -> str:
    for (start, end), table in ((README_MARKERS, readme_table()), (README_COST_MARKERS, "\n".join(cost_table()))):
        before, rest = readme.split(start)
        _, after = rest.split(end)
        readme = f"{before}{start}\n{table}\n{end}{after}"
    return readme


def render() -> str:
    lines = [
        "# Measured results",
        "",
        "Generated by `docs/make_results.py` from the files in `docs/results/`; each section gives the command and "
        "the machine: the Xeon box (480 MiB L3 per `lscpu`), an AMD EPYC box (32 MiB L3, CPU family 25 or 26) or the "
        "first EPYC box (8 MB L3); each 2 cores, 23-24 GiB, no GPU, Python 3.11.7, torch 2.13.0+cpu, one core per "
        "run. Test starts (seeds 2000 and up) are fixed and never used to choose settings; "
        "studies that choose use validation starts (seeds 1000 and up). Success: the share of all test episodes of "
        "all seeds, ± its standard error.",
    ]
    for section in SECTIONS:
        names = section.files + [name for name in section.compare if name not in section.files]
        commands = section.commands or as_value_loops(
            as_loops([command_of(name, section.then.get(name, section.then.get("*", {}))) for name in names])
        )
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
