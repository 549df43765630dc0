"""`python -m idlearn.plots` writes readable, non-trivial PNG figures of the paper's Fig. 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pytest

import idlearn
from idlearn import plots

WEIGHTS = Path(__file__).resolve().parents[2] / "assets/weights/ur5_table1.safetensors"
# both of the paper's controllers once the shipped weights exist; the weight-free ablation before
CONTROLLERS = "backstepping,learned" if WEIGHTS.is_file() else "backstepping,offset-only"


def test_cli_writes_every_figure(tmp_path: Path) -> None:
    out = tmp_path / "fig"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "idlearn.plots",
            "--case",
            "5",
            "--seed",
            "2",
            "--controllers",
            CONTROLLERS,
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    first, second = CONTROLLERS.split(",")
    names = {
        "trajectory.png",
        f"torques_{first}.png",
        f"torques_{second}.png",
        "rms_error.png",
        "fig2.png",
    }
    assert {p.name for p in out.iterdir()} == names
    for name in names:
        image = plt.imread(out / name)
        height, width = image.shape[:2]
        assert height >= 400 and width >= 600, name
        # a plot, not a blank canvas: many distinct colours and a fair share of non-white pixels
        rgb = image[..., :3].reshape(-1, 3)
        assert len(np.unique(rgb, axis=0)) > 100, name
        assert (rgb.min(axis=1) < 0.9).mean() > 0.02, name
    assert "RMS tool error" in done.stdout


def test_cli_reports_errors_without_a_traceback(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "idlearn.plots", "--case", "9", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 1
    assert "unknown case `9`" in done.stderr and "Traceback" not in done.stderr


def test_cases_write_one_column_per_case(tmp_path: Path) -> None:
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "idlearn.plots",
            "--cases",
            "1,2",
            "--seed",
            "0",
            "--controllers",
            CONTROLLERS,
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["fig2.png"]
    image = plt.imread(tmp_path / "fig2.png")
    height, width = image.shape[:2]
    # a 4.2 in column per case, a 3.6 in row per panel (path, two torque panels, error) at 100 dpi
    assert (width, height) == (2 * 420, 4 * 360)
    rgb = image[..., :3].reshape(-1, 3)
    assert len(np.unique(rgb, axis=0)) > 100


def test_the_tool_path_panel_has_equal_axis_scales() -> None:
    run = idlearn.run_case(2, "backstepping", seed=0, trajectory=0)
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    plots._trajectory_3d(ax, [run])
    spans = [hi - lo for lo, hi in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    assert max(spans) == pytest.approx(min(spans), rel=1e-9)
    plt.close(fig)


def test_derived_curves() -> None:
    run = idlearn.run_case(1, "backstepping", seed=0, trajectory=0)
    err = plots.tool_error(run)
    rms = plots.running_rms(err)
    assert rms[-1] == pytest.approx(run.rms_tool_error, rel=1e-12)
    assert rms[0] == pytest.approx(err[0])
    dist = plots.end_point_distance(run)
    np.testing.assert_allclose(dist[-1], np.linalg.norm(run.p_actual[-1] - run.p_desired[-1]))


def curves(ax: Any) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The lines of a panel by label: ``(x, y)`` as plotted."""
    return {
        line.get_label(): (np.asarray(line.get_xdata()), np.asarray(line.get_ydata()))
        for line in ax.get_lines()
    }


def test_the_plotted_curves_are_the_runs_signals() -> None:
    runs = [idlearn.run_case(2, kind, seed=0, trajectory=0) for kind in CONTROLLERS.split(",")]
    # every curve computed here from the run's arrays: the tracking error, its running RMS
    # (ending at the run's RMS) and the distance to the end point
    for name, figure in (("error", plots.error_figure(runs)), ("fig2", plots.figure2(runs))):
        lines: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for ax in figure.axes:
            lines.update(curves(ax))
        for run in runs:
            error = np.sqrt(((run.p_desired - run.p_actual) ** 2).sum(axis=1))
            rms = np.sqrt(np.cumsum(error**2) / np.arange(1, run.steps + 1))
            assert rms[-1] == pytest.approx(run.rms_tool_error, rel=1e-12)
            to_end = np.sqrt(((run.p_actual - run.p_desired[-1]) ** 2).sum(axis=1))
            c = run.controller
            expected = {
                "error": {
                    f"{c}: ‖p_d − p‖": error,
                    f"{c}: running RMS ({run.rms_tool_error:.2e} m)": rms,
                    c: to_end,
                },
                "fig2": {f"{c}: to end point": to_end, f"{c}: running RMS tracking": rms},
            }[name]
            for label, y in expected.items():
                np.testing.assert_array_equal(lines[label][0], run.time, err_msg=f"{name} {label}")
                np.testing.assert_allclose(
                    lines[label][1], y, rtol=1e-12, atol=0, err_msg=f"{name} {label}"
                )
        plt.close(figure)
    # the tool path over time: desired and actual x, y, z
    figure = plots.trajectory_figure(runs)
    for k, ax in enumerate(figure.axes[1:]):
        lines = curves(ax)
        np.testing.assert_array_equal(lines["desired"][1], runs[0].p_desired[:, k])
        for run in runs:
            np.testing.assert_array_equal(lines[run.controller][1], run.p_actual[:, k])
    plt.close(figure)


def test_the_torque_panel_shows_the_applied_torque() -> None:
    # case 2 with a 12 kg payload the controller does not know: its commands pass the effort
    # limits on some steps, so the applied torque is not the command there
    heavy = {
        "name": "heavy",
        "description": "12 kg payload (unknown)",
        "controller_knows_payload": False,
        "friction": 0.0,
        "damping": 0.0,
        "payload": {"mass": 12.0},
    }
    run = idlearn.run_case(heavy, CONTROLLERS.split(",")[1], seed=3, trajectory=1)
    assert not np.array_equal(run.tau_command, run.tau_applied)
    figure = plots.torque_figure(run)
    lines = curves(figure.axes[0])
    for j, name in enumerate(run.joint_names):
        x, y = lines[name.removesuffix("_joint")]
        np.testing.assert_array_equal(x, run.time)
        np.testing.assert_array_equal(y, run.tau_applied[:, j], err_msg=name)
    plt.close(figure)
