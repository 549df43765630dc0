"""The searches behind the paper's recipe beside ours (docs/paper-recipe.md), on seed 1's
trajectories (the benchmark reports seed 0), by the paper's own criterion, the tracking error:

1. the preset ``paper``'s values the paper does not give, for the learned controller: its one
   scalar offset rate ``eta`` (eq. 12) at the window of 200, then the sliding window's length
   (§III-C) at the preset's ``eta`` (the chosen one, once written into the preset);
2. the scalar ``eta`` on PyBullet as loaded, the paper's trajectories, as printed (its world,
   ``regenerate_docs.WORLDS``), where the tool body lifts the bound that holds it on the arm
   as the file describes it;
3. a stiff backstepping: the gain ``Kp = Kd`` that gives backstepping its own best tracking on
   the shipped cases, with no diverged or saturating run, beside the calibrated 21.1 that puts
   case 2 at the paper's 30 mm.

    .venv/bin/python python/tools/tune_paper.py [--trajectories 10]
        [--only eta|window|world-eta|stiff]
"""

from __future__ import annotations

import argparse

import regenerate_docs
from tune_baselines import row

ETA = [1e-5, 3e-5, 1e-4, 2e-4, 3e-4, 1e-3]
WINDOWS = [50, 200, 1000]
WORLD_ETA = [2e-4, 1e-3, 1e-2, 0.1, 0.3, 0.5]
GAINS = [21.1, 30.0, 50.0, 100.0, 150.0, 200.0, 250.0, 300.0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectories", type=int, default=10)
    parser.add_argument("--only", choices=("eta", "window", "world-eta", "stiff"))
    args = parser.parse_args()
    print("| controller | parameters | cases 1-5 (mm) | sum | diverged / saturating runs |")
    print("|---|---|---|---|---|")
    if args.only in (None, "eta"):
        for eta in ETA:
            row("learned", {"offset_rate": eta, "window": 200}, args.trajectories, preset="paper")
    if args.only in (None, "window"):
        for window in WINDOWS:
            row("learned", {"window": window}, args.trajectories, preset="paper")
    if args.only in (None, "world-eta"):
        world = {w: over for w, _, over in regenerate_docs.WORLDS}["pybullet-loaded-tool-points"]
        world = {k: v for k, v in world.items() if k != "offset_rate"}
        for eta in WORLD_ETA:
            row("learned", {"offset_rate": eta}, args.trajectories, preset="paper", world=world)
    if args.only in (None, "stiff"):
        for gain in GAINS:
            row("backstepping", {"kp": gain, "kd": gain}, args.trajectories)


if __name__ == "__main__":
    main()
