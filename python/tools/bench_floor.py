"""The benchmark's wall time against its floor, from parts measured on the same machine in the
same run (a measurement report, not a test; `scripts/bench-floor.sh` runs the benches and the
jobs, then this).

    python3 python/tools/bench_floor.py --criterion target/criterion --job NAME=DIR:SECONDS ...

A job's floor is what its runs cannot take less than, shared out over the cores:

    floor = Σ_runs steps × (plant[case] + nets[controller]) / cores

- `plant[case]`: the median step of `plant_alone/<case>`, the case's episode (the Rapier plant
  with its friction and damping, the reference and the metrics) replaying a backstepping run's
  torques with no controller;
- `nets[learned]`: the bank's memory floor, in passes over its weights (`bank_weights_read_pass`,
  `bank_weights_update_pass`): each of the job's `sgd_steps` reads every weight twice (the
  minibatch's forward and backward passes) and writes it once (the update, which the prediction
  rides on), `sgd_steps × (2 read + 1 update)`; a minibatch with draws from the window counts
  one read pass more, `sgd_steps × (2 read + 1 update) + 1 read`, the floor of the batched step.
  With the main job's one step on the newest sample that is 2 read + 1 update passes, the fewest
  an online step can make. A controller without nets adds nothing (its own law is part of the
  ratio).

Each job's runs and their cases come from its `runs.csv`, each controller's `sgd_steps` and
`draws` from its `summary.json` (the controller's own values where it has some); every run is
counted at the whole trajectory's steps (a diverged run's are fewer, so it is flagged). The
plant's part is the ideal arm's in every job (a realistic job's perturbed plant, sensors and
drives add to its ratio). Each job's wall time is also given against the first job's (the main
job in `scripts/bench-floor.sh`). Standard library only.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
from pathlib import Path

#: The controllers that learn online, with `sgd_steps` SGD steps on a minibatch; the frozen
#: model only predicts.
ONLINE = ("learned", "scratch")


def net_passes(controller: str, sgd_steps: int, draws: int) -> tuple[int, int]:
    """How many passes over the bank's weights `controller`'s step cannot do without, as (read
    passes, update passes), with `sgd_steps` steps on the newest sample and `draws` more."""
    if controller in ONLINE:
        return 2 * sgd_steps + (1 if draws > 0 else 0), sgd_steps
    if controller == "frozen":
        return 1, 0
    return 0, 0


def online_steps(summary: dict, controller: str) -> tuple[int, int]:
    """`controller`'s `sgd_steps` and `draws` in a job's `summary` (its summary.json): its own
    values where the job gave it some (`controller_parameters`, as a realism profile's
    `[params.<controller>]`), else the job's shared `parameters`."""
    own = summary.get("controller_parameters") or {}
    params = own.get(controller, summary["parameters"])
    return int(params["sgd_steps"]), int(params["draws"])


def estimate_file(criterion: Path, bench: str, round_name: str, name: str) -> Path:
    path = criterion / bench / round_name / name
    if not path.exists():
        sys.exit(
            f"bench_floor: no criterion file at {path}: "
            f"run its bench with --save-baseline {round_name}"
        )
    return path


def median_us(criterion: Path, bench: str, round_name: str) -> float:
    """Criterion's median of `bench` (its id, `group/function` or `function`) in round
    `round_name` (the baseline it was saved under), in µs."""
    estimates = json.loads(
        estimate_file(criterion, bench, round_name, "estimates.json").read_text()
    )
    return float(estimates["median"]["point_estimate"]) / 1000.0


def elements(criterion: Path, bench: str, round_name: str) -> int:
    """The throughput (elements per iteration) that `bench` declares."""
    meta = json.loads(estimate_file(criterion, bench, round_name, "benchmark.json").read_text())
    throughput = meta.get("throughput") or {}
    if "Elements" not in throughput:
        sys.exit(f"bench_floor: {bench} declares no throughput in elements")
    return int(throughput["Elements"])


def per_step_us(criterion: Path, bench: str, round_name: str) -> float:
    """`bench`'s median per element (per control step), in µs."""
    return median_us(criterion, bench, round_name) / elements(criterion, bench, round_name)


def against(value: float, floor: float) -> str:
    """`value` (µs) and its ratio to `floor`."""
    return f"{value:.1f} ({value / floor:.2f}×)"


class Parts:
    """The parts of one round of benches, per control step (µs)."""

    def __init__(self, criterion: Path, round_name: str) -> None:
        self.read = median_us(criterion, "bank_weights_read_pass", round_name)
        self.update = median_us(criterion, "bank_weights_update_pass", round_name)
        self.steps = elements(criterion, "plant_alone/case1", round_name)
        self.plant = {
            f"case{n}": per_step_us(criterion, f"plant_alone/case{n}", round_name)
            for n in range(1, 6)
        }

        def median(bench: str) -> float:
            return median_us(criterion, bench, round_name)

        def step(bench: str) -> float:
            return per_step_us(criterion, bench, round_name)

        self.rows = [
            (
                "plant, cases 1 to 5 (plant_alone/case1..5)",
                " ".join(f"{v:.1f}" for v in self.plant.values()),
            ),
            (
                "plant step alone, no friction (plant_step/ur5_4_substeps)",
                f"{median('plant_step/ur5_4_substeps'):.1f}",
            ),
            (
                "Rapier's part of it (…_bare_rapier)",
                f"{median('plant_step/ur5_4_substeps_bare_rapier'):.1f}",
            ),
            (
                "nets' floor: 2 read passes + 1 update pass",
                f"{self.nets('learned', 1, 0):.1f} = 2 × {self.read:.1f} + {self.update:.1f}",
            ),
            (
                "nets' online step alone (bank_sgd_step_then_predict_window1_polyak_unbound)",
                against(
                    median("bank_sgd_step_then_predict_window1_polyak_unbound"),
                    self.nets("learned", 1, 0),
                ),
            ),
            (
                "nets' prediction alone (bank_predict), against one read pass",
                against(median("bank_predict"), self.read),
            ),
            (
                "nets' minibatch floor, 3 steps, 1 draw: 3 × (2 read + 1 update) + 1 read",
                f"{self.nets('learned', 3, 1):.1f}",
            ),
            (
                "nets' minibatch step alone (bank_sgd_steps3_then_predict_batch2_polyak_unbound)",
                against(
                    median("bank_sgd_steps3_then_predict_batch2_polyak_unbound"),
                    self.nets("learned", 3, 1),
                ),
            ),
            (
                "controller steps alone: backstepping, learned (control_step)",
                f"{median('backstepping_step'):.2f} {median('learned_step'):.1f}",
            ),
        ]
        for kind in ("backstepping", "learned"):
            alone = step(f"closed_loop_concurrent/{kind}_1_runs")
            two = step(f"closed_loop_concurrent/{kind}_2_runs")
            self.rows.append(
                (f"{kind} closed loop, case 1: 1 run, 2 runs at once", f"{alone:.1f} {two:.1f}")
            )

    def nets(self, controller: str, sgd_steps: int, draws: int) -> float:
        """The nets' floor of one control step of `controller` (µs), see `net_passes`."""
        reads, updates = net_passes(controller, sgd_steps, draws)
        return reads * self.read + updates * self.update

    def floor_s(self, runs: list[dict[str, str]], summary: dict, cores: int) -> float:
        """The floor of `runs` (rows of a runs.csv) of the job whose summary.json is `summary`
        on `cores` cores, in seconds."""
        unknown = sorted({r["case"] for r in runs} - self.plant.keys())
        if unknown:
            sys.exit(f"bench_floor: cases without a plant_alone bench: {unknown}")
        nets = {
            kind: self.nets(kind, *online_steps(summary, kind))
            for kind in {r["controller"] for r in runs}
        }
        total_us = sum(self.steps * (self.plant[r["case"]] + nets[r["controller"]]) for r in runs)
        return total_us / 1e6 / cores


def parse_job(text: str) -> tuple[str, Path, float]:
    name, _, rest = text.partition("=")
    folder, _, seconds = rest.rpartition(":")
    if not (name and folder and seconds):
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=DIR:SECONDS")
    return name, Path(folder), float(seconds)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--criterion", type=Path, default=Path("target/criterion"))
    parser.add_argument(
        "--rounds", default="before,after", help="the baselines the parts were saved under"
    )
    parser.add_argument(
        "--job", type=parse_job, action="append", required=True, help="NAME=DIR:SECONDS"
    )
    parser.add_argument("--cores", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    names = args.rounds.split(",")
    rounds = [Parts(args.criterion, name) for name in names]

    print(
        f"parts on this machine, µs per control step ({args.cores} cores; "
        f"criterion medians, rounds {args.rounds}):"
    )
    width = max(len(label) for label, _ in rounds[0].rows)
    for i, (label, _) in enumerate(rounds[0].rows):
        values = " | ".join(r.rows[i][1] for r in rounds)
        print(f"  {label:<{width}}  {values}")

    print(
        f"\n{'job':<10} {'runs':>5} {'wall s':>7} {'floor s':>15} {'wall/floor':>12} "
        f"{'wall/first':>10}"
    )
    first_wall = args.job[0][2]
    for name, folder, wall in args.job:
        with (folder / "runs.csv").open(newline="") as f:
            runs = list(csv.DictReader(f))
        summary = json.loads((folder / "summary.json").read_text())
        floors = [r.floor_s(runs, summary, args.cores) for r in rounds]
        mean = sum(floors) / len(floors)
        spread = " | ".join(f"{f:.1f}" for f in floors)
        ratios = "–".join(f"{wall / f:.2f}" for f in sorted(floors, reverse=True))
        diverged = sum(r["status"] != "ok" for r in runs)
        note = f"  ({diverged} runs stopped early, counted whole)" if diverged else ""
        print(
            f"{name:<10} {len(runs):>5} {wall:>7.1f} {spread:>15} "
            f"{wall / mean:>5.2f} ({ratios}) {wall / first_wall:>5.2f}{note}"
        )


if __name__ == "__main__":
    main()
