"""The docs users read: README at most 8 KB, the benchmark page (docs/RESULTS.md) one hardware line a section and no
history, both what the committed result files give (results/make_page.py), and the README's first example runs as
written."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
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
        [sys.executable, str(ROOT / "results" / "make_page.py"), "--check"], capture_output=True, text=True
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


@pytest.fixture
def make_page():
    sys.path.insert(0, str(ROOT / "results"))
    import make_page

    yield make_page
    sys.path.remove(str(ROOT / "results"))


def test_the_seed_0_column_counts_a_start_as_the_same_only_with_its_cost_and_outcome(make_page):
    archived = {"seeds": [1, 0], "costs": np.array([[9.0, 9.0, 9.0], [3.0, 4.0, 5.0]]),
                "successes": np.array([[False] * 3, [True, False, True]])}  # fmt: skip
    zoo = {"episode_costs": [3.0, 4.0, 5.0 + 1e-6], "episode_successes": [True, True, True]}
    assert make_page.same_starts(zoo, archived) == (1, 3, "1.00 vs 0.67")  # the 2nd start's outcome differs, the 3rd's cost
    archived["successes"] = None  # a task without successes: costs alone
    assert make_page.same_starts(zoo, archived)[:2] == (2, 3)


def test_a_page_row_naming_runs_the_file_does_not_have_says_which(make_page, tmp_path):
    (tmp_path / "results.json").write_text(json.dumps({"runs": [{"agent": "mpq", "horizon": 4, "seed": 0}]}))
    with pytest.raises(SystemExit, match="no runs of 'mpq H=8'"):
        make_page.archived(tmp_path / "results.json", "mpq H=8")
    assert make_page.archived(tmp_path / "results.json", "mpq H=8", required=False) is None
