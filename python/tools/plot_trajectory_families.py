"""The two trajectory families on the UR5 side by side (docs/trajectory-families.png): today's
joint-space sampler (a joint box, wrist 3 held at its random start) and the tool-point sampler
(points in a workspace shell solved by position-only inverse kinematics, wrist 3 held at home).

For each family, from both ends of 2000 sampled paths: the tool points seen from above (x-y)
and from the side (distance from the base axis against height), with the tool-point shell and
the workspace check's reach about the shoulder outlined; each joint's angle at the ends; and
each joint's motion over a path, |q_target - q_start|.

    .venv/bin/python python/tools/plot_trajectory_families.py [--csv FILE] [--out PNG]

Without ``--csv`` it writes the CSV first with the controllers crate's example
(``cargo run --release -p idlearn-harness --example trajectory_families``).
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
FAMILIES = {
    "joint_box": "joint-space box (today)",
    "tool_points": "tool points in a shell (paper §IV-B)",
}
# the UR5's WorkspaceCheck defaults: tool 0.25-0.75 m from the shoulder, 0.1 m above the table
MIN_REACH, MAX_REACH, TABLE = 0.25, 0.75, 0.1


def read(csv: Path) -> tuple[dict[str, float], np.ndarray, dict[str, np.ndarray]]:
    """The shell, the shoulder and each family's rows ``x, y, z, q1..q6`` (start, target, ...)."""
    shell: dict[str, float] = {}
    shoulder = np.zeros(3)
    rows: dict[str, list[list[float]]] = {family: [] for family in FAMILIES}
    with csv.open() as f:
        for line in f:
            fields = line.split()
            if line.startswith("# shell"):
                shell = {k: float(v) for k, v in (field.split("=") for field in fields[2:])}
            elif line.startswith("# shoulder"):
                shoulder = np.array([float(field.split("=")[1]) for field in fields[2:]])
            elif not line.startswith(("#", "family")):
                family, _, _, *values = line.strip().split(",")
                rows[family].append([float(v) for v in values])
    return shell, shoulder, {family: np.array(r) for family, r in rows.items()}


def shell_mask(shell: dict[str, float], r: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Whether (distance from the base axis, height above the shoulder) lies in the shell."""
    rho = np.hypot(r, h)
    return (
        (rho >= shell["min_radius"])
        & (rho <= shell["max_radius"])
        & (h >= shell["min_height"])
        & (h <= shell["max_height"])
        & (r >= shell["min_axis_distance"])
    )


def outline(ax, shell: dict[str, float], shoulder: np.ndarray) -> None:
    """The shell (solid) and the check's reach and table (dashed) in the side view."""
    r, z = np.meshgrid(np.linspace(0.0, 0.85, 600), np.linspace(-0.1, 0.95, 600))
    inside = shell_mask(shell, r, z - shoulder[2]).astype(float)
    ax.contour(r, z, inside, levels=[0.5], colors="tab:red", linewidths=1.2)
    angle = np.linspace(-np.pi / 2, np.pi / 2, 200)
    for reach in (MIN_REACH, MAX_REACH):
        ax.plot(reach * np.cos(angle), shoulder[2] + reach * np.sin(angle), "k--", lw=0.8)
    ax.axhline(TABLE, color="k", ls=":", lw=0.8)


def joint_violins(ax, values: np.ndarray) -> None:
    """One violin per joint; a joint that never moves is a bar at its one value."""
    for j in range(values.shape[1]):
        column = values[:, j]
        if np.ptp(column) > 1e-9:
            parts = ax.violinplot(column, positions=[j + 1], widths=0.8, showextrema=True)
            for body in parts["bodies"]:
                body.set(facecolor="tab:blue", alpha=0.5)
            for line in ("cbars", "cmins", "cmaxes"):
                parts[line].set_color("tab:blue")
        else:
            ax.plot([j + 0.6, j + 1.4], [column[0]] * 2, color="tab:blue", lw=3)


def figure(csv: Path, out: Path) -> None:
    shell, shoulder, rows = read(csv)
    fig, axes = plt.subplots(2, 4, figsize=(17, 8.5), constrained_layout=True)
    for row, (family, title) in zip(axes, FAMILIES.items(), strict=True):
        data = rows[family]
        points, q = data[:, :3], data[:, 3:]
        n_paths = len(data) // 2
        offset = points - shoulder
        axis_distance = np.hypot(offset[:, 0], offset[:, 1])
        top, side, angles, motion = row

        top.scatter(points[:, 0], points[:, 1], s=2, alpha=0.3, lw=0)
        for radius in (MIN_REACH, MAX_REACH):
            top.add_patch(plt.Circle((0, 0), radius, fill=False, ls="--", lw=0.8))
        top.add_patch(plt.Circle((0, 0), shell["min_axis_distance"], fill=False, ec="tab:red"))
        top.add_patch(plt.Circle((0, 0), shell["max_radius"], fill=False, ec="tab:red"))
        top.set(xlim=(-0.8, 0.8), ylim=(-0.8, 0.8), aspect="equal", xlabel="x (m)")
        top.set_ylabel(f"{title}\n\ny (m)", fontsize=11)
        top.set_title(f"tool points, top view ({2 * n_paths} ends)")

        side.scatter(axis_distance, points[:, 2], s=2, alpha=0.3, lw=0)
        outline(side, shell, shoulder)
        side.set(xlim=(0, 0.85), ylim=(-0.1, 0.95), aspect="equal")
        side.set(xlabel="distance from the base axis (m)", ylabel="height z (m)")
        side.set_title("side view: shell (red); check's reach, table")

        joint_violins(angles, q)
        angles.set(ylim=(-3.5, 3.5), xticks=range(1, 7), ylabel="q (rad)")
        angles.set_xticklabels([f"q{j}" for j in range(1, 7)])
        angles.set_title("joint angles at the ends")

        delta = np.abs(q[1::2] - q[0::2])
        motion.boxplot(delta, whis=(0, 100))
        motion.set(ylim=(-0.2, 6.5), ylabel="|Δq| (rad), whiskers: the range")
        motion.set_xticks(range(1, 7), [f"q{j}" for j in range(1, 7)])
        motion.set_title(f"motion per path ({n_paths} paths)")
    fig.suptitle(
        f"UR5 trajectory families: {n_paths} sampled paths each, seed 0, wrist 3 held",
        fontsize=13,
    )
    fig.savefig(out, dpi=90)
    print(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--csv", type=Path, help="the example's CSV (default: write it now)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "trajectory-families.png")
    args = parser.parse_args()
    if args.csv is not None:
        figure(args.csv, args.out)
        return
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "trajectory-families.csv"
        command = ["cargo", "run", "--release", "-q", "-p", "idlearn-harness"]
        command += ["--example", "trajectory_families", "--", str(csv)]
        subprocess.run(command, cwd=ROOT, check=True)
        figure(csv, args.out)


if __name__ == "__main__":
    main()
