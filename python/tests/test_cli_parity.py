"""`run_case` and `bench` give bit-for-bit the runs of the `idlearn` binary (`run`, `bench`):
both front ends call the same library functions, so the benchmark's report and result files are
byte-identical, from `idlearn.bench()` and from `python -m idlearn bench` alike.

They need the release binary (`cargo build --release -p idlearn-cli`; the test command builds it).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import idlearn

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "idlearn"


def cli(*args: str) -> str:
    done = subprocess.run(
        [str(BINARY), *args], capture_output=True, text=True, timeout=600, check=False
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_bench_rows_equal_run_case(tmp_path: Path) -> None:
    cli(
        "bench",
        "--cases",
        "2,5",
        "--controllers",
        "backstepping,offset-only",
        "--trajectories",
        "2",
        "--seed",
        "3",
        "--out",
        str(tmp_path),
    )
    rows = json.loads((tmp_path / "runs.json").read_text())
    assert len(rows) == 8
    py_bench = idlearn.bench(
        cases=[2, 5], controllers=["backstepping", "offset-only"], trajectories=2, seed=3
    )
    by_key = {(r["case"], r["controller"], r["trajectory"]): r for r in py_bench.runs}
    for row in rows:
        run = idlearn.run_case(
            row["case"], row["controller"], seed=row["seed"], trajectory=row["trajectory"]
        )
        for metric in ("rms_tool_error", "final_tool_error", "max_tool_error", "rms_joint_error"):
            assert getattr(run, metric) == row[metric], metric
            assert (
                by_key[(row["case"], row["controller"], row["trajectory"])][metric] == row[metric]
            )
        assert run.saturated_steps == row["saturated_steps"]
        np.testing.assert_array_equal(run.start, row["start"])
        np.testing.assert_array_equal(run.target, row["target"])


def test_run_case_writes_the_binarys_log_byte_for_byte(tmp_path: Path) -> None:
    cli(
        "run",
        "--case",
        "5",
        "--controller",
        "learned",
        "--seed",
        "2",
        "--trajectory",
        "1",
        "--mcap",
        str(tmp_path / "binary.mcap"),
    )
    run = idlearn.run_case(5, "learned", seed=2, trajectory=1, mcap=tmp_path / "python.mcap")
    assert run.log_status == "complete"
    assert (tmp_path / "python.mcap").read_bytes() == (tmp_path / "binary.mcap").read_bytes()
    assert not list(tmp_path.glob("*.part"))


def heavy_case(folder: Path) -> Path:
    """Case 2 with a 500 kg payload that backstepping does not know: it loses the arm."""
    case2 = (ROOT / "assets" / "cases" / "case2.toml").read_text()
    heavy = folder / "heavy.toml"
    heavy.write_text(case2.replace("mass = 2.0", "mass = 500.0").replace('"case2"', '"heavy"'))
    return heavy


def test_a_lost_run_leaves_the_binarys_failed_log_byte_for_byte(tmp_path: Path) -> None:
    heavy = heavy_case(tmp_path)
    done = subprocess.run(
        [
            str(BINARY),
            "run",
            "--case",
            str(heavy),
            "--controller",
            "backstepping",
            "--mcap",
            str(tmp_path / "binary.mcap"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 1, done.stderr
    with pytest.raises(
        idlearn.DivergenceError, match=r"diverged at step \d+.*, marked failed$"
    ) as lost:
        idlearn.run_case(heavy, "backstepping", mcap=tmp_path / "python.mcap")
    assert str(lost.value).replace("python.mcap", "binary.mcap") in done.stderr
    assert (tmp_path / "python.mcap").read_bytes() == (tmp_path / "binary.mcap").read_bytes()
    assert not list(tmp_path.glob("*.part"))


def test_run_log_equals_run_case_arrays(tmp_path: Path) -> None:
    from mcap import reader

    log = tmp_path / "run.mcap"
    cli(
        "run",
        "--case",
        "5",
        "--controller",
        "backstepping",
        "--seed",
        "7",
        "--trajectory",
        "2",
        "--mcap",
        str(log),
    )
    run = idlearn.run_case(5, "backstepping", seed=7, trajectory=2)
    q, tau, p_actual = [], [], []
    with log.open("rb") as f:
        for _, channel, message in reader.make_reader(f).iter_messages(
            topics=["/joint_states", "/tool/position"]
        ):
            msg = json.loads(message.data)
            if channel.topic == "/joint_states":
                q.append(msg["position"])
                tau.append(msg["effort"])
            else:
                p_actual.append([msg["actual"][k] for k in "xyz"])
    np.testing.assert_array_equal(np.array(q), run.q)
    np.testing.assert_array_equal(np.array(tau), run.tau_applied)
    np.testing.assert_array_equal(np.array(p_actual), run.p_actual)


RESULT_FILES = ("runs.csv", "runs.json", "summary.json", "table3.md")


def module_bench_matches(tmp_path: Path, options: list[str]) -> subprocess.CompletedProcess[str]:
    """Runs `python -m idlearn bench OPTIONS --out tmp_path/module` and checks that its result
    files, and those `idlearn.bench` wrote to `tmp_path/bench`, are the binary's
    (`tmp_path/binary`) byte for byte."""
    module = subprocess.run(
        [sys.executable, "-m", "idlearn", "bench", *options, "--out", str(tmp_path / "module")],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert module.returncode == 0, module.stderr
    for name in RESULT_FILES:
        expected = (tmp_path / "binary" / name).read_bytes()
        assert (tmp_path / "bench" / name).read_bytes() == expected, name
        assert (tmp_path / "module" / name).read_bytes() == expected, name
    return module


def test_bench_report_is_the_binarys_byte_for_byte(tmp_path: Path) -> None:
    # a case whose payload makes backstepping lose the arm, so the plan has diverged rows
    heavy = heavy_case(tmp_path)
    options = [
        "--cases",
        f"2,{heavy}",
        "--controllers",
        "backstepping,offset-only,learned",
        "--trajectories",
        "2",
        "--seed",
        "3",
        "--kd",
        "12",
        "--hold-joints",
        "0,5",
    ]
    binary_out = cli("bench", *options, "--out", str(tmp_path / "binary"))
    report = idlearn.bench(
        cases=[2, heavy],
        controllers=["backstepping", "offset-only", "learned"],
        trajectories=2,
        seed=3,
        kd=12,
        hold_joints=[0, 5],
    )
    report.write(tmp_path / "bench")
    module = module_bench_matches(tmp_path, options)
    whole = json.loads(report.to_json())
    assert whole == {
        "runs": json.loads((tmp_path / "binary" / "runs.json").read_text()),
        "summary": json.loads((tmp_path / "binary" / "summary.json").read_text()),
    }
    assert whole["runs"] == report.runs and whole["summary"] == report.summary
    assert whole["summary"]["hold_joints"] == [0, 5]
    diverged = [r for r in report.runs if r["status"] == "diverged"]
    assert diverged and all(r["case"] == "heavy" and r["rms_tool_error"] is None for r in diverged)
    assert "diverged" in report.table() and report.table() in binary_out
    table = binary_out.rsplit("results written to", 1)[0]
    assert module.stdout.rsplit("results written to", 1)[0] == table


def test_bench_on_another_arm_is_the_binarys_byte_for_byte(tmp_path: Path) -> None:
    options = [
        "--robot",
        "panda",
        "--cases",
        "1,3",
        "--controllers",
        "backstepping,offset-only",
        "--trajectories",
        "2",
        "--seed",
        "4",
    ]
    cli("bench", *options, "--out", str(tmp_path / "binary"))
    report = idlearn.bench(
        cases=[1, 3],
        controllers=["backstepping", "offset-only"],
        trajectories=2,
        seed=4,
        robot="panda",
    )
    report.write(tmp_path / "bench")
    module_bench_matches(tmp_path, options)
    summary = report.summary
    assert summary["robot"] == "panda" and summary["hold_joints"] == [6]
    assert len(report.runs[0]["start"]) == 7


def test_a_supervised_bench_is_the_binarys_byte_for_byte(tmp_path: Path) -> None:
    # the adaptive controller on the realistic UR5, its model without the armature, trips the
    # slew limit; the stops are on
    options = [
        "--realism",
        "ur5",
        "--cases",
        "2",
        "--controllers",
        "adaptive,observer",
        "--trajectories",
        "3",
        "--seed",
        "1",
        "--protective-stops",
        "--supervisor",
        "fallback=pid,hold_time=0.3",
        "--model-armature",
        "false",
    ]
    cli("bench", *options, "--out", str(tmp_path / "binary"))
    report = idlearn.bench(
        cases=[2],
        controllers=["adaptive", "observer"],
        trajectories=3,
        seed=1,
        realism="ur5",
        protective_stops=True,
        supervisor={"fallback": "pid", "hold_time": 0.3},
        model_armature=False,
    )
    report.write(tmp_path / "bench")
    module_bench_matches(tmp_path, options)
    summary = report.summary
    assert summary["supervisor"]["fallback"] == "pid" and summary["supervisor"]["hold_time"] == 0.3
    assert summary["protective_stops"] is True
    tripped = [r for r in report.runs if r["supervision"]["trips"] > 0]
    assert tripped, "the test needs a run that trips"


def option_names(help_text: str) -> set[str]:
    return set(re.findall(r"(?<![\w-])--[a-z][a-z-]*", help_text)) - {"--help", "--version"}


#: What only the module takes: the plants of `idlearn.plants` are Python engines, and worker
#: processes serve Python plants and controllers, which hold the GIL.
MODULE_ONLY = {"--plant", "--plant-option", "--workers"}


def test_module_takes_the_binarys_bench_options_and_its_parameters_help() -> None:
    module = subprocess.run(
        [sys.executable, "-m", "idlearn", "bench", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    binary = cli("bench", "--help")
    assert option_names(module.stdout) == option_names(binary) | MODULE_ONLY
    # the parameters' flags come from the binary's own table: the same help, word for word
    flat = " ".join(module.stdout.split())
    for parameter in idlearn.parameter_table():
        words = " ".join(parameter["help"].removesuffix(".").split())
        assert words in flat, parameter["name"]
        assert words in " ".join(binary.split()), parameter["name"]


@pytest.mark.parametrize("preset", [[], ["--preset", "paper"]], ids=["robot", "preset"])
def test_a_parameter_file_under_a_flag_is_the_same_for_the_module_and_the_binary(
    tmp_path: Path, preset: list[str]
) -> None:
    # the file sets its own lines only: the preset's other parameters stay
    params = tmp_path / "params.toml"
    params.write_text("learning_rate = 0.001\noffset_rate = 0.3\nwindow = 7\n")
    options = [
        "--cases",
        "2",
        "--controllers",
        "learned",
        "--trajectories",
        "1",
        "--params",
        str(params),
        "--offset-rate",
        "0.2",
        *preset,
    ]
    cli("bench", *options, "--out", str(tmp_path / "binary"))
    module = subprocess.run(
        [sys.executable, "-m", "idlearn", "bench", *options, "--out", str(tmp_path / "module")],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert module.returncode == 0, module.stderr
    expected = (tmp_path / "binary" / "summary.json").read_bytes()
    assert (tmp_path / "module" / "summary.json").read_bytes() == expected
    recorded = json.loads(expected)["parameters"]
    assert (recorded["learning_rate"], recorded["offset_rate"], recorded["window"]) == (
        1e-3,
        0.2,
        7,
    )
