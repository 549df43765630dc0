"""Python-binding overhead, printed as ratios (a measurement script, not a test).

    .venv/bin/python python/tools/bench_py.py [--repeats N]

1. `Plant.step` from Python vs the same steps in a Rust loop (`Plant._time_steps`, GIL released):
   the difference is what the binding adds per step (argument check, state snapshot, call).
2. `idlearn.run_case` vs `idlearn run` (the release CLI binary, process start included) on the
   same run, and `idlearn.bench` vs `idlearn bench` on the same runs.
3. A controller through the benchmark's door for Python controllers: the built-in backstepping
   against the same law as an `idlearn.Controller` object stepped from Python (the difference is
   the boundary's cost per control step), and that benchmark on 1 and on 2 worker processes
   (`bench(workers=2)`; the speed-up, and the reports compared byte for byte).
"""

from __future__ import annotations

import argparse
import functools
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import idlearn

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "idlearn"
WEIGHTS = ROOT / "assets" / "weights" / "ur5_table1.safetensors"


def step_overhead(repeats: int, steps: int = 300) -> None:
    model = idlearn.Model.ur5()
    plant = idlearn.Plant(model)
    q = np.array([0.1, -1.2, 1.0, -0.5, 1.4, 0.3])
    g = model.gravity(q)  # holds the pose, so every batch runs the same states
    rust, python = [], []
    for _ in range(repeats):
        plant.reset(q)
        rust.append(plant._time_steps(g, steps))
        plant.reset(q)
        start = time.perf_counter()
        for _ in range(steps):
            plant.step(g)
        python.append((time.perf_counter() - start) / steps)
    r, p = statistics.median(rust), statistics.median(python)
    print(
        f"Plant.step: Rust loop {r * 1e6:.2f} us, from Python {p * 1e6:.2f} us per step "
        f"(medians of {repeats} x {steps}); binding adds {(p - r) * 1e6:.2f} us, ratio {p / r:.3f}"
    )


def timed(f: object, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()  # type: ignore[operator]
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run_vs_cli(repeats: int) -> None:
    if not BINARY.is_file():
        print(f"{BINARY} not built: cargo build --release -p idlearn-cli")
        return
    kinds = ["backstepping"] + (["learned"] if WEIGHTS.is_file() else ["offset-only"])
    for kind in kinds:
        args = ["run", "--case", "2", "--controller", kind, "--seed", "0", "--trajectory", "0"]
        cli = timed(
            functools.partial(
                subprocess.run, [str(BINARY), *args], check=True, capture_output=True
            ),
            repeats,
        )
        py = timed(functools.partial(idlearn.run_case, 2, kind, seed=0, trajectory=0), repeats)
        print(
            f"run_case(2, {kind!r}): Python {py * 1e3:.1f} ms, "
            f"CLI `idlearn run` {cli * 1e3:.1f} ms "
            f"(medians of {repeats}); ratio Python/CLI {py / cli:.3f}"
        )
    with tempfile.TemporaryDirectory() as out:
        args = [
            "bench",
            "--cases",
            "2",
            "--controllers",
            ",".join(kinds),
            "--trajectories",
            "8",
            "--seed",
            "0",
            "--out",
            out,
        ]
        cli = timed(
            lambda: subprocess.run([str(BINARY), *args], check=True, capture_output=True), repeats
        )
    py = timed(lambda: idlearn.bench(cases=[2], controllers=kinds, trajectories=8, seed=0), repeats)
    print(
        f"bench(case 2, {'+'.join(kinds)}, 8 trajectories): Python {py:.2f} s, CLI {cli:.2f} s; "
        f"ratio Python/CLI {py / cli:.3f}"
    )


def through_the_door(context: dict) -> idlearn.Controller:
    """The built-in backstepping as an object stepped from Python."""
    return idlearn.Controller(
        "backstepping", context["case_id"], context["seed"], context["trajectory"]
    )


def custom_controllers(repeats: int, trajectories: int = 8) -> None:
    steps = trajectories * idlearn.PAPER_STEPS
    kwargs = dict(cases=[2], trajectories=trajectories, seed=0, threads=1)
    built_in = timed(lambda: idlearn.bench(controllers=["backstepping"], **kwargs), repeats)
    door = timed(lambda: idlearn.bench(controllers=[("door", through_the_door)], **kwargs), repeats)
    print(
        f"bench(case 2, {trajectories} trajectories, 1 thread): built-in backstepping "
        f"{built_in / steps * 1e6:.1f} us a step, through the Python door "
        f"{door / steps * 1e6:.1f} us; the boundary adds {(door - built_in) / steps * 1e6:.1f} us "
        f"a step, ratio {door / built_in:.3f}"
    )
    door_runs = dict(cases=[2], controllers=[("door", through_the_door)], trajectories=50, seed=0)
    one = timed(lambda: idlearn.bench(**door_runs, threads=1), repeats)
    two = timed(lambda: idlearn.bench(**door_runs, workers=2), repeats)
    same = (
        idlearn.bench(**door_runs, threads=1).to_json()
        == idlearn.bench(**door_runs, workers=2).to_json()
    )
    print(
        f"bench(case 2, backstepping through the door, 50 trajectories): 1 process {one:.2f} s, "
        f"2 worker processes {two:.2f} s (medians of {repeats}); speed-up {one / two:.2f}x; "
        f"reports byte-identical: {same}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    step_overhead(args.repeats * 3)
    run_vs_cli(args.repeats)
    custom_controllers(args.repeats)


if __name__ == "__main__":
    main()
