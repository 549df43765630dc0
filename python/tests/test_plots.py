"""`python -m idlearn.plots` writes readable, non-trivial PNG figures of the paper's Fig. 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import idlearn

plt = pytest.importorskip("matplotlib.pyplot")
from idlearn import plots  # noqa: E402

WEIGHTS = Path(__file__).resolve().parents[2] / "assets/weights/ur5_table1.safetensors"
# both of the paper's controllers once the shipped weights exist; the weight-free ablation before
CONTROLLERS = "backstepping,learned" if WEIGHTS.is_file() else "backstepping,offset-only"


def test_cli_writes_every_figure(tmp_path: Path) -> None:
    out = tmp_path / "fig"
    done = subprocess.run(
        [sys.executable, "-m", "idlearn.plots", "--case", "5", "--seed", "2", "--controllers", CONTROLLERS, "--out", str(out)],
        capture_output=True, text=True, timeout=300, check=False,
    )
    assert done.returncode == 0, done.stderr
    first, second = CONTROLLERS.split(",")
    names = {"trajectory.png", f"torques_{first}.png", f"torques_{second}.png", "rms_error.png", "fig2.png"}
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
        capture_output=True, text=True, timeout=120, check=False,
    )
    assert done.returncode == 1
    assert "unknown case `9`" in done.stderr and "Traceback" not in done.stderr


def test_derived_curves() -> None:
    run = idlearn.run_case(1, "backstepping", seed=0, trajectory=0)
    err = plots.tool_error(run)
    rms = plots.running_rms(err)
    assert rms[-1] == pytest.approx(run.rms_tool_error, rel=1e-12)
    assert rms[0] == pytest.approx(err[0])
    dist = plots.end_point_distance(run)
    np.testing.assert_allclose(dist[-1], np.linalg.norm(run.p_actual[-1] - run.p_desired[-1]))
