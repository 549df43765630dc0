"""The cost of one control step on each engine next to Rapier's in the same run, as ratios.

    python python/tools/bench_plants.py [--steps N] [--repeats R]

Each plant holds the UR5 at a pose with its gravity torque, at the
paper's period at 4 substeps, case 4's friction and damping or none; the best of R repeats of
N steps is reported per step and as a ratio to ``idlearn.Plant.step`` (Rapier, called from
Python like the others), measured in the same process.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import idlearn
from idlearn import plants

Q = np.array([0.1, -1.2, 1.0, -0.5, 1.4, 0.3])
URDF = (Path(__file__).resolve().parents[2] / "assets" / "ur5" / "ur5.urdf").read_text()


def best_per_step(
    reset: Callable[[], object],
    step: Callable[[np.ndarray], object],
    tau: np.ndarray,
    steps: int,
    repeats: int,
) -> float:
    """The best over ``repeats`` of the mean time of ``steps`` steps, each run from ``reset()``
    (the held pose drifts off its unstable balance over a few thousand steps)."""
    best = float("inf")
    for _ in range(repeats):
        reset()
        start = time.perf_counter()
        for _ in range(steps):
            step(tau)
        best = min(best, (time.perf_counter() - start) / steps)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    model = idlearn.Model.ur5()
    tau = model.gravity(Q)
    child = {
        "shoulder_pan_joint": "shoulder_link",
        "shoulder_lift_joint": "upper_arm_link",
        "elbow_joint": "forearm_link",
        "wrist_1_joint": "wrist_1_link",
        "wrist_2_joint": "wrist_2_link",
        "wrist_3_joint": "wrist_3_link",
    }
    bodies = []
    for name, pi in zip(model.joint_names, model.dynamic_parameters().reshape(-1, 10), strict=True):
        mass, com = pi[0], pi[1:4] / pi[0]
        xx, xy, yy, xz, yz, zz = pi[4:]
        at_origin = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        inertia = at_origin - mass * (com @ com * np.eye(3) - np.outer(com, com))
        bodies.append({"link": child[name], "mass": mass, "com": com, "inertia": inertia})
    case4 = idlearn.case(4)
    print(f"{'effects':<10}{'plant':<10}{'µs/step':>10}{'× Rapier':>10}")
    for label, friction, damping in (
        ("none", np.zeros(6), np.zeros(6)),
        ("case 4", case4["friction"], case4["damping"]),
    ):
        rapier = idlearn.Plant(model, substeps=4, friction=friction, damping=damping)
        floor = best_per_step(
            lambda rapier=rapier: rapier.reset(Q), rapier.step, tau, args.steps, args.repeats
        )
        print(f"{label:<10}{'rapier':<10}{floor * 1e6:>10.1f}{1.0:>10.2f}")
        for engine in sorted(plants.PLANTS):
            plant = plants.factory(engine)(
                {
                    "urdf": URDF,
                    "tool_frame": "tool0",
                    "joint_names": model.joint_names,
                    "dt": idlearn.PAPER_DT,
                    "substeps": 4,
                    "friction": friction,
                    "friction_model": "coulomb",
                    "damping": damping,
                    "armature": np.zeros(6),
                    "stribeck": None,
                    "bodies": bodies,
                    "options": {},
                    "case": "bench",
                    "seed": 0,
                    "trajectory": 0,
                }
            )
            cost = best_per_step(
                lambda plant=plant: plant.reset(Q, np.zeros(6)),
                plant.step,
                tau,
                args.steps,
                args.repeats,
            )
            print(f"{label:<10}{engine:<10}{cost * 1e6:>10.1f}{cost / floor:>10.2f}")


if __name__ == "__main__":
    main()
