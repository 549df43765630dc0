"""The paper's Fig. 2 from any run: ``python -m idlearn.plots --case N --seed S --out DIR``,
or for several cases side by side: ``python -m idlearn.plots --cases 1,2,3,4,5 --out DIR``.

Runs one trajectory of a case under backstepping and the learned controller (the same
trajectory for both, see :func:`idlearn.run_case`) and writes, with matplotlib's Agg backend:

- ``trajectory.png``: the tool path, desired vs actual for both controllers, in 3D and as
  x, y, z over time (Fig. 2, columns 1-2);
- ``torques_<controller>.png``: the applied torque of every joint over time, one file per
  controller (columns 3-4), with the effort limits;
- ``rms_error.png``: the tool position error ``‖p_d − p‖`` and its running RMS over time, and the
  distance from the tool to the trajectory's end point (column 5);
- ``fig2.png``: the five columns side by side, as in the paper.

With ``--cases`` it writes only ``fig2.png``, one column per case (the same trajectory index and
seed in each): the tool path in 3D (equal axis scales), each controller's torques, and the RMS
error over time. ``docs/fig2.png`` is ``--cases 1,2,3,4,5 --seed 0 --trajectory 0``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import cast

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import Axes3D  # type: ignore[import-untyped]

from . import _native

_F64 = npt.NDArray[np.float64]

_STYLE = {"backstepping": "tab:red", "learned": "tab:blue"}
_OTHER_COLOURS = ["tab:green", "tab:purple", "tab:orange", "tab:brown"]


def _colour(name: str, index: int) -> str:
    return _STYLE.get(name, _OTHER_COLOURS[index % len(_OTHER_COLOURS)])


def tool_error(run: _native.Run) -> _F64:
    """``‖p_desired − p_actual‖`` at every step (m)."""
    return np.asarray(np.linalg.norm(run.p_desired - run.p_actual, axis=1), dtype=np.float64)


def running_rms(error: _F64) -> _F64:
    """RMS of ``error`` over the steps so far: ``sqrt(mean(e[:k+1]²))``."""
    return np.asarray(np.sqrt(np.cumsum(error**2) / np.arange(1, error.size + 1)), dtype=np.float64)


def end_point_distance(run: _native.Run) -> _F64:
    """Distance from the tool to the trajectory's end point ``FK(q_target)`` at every step (m)."""
    return np.asarray(np.linalg.norm(run.p_actual - run.p_desired[-1], axis=1), dtype=np.float64)


def _per_run(
    ax: Axes,
    runs: Sequence[_native.Run],
    signal: Callable[[_native.Run], _F64],
    ylabel: str,
    title: str,
    *,
    log: bool,
    lw: float,
) -> None:
    """One curve of ``signal(run)`` over time per run, coloured and labelled by controller."""
    plot = ax.semilogy if log else ax.plot
    for i, run in enumerate(runs):
        plot(run.time, signal(run), color=_colour(run.controller, i), lw=lw, label=run.controller)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize="small")


def _equal_axes(ax: Axes3D, points: _F64) -> None:
    """Equal scales on the three axes, so the path is not distorted."""
    centre = (points.max(axis=0) + points.min(axis=0)) / 2
    half = max(float(np.ptp(points, axis=0).max()) / 2, 1e-3)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _trajectory_3d(ax: Axes3D, runs: Sequence[_native.Run], title: str = "tool path") -> None:
    p_d = runs[0].p_desired
    ax.plot(p_d[:, 0], p_d[:, 1], p_d[:, 2], "k--", lw=1.5, label="desired")
    for i, run in enumerate(runs):
        p = run.p_actual
        ax.plot(
            p[:, 0],
            p[:, 1],
            p[:, 2],
            color=_colour(run.controller, i),
            lw=1.0,
            label=run.controller,
        )
    for point, marker in ((p_d[0], "o"), (p_d[-1], "x")):
        ax.scatter(point[0], point[1], point[2], color="k", marker=marker, s=25)
    _equal_axes(ax, np.vstack([p_d, *(run.p_actual for run in runs)]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)", labelpad=-2)
    ax.set_title(title)
    ax.legend(fontsize="small")


def _torques(ax: Axes, run: _native.Run, effort: _F64 | None) -> None:
    for j, name in enumerate(run.joint_names):
        line = ax.plot(run.time, run.tau_applied[:, j], lw=0.9, label=name.removesuffix("_joint"))
        if effort is not None and effort[j] < 100:
            ax.axhline(effort[j], color=line[0].get_color(), lw=0.5, ls=":")
            ax.axhline(-effort[j], color=line[0].get_color(), lw=0.5, ls=":")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("torque (N·m)")
    ax.set_title(f"control input: {run.controller}")
    ax.legend(fontsize="x-small", ncol=2)


def _errors(ax: Axes, runs: Sequence[_native.Run]) -> None:
    for i, run in enumerate(runs):
        c = _colour(run.controller, i)
        ax.semilogy(
            run.time,
            end_point_distance(run),
            color=c,
            lw=1.0,
            label=f"{run.controller}: to end point",
        )
        ax.semilogy(
            run.time,
            running_rms(tool_error(run)),
            color=c,
            lw=1.0,
            ls="--",
            label=f"{run.controller}: running RMS tracking",
        )
    ax.set_xlabel("time (s)")
    ax.set_ylabel("error (m)")
    ax.set_title("RMS error")
    ax.legend(fontsize="x-small")


def trajectory_figure(runs: Sequence[_native.Run]) -> Figure:
    """Desired vs actual tool path for every run: 3D, and x, y, z over time."""
    fig = plt.figure(figsize=(12, 6), layout="constrained")
    grid = fig.add_gridspec(3, 2)
    _trajectory_3d(cast(Axes3D, fig.add_subplot(grid[:, 0], projection="3d")), runs)
    for k, axis in enumerate("xyz"):
        ax = fig.add_subplot(grid[k, 1])
        ax.plot(runs[0].time, runs[0].p_desired[:, k], "k--", lw=1.5, label="desired")
        for i, run in enumerate(runs):
            ax.plot(
                run.time,
                run.p_actual[:, k],
                color=_colour(run.controller, i),
                lw=1.0,
                label=run.controller,
            )
        ax.set_ylabel(f"{axis} (m)")
        if k == 2:
            ax.set_xlabel("time (s)")
        if k == 0:
            ax.legend(fontsize="small", ncol=3)
    fig.suptitle(_title(runs))
    return fig


def torque_figure(run: _native.Run, effort: _F64 | None = None) -> Figure:
    """Applied torque per joint over time; dotted lines mark the wrist effort limits."""
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    _torques(ax, run, effort)
    fig.suptitle(_title([run]))
    return fig


def error_figure(runs: Sequence[_native.Run]) -> Figure:
    """Tracking error, its running RMS, and the distance to the end point, over time."""
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
    for i, run in enumerate(runs):
        c = _colour(run.controller, i)
        ax0.semilogy(
            run.time,
            tool_error(run),
            color=c,
            lw=0.8,
            alpha=0.6,
            label=f"{run.controller}: ‖p_d − p‖",
        )
        ax0.semilogy(
            run.time,
            running_rms(tool_error(run)),
            color=c,
            lw=1.5,
            label=f"{run.controller}: running RMS ({run.rms_tool_error:.2e} m)",
        )
    ax0.set_xlabel("time (s)")
    ax0.set_ylabel("tool position error (m)")
    ax0.set_title("tracking error")
    ax0.legend(fontsize="small")
    _per_run(
        ax1,
        runs,
        end_point_distance,
        "distance to end point (m)",
        "error to the trajectory end point",
        log=True,
        lw=1.2,
    )
    fig.suptitle(_title(runs))
    return fig


def figure2_cases(
    runs_by_case: Sequence[Sequence[_native.Run]], effort: _F64 | None = None
) -> Figure:
    """Fig. 2 with one column per case: the tool path (3D), each controller's torques and the
    RMS error over time, one row each."""
    columns = len(runs_by_case)
    rows = 2 + len(runs_by_case[0])
    fig = plt.figure(figsize=(4.2 * columns, 3.6 * rows), layout="constrained")
    grid = fig.add_gridspec(rows, columns)
    for c, runs in enumerate(runs_by_case):
        title = f"{runs[0].case}: tool path"
        _trajectory_3d(cast(Axes3D, fig.add_subplot(grid[0, c], projection="3d")), runs, title)
        for i, run in enumerate(runs):
            _torques(fig.add_subplot(grid[1 + i, c]), run, effort)
        _errors(fig.add_subplot(grid[rows - 1, c]), runs)
    r = runs_by_case[0][0]
    fig.suptitle(f"Fig. 2: seed {r.seed}, trajectory {r.trajectory} of each case")
    return fig


def figure2(runs: Sequence[_native.Run], effort: _F64 | None = None) -> Figure:
    """The five columns of the paper's Fig. 2 in one row (two torque panels for two runs)."""
    fig = plt.figure(figsize=(5 * (3 + len(runs)) * 0.8, 4.5), layout="constrained")
    n = 3 + len(runs)
    _trajectory_3d(cast(Axes3D, fig.add_subplot(1, n, 1, projection="3d")), runs)
    _per_run(
        fig.add_subplot(1, n, 2),
        runs,
        tool_error,
        "‖p_d − p‖ (m)",
        "trajectory comparison",
        log=False,
        lw=1.0,
    )
    for i, run in enumerate(runs):
        _torques(fig.add_subplot(1, n, 3 + i), run, effort)
    _errors(fig.add_subplot(1, n, n), runs)
    fig.suptitle(_title(runs))
    return fig


def _title(runs: Sequence[_native.Run]) -> str:
    r = runs[0]
    return f"{r.case}, seed {r.seed}, trajectory {r.trajectory}"


def write_figures(
    runs: Sequence[_native.Run], out: str | Path, effort: _F64 | None = None, dpi: int = 120
) -> list[Path]:
    """Writes every figure of the module docstring for ``runs`` into ``out``; returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures: list[tuple[str, Figure]] = [("trajectory.png", trajectory_figure(runs))]
    figures += [(f"torques_{run.controller}.png", torque_figure(run, effort)) for run in runs]
    figures += [("rms_error.png", error_figure(runs)), ("fig2.png", figure2(runs, effort))]
    paths = []
    for name, fig in figures:
        path = out / name
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point of ``python -m idlearn.plots``."""
    parser = argparse.ArgumentParser(
        prog="python -m idlearn.plots",
        description="Plot the paper's Fig. 2 (tool path, torques, RMS error) for one trajectory.",
    )
    parser.add_argument("--case", default="1", help="case: 1-5, caseN, or a case .toml file")
    parser.add_argument(
        "--cases",
        default=None,
        help="comma-separated cases: writes fig2.png alone, one column per case",
    )
    parser.add_argument("--seed", type=int, default=0, help="master seed (as idlearn bench --seed)")
    parser.add_argument("--trajectory", type=int, default=0, help="trajectory index in the case")
    parser.add_argument(
        "--controllers",
        default="backstepping,learned",
        help=f"comma-separated, from: {', '.join(_native.CONTROLLERS)}",
    )
    parser.add_argument("--weights", default=None, help="network weights (default: shipped)")
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    args = parser.parse_args(argv)
    effort = _native.Model.ur5().effort_limits
    names = [name.strip() for name in args.controllers.split(",")]
    if args.cases is not None:
        try:
            by_case = [
                [
                    _native.run_case(case, name, args.seed, args.trajectory, weights=args.weights)
                    for name in names
                ]
                for case in args.cases.split(",")
            ]
        except _native.Error as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        fig = figure2_cases(by_case, effort)
        fig.savefig(out / "fig2.png", dpi=100)
        plt.close(fig)
        print(out / "fig2.png")
        return 0
    try:
        runs = [
            _native.run_case(
                args.case, name.strip(), args.seed, args.trajectory, weights=args.weights
            )
            for name in args.controllers.split(",")
        ]
    except _native.Error as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    for path in write_figures(runs, args.out, effort):
        print(path)
    for run in runs:
        print(f"{run.controller}: RMS tool error {run.rms_tool_error:.3e} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
