"""The search that chose the model-based baselines' own gains (docs/baselines.md).

Each baseline adds one mechanism to backstepping's calibrated PD loop (the same Kp = Kd), and its
gain is searched alone on seed 1's trajectories (the benchmark reports seed 0): for every value,
the mean RMS tool error of each case and their sum, diverged and saturating runs. The rule is
the learned controller's (docs/tuning.md): the value with the lowest sum among those with no
diverged or saturating run, with a margin below the values where runs start to diverge.

    .venv/bin/python python/tools/tune_baselines.py [--trajectories 50]
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import idlearn

GRID: dict[str, tuple[str, list[float]]] = {
    "pid": ("ki", [250.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0]),
    "observer": ("observer_gain", [10.0, 20.0, 50.0, 100.0, 200.0, 300.0]),
    "adaptive": ("adaptation_gain", [5.0, 10.0, 20.0, 50.0, 100.0, 200.0]),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectories", type=int, default=50)
    parser.add_argument("--controllers", default=",".join(GRID))
    parser.add_argument(
        "--friction-gains",
        default="1,10,30,100",
        help="friction_adaptation_gain values tried at the chosen adaptation_gain",
    )
    parser.add_argument(
        "--adaptation-gain",
        type=float,
        default=None,
        help="the adaptation_gain the friction search uses (default: the shipped one)",
    )
    args = parser.parse_args()
    print("| controller | parameters | cases 1-5 (mm) | sum | diverged / saturating runs |")
    print("|---|---|---|---|---|")
    for controller in args.controllers.split(","):
        name, values = GRID[controller]
        for value in values:
            row(controller, {name: value}, args.trajectories)
    if "adaptive" in args.controllers.split(","):
        gain = args.adaptation_gain or idlearn.default_parameters()["adaptation_gain"]
        for value in (float(v) for v in args.friction_gains.split(",")):
            row(
                "adaptive",
                {"adaptation_gain": gain, "friction_adaptation_gain": value},
                args.trajectories,
            )


def row(
    controller: str,
    params: dict[str, float],
    trajectories: int,
    preset: str | None = None,
    world: dict[str, Any] | None = None,
) -> None:
    """One table row: ``controller`` under ``params`` (and ``preset``, and ``world``'s
    keywords, which the row does not print) on seed 1."""
    start = time.perf_counter()
    report = idlearn.bench(
        controllers=[controller],
        trajectories=trajectories,
        seed=1,
        preset=preset,
        **(world or {}),
        **params,
    )  # type: ignore[arg-type]
    means, diverged, saturating = [], 0, 0
    for case in report.summary["cases"]:
        (c,) = case["controllers"]
        means.append(c["rms_tool_error"]["mean"] * 1e3 if c["rms_tool_error"] else float("nan"))
        diverged += c["diverged"]
        saturating += c["runs_with_saturation"]
    label = ", ".join(f"{k} = {v:g}" for k, v in params.items())
    print(
        f"| {controller} | {label} | {' '.join(f'{m:.3g}' for m in means)} | {sum(means):.4g} | "
        f"{diverged} / {saturating} |  ({time.perf_counter() - start:.0f} s)",
        flush=True,
    )


if __name__ == "__main__":
    main()
