"""Writes the benchmark page, docs/RESULTS.md, and the README's two tables (``--check``: exit 1 if they are not what
the files give) from committed result files: the archived runs (``results/archive/<name>/results.json``), the zoo's
re-run of their seed 0 (``results/<experiment>/seed0/``) and the benchmarks' outputs. The words, and which rows each
table has, are data: results/page.yml. Run: ``.venv/bin/python results/make_page.py``."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from sb3_mpq.evaluation import paired_gain  # noqa: E402
from sb3_mpq.zoo_plot import agents, run_args  # noqa: E402

ARCHIVE = ROOT / "results" / "archive"
PAGE, README = ROOT / "docs" / "RESULTS.md", ROOT / "README.md"
SPEC = yaml.safe_load((ROOT / "results" / "page.yml").read_text())
for section in SPEC["sections"]:  # a row's file defaults to its section's
    section["rows"] = [{"file": section.get("file"), **row} for row in section.get("rows", [])]


def archived(path: Path, agent: str, required: bool = True) -> dict | None:
    """One agent's test episodes in a runner's ``results.json``: ``costs`` (seeds, starts), ``successes`` (the same
    shape, None where the task reports none), ``seeds`` and ``wall_s``. ``agent`` is ``"<agent> H=<horizon>"`` as the
    runner named it, ``"mppi on <agent> H=<horizon>"`` MPPI on the models that agent calibrated, and in a demo's file
    (examples/pendulum_demo.py) one of its labels. None if the file has no such runs and ``required`` is False."""
    data = json.loads(path.read_text())
    if "episode_costs" in data:  # the demo's: every seed's starts in one list
        seeds = data["args"]["seeds"]
        costs = np.array(data["episode_costs"][agent], dtype=float).reshape(len(seeds), -1)
        return {"costs": costs, "successes": None, "seeds": seeds, "wall_s": []}
    calibrated, (kind, _, horizon) = agent.startswith("mppi on "), agent.removeprefix("mppi on ").partition(" H=")
    runs = sorted((r for r in data["runs"] if r["agent"] == kind and str(r["horizon"]) == horizon), key=lambda r: r["seed"])
    if not runs:
        return None if not required else sys.exit(f"results/page.yml: {path.parent} has no runs of {agent!r}")
    tests = [(r["calibration"], "mppi_test_") if calibrated else (r, "test_") for r in runs]
    return {
        "costs": np.array([test[f"{prefix}episode_costs"] for test, prefix in tests], dtype=float),
        "successes": np.array([t[f"{p}episode_successes"] for t, p in tests]) if data.get("reports_success", True) else None,
        "seeds": [r["seed"] for r in runs],
        "wall_s": [r["wall_s"] for r in runs],
    }


def same_starts(test: dict, old: dict, sign: int = 1) -> tuple[int, int, str]:
    """How many test starts of the zoo's seed 0 (``test``) end as the archived seed 0 did (the same cost and outcome),
    of how many, and the two runs' success rates (where the task reports none, mean costs times ``sign``)."""
    row = old["seeds"].index(0)
    costs, old_costs = np.array(test["episode_costs"]), old["costs"][row]
    same = np.isclose(costs, old_costs, rtol=1e-9, atol=0)
    rates = (sign * costs.mean(), sign * old_costs.mean())
    if old["successes"] is not None:
        same &= np.array(test["episode_successes"]) == old["successes"][row]
        rates = (np.mean(test["episode_successes"]), old["successes"][row].mean())
    return int(same.sum()), len(costs), "{:.2f} vs {:.2f}".format(*rates)


def zoo_cell(section: dict, row: dict) -> str:
    """The seed-0 column: the zoo's run of this row against the archived one, and where a file predates the code,
    against the earlier runner re-run at the zoo's code (``seed0/paper_experiments/<file>*/``)."""
    folder = ROOT / "results" / section["zoo"] / "seed0"
    runs = agents(folder, row.get("env", section["env"]), ["mpq", "mppi", "softq", "sac"], "test.json").get(row.get("zoo"), [])
    run = next((run for run in runs if run_args(run)["seed"] == 0), None)
    if run is None:
        return "-"
    test = json.loads((run / row.get("zoo_test", "test.json")).read_text())
    sign = -1 if section.get("returns") else 1
    same, n, rates = same_starts(test, archived(ARCHIVE / row["file"] / "results.json", row["agent"]), sign)
    reruns = sorted((folder / "paper_experiments").glob(f"{Path(row['file']).name}*/results.json"))
    rerun = next(filter(None, (archived(path, row["agent"], required=False) for path in reruns)), None)
    runner = " (the runner now: {}/{})".format(*same_starts(test, rerun)) if rerun else ""
    return f"{same}/{n}" if same == n else f"{same}/{n}, {rates}{runner}"


def gain_over(section: dict, row: dict) -> tuple[float, float, int] | None:
    """The row's test return over the section's ``versus`` agent in the same file, paired by seed and start."""
    if "versus" not in section or row["agent"] == section["versus"]:
        return None
    versus = archived(ARCHIVE / row["file"] / "results.json", section["versus"])["costs"]
    return paired_gain(-archived(ARCHIVE / row["file"] / "results.json", row["agent"])["costs"], -versus)


def success_cell(successes: np.ndarray | None) -> str:
    won, n = (int(successes.sum()), successes.size) if successes is not None else (0, 0)
    return f"{won / n:.2f} ± {np.sqrt(won / n * (1 - won / n) / n):.2f} ({won} / {n})" if n else "-"


def runs_table(section: dict) -> list[str]:
    rows = [(row, archived(ARCHIVE / row["file"] / "results.json", row["agent"])) for row in section["rows"]]
    value = "return" if section.get("returns") else "cost"
    columns = ["", "seeds"] + ["test success (± s.e.)"] * any(o["successes"] is not None for _, o in rows)
    columns += [f"mean test {value} (per seed)"] + [f"over {section.get('versus_name')} (± s.e.)"] * ("versus" in section)
    columns += ["s per seed"] * bool(section.get("wall_clock")) + ["seed 0 through the zoo: same starts"] * ("zoo" in section)
    columns += ["the paper"] * any("paper" in row for row, _ in rows)
    lines = ["| " + " | ".join(columns) + " |", "|---" * len(columns) + "|"]
    for row, outcome in rows:
        per_seed = -outcome["costs"].mean(axis=1) if value == "return" else outcome["costs"].mean(axis=1)
        cells = [row["label"], str(len(per_seed))]
        if "test success (± s.e.)" in columns:
            cells.append(success_cell(outcome["successes"]))
        seeds = f" ({', '.join(f'{v:.1f}' for v in per_seed)})" if len(per_seed) > 1 else ""
        cells.append(f"{per_seed.mean():.1f}{seeds}")
        if "versus" in section:
            gain = gain_over(section, row)
            cells.append(f"{gain[0]:+.1f} ± {gain[1]:.1f}" if gain else "-")
        if section.get("wall_clock"):
            cells.append(f"{np.mean(outcome['wall_s']):.0f}")
        if "zoo" in section:
            cells.append(zoo_cell(section, row))
        if "the paper" in columns:
            cells.append(row.get("paper", ""))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


BENCH_CASE = re.compile(r"(?:MPQ/)?(\S+?)(?:-v0)? \(([^)]+)\): E=(\d+) states x N=(\d+) samples x H=(\d+) env steps")
BENCH_LINE = re.compile(r"\s+(\d) thread\(s\): physics limit ([\d,]+) steps/s, planner ([\d,]+) steps/s \((\d+) %")
BENCH_FLAGS_SHOWN = re.compile(r"--(env|samples|horizon|states|dynamics|repeats|rounds|redraw-fraction) \S+")


def bench_table(section: dict) -> list[str]:
    """``make bench``'s log: per case (env, dynamics, states x samples x H, flags) the physics and planner rates."""
    rows, flags, title = {}, "", ""
    for line in (ARCHIVE / section["bench"]).read_text().splitlines():
        if line.startswith("### "):
            flags = " ".join(BENCH_FLAGS_SHOWN.sub("", line[4:]).replace("--", "").split())
        if case := BENCH_CASE.match(line):
            env, dynamics, states, samples, horizon = case.groups()
            title = f"{env} ({dynamics}), {states} x {samples} x H {horizon}" + (f", {flags}" if flags else "")
        if match := BENCH_LINE.match(line):
            rows.setdefault(title, []).append(match.groups())
    threads = " / ".join(run[0] for run in next(iter(rows.values())))
    lines = [f"| model, states x samples x H | physics limit (steps/s), {threads} threads | planner (steps/s) | share |",
             "|---|---|---|---|"]  # fmt: skip
    for title, runs in rows.items():
        _, limits, planners, shares = (" / ".join(column) for column in zip(*runs, strict=True))
        lines.append(f"| {title} | {limits} | {planners} | {shares} % |")
    return lines


def cost_table() -> list[str]:
    """ms per real step of a whole learn() (benchmarks/bench_learn_cost.py); MPQ's over acting's in brackets."""
    cost = SPEC["cost_table"]
    runs = [run for name in cost["files"] for run in json.loads((ARCHIVE / name).read_text())["runs"]]
    cell = {(run["case"], run["agent"]): run for run in runs}
    lines = ["| task | " + " | ".join(cost["agents"].values()) + " |", "|---" * (len(cost["agents"]) + 1) + "|"]
    for case in dict.fromkeys(run["case"] for run in runs):
        cells = []
        for agent in cost["agents"]:
            run = cell.get((case, agent))
            ratio = f" ({run['ratio_to_acting']:.1f}x)" if run and agent in cost["over_acting"] else ""
            cells.append(f"{run['ms_per_step']:.0f}{ratio}" if run else "")
        lines.append(f"| {cost['cases'][case]} | " + " | ".join(cells) + " |")
    return lines


def readme_value(file: str, agent: str) -> str:
    if file == "stock_suite":  # MPQ over SAC on how many envs, by more than 2 s.e.
        section = next(s for s in SPEC["sections"] if s.get("versus") and s.get("zoo") == "stock_suite")
        rows = [row for row in section["rows"] if row["agent"] == agent]
        gains = [gain_over(section, row) for row in rows]
        seeds = len(archived(ARCHIVE / rows[0]["file"] / "results.json", agent)["seeds"])
        return f"above SAC on {sum(g[0] > 2 * g[1] for g in gains)} of {len(gains)} by > 2 s.e. ({seeds} seeds)"
    outcome = archived(ARCHIVE / file / "results.json", agent)
    seeds = f"{len(outcome['seeds'])} seed{'s' * (len(outcome['seeds']) > 1)}"
    if outcome["successes"] is None:
        return f"{outcome['costs'].mean():.1f} ({seeds})"
    won, n = int(outcome["successes"].sum()), outcome["successes"].size
    return f"{won / n:.2f} ({won} / {n}, {seeds})"


def readme(text: str) -> str:
    results = ["| task | agent | the paper | here |", "|---|---|---|---|"]
    for task, what, file, agent, paper in SPEC["readme_rows"]:
        results.append(f"| {task} | {what} | {paper} | {readme_value(file, agent)} |")
    for marker, table in (("results table", results), ("cost table", cost_table())):
        start, end = f"<!-- {marker}: results/make_page.py -->", f"<!-- end of the {marker} -->"
        before, rest = text.split(start)
        text = f"{before}{start}\n" + "\n".join(table) + f"\n{end}{rest.split(end)[1]}"
    return text


def page() -> str:
    lines = ["# Benchmarks", "", SPEC["intro"].strip()]
    for section in SPEC["sections"]:
        lines += ["", f"## {section['title']}", "", section["text"].strip(), "", f"Machine: {section['machine']}."]
        lines += ["", "```bash", *section["commands"], "```", ""]
        if section["rows"]:
            lines += runs_table(section)
        elif "bench" in section:
            lines += bench_table(section)
        elif "include" in section:
            lines += ["```", *(ARCHIVE / section["include"]).read_text().strip().splitlines(), "```"]
        else:
            lines += ['The table: [README.md](../README.md), "What it costs".']
        if "figure" in section:
            lines += ["", f"![{section['title']}]({section['figure']})"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if docs/RESULTS.md or the README is out of date")
    args = parser.parse_args(argv)
    written = {PAGE: page(), README: readme(README.read_text())}
    for path, text in written.items():
        if args.check and path.read_text() != text:
            sys.exit(f"{path} is not what the result files give: run .venv/bin/python results/make_page.py")
        if not args.check:
            path.write_text(text)


if __name__ == "__main__":
    main()
