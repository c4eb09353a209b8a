"""The docs users read: README at most 8 KB, RESULTS.md one hardware line a section and no history, both what the
committed result files give (docs/make_results.py), and the README's first example runs as written."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_readme_is_short_and_results_say_what_was_measured_not_when():
    """The README fits 8 KB; each section of RESULTS.md names its hardware in one line, and no section tells the
    history of a number (dates, commits): that goes in the commit messages."""
    assert (ROOT / "README.md").stat().st_size <= 8 * 1024
    sections = (ROOT / "docs" / "RESULTS.md").read_text().split("\n## ")[1:]
    assert sections
    for section in sections:
        title = section.splitlines()[0]
        assert len(re.findall(r"^Machine: ", section, flags=re.MULTILINE)) == 1, title
        assert not re.search(r"\b20\d\d-\d\d-\d\d\b", section), f"{title}: a date"
        assert not re.search(r"\b[0-9a-f]{7,40}\b|git show", section), f"{title}: a commit"


def test_results_are_generated_from_the_result_files():
    checked = subprocess.run(
        [sys.executable, str(ROOT / "docs" / "make_results.py"), "--check"], capture_output=True, text=True
    )
    assert checked.returncode == 0, checked.stderr


def test_every_local_link_in_the_docs_exists():
    for page in [ROOT / "README.md", *(ROOT / "docs").glob("*.md")]:
        for target in re.findall(r"\]\(([^)#]+)\)", page.read_text()):
            if not target.startswith("http"):
                assert (page.parent / target).exists(), f"{page.name} links to {target}"


def test_the_readme_example_runs(tmp_path):
    example = re.search(r"## First example\n\n```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    example = example.replace("learn(4_000", "learn(50")  # the same calls, a shorter run
    subprocess.run([sys.executable, "-c", example], cwd=tmp_path, check=True, timeout=300)
    assert (tmp_path / "mpq_pendulum.zip").is_file()


def test_runs_that_differ_in_planner_options_read_as_one_loop_that_expands_to_each_command():
    sys.path.insert(0, str(ROOT / "docs"))
    from make_results import as_loops

    base = ".venv/bin/python examples/paper_experiments.py fig3 --env MPQ/BallInCupSparse-v0 --agents mppi"
    commands = [
        f"{base} --planner-kwargs '{{\"clip_samples\": false}}' --out runs/options/unclipped",
        f"{base} --planner-kwargs '{{\"noise_filter\": [0.25, 0.8, 0.0]}}' --out runs/options/filtered",
        f"{base} --horizons 8 --out runs/other",  # no planner options: as it is
    ]
    loop, other = as_loops(commands)
    assert other == commands[2] and loop.startswith("for run in ")
    expanded = subprocess.run(["bash", "-c", loop.replace("do .venv/bin/python", "do echo .venv/bin/python")],
                              capture_output=True, text=True, check=True).stdout.splitlines()  # fmt: skip
    assert expanded == [command.replace("'", "") for command in commands[:2]]  # the shell's words, unquoted


def test_runs_that_differ_in_one_number_read_as_one_loop_over_it_that_expands_to_each_command():
    sys.path.insert(0, str(ROOT / "docs"))
    from make_results import as_value_loops

    base = ".venv/bin/python examples/paper_experiments.py fig3 --env MPQ/BallInCupSparse-v0 --agents mppi --seeds 0"
    steps = [f"{base} --env-kwargs '{{\"control_step\": {step}}}' --episodes 10 --out runs/study/dt{step}"
             for step in ("0.02", "0.05")]  # fmt: skip
    # the 5 of --eval-every stays as it is: only where the commands differ is the loop's variable
    substeps = [f"{base} --model-env-kwargs '{{\"model_substeps\": {n}}}' --eval-every 5 --out runs/s{n}_task"
                for n in ("20", "10", "5")]  # fmt: skip
    commands = steps + substeps + [f"{base} --episodes 20 --out runs/other"]  # another run: as it is
    step_loop, substep_loop, other = as_value_loops(commands)
    assert other == commands[-1] and step_loop.startswith("for value in 0.02 0.05; do ")
    assert substep_loop.startswith("for value in 20 10 5; do ")
    for loop, looped in ((step_loop, steps), (substep_loop, substeps)):
        expanded = subprocess.run(["bash", "-c", loop.replace("do .venv/bin/python", "do echo .venv/bin/python")],
                                  capture_output=True, text=True, check=True).stdout.splitlines()  # fmt: skip
        assert expanded == [command.replace("'", "") for command in looped]  # the shell's words, unquoted


def test_a_task_judged_at_its_last_step_counts_the_episodes_that_reached_success_and_lost_it(tmp_path, monkeypatch):
    sys.path.insert(0, str(ROOT / "docs"))
    import make_results

    runs = tmp_path / "study" / "runs"
    runs.mkdir(parents=True)
    for seed, (first, won) in enumerate([([12, -1, 30], [True, False, False]), ([5, 40, -1], [False, True, False])]):
        run = {"agent": "mpq", "horizon": 10, "test_first_success_steps": first, "test_episode_successes": won}
        (runs / f"mpq_h10_seed{seed}.json").write_text(make_results.json.dumps(run))
    (runs / "mpq_h1_seed0.json").write_text('{"agent": "mpq", "horizon": 1, "test_episode_successes": [true]}')
    monkeypatch.setattr(make_results, "RESULTS", tmp_path)
    # seed 0: 2 reached, 1 of them lost; seed 1: 2 reached, 1 lost. A run without first-success steps: no entry.
    assert make_results.reached_and_lost("study") == {"mpq H=10": [4, 2]}


def test_the_readme_table_gives_a_cost_where_the_env_reports_no_success(tmp_path, monkeypatch):
    sys.path.insert(0, str(ROOT / "docs"))
    import make_results

    for name, reports_success in (("sparse", True), ("stock", False)):
        summary = {"mpq H=10": {"won": 3, "test_episodes": 10, "cost": [40.0, 50.0]}}
        (tmp_path / name).mkdir()
        (tmp_path / name / "results.json").write_text(
            make_results.json.dumps({"reports_success": reports_success, "summary": summary})
        )
    monkeypatch.setattr(make_results, "RESULTS", tmp_path)
    rows = [("Task", "MPQ", name, "mpq H=10", "") for name in ("sparse", "stock")]
    monkeypatch.setattr(make_results, "README_ROWS", rows)
    assert make_results.readme_table().splitlines()[2:] == [
        "| Task | MPQ |  | 0.30 (3 / 10, 2 seeds) |",
        "| Task | MPQ |  | 45.0 (2 seeds) |",  # Pusher's success is always 0: the mean cost tells
    ]


def test_mpq_with_and_without_calibration_is_compared_seed_by_seed_and_start_by_start(tmp_path, monkeypatch):
    sys.path.insert(0, str(ROOT / "docs"))
    import make_results

    def write(name: str, agent: str, successes_by_seed: list[list[bool]]) -> None:
        runs = [{"agent": agent, "horizon": 10, "seed": seed, "train_success": [0.0] * 30, "test_cost": float(seed),
                 "test_episode_successes": successes} for seed, successes in enumerate(successes_by_seed)]  # fmt: skip
        (tmp_path / name).mkdir()
        (tmp_path / name / "results.json").write_text(make_results.json.dumps({"runs": runs}))

    write("calibrating", "mpq_cal", [[True, True, False], [True, False, True]])
    # starts 2 and 4 won only calibrating; seed 2 is not calibrated, so it stays out of both cells
    write("plain", "mpq", [[True, False, False], [False, False, True], [True, True, True]])
    monkeypatch.setattr(make_results, "RESULTS", tmp_path)
    section = make_results.Section(title="t", text="", machine="", commands=[], compare={"calibrating": "plain"},
                                   file_labels={"calibrating": "Task"})  # fmt: skip
    row = make_results.calibration_gains(section)[-1]
    # 4 of 6 against 2 of 6 (binomial s.e. 0.19 each), costs 0 and 1; gains [0, 1, 0, 1, 0, 0]: s.e. sqrt(4/15 / 6)
    assert row.startswith("| Task, 30 (seeds 0, 1) | 0.67 ± 0.19, 0.5 | 0.33 ± 0.19, 0.5 | +0.33 ± 0.21 (+1.6 s.e., 6 starts)")
    write("fewer_seeds", "mpq", [[True, False, False]])
    section.compare = {"calibrating": "fewer_seeds"}
    with pytest.raises(SystemExit, match=r"seeds \[1\] calibrated but not run without"):
        make_results.calibration_gains(section)
