"""The docs check: README.md and docs/ say what the code and the committed results say.

- every generated block (results tables, findings, the CLI's help) equals what its command
  prints from the committed results in docs/results/, so a number changed by hand fails;
- the committed results are what the experiments give: the main job is re-run whole and
  compared byte for byte, every other experiment on its first trajectories, row by row, and
  each summary's means and standard deviations are recomputed from its runs;
- every fenced command of README.md runs (with small arguments), every relative link in
  README.md and docs/ resolves, and the reference pages carry no dates or history;
- every ``file::item`` that docs/paper-map.md names exists.
"""

from __future__ import annotations

import csv
import functools
import io
import os
import re
import shlex
import subprocess
import sys
import venv
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python" / "tools"))

import regenerate_docs as docs  # noqa: E402

README = ROOT / "README.md"
REFERENCE_PAGES = [
    README,
    *sorted((ROOT / "docs").glob("*.md")),
    ROOT / "assets" / "weights" / "README.md",
]
ALL_PAGES = [*REFERENCE_PAGES, *sorted((ROOT / "docs" / "record").rglob("*.md"))]


def test_every_generated_block_is_what_its_command_prints() -> None:
    assert docs.stale() == [], "run `python python/tools/regenerate_docs.py`"


def test_a_number_changed_by_hand_is_found(tmp_path: Path) -> None:
    text = README.read_text()
    m = docs.MARKER.search(text)
    assert m is not None and m.group(2) == "table3"
    edited = text.replace(m.group(3), re.sub(r"\d", "7", m.group(3), count=1), 1)
    assert edited != text
    assert docs.render(edited, {}) == text


def test_the_main_job_reproduces_its_committed_results(tmp_path: Path) -> None:
    docs.run_experiment("main", tmp_path)
    for name in docs.MAIN_FILES:
        assert (tmp_path / name).read_bytes() == (docs.RESULTS / "main" / name).read_bytes(), name


@pytest.mark.parametrize("experiment", [s for s in docs.EXPERIMENTS if s != "main"])
def test_each_experiment_reproduces_its_first_trajectories(experiment: str, tmp_path: Path) -> None:
    docs.run_experiment(experiment, tmp_path, trajectories=2)
    with (tmp_path / "runs.csv").open(newline="") as f:
        fresh = list(csv.DictReader(f))
    committed = {
        (r["case"], r["controller"], r["trajectory"]): r for r in docs.load_runs(experiment)
    }
    assert fresh
    for row in fresh:
        assert row == committed[(row["case"], row["controller"], row["trajectory"])]


@pytest.mark.parametrize("experiment", list(docs.EXPERIMENTS))
def test_each_summary_is_the_statistics_of_its_runs(experiment: str) -> None:
    runs = docs.load_runs(experiment)
    summary = docs.load(experiment)
    seed = docs.EXPERIMENTS[experiment].get("seed", 0)
    assert summary["trajectories"] == 50 and summary["seed"] == seed
    assert summary["status"] == "complete" and summary["runs_completed"] == summary["runs_planned"]
    for case in summary["cases"]:
        for c in case["controllers"]:
            rows = [
                r for r in runs if r["case"] == case["case"] and r["controller"] == c["controller"]
            ]
            ok = np.array([float(r["rms_tool_error_m"]) for r in rows if r["status"] == "ok"])
            assert len(rows) == c["runs"] == 50
            assert len(rows) - len(ok) == c["diverged"]
            assert sum(int(r["saturated_steps"]) > 0 for r in rows) == c["runs_with_saturation"]
            if not len(ok):
                assert c["rms_tool_error"] is None
                continue
            np.testing.assert_allclose(c["rms_tool_error"]["mean"], ok.mean(), rtol=1e-12)
            # the summary's convention: the sample std of a single value is 0
            std = ok.std(ddof=1) if len(ok) > 1 else 0.0
            np.testing.assert_allclose(c["rms_tool_error"]["std"], std, rtol=1e-9)


def test_readme_is_short() -> None:
    assert len(README.read_text().splitlines()) <= 150


def fenced(text: str) -> list[tuple[str, str]]:
    """Every fenced block of ``text``: (language, body)."""
    return re.findall(r"^```(\w*)\n(.*?)^```", text, re.S | re.M)


#: How the docs check runs each shell command of README.md: with small arguments where the full
#: command takes minutes (the main job's whole run is checked above), or not at all where this
#: check is itself part of it.
SMALL = {
    "cargo run --release -p idlearn-cli -- bench": "--cases 1 --trajectories 1",
    "python -m idlearn bench --cases 2 --trajectories 10": None,
}
RUN_BY_ITSELF = {"bash scripts/test.sh": "the command this check runs in"}


def readme_commands() -> list[str]:
    commands = []
    for language, body in fenced(README.read_text()):
        if language in ("", "sh", "bash", "console"):
            commands += [line.split("  #")[0].strip() for line in body.splitlines() if line.strip()]
    return commands


def test_every_readme_command_runs(tmp_path: Path) -> None:
    commands = readme_commands()
    assert commands, "README.md has no fenced command"
    env = {**os.environ, "CARGO_TERM_QUIET": "true"}
    pip_venv = None
    for command in commands:
        if command in RUN_BY_ITSELF:
            continue
        argv = shlex.split(command)
        if argv[:2] == ["pip", "install"]:
            # into a fresh environment of its own, as a user would, reusing the test build
            pip_venv = tmp_path / "venv"
            venv.create(pip_venv, with_pip=True, system_site_packages=True)
            argv = [str(pip_venv / "bin" / "python"), "-m", *argv]
        elif argv[0] == "python":
            argv[0] = str(pip_venv / "bin" / "python") if pip_venv else sys.executable
        if SMALL.get(command):
            argv += shlex.split(SMALL[command])
        if "bench" in argv and "--out" not in argv:
            argv += ["--out", str(tmp_path / "results")]
        done = subprocess.run(
            argv, cwd=ROOT, capture_output=True, text=True, timeout=900, env=env, check=False
        )
        assert done.returncode == 0, f"`{command}` failed:\n{done.stderr[-3000:]}"


def test_every_readme_python_block_runs() -> None:
    blocks = [body for language, body in fenced(README.read_text()) if language == "python"]
    assert blocks
    for body in blocks:
        out = io.StringIO()
        namespace: dict[str, object] = {"print": functools.partial(print, file=out)}
        exec(compile(body, "README.md", "exec"), namespace)
        assert out.getvalue()


LINK = re.compile(r"\]\(([^)\s]+)\)")


@pytest.mark.parametrize("page", ALL_PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page: Path) -> None:
    text = re.sub(r"^```.*?^```", "", page.read_text(), flags=re.S | re.M)
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        resolved = (page.parent / path).resolve() if path else page
        assert resolved.exists(), f"{page.relative_to(ROOT)} links to a missing {target}"
        if anchor and resolved.suffix == ".md":
            assert anchor in anchors(resolved), (
                f"{page.relative_to(ROOT)}: no heading #{anchor} in {path}"
            )


def anchors(page: Path) -> set[str]:
    """GitHub's heading anchors of a Markdown page."""
    out = set()
    for heading in re.findall(r"^#+ (.+)$", page.read_text(), re.M):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        out.add(slug)
    return out


HISTORY = re.compile(
    r"\b20\d\d-\d\d-\d\d\b|\b(Intel|AMD|EPYC|Xeon)\b|previous model|that day|this session",
)


@pytest.mark.parametrize("page", REFERENCE_PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_reference_pages_carry_no_dates_or_history(page: Path) -> None:
    found = HISTORY.findall(page.read_text())
    assert not found, f"{page.relative_to(ROOT)} names {found}: that belongs in docs/record/"


@pytest.mark.parametrize("page", ALL_PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_path_outside_the_repository(page: Path) -> None:
    assert "shared/" not in page.read_text()


ITEM = re.compile(r"`((?:crates|python)/[\w/.-]+\.(?:rs|py))::([\w:]+)`")


def test_every_item_of_the_paper_map_exists() -> None:
    text = (ROOT / "docs" / "paper-map.md").read_text()
    items = ITEM.findall(text)
    assert len(items) >= 20
    for path, item in items:
        source = (ROOT / path).read_text()
        for name in item.split("::"):
            defined = (
                rf"\b(fn|struct|enum|trait|type|const|mod|impl|def|class)\s+{name}\b"
                rf"|^\s*{name}\s*[=:(]"
            )
            assert re.search(defined, source, re.M), (
                f"docs/paper-map.md: {path} defines no `{name}`"
            )


def test_the_ladder_ends_at_the_shipped_defaults() -> None:
    # the paper's recipe with every departure switched on is the shipped recipe: its runs are
    # the main job's, row for row
    assert docs.load_runs("ladder-to-model") == docs.load_runs("main")
    assert docs.EXPERIMENTS["ladder-to-model"]["preset"] == "paper"
