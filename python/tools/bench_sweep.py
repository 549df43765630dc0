"""A study's throughput on one worker and on several, printed as ratios (a measurement script,
not a test).

    .venv/bin/python python/tools/bench_sweep.py [--workers 2] [--trajectories 10]

Runs the same study (4 configurations x 5 cases x N trajectories of the learned controller,
seed 1) on 1 local worker thread, on ``--workers`` local threads and on a local Ray instance
with ``--workers`` CPUs (started by the study, and already running), checks that the tables
are byte-identical and prints each wall time, runs per second and the speed-up over one worker.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

from idlearn import sweep


def study(trajectories: int) -> dict[str, Any]:
    return {
        "name": "throughput",
        "cases": [1, 2, 3, 4, 5],
        "controllers": ["learned"],
        "trajectories": trajectories,
        "seeds": [1],
        "grid": {"learning_rate": [1e-3, 2e-3], "offset_rate": [0.1, 0.2]},
    }


def timed(description: dict[str, Any], out: Path, **engine: Any) -> tuple[float, bytes]:
    start = time.perf_counter()
    result = sweep.run_study(description, out, **engine)
    return time.perf_counter() - start, result.runs.read_bytes()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--trajectories", type=int, default=10)
    args = parser.parse_args()
    description = study(args.trajectories)
    runs = 4 * 5 * args.trajectories
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        one, table = timed(description, root / "one", workers=1)
        many, table_many = timed(description, root / "many", workers=args.workers)
        ray_wall, table_ray = timed(
            description, root / "ray", address="local", workers=args.workers
        )
        import ray

        ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
        try:
            warm, table_warm = timed(description, root / "warm", address="auto")
        finally:
            ray.shutdown()
    assert table_many == table and table_ray == table == table_warm, "the tables differ"
    print(f"{runs} runs, tables byte-identical")
    for name, wall in (
        ("1 thread", one),
        (f"{args.workers} threads", many),
        (f"Ray, {args.workers} CPUs (start-up included)", ray_wall),
        (f"Ray, {args.workers} CPUs (already running)", warm),
    ):
        print(f"{name:<36} {wall:7.1f} s  {runs / wall:6.2f} runs/s  x{one / wall:.2f}")


if __name__ == "__main__":
    main()
