"""The docs check: README.md and docs/ say what the code and the committed results say.

- every generated block (results tables, findings, the UR5 profile, the CLI's help) equals
  what its template prints filled from the committed results in docs/results/ (and from the
  ``idlearn`` binary built here), so a number changed by hand fails; the blocks found on the
  pages are those the generator places, so a block deleted and typed over fails too;
- the committed results are what the experiments give: the main job is re-run whole and
  compared byte for byte, every other experiment on a spread part of its runs (1/25 of them,
  late trajectories included), row by row, and every statistic of each summary (means, spreads,
  final errors, improvements, wins and the Wilcoxon test) is recomputed from its runs;
- the numbers the prose states outside the blocks (the README's floor ratio and I-SSGPR
  ranking, the ladder's last rung) are those of the pages they come from;
- every fenced command of README.md runs (with small arguments), every relative link in
  README.md and docs/ resolves, and the reference pages carry no dates or history;
- every ``file::item`` that docs/paper-map.md names exists.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import math
import os
import re
import shlex
import subprocess
import sys
import venv
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import scipy.stats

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
#: An experiment other than the main job is re-run on part k of this many: two trajectories of
#: each of its cases for 50 a case; one for a break point, whose sweeps hold 17 experiments of
#: the costliest runs (the UR5e's 2500 steps, the learned controller's minibatch steps).
PARTS = 25
BREAK_POINT_PARTS = 50


def parts_of(experiment: str) -> int:
    """How many parts ``experiment`` is cut into for its re-run."""
    return BREAK_POINT_PARTS if experiment in docs.break_points.experiments() else PARTS


@pytest.fixture(scope="module")
def idlearn_binary() -> Path:
    """The ``idlearn`` binary of this tree, built now, whose ``--help`` the CLI block must
    show: the build of the README's ``cargo run --release -p idlearn-cli`` (the same
    features, so whichever of the two comes first builds it for both)."""
    done = subprocess.run(
        ["cargo", "build", "--release", "--locked", "-p", "idlearn-cli", "--message-format=json"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1800,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    executables = [
        message["executable"]
        for message in map(json.loads, done.stdout.splitlines())
        if message.get("reason") == "compiler-artifact" and message.get("executable")
    ]
    (binary,) = [Path(e) for e in executables if Path(e).name == "idlearn"]
    return binary


def pages() -> dict[str, str]:
    return {str(p.relative_to(ROOT)): p.read_text() for p in docs.documents()}


def test_every_generated_block_is_what_its_command_prints(idlearn_binary: Path) -> None:
    assert docs.stale(idlearn_binary) == [], "run `python python/tools/regenerate_docs.py`"


def test_a_number_changed_by_hand_is_found() -> None:
    text = README.read_text()
    m = docs.MARKER.search(text)
    assert m is not None and m.group(2) == "table3"
    edited = text.replace(m.group(3), re.sub(r"\d", "7", m.group(3), count=1), 1)
    assert edited != text
    assert docs.render(edited, {}) == text


def test_the_pages_hold_the_generators_blocks() -> None:
    assert docs.misplaced(pages()) == []
    placed = {name for names in docs.PAGES.values() for name in names}
    assert placed == set(docs.BLOCKS)
    # one template a block or one a block shares with another arm's (`TEMPLATE_OF`), every one
    # in use, and the shared parts (`_cells.md`) besides
    templates = {p.stem for p in docs.TEMPLATES.glob("*.md") if not p.name.startswith("_")}
    assert templates == {docs.TEMPLATE_OF.get(name, name) for name in docs.BLOCKS}


def test_a_block_deleted_and_typed_over_is_found() -> None:
    text = README.read_text()
    (findings,) = [m for m in docs.MARKER.finditer(text) if m.group(2) == "findings"]
    typed = text.replace(findings.group(0), findings.group(3).replace("249", "250"))
    # nothing rewrites the typed text; the missing marker is what finds it
    assert docs.render(typed, {}) == typed
    assert docs.misplaced({**pages(), "README.md": typed}) == [
        "README.md has the blocks ['table3'], not ['table3', 'findings']"
    ]


def test_a_rerun_resumes_from_an_experiment_and_refuses_unknown_names() -> None:
    every = list(docs.EXPERIMENTS)
    assert docs.experiments_to_run([]) == every
    assert docs.experiments_to_run([], every[3]) == every[3:]
    assert docs.experiments_to_run(["ur10", "main", "panda"], "main") == ["main", "panda"]
    with pytest.raises(SystemExit, match="unknown experiment nonesuch"):
        docs.experiments_to_run(["main", "nonesuch"])
    with pytest.raises(SystemExit, match="--from ur10: not among"):
        docs.experiments_to_run(["main", "panda"], "ur10")


def test_the_main_job_reproduces_its_committed_results(tmp_path: Path) -> None:
    docs.run_experiment("main", tmp_path)
    for name in docs.MAIN_FILES:
        assert (tmp_path / name).read_bytes() == (docs.RESULTS / "main" / name).read_bytes(), name


def part_of(experiment: str) -> int:
    """The part of ``experiment`` the check re-runs: fixed by its name (not Python's salted
    hash), spread over the experiments."""
    return zlib.crc32(experiment.encode()) % parts_of(experiment)


def settings(summary: dict[str, Any]) -> dict[str, Any]:
    """What a summary records of how it was run (robot, weights, parameters, profile, cases),
    not of which runs or what they gave."""
    counts = ("status", "runs_planned", "runs_completed", "part", "cases")
    return {
        **{k: v for k, v in summary.items() if k not in counts},
        "cases": [{k: v for k, v in c.items() if k != "controllers"} for c in summary["cases"]],
    }


@pytest.mark.parametrize("experiment", [s for s in docs.EXPERIMENTS if s != "main"])
def test_each_experiment_reproduces_a_spread_part_of_its_runs(
    experiment: str, tmp_path: Path
) -> None:
    k, parts = part_of(experiment), parts_of(experiment)
    docs.run_experiment(experiment, tmp_path, part=(k, parts))
    with (tmp_path / "runs.csv").open(newline="") as f:
        fresh = list(csv.DictReader(f))
    committed = docs.load_runs(experiment)
    by_run = {(r["case"], r["controller"], r["trajectory"]): r for r in committed}
    # every 25th (50th) run of the plan from the k-th: trajectories k and k + 25 (k alone) of
    # each case and controller
    assert len(fresh) * parts == len(committed)
    assert {int(r["trajectory"]) for r in fresh} == set(range(k, 50, parts))
    for row in fresh:
        assert row == by_run[(row["case"], row["controller"], row["trajectory"])]
    fresh_summary = json.loads((tmp_path / "summary.json").read_text())
    assert settings(fresh_summary) == settings(docs.load(experiment))


@functools.cache
def t_quantile(df: int) -> float:
    """Student's t 0.975 quantile with ``df`` degrees of freedom, by scipy (the half-width of
    the 95 % interval of a mean is this times ``s / sqrt(n)``)."""
    return float(scipy.stats.t.ppf(0.975, df))


def summary_of(values: np.ndarray) -> dict[str, Any] | None:
    """The statistics ``controllers::Summary`` gives of ``values``: the sample std and
    variance (``n - 1``; 0 for one value) and Student's t interval of the mean (none for one
    value)."""
    if not len(values):
        return None
    n, mean = len(values), values.mean()
    std = values.std(ddof=1) if n > 1 else 0.0
    half = t_quantile(n - 1) * std / np.sqrt(n) if n > 1 else None
    low, high = (mean - half, mean + half) if half is not None else (None, None)
    return {
        "n": n,
        "mean": mean,
        "std": std,
        "variance": std**2,
        "min": values.min(),
        "max": values.max(),
        "median": np.median(values),
        "ci95_low": low,
        "ci95_high": high,
    }


def assert_summary(recorded: dict[str, Any] | None, expected: dict[str, Any] | None) -> None:
    if expected is None or recorded is None:
        assert recorded == expected
        return
    assert set(recorded) == set(expected)
    assert recorded["n"] == expected["n"]
    assert (recorded["min"], recorded["max"]) == (expected["min"], expected["max"])
    for key in ("mean", "median"):
        np.testing.assert_allclose(recorded[key], expected[key], rtol=1e-12, err_msg=key)
    # the spreads sum squares, the interval inverts a distribution: looser
    for key in ("std", "variance", "ci95_low", "ci95_high"):
        if expected[key] is None:
            assert recorded[key] is None, key
        else:
            np.testing.assert_allclose(recorded[key], expected[key], rtol=1e-9, err_msg=key)


def wilcoxon(x: np.ndarray, y: np.ndarray) -> dict[str, Any] | None:
    """The two-sided signed-rank test as ``controllers::statistics::wilcoxon`` defines it, by
    scipy: zero differences dropped, exact for at most 50 pairs without tied ``|d|``, else the
    normal approximation with the tie-corrected variance, no continuity correction."""
    keep = x != y
    x, y = x[keep], y[keep]
    if not len(x):
        return None
    exact = len(x) <= 50 and len(np.unique(np.abs(x - y))) == len(x)
    result = scipy.stats.wilcoxon(
        x, y, zero_method="wilcox", correction=False, method="exact" if exact else "asymptotic"
    )
    return {"n": len(x), "statistic": result.statistic, "p_value": result.pvalue, "exact": exact}


def assert_supervision(recorded: dict[str, Any] | None, rows: list[dict[str, str]]) -> None:
    """A controller's supervisor summary against its ``runs.csv`` rows: the runs tripped, the
    trips, the steps in fallback and the runs each bound tripped in."""
    if "supervisor_trips" not in rows[0]:
        assert recorded is None
        return
    assert recorded is not None
    trips = [int(r["supervisor_trips"]) for r in rows]
    assert recorded["runs_tripped"] == sum(t > 0 for t in trips)
    assert recorded["trips"] == sum(trips)
    assert recorded["fallback_steps"] == sum(int(r["supervisor_fallback_steps"]) for r in rows)
    for bound in ("slew", "model", "tracking"):
        tripped = sum(bound in r["supervisor_bounds"].split("+") for r in rows)
        assert recorded[bound] == tripped, bound
    # the first trip is where there was one
    assert all(
        (r["supervisor_first_trip_step"] == "") == (t == 0)
        for r, t in zip(rows, trips, strict=True)
    )


@pytest.mark.parametrize("experiment", list(docs.EXPERIMENTS))
def test_each_summary_is_the_statistics_of_its_runs(experiment: str) -> None:
    runs = docs.load_runs(experiment)
    summary = docs.load(experiment)
    seed = docs.EXPERIMENTS[experiment].get("seed", 0)
    assert summary["trajectories"] == 50 and summary["seed"] == seed
    assert summary["status"] == "complete" and summary["runs_completed"] == summary["runs_planned"]
    assert summary["runs_planned"] == len(runs)
    for case in summary["cases"]:
        mine = [r for r in runs if r["case"] == case["case"]]

        def ok(kind: str, metric: str, rows: list[dict[str, str]] = mine) -> dict[int, float]:
            """``metric`` of each run of ``kind`` that finished, by trajectory."""
            return {
                int(r["trajectory"]): float(r[metric])
                for r in rows
                if r["controller"] == kind and r["status"] == "ok"
            }

        kinds = [c["controller"] for c in case["controllers"]]
        for c in case["controllers"]:
            rows = [r for r in mine if r["controller"] == c["controller"]]
            finished = [r for r in rows if r["status"] == "ok"]
            assert len(rows) == c["runs"] == 50
            statuses = [r["status"] for r in rows]
            assert statuses.count("diverged") == c["diverged"]
            assert statuses.count("protective_stop") == c.get("protective_stops", 0)
            assert len(rows) - len(finished) == c["diverged"] + c.get("protective_stops", 0)
            assert_supervision(c.get("supervision"), rows)
            assert sum(int(r["saturated_steps"]) > 0 for r in finished) == c["runs_with_saturation"]
            for metric, column in (
                ("rms_tool_error", "rms_tool_error_m"),
                ("final_tool_error", "final_tool_error_m"),
                ("rms_joint_error", "rms_joint_error_rad"),
            ):
                values = np.array(list(ok(c["controller"], column).values()))
                assert_summary(c[metric], summary_of(values))
            joints = [f"rms_joint_error_rad_{j}" for j in summary["joint_names"]]
            per_joint = [
                summary_of(np.array(list(ok(c["controller"], j).values()))) for j in joints
            ]
            per_joint = [s for s in per_joint if s is not None]
            for recorded, expected in zip(c["rms_joint_errors"], per_joint, strict=True):
                assert_summary(recorded, expected)
            if c["controller"] == "backstepping" or "backstepping" not in kinds:
                assert c["improvement_percent"] is None and c["against_backstepping"] is None
                continue
            # paired with backstepping on the trajectories both finished
            errors = ok(c["controller"], "rms_tool_error_m")
            baseline = ok("backstepping", "rms_tool_error_m")
            if not baseline:
                # every backstepping run lost (stopped): nothing to pair with or improve on
                assert c["against_backstepping"] is None and c["improvement_percent"] is None
                continue
            both = sorted(set(errors) & set(baseline))
            x, y = np.array([errors[t] for t in both]), np.array([baseline[t] for t in both])
            paired = c["against_backstepping"]
            assert (paired["n"], paired["wins"]) == (len(both), int((x < y).sum()))
            expected = wilcoxon(x, y)
            if expected is None or paired["wilcoxon"] is None:
                assert paired["wilcoxon"] == expected
            else:
                assert paired["wilcoxon"]["n"] == expected["n"]
                assert paired["wilcoxon"]["exact"] == expected["exact"]
                assert paired["wilcoxon"]["statistic"] == expected["statistic"]
                np.testing.assert_allclose(
                    paired["wilcoxon"]["p_value"], expected["p_value"], rtol=1e-9
                )
            mine_mean = np.mean(list(errors.values())) if errors else None
            if mine_mean is None:
                assert c["improvement_percent"] is None
            else:
                # (1 - mine / backstepping) · 100 on the means over every finished run
                improvement = (1 - mine_mean / np.mean(list(baseline.values()))) * 100
                np.testing.assert_allclose(c["improvement_percent"], improvement, rtol=1e-12)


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


def prose(page: Path) -> str:
    """``page`` outside its generated blocks, its lines joined (a sentence may wrap)."""
    return " ".join(docs.MARKER.sub("", page.read_text()).split())


def test_the_readme_floor_ratio_is_the_performance_pages() -> None:
    (said,) = re.findall(r"the main job runs at about ([\d.]+) times its floor", prose(README))
    performance = prose(ROOT / "docs" / "performance.md")
    (measured,) = re.findall(r"the main job runs at ([\d.]+) times its floor", performance)
    assert docs.sig(float(measured), 2) == said
    # the performance page's figure is the record's newest measurement of the main job
    record = (ROOT / "docs" / "record" / "performance.md").read_text()
    newest = re.search(r"^\| main job \| \d+ \| [\d.]+ s \| .*? s \| ([\d.]+) \(", record, re.M)
    assert newest is not None and newest.group(1) == measured


ISSGPR_KINDS = ("backstepping", "learned", "observer", "issgpr")


def issgpr_table() -> dict[str, dict[str, str]]:
    """The lab record's Table III of the I-SSGPR example: case → controller → its mean, in mm
    as the table prints it."""
    text = (ROOT / "docs" / "record" / "custom-controllers.md").read_text()
    header = "| case | " + " | ".join(ISSGPR_KINDS) + " | issgpr impr. |"
    rows: dict[str, dict[str, str]] = {}
    for line in text[text.index(header) :].splitlines()[2:]:
        if not line.startswith("|"):
            break
        case, *cells, _ = (c.strip() for c in line.strip("|").split("|"))
        rows[case] = {k: cell.split(" ± ")[0] for k, cell in zip(ISSGPR_KINDS, cells, strict=True)}
    return rows


def test_the_issgpr_ranking_is_its_tables() -> None:
    table = issgpr_table()
    main, baselines = docs.cases_of(docs.load("main")), docs.cases_of(docs.load("baselines"))
    assert list(table) == list(main)
    for name, row in table.items():
        # the table's built-ins are the committed results, at the table's decimals
        for kind, summary in (("backstepping", main), ("learned", main), ("observer", baselines)):
            committed = docs.mean(docs.controller(summary[name], kind)) * docs.MM
            assert row[kind] == f"{committed:.3f}", (name, kind)
    mm = {name: {k: float(v) for k, v in row.items()} for name, row in table.items()}
    hard = [name for name in mm if name != "case1"]
    assert "I-SSGPR, beats backstepping but not the learned controller" in prose(README)
    assert all(row["issgpr"] < row["backstepping"] for row in mm.values())
    assert all(row["issgpr"] >= row["learned"] for row in mm.values())
    assert (
        "It beats backstepping in every case but stays above the learned controller and the "
        "observer in cases 2–5" in prose(ROOT / "docs" / "custom-controllers.md")
    )
    assert hard == ["case2", "case3", "case4", "case5"]
    assert all(mm[n]["issgpr"] > max(mm[n]["learned"], mm[n]["observer"]) for n in hard)


def test_the_ladders_last_rung_is_its_results() -> None:
    said = re.findall(
        r"the last rung, the shipped model, takes every case below ([\d.]+) mm with no run lost",
        prose(ROOT / "docs" / "results.md"),
    )
    (bound,) = said
    learned = [docs.controller(c, "learned") for c in docs.load("ladder-to-model")["cases"]]
    assert max(docs.mean(c) * docs.MM for c in learned) < float(bound)
    assert sum(docs.lost(c) for c in learned) == 0


@pytest.mark.parametrize("realism", list(docs.SEARCHES))
def test_the_profile_params_writer_puts_back_each_searched_value(realism: str) -> None:
    text = (ROOT / "assets" / "realism" / f"{realism}.toml").read_text()
    # every searched value of every table moved, the file's other lines untouched
    moved = text
    for kind in docs.TUNED:
        for name in docs.searched(kind, realism):
            moved = re.sub(
                rf"(\[params\.{kind}\][^\[]*?^{name} = )\S+$", r"\g<1>1.5", moved, flags=re.M
            )
    changed = sum(a != b for a, b in zip(moved.splitlines(), text.splitlines(), strict=True))
    assert changed == sum(len(docs.searched(kind, realism)) for kind in docs.TUNED)
    assert docs.with_best_params(moved, realism) == text


@pytest.mark.parametrize("realism", list(docs.SEARCHES))
def test_the_profiles_controller_tables_are_their_searches_best_trials(realism: str) -> None:
    import tomllib

    profile = tomllib.loads((ROOT / "assets" / "realism" / f"{realism}.toml").read_text())
    tables = profile["params"]
    assert set(tables) == set(docs.TUNED), "each tuned controller has its own table, only they"
    for kind in docs.TUNED:
        rows = docs.trials(kind, realism)
        study = tomllib.loads(docs.study_path(kind, realism).read_text())
        assert study["realism"] == realism, kind
        # the equal budget: the base configuration and the same number of draws for each
        assert len(rows) == study["search"]["samples"] + 1 == 40, kind
        assert sum(r["is_base"] == "True" for r in rows) == 1, kind
        scores = [float(r["score"]) for r in rows]
        assert scores == sorted(scores), f"{kind}: the trials are not best first"
        best = rows[0]
        assert int(best["lost"]) == 0 and math.isfinite(scores[0]), kind
        for name in docs.searched(kind, realism):
            assert tables[kind][name] == type(tables[kind][name])(best[name]), f"{kind}.{name}"
        # the profile gives the controller the searched parameters and the study's fixed ones
        assert set(tables[kind]) == set(docs.searched(kind, realism)) | set(study.get("params", {}))


def test_the_values_before_the_equal_budget_are_the_ideal_arms() -> None:
    import idlearn

    defaults = idlearn.default_parameters()
    assert {k: defaults[k] for k in docs.AS_SHIPPED} == docs.AS_SHIPPED
    # and every parameter the searches moved is pinned back to them
    assert {n for k in docs.TUNED for n in docs.searched(k)} <= set(docs.AS_SHIPPED)


def test_the_break_point_inputs_are_the_profile_and_case_with_one_value_moved(
    tmp_path: Path,
) -> None:
    import tomllib

    docs.break_points.write_inputs(tmp_path)
    committed = sorted(p.name for p in docs.break_points.INPUTS.glob("*.toml"))
    assert committed == sorted(p.name for p in tmp_path.iterdir())
    for name in committed:
        assert (tmp_path / name).read_text() == (docs.break_points.INPUTS / name).read_text()
    profile = tomllib.loads(docs.break_points.PROFILE.read_text())
    # one value moved, read back through the TOML parser
    moved = tomllib.loads((tmp_path / "break-delay-3.toml").read_text())
    assert moved["actuators"]["delay_steps"] == 3
    assert {k: v for k, v in moved.items() if k not in ("name", "description", "actuators")} == {
        k: v for k, v in profile.items() if k not in ("name", "description", "actuators")
    }
    noisy = tomllib.loads((tmp_path / "break-noise-4.toml").read_text())
    assert (
        noisy["sensors"]["counts_per_revolution"] * 4 == profile["sensors"]["counts_per_revolution"]
    )
    heavy = tomllib.loads((tmp_path / "break-payload-5.toml").read_text())
    assert heavy["payload"]["mass"] == 5.0
