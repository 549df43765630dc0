"""``idlearn.sweep``: a study's rows are byte for byte the rows of the same configuration run
through ``idlearn bench`` alone (the library call and the binary), on a local Ray instance as
on local threads; an interrupted study resumes to the same table; bad studies fail before any
run; a Ray Tune search returns a parameter file that replays its best score."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import idlearn
from idlearn import sweep
from idlearn.sweep import table
from idlearn.sweep.tune import evaluate

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "idlearn"

GRID: dict[str, Any] = {
    "name": "2x2 grid",
    "cases": [2, 4],
    "controllers": ["backstepping", "learned"],
    "trajectories": 2,
    "seeds": [1],
    "params": {"window": 100},
    "grid": {"learning_rate": [1e-3, 3e-3], "offset_rate": [0.1, 0.3]},
}
PREFIX = 1 + len(table.PARAMETER_NAMES)  # configuration and the parameter columns


def bench_rows(configuration: dict[str, Any]) -> list[str]:
    """The rows of ``idlearn.bench`` over the whole grid's cases under one configuration."""
    report = idlearn.bench(
        cases=GRID["cases"],
        controllers=GRID["controllers"],
        trajectories=GRID["trajectories"],
        seed=1,
        threads=1,
        **configuration,
    )
    return report.runs_csv().splitlines()[1:]


def suffixes(runs_csv: Path, configuration: int) -> list[str]:
    """The ``idlearn bench`` part of a study's rows of one configuration."""
    lines = runs_csv.read_text().splitlines()[1:]
    return [
        line.split(",", PREFIX)[PREFIX]
        for line in lines
        if line.split(",", 1)[0] == str(configuration)
    ]


def binary_rows(out: Path, *args: str) -> list[str]:
    """The ``runs.csv`` rows (header aside) of ``idlearn <args> --out out``, seed 1."""
    done = subprocess.run(
        [str(BINARY), *args, "--seed", "1", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return (out / "runs.csv").read_text().splitlines()[1:]


@pytest.fixture(scope="module")
def local_ray() -> Any:
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def threaded(tmp_path_factory: pytest.TempPathFactory) -> sweep.StudyResult:
    return sweep.run_study(GRID, tmp_path_factory.mktemp("threads") / "out", workers=2)


def test_the_grid_expands_in_order_with_every_parameter() -> None:
    study = sweep.load_study(GRID)
    configurations = study.configurations()
    assert [(c["learning_rate"], c["offset_rate"]) for c in configurations] == [
        (1e-3, 0.1),
        (1e-3, 0.3),
        (3e-3, 0.1),
        (3e-3, 0.3),
    ]
    assert all(
        c["window"] == 100 and c["kp"] == idlearn.default_parameters()["kp"] for c in configurations
    )
    assert [(c.configuration, c.case) for c in study.chunks()] == [
        (i, case) for i in range(4) for case in (2, 4)
    ]


def test_a_grid_on_ray_gives_the_rows_of_the_serial_bench(
    local_ray: Any, threaded: sweep.StudyResult, tmp_path: Path
) -> None:
    on_ray = sweep.run_study(GRID, tmp_path / "ray")  # joins the Ray instance started here
    assert on_ray.chunks_run == 8
    assert on_ray.runs.read_bytes() == threaded.runs.read_bytes()
    assert on_ray.summary.read_bytes() == threaded.summary.read_bytes()
    study = sweep.load_study(GRID)
    for index, configuration in enumerate(study.configurations()):
        assert suffixes(on_ray.runs, index) == bench_rows(configuration), index
    rows = table.read_rows(on_ray.runs)
    assert len(rows) == 4 * 2 * 2 * 2
    assert {r["window"] for r in rows} == {"100"}
    assert {(r["learning_rate"], r["offset_rate"]) for r in rows} == {
        ("0.001", "0.1"),
        ("0.001", "0.3"),
        ("0.003", "0.1"),
        ("0.003", "0.3"),
    }


def test_a_study_row_is_the_binarys_row_under_the_same_parameter_file(
    threaded: sweep.StudyResult, tmp_path: Path
) -> None:
    configuration = sweep.load_study(GRID).configurations()[3]
    params = tmp_path / "params.toml"
    params.write_text(idlearn.parameters_toml(**configuration))
    assert idlearn.read_parameters(params) == configuration
    cli_rows = binary_rows(
        tmp_path / "cli",
        "bench",
        "--cases",
        "2,4",
        "--controllers",
        "backstepping,learned",
        "--trajectories",
        "2",
        "--params",
        str(params),
    )
    assert suffixes(threaded.runs, 3) == cli_rows


def test_a_study_on_another_arm_runs_its_defaults_as_the_binary_does(
    tmp_path: Path, omitted_at_default: dict[str, str]
) -> None:
    study = {
        "name": "panda",
        "robot": "panda",
        "cases": [2],
        "controllers": ["learned"],
        "trajectories": 2,
        "seeds": [1],
        "grid": {"kd": [15.0, 25.0]},
    }
    configurations = sweep.load_study(study).configurations()
    # the robot's defaults, as its bench records them, under the grid
    recorded = idlearn.bench(cases=[2], controllers=["learned"], trajectories=1, robot="panda")
    robot_defaults = recorded.summary["parameters"]
    # a summary leaves out the parameters added after the first results at their defaults
    in_summary = {
        k: v
        for k, v in idlearn.default_parameters("panda").items()
        if omitted_at_default.get(k) != v
    }
    assert robot_defaults == in_summary
    assert idlearn.default_parameters("panda") != idlearn.default_parameters()
    assert idlearn.default_parameters("ur5") == idlearn.default_parameters()  # the default robot
    assert configurations == [
        {**idlearn.default_parameters("panda"), "kd": kd} for kd in (15.0, 25.0)
    ]
    result = sweep.run_study(study, tmp_path / "study", workers=2)
    assert json.loads((result.out / "study.json").read_text())["robot"] == "panda"
    for index, kd in enumerate((15.0, 25.0)):
        rows = binary_rows(
            tmp_path / f"cli{index}",
            "--robot",
            "panda",
            "bench",
            "--cases",
            "2",
            "--controllers",
            "learned",
            "--trajectories",
            "2",
            "--kd",
            str(kd),
        )
        assert suffixes(result.runs, index) == rows


def test_a_study_on_a_profile_runs_its_controllers_own_values_as_the_binary_does(
    tmp_path: Path,
) -> None:
    profile = tmp_path / "arm.toml"
    profile.write_text(
        'name = "arm"\n[sensors]\ncounts_per_revolution = 524288\n'
        "[params]\nki = 1000.0\n[params.observer]\nkp = 40.0\nobserver_gain = 80.0\n"
    )
    study = {
        "cases": [2],
        "controllers": ["observer"],
        "trajectories": 2,
        "seeds": [1],
        "realism": str(profile),
        "grid": {"kd": [15.0, 25.0]},
    }
    # the profile's shared line and the controller's own table, under the grid
    (first, _) = sweep.load_study(study).configurations()
    assert (first["ki"], first["kp"], first["observer_gain"], first["kd"]) == (
        1000.0,
        40.0,
        80.0,
        15.0,
    )
    assert first == {
        **idlearn.default_parameters(realism=str(profile), controller="observer"),
        "kd": 15.0,
    }
    result = sweep.run_study(study, tmp_path / "study", workers=1)
    rows = binary_rows(
        tmp_path / "cli",
        "bench",
        "--realism",
        str(profile),
        "--cases",
        "2",
        "--controllers",
        "observer",
        "--trajectories",
        "2",
        "--kd",
        "15",
    )
    assert suffixes(result.runs, 0) == rows
    # two controllers the profile gives different values cannot share one configuration
    with pytest.raises(idlearn.InputError, match="one controller per study"):
        sweep.load_study({**study, "controllers": ["observer", "pid"]}).configurations()


def test_an_interrupted_study_resumes_to_the_same_table(
    threaded: sweep.StudyResult, tmp_path: Path
) -> None:
    out = tmp_path / "resumed"
    seen: list[int] = []

    def stop_after_three(chunk: sweep.Chunk, done: int, total: int) -> None:
        seen.append(chunk.index)
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep.run_study(GRID, out, workers=1, progress=stop_after_three)
    assert len(list((out / "chunks").glob("*.csv"))) == 3
    assert not (out / "runs.csv").exists()
    again = sweep.run_study(GRID, out, workers=2)
    assert (again.chunks_run, again.chunks_resumed) == (5, 3)
    assert again.runs.read_bytes() == threaded.runs.read_bytes()
    # a lost chunk file is the only one redone
    (out / "chunks" / f"{sweep.load_study(GRID).chunks()[6].key}.csv").unlink()
    last = sweep.run_study(GRID, out, workers=2)
    assert (last.chunks_run, last.chunks_resumed) == (1, 7)
    assert last.runs.read_bytes() == threaded.runs.read_bytes()


def test_the_summary_is_computed_from_the_rows(threaded: sweep.StudyResult) -> None:
    rows = table.read_rows(threaded.runs)
    summary = table.read_rows(threaded.summary)
    assert len(summary) == 4 * 2 * 2
    for line in summary:
        members = [
            float(r["rms_tool_error_m"])
            for r in rows
            if (r["configuration"], r["case"], r["controller"])
            == (line["configuration"], line["case"], line["controller"])
        ]
        assert int(line["runs"]) == len(members) == 2
        assert float(line["rms_tool_error_m_mean"]) == pytest.approx(sum(members) / 2, rel=1e-15)
        assert float(line["rms_tool_error_m_median"]) == pytest.approx(sum(members) / 2, rel=1e-15)


def test_the_summary_median_is_the_middle_run_not_the_mean() -> None:
    # an odd-sized group with one outlier and one diverged run, which the statistics leave out:
    # its median is the middle value, which neither the mean nor the mean of two middle values is
    errors = [2.0e-4, 7.5e-5, 0.31, 1.25e-4, 9.0e-5]
    parameters = {n: str(v) for n, v in idlearn.default_parameters().items()}
    rows = [
        {
            "configuration": "0",
            **parameters,
            "case": "2",
            "controller": "learned",
            "status": "ok",
            "rms_tool_error_m": repr(e),
        }
        for e in errors
    ]
    rows.append({**rows[0], "status": "diverged", "rms_tool_error_m": "nan"})
    (line,) = csv.DictReader(io.StringIO(table.summary_text(rows)))
    assert (int(line["runs"]), int(line["diverged"])) == (6, 1)
    assert float(line["rms_tool_error_m_median"]) == float(np.median(errors)) == 1.25e-4
    assert float(line["rms_tool_error_m_mean"]) == pytest.approx(float(np.mean(errors)), rel=1e-15)
    assert float(line["rms_tool_error_m_std"]) == pytest.approx(
        float(np.std(errors, ddof=1)), rel=1e-12
    )


def test_the_summary_plot_draws_each_groups_mean(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import matplotlib.pyplot as plt

    from idlearn.sweep.plot import plot_summary

    # a summary of two learning rates × two offset rates, two groups each, from rows made here
    # (each group's mean away from its median)
    errors = {
        (lr, c, case): [1e-4 * (1 + i) * lr * 1e3 / c * f for f in (1.0, 1.1, 5.0)]
        for i, case in enumerate(("2", "4"))
        for lr in (1e-3, 3e-3)
        for c in (0.1, 0.3)
    }
    defaults = {n: str(v) for n, v in idlearn.default_parameters().items()}
    configuration = {(1e-3, 0.1): "0", (1e-3, 0.3): "1", (3e-3, 0.1): "2", (3e-3, 0.3): "3"}
    rows = [
        {
            "configuration": configuration[(lr, c)],
            **defaults,
            "learning_rate": repr(lr),
            "offset_rate": repr(c),
            "case": case,
            "controller": "learned",
            "status": "ok",
            "rms_tool_error_m": repr(e),
        }
        for (lr, c, case), values in errors.items()
        for e in values
    ]
    (tmp_path / "summary.csv").write_text(table.summary_text(rows))
    # the figure, kept open for its lines
    figures: list[Any] = []
    monkeypatch.setattr(plt, "close", figures.append)
    plot_summary(tmp_path, "learning_rate", "offset_rate", tmp_path / "grid.png")
    (figure,) = figures
    for ax, c in zip(figure.axes, (0.1, 0.3), strict=True):
        lines = {line.get_label(): line for line in ax.get_lines()}
        assert set(lines) == {"2 learned", "4 learned"}
        for case in ("2", "4"):
            line = lines[f"{case} learned"]
            np.testing.assert_array_equal(line.get_xdata(), [1e-3, 3e-3])
            expected = [1e3 * float(np.mean(errors[(lr, c, case)])) for lr in (1e-3, 3e-3)]
            np.testing.assert_allclose(line.get_ydata(), expected, rtol=1e-12)


@pytest.mark.parametrize(
    ("edit", "error", "words"),
    [
        ({"colour": "red"}, idlearn.InputError, "colour"),
        ({"controllers": ["mpc"]}, idlearn.InputError, "mpc"),
        ({"trajectories": 0}, idlearn.InputError, "trajectories"),
        ({"seeds": []}, idlearn.InputError, "seeds"),
        ({"configurations": [{"window": 3}]}, idlearn.InputError, "not both"),
        ({"grid": {"learning_rat": [1e-3]}}, TypeError, "learning_rat"),
        ({"grid": {"learning_rate": [-1.0]}}, idlearn.InputError, "learning_rate"),
        ({"params": {"window": "ten"}}, idlearn.InputError, "window"),
        ({"robot": "kuka"}, idlearn.ModelError, "unknown robot `kuka`"),
    ],
)
def test_a_bad_study_fails_before_any_run(
    edit: dict[str, Any], error: type[Exception], words: str, tmp_path: Path
) -> None:
    with pytest.raises(error, match=words):
        sweep.run_study({**GRID, **edit}, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_folder_of_another_study_is_refused(threaded: sweep.StudyResult) -> None:
    with pytest.raises(idlearn.InputError, match="another study"):
        sweep.run_study({**GRID, "trajectories": 3}, threaded.out)


def test_a_study_file_runs_from_the_command_line(tmp_path: Path) -> None:
    study = tmp_path / "study.toml"
    study.write_text(
        'cases = [1]\ncontrollers = ["backstepping"]\ntrajectories = 1\n[grid]\nkp = [10.0, 21.1]\n'
    )
    done = subprocess.run(
        [sys.executable, "-m", "idlearn.sweep", str(study), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    rows = table.read_rows(tmp_path / "out" / "runs.csv")
    assert [r["kp"] for r in rows] == ["10.0", "21.1"]
    expected = idlearn.bench(cases=[1], controllers=["backstepping"], trajectories=1, kp=10.0)
    assert (
        rows[0]["rms_tool_error_m"]
        == next(csv.DictReader(io.StringIO(expected.runs_csv())))["rms_tool_error_m"]
    )
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "idlearn.sweep",
            str(tmp_path / "none.toml"),
            "--out",
            str(tmp_path / "x"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert bad.returncode == 1 and "none.toml" in bad.stderr and "Traceback" not in bad.stderr


def test_a_tune_search_writes_a_parameter_file_that_replays_its_best_score(
    local_ray: Any, tmp_path: Path
) -> None:
    study = {
        "cases": [2],
        "controllers": ["learned"],
        "trajectories": 1,
        "seeds": [1],
        "search": {
            "samples": 2,
            "seed": 3,
            "space": {
                "learning_rate": {"loguniform": [5e-4, 8e-3]},
                "window": {"choice": [50, 200]},
            },
        },
    }
    found = sweep.tune(study, tmp_path / "tune")
    trials = table.read_rows(found.trials)
    assert len(trials) == 3
    assert sum(t["is_base"] == "True" for t in trials) == 1
    assert found.best_score == float(trials[0]["score"]) <= found.base_score
    replayed = idlearn.read_parameters(found.best_file)
    assert replayed == found.best
    again, _, _ = evaluate(sweep.load_study(study).to_dict(), replayed)
    assert again == found.best_score
    base, _, _ = evaluate(sweep.load_study(study).to_dict(), idlearn.default_parameters())
    assert base == found.base_score


def test_a_draw_of_the_base_values_is_a_draw_and_not_the_base(
    local_ray: Any, tmp_path: Path
) -> None:
    # a space of one value: every draw repeats the base configuration
    study = {
        "cases": [1],
        "controllers": ["backstepping"],
        "trajectories": 1,
        "seeds": [1],
        "params": {"kp": 10.0},
        "search": {"samples": 2, "seed": 0, "space": {"kp": {"choice": [10.0]}}},
    }
    found = sweep.tune(study, tmp_path / "tune")
    trials = table.read_rows(found.trials)
    assert [t["kp"] for t in trials] == ["10.0"] * 3
    assert [t["is_base"] for t in trials] == ["True", "False", "False"]
    assert found.base_score == float(trials[0]["score"])


def test_the_summary_plot_has_one_panel_per_value(
    threaded: sweep.StudyResult, tmp_path: Path
) -> None:
    from matplotlib import image

    from idlearn.sweep.plot import plot_summary

    path = plot_summary(threaded.out, "learning_rate", "offset_rate", tmp_path / "grid.png")
    pixels = image.imread(path)
    assert pixels.shape[:2] == (round(3.6 * 110), round(2 * 4.2 * 110))
    single = plot_summary(threaded.out, "learning_rate", None, tmp_path / "one.png")
    assert image.imread(single).shape[1] == round(4.2 * 110)
    with pytest.raises(ValueError, match="colour"):
        plot_summary(threaded.out, "colour")
