"""The benchmark's floor (``python/tools/bench_floor.py``): each run counts the passes over the
nets' weights its own controller's online step makes, ``sgd_steps × (2 read + 1 update)`` and
one read more with draws, with the controller's own ``sgd_steps`` and ``draws`` where the job
gave it some (a realism profile's ``[params.<controller>]``)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python" / "tools"))

import bench_floor  # noqa: E402

READ_US, UPDATE_US, PLANT_US, STEPS, CORES = 2.0, 5.0, 11.0, 10, 2


def parts() -> bench_floor.Parts:
    """A round's parts with passes and a plant of known cost (no criterion files read)."""
    p = object.__new__(bench_floor.Parts)
    p.read, p.update, p.steps, p.plant = READ_US, UPDATE_US, STEPS, {"case1": PLANT_US}
    return p


def floor_by_hand(sgd_steps: int, draws: int) -> float:
    """One run of the plant and a learning controller, and one of the plant alone, in s."""
    nets = sgd_steps * (2 * READ_US + UPDATE_US) + (READ_US if draws else 0.0)
    return STEPS * ((PLANT_US + nets) + PLANT_US) / 1e6 / CORES


RUNS = [{"case": "case1", "controller": "learned"}, {"case": "case1", "controller": "pid"}]
SHARED = {"sgd_steps": 1, "draws": 0}


@pytest.mark.parametrize(
    ("summary", "own"),
    [
        ({"parameters": SHARED}, (1, 0)),
        ({"parameters": {"sgd_steps": 3, "draws": 1}}, (3, 1)),
        (
            {
                "parameters": SHARED,
                "controller_parameters": {
                    "learned": {"sgd_steps": 3, "draws": 1},
                    "pid": {"sgd_steps": 2, "draws": 0},
                },
            },
            (3, 1),
        ),
        (
            {"parameters": SHARED, "controller_parameters": {"pid": {"sgd_steps": 4, "draws": 1}}},
            (1, 0),
        ),
    ],
)
def test_a_runs_floor_counts_its_own_controllers_online_steps(summary, own):
    assert bench_floor.online_steps(summary, "learned") == own
    assert parts().floor_s(RUNS, summary, CORES) == pytest.approx(floor_by_hand(*own), rel=1e-12)
