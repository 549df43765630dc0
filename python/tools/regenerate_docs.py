"""Writes every results table of README.md and docs/ from the committed benchmark results.

    python python/tools/regenerate_docs.py --run     # re-run every experiment into docs/results/
    python python/tools/regenerate_docs.py --run --from NAME  # … from experiment NAME on
    python python/tools/regenerate_docs.py           # rewrite the generated blocks from them
    python python/tools/regenerate_docs.py --check   # exit 1 if a generated block is stale
    python python/tools/regenerate_docs.py --profile-params ur5e  # a profile's tuned tables

An experiment is one ``idlearn.bench`` call (``EXPERIMENTS``); ``--run`` writes its ``Report``
to ``docs/results/<experiment>/`` exactly as ``idlearn bench --out`` would. A generated block is
the text between ``<!-- generated: NAME -->`` and ``<!-- /generated -->`` in a Markdown file,
where ``PAGES`` puts it. Its text is the template ``docs/templates/NAME.md`` (Jinja) filled with
the values ``BLOCKS[NAME]`` computes from the committed results (and, for ``cli-help``, from
the ``idlearn`` binary's help): the prose lives in the template, the numbers come from here. So
a number changed by hand in a table, or a block whose marker was deleted, is found by
``--check`` (``python/tests/test_docs.py`` runs it, and re-runs the experiments to check the
results files).
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import math
import re
import subprocess
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import jinja2

import break_points

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results"
TEMPLATES = ROOT / "docs" / "templates"
BINARY = ROOT / "target" / "release" / "idlearn"

#: The controllers of Table III on the realistic UR5 (``assets/realism/ur5.toml``).
REALISTIC_CONTROLLERS = ["backstepping", "learned", "frozen", "pid", "adaptive", "observer"]
#: Backstepping's gain ``Kp = Kd`` for its own best tracking, chosen on seed 1
#: (``python/tools/tune_paper.py --only stiff``), beside the calibrated 21.1.
STIFF_GAIN = 200.0
#: The model-based controllers, whose model a profile's ``[model]`` reaches.
MODEL_BASED = ["backstepping", "pid", "adaptive", "observer"]
#: The effects of a realism profile, each run alone.
EFFECTS = ("plant", "sensors", "actuators")

#: Each experiment's ``idlearn.bench`` keywords, beyond the defaults (seed 0, 50 trajectories
#: of cases 1-5, the robot's shipped weights).
EXPERIMENTS: dict[str, dict[str, Any]] = {
    "main": {},
    "baselines": {"controllers": ["backstepping", "pid", "adaptive", "observer"]},
    "ablations": {"controllers": ["frozen", "scratch", "offset-only"]},
    "printed": {"controllers": ["learned"], "net_input": "desired", "offset_target": "desired"},
    "stiff": {"controllers": ["backstepping"], "kp": STIFF_GAIN, "kd": STIFF_GAIN},
    "paper": {"preset": "paper", "controllers": ["backstepping", "learned"]},
    "ur10": {"robot": "ur10"},
    "panda": {"robot": "panda"},
    "realistic": {"realism": "ur5", "controllers": REALISTIC_CONTROLLERS},
    "realistic-seed1": {"realism": "ur5", "controllers": ["learned"], "seed": 1},
    **{
        f"realistic-{effect}": {"realism": f"ur5:{effect}", "controllers": ["learned", "observer"]}
        for effect in EFFECTS
    },
    "realistic-unmodelled": {
        "realism": "ur5",
        "controllers": MODEL_BASED,
        "model_armature": False,
    },
    "ur5e": {"robot": "ur5e"},
    # the UR5e profile names its arm: these run the UR5e at its 500 Hz
    "ur5e-realistic": {"realism": "ur5e", "controllers": REALISTIC_CONTROLLERS},
    "ur5e-unmodelled": {"realism": "ur5e", "controllers": MODEL_BASED, "model_armature": False},
}
#: The controllers of the equal tuning budget on the realistic UR5, each searched by its study
#: ``assets/studies/tune_realistic_<controller>.toml``; their trials are
#: ``docs/results/tuning/<controller>.csv`` and the values found the profile's
#: ``[params.<controller>]``.
TUNED = ["backstepping", "learned", "pid", "adaptive", "observer"]
TUNING = RESULTS / "tuning"
#: The realistic arms searched at the equal budget: each profile's studies
#: (``assets/studies/<prefix>_<controller>.toml``) and the folder of their trials.
SEARCHES: dict[str, tuple[str, Path]] = {
    "ur5": ("tune_realistic", TUNING),
    "ur5e": ("tune_ur5e", TUNING / "ur5e"),
}
#: What every controller ran with on the realistic UR5 before the equal budget: its ideal-arm
#: values (the defaults, as the docs test checks), the learned controller's online step from its
#: own earlier search on this arm (docs/record/tuning.md).
AS_SHIPPED: dict[str, Any] = {
    "kp": 21.1,
    "kd": 21.1,
    "offset_rate": 0.15,
    "learning_rate": 4e-3,
    "polyak_c": 0.25,
    "draws": 0,
    "sgd_steps": 1,
    "ki": 2000.0,
    "observer_gain": 300.0,
    "adaptation_gain": 100.0,
    "friction_adaptation_gain": 30.0,
}
AS_SHIPPED_LEARNED: dict[str, Any] = {"polyak_c": 1.0, "draws": 1, "sgd_steps": 3}
EXPERIMENTS["realistic-as-shipped"] = {
    "realism": "ur5",
    "controllers": REALISTIC_CONTROLLERS,
    **AS_SHIPPED,
    "controller_params": {"learned": AS_SHIPPED_LEARNED},
}
EXPERIMENTS.update(break_points.experiments())


def shipped_weights(stem: str) -> str:
    """The path of the shipped weights ``assets/weights/<stem>.safetensors``."""
    return str(ROOT / "assets" / "weights" / f"{stem}.safetensors")


#: The deviation ladder: the preset ``paper`` (the paper's recipe as printed), then each of the
#: shipped recipe's departures from it, alone and then one after another in this order up to
#: the shipped defaults. Each rung: its name, what it switches, the command line's flags, and
#: ``idlearn.bench``'s keywords over the preset.
LADDER: list[tuple[str, str, str, dict[str, Any]]] = [
    (
        "eta",
        "inertia-scaled offset rate",
        "--offset-scale inertia --offset-rate 0.15",
        {"offset_scale": "inertia", "offset_rate": 0.15},
    ),
    (
        "net-input",
        "outer loop in the net's input",
        "--net-input reference",
        {"net_input": "reference"},
    ),
    (
        "offset-target",
        "outer loop in the offset's target",
        "--offset-target reference",
        {"offset_target": "reference"},
    ),
    ("polyak", "Polyak cap on the online step", "--polyak-c 0.25", {"polyak_c": 0.25}),
    (
        "online-sgd",
        "online rate 4e-3 on the newest sample",
        "--learning-rate 4e-3 --draws 0",
        {"learning_rate": 4e-3, "draws": 0},
    ),
    ("friction", "Coulomb friction, calibrated", "--cases 1,2,3,4,5", {"cases": [1, 2, 3, 4, 5]}),
    ("wrist", "wrist 3 held", "--hold-joints 5", {"hold_joints": [5]}),
    (
        "model",
        "the shipped model (data recipe, 40 epochs, best held-out epoch, wrist 3 held)",
        "--weights assets/weights/ur5_table1.safetensors",
        {"weights": shipped_weights("ur5_table1")},
    ),
]
#: Rungs the ladder takes alone only: the shipped model's two halves, each on the paper's side
#: of the other (their weights trained for the ladder, assets/weights/README.md).
LADDER_ALONE: list[tuple[str, str, str, dict[str, Any]]] = [
    (
        "data",
        "data recipe: windows, dither, backstepping's feedback (200 epochs, every joint)",
        "--weights assets/weights/ur5_windows_wrist_free.safetensors",
        {"weights": shipped_weights("ur5_windows_wrist_free")},
    ),
    (
        "epochs",
        "40 epochs, best held-out epoch kept (the paper's data)",
        "--weights assets/weights/ur5_paper_early_stop.safetensors",
        {"weights": shipped_weights("ur5_paper_early_stop")},
    ),
]


def ladder_experiments() -> dict[str, dict[str, Any]]:
    """The ladder's experiments: ``ladder-<rung>`` each rung alone, ``ladder-to-<rung>`` the
    rungs up to it together."""
    base = {"preset": "paper", "controllers": ["backstepping", "learned"]}
    experiments = {
        f"ladder-{name}": {**base, **kwargs} for name, _, _, kwargs in [*LADDER_ALONE, *LADDER]
    }
    together: dict[str, Any] = dict(base)
    for name, _, _, kwargs in LADDER:
        together = {**together, **kwargs}
        experiments[f"ladder-to-{name}"] = dict(together)
    return experiments


EXPERIMENTS.update(ladder_experiments())

#: PyBullet as the paper would have met it (``docs/plants.md``): its default loading, a link
#: without ``<inertial>`` (the UR5's ``tool0``) a 1 kg body of unit inertia, with the velocity
#: motors off (on, they hold every joint at rest) and the inertias from the file (recomputed
#: from the mesh-less URDF's shapes, the arm diverges within 50 steps).
PYBULLET_AS_LOADED = {"loading": "default", "velocity_motors": "off", "inertia": "file"}
#: The one scalar ``eta`` of eq. 12 on PyBullet as loaded, chosen on seed 1 on the paper's
#: trajectories as printed (``python/tools/tune_paper.py --only world-eta``); its tool body
#: lifts the bound that holds the preset's 2e-4 on the arm as the file describes it.
PYBULLET_AS_LOADED_ETA = 0.3


#: The paper's world: each engine and trajectory family, its ``idlearn.bench`` keywords over
#: the preset ``paper``. The exact engines reproduce Rapier's plant, so they run Rapier's
#: models; PyBullet as loaded runs the models of data collected on it
#: (``assets/weights/README.md``).
WORLDS: list[tuple[str, str, dict[str, Any]]] = [
    ("rapier-joint-box", "Rapier, joint box", {}),
    (
        "rapier-tool-points",
        "Rapier, tool points",
        {"trajectory_family": "tool_points", "weights": shipped_weights("ur5_paper_tool_points")},
    ),
    ("pybullet-exact-joint-box", "PyBullet exact, joint box", {"plant": "pybullet"}),
    (
        "pybullet-exact-tool-points",
        "PyBullet exact, tool points",
        {
            "plant": "pybullet",
            "trajectory_family": "tool_points",
            "weights": shipped_weights("ur5_paper_tool_points"),
        },
    ),
    ("mujoco-joint-box", "MuJoCo, joint box", {"plant": "mujoco"}),
    (
        "mujoco-tool-points",
        "MuJoCo, tool points",
        {
            "plant": "mujoco",
            "trajectory_family": "tool_points",
            "weights": shipped_weights("ur5_paper_tool_points"),
        },
    ),
    (
        "pybullet-loaded-joint-box",
        "PyBullet as loaded, joint box",
        {
            "plant": "pybullet",
            "plant_options": PYBULLET_AS_LOADED,
            "offset_rate": PYBULLET_AS_LOADED_ETA,
            "weights": shipped_weights("ur5_paper_pybullet_joint_box"),
        },
    ),
    (
        "pybullet-loaded-tool-points",
        "PyBullet as loaded, tool points",
        {
            "plant": "pybullet",
            "plant_options": PYBULLET_AS_LOADED,
            "offset_rate": PYBULLET_AS_LOADED_ETA,
            "trajectory_family": "tool_points",
            "weights": shipped_weights("ur5_paper_pybullet_tool_points"),
        },
    ),
]
#: The readings of the online step the paper leaves open, each over its world: its name, what
#: it is, the flags, and ``idlearn.bench``'s keywords. The whole window as the batch is
#: measured on seed 1 only ([record/tuning.md]): 200 samples a step cost too much for 250 runs.
READINGS: list[tuple[str, str, str, dict[str, Any]]] = [
    ("printed", "as printed", "", {}),
    ("adam", "Adam online", "--online-optimizer adam", {"online_optimizer": "adam"}),
    (
        "policy",
        "`qdd_d` as an acceleration policy",
        "--net-input reference --offset-target reference",
        {"net_input": "reference", "offset_target": "reference"},
    ),
    (
        "all",
        "Adam, `qdd_d` as a policy",
        "--online-optimizer adam --net-input reference --offset-target reference",
        {"online_optimizer": "adam", "net_input": "reference", "offset_target": "reference"},
    ),
]


def world_experiment(world: str, reading: str) -> str:
    """The experiment of ``world`` under ``reading``: the preset itself for Rapier's joint box
    as printed."""
    return (
        "paper"
        if (world, reading) == ("rapier-joint-box", "printed")
        else f"world-{world}-{reading}"
    )


def world_experiments() -> dict[str, dict[str, Any]]:
    """The paper's world's experiments: backstepping once per world (as printed), the learned
    controller under every reading."""
    experiments = {}
    for world, _, over in WORLDS:
        for reading, _, _, kwargs in READINGS:
            name = world_experiment(world, reading)
            if name == "paper":
                continue
            kinds = ["backstepping", "learned"] if reading == "printed" else ["learned"]
            experiments[name] = {"preset": "paper", "controllers": kinds, **over, **kwargs}
    return experiments


EXPERIMENTS.update(world_experiments())
#: The world and reading that work best without the nets: the offset of eq. 12 alone.
OFFSET_ONLY_WORLD = ("pybullet-loaded-tool-points", "policy")
EXPERIMENTS["world-offset-only"] = {
    **EXPERIMENTS[world_experiment(*OFFSET_ONLY_WORLD)],
    "controllers": ["offset-only"],
}

#: Table III of the shipped controllers on each other engine, at its exact settings.
ENGINES = {"pybullet": "PyBullet", "mujoco": "MuJoCo"}
ENGINE_CONTROLLERS = ["backstepping", "learned", "observer"]
EXPERIMENTS.update(
    {f"engine-{e}": {"plant": e, "controllers": ENGINE_CONTROLLERS} for e in ENGINES}
)

#: The supervisor's worlds (docs/supervisor.md): every shipped arm on the ideal plant, and the
#: realistic UR5 whole and each effect alone; each world's experiment name and its label.
SUPERVISOR_WORLDS: dict[str, tuple[str, dict[str, Any]]] = {
    "ur5": ("UR5", {}),
    "ur10": ("UR10", {"robot": "ur10"}),
    "panda": ("Panda", {"robot": "panda"}),
    "realistic": ("realistic UR5", {"realism": "ur5"}),
    **{f"realistic-{e}": (f"realistic UR5, {e} alone", {"realism": f"ur5:{e}"}) for e in EFFECTS},
}
#: The controllers run with and without the supervisor.
SUPERVISED_CONTROLLERS = ["backstepping", "learned", "pid", "adaptive", "observer"]
#: How much the supervised mean may exceed the better of the controller and its fallback alone.
SUPERVISOR_MARGIN = 0.10
#: Every world twice, the arm's protective stops on: ``stops-<world>`` without the supervisor,
#: ``supervised-<world>`` with it at its defaults.
EXPERIMENTS.update(
    {
        f"{name}-{world}": {
            "controllers": SUPERVISED_CONTROLLERS,
            "protective_stops": True,
            **over,
            **extra,
        }
        for world, (_, over) in SUPERVISOR_WORLDS.items()
        for name, extra in (("stops", {}), ("supervised", {"supervisor": True}))
    }
)

#: The files of an experiment that are committed (``runs.json`` repeats ``runs.csv`` with the
#: trajectories' end points; only the main job's is kept, to check the main job byte for byte).
EXPERIMENT_FILES = ("runs.csv", "summary.json", "table3.md")
MAIN_FILES = ("runs.csv", "runs.json", "summary.json", "table3.md")

#: ``idlearn`` commands whose ``--help`` docs/cli.md shows.
CLI_COMMANDS: tuple[tuple[str, ...], ...] = ((), ("bench",), ("run",), ("collect",), ("calibrate",))

MM = 1e3


def experiment_files(name: str) -> tuple[str, ...]:
    return MAIN_FILES if name == "main" else EXPERIMENT_FILES


def run_experiment(name: str, out: Path, **overrides: Any) -> None:
    """Runs experiment ``name`` into ``out``, with ``overrides`` of its keywords (``part=(k,
    n)`` for a part of its runs)."""
    import idlearn

    report = idlearn.bench(**{**EXPERIMENTS[name], **overrides})
    out.mkdir(parents=True, exist_ok=True)
    report.write(out)
    for path in out.iterdir():
        if path.name not in experiment_files(name):
            path.unlink()


@functools.cache
def load(name: str) -> dict[str, Any]:
    """The committed ``summary.json`` of experiment ``name``."""
    summary: dict[str, Any] = json.loads((RESULTS / name / "summary.json").read_text())
    return summary


@functools.cache
def load_runs(name: str) -> list[dict[str, str]]:
    """The committed ``runs.csv`` of experiment ``name``, one dict per row."""
    with (RESULTS / name / "runs.csv").open(newline="") as f:
        return list(csv.DictReader(f))


# ---- numbers as the tables print them (the templates' filters) -----------------------------


def sig(x: float, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures, without an exponent (``0.00621``, ``27.2``)."""
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    decimals = max(digits - 1 - math.floor(math.log10(abs(x))), 0)
    return f"{x:.{decimals}f}"


def mean_std(stats: dict[str, Any] | None) -> str:
    """A summary's ``mean ± std`` in mm, the std to the mean's decimals; ``-`` for none."""
    if stats is None:
        return "-"
    mean = sig(stats["mean"] * MM)
    decimals = len(mean.split(".")[1]) if "." in mean else 0
    return f"{mean} ± {stats['std'] * MM:.{decimals}f}"


def ratio_range(ratios: Iterable[float]) -> str:
    """``3.1–9.3×`` from the lowest to the highest ratio, to 2 figures (``2.7×`` if equal)."""
    ratios = list(ratios)
    lo, hi = sig(min(ratios), 2), sig(max(ratios), 2)
    return f"{lo}×" if lo == hi else f"{lo}–{hi}×"


def sci(x: float, digits: int = 2) -> str:
    """``x`` to ``digits`` significant figures with an exponent (``3.7e-3``)."""
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def uniform(values: list[Any], start: int, stop: int) -> Any:
    """The one value of ``values[start:stop]`` (a profile's per-joint list that a page prints
    once for several joints), refused if they differ."""
    distinct = set(values[start:stop])
    if len(distinct) != 1:
        raise ValueError(f"joints {start + 1}-{stop} differ: {values[start:stop]}")
    return distinct.pop()


def power_of_two(n: int) -> int:
    """The exponent ``k`` of ``n = 2^k``, refused if there is none."""
    if n <= 0 or n & (n - 1):
        raise ValueError(f"{n} is not a power of two")
    return n.bit_length() - 1


FILTERS: dict[str, Callable[..., Any]] = {
    "fmt": format,
    "sig": sig,
    "mean_std": mean_std,
    "ratio_range": ratio_range,
    "sci": sci,
    "uniform": uniform,
    "power_of_two": power_of_two,
}


def fail(message: str) -> str:
    """Stops a template that meets values its prose does not describe."""
    raise ValueError(message)


# ---- what the blocks compare ----------------------------------------------------------------


def controller(case: dict[str, Any], kind: str) -> dict[str, Any]:
    for c in case["controllers"]:
        if c["controller"] == kind:
            return c
    raise KeyError(f"case {case['case']} has no controller {kind}")


def cases_of(summary: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {case["case"]: case for case in summary["cases"]}


def case_number(case: dict[str, Any]) -> str:
    return case["case"].removeprefix("case")


def mean(c: dict[str, Any]) -> float:
    """A controller's mean RMS tool error over its runs (m)."""
    value: float = c["rms_tool_error"]["mean"]
    return value


def lost(c: dict[str, Any]) -> int:
    """A controller's runs that diverged or touched a torque limit."""
    return int(c["diverged"] + c["runs_with_saturation"])


def means_mm(cs: list[dict[str, Any]]) -> list[float]:
    """Each controller summary's mean RMS tool error in mm, infinite where every run diverged."""
    return [mean(c) * MM if c["rms_tool_error"] else math.inf for c in cs]


def best(cells: dict[str, dict[str, Any]]) -> str:
    """The controller with the lowest mean RMS error among ``cells``."""
    return min(
        (kind for kind, c in cells.items() if c["rms_tool_error"] is not None),
        key=lambda kind: mean(cells[kind]),
    )


def row(cells: dict[str, dict[str, Any]], **more: Any) -> dict[str, Any]:
    """A table row of ``cells`` (controller → its summary), with the lowest mean's controller
    as ``best``."""
    return {"cells": cells, "best": best(cells), **more}


# ---- the blocks: each computes its template's values -----------------------------------------


def block_table3() -> dict[str, Any]:
    """README, docs/results.md: Table III of the main job beside the paper's."""
    rows = []
    for case in load("main")["cases"]:
        learned = controller(case, "learned")
        paper = case["paper"]
        rows.append(
            row(
                {k: controller(case, k) for k in ("backstepping", "learned")},
                case=case_number(case),
                description=case["description"],
                improvement=learned["improvement_percent"],
                paired=learned["against_backstepping"],
                paper=paper,
                # the improvement the paper's own table gives
                paper_table=100 * (1 - paper["learned_mean"] / paper["backstepping_mean"]),
            )
        )
    return {"rows": rows}


def block_baselines() -> dict[str, Any]:
    """docs/results.md: the model-based baselines and a stiff backstepping beside the main
    job's two controllers."""
    main, base, stiff = cases_of(load("main")), cases_of(load("baselines")), cases_of(load("stiff"))
    rows = []
    for name, case in main.items():
        cells = {k: controller(main[name], k) for k in ("backstepping", "learned")}
        cells |= {k: controller(base[name], k) for k in ("pid", "adaptive", "observer")}
        cells["stiff"] = controller(stiff[name], "backstepping")
        rows.append(row(cells, case=case_number(case)))
    return {"rows": rows, "stiff_gain": STIFF_GAIN}


def block_paper_recipe() -> dict[str, Any]:
    """docs/results.md: Table III of the preset ``paper`` beside the shipped recipe's."""
    main, paper = cases_of(load("main")), cases_of(load("paper"))
    kinds = ("backstepping", "learned")
    return {
        "rows": [
            {
                "case": case_number(case),
                "shipped": {k: controller(case, k) for k in kinds},
                "paper": {k: controller(paper[name], k) for k in kinds},
            }
            for name, case in main.items()
        ]
    }


def block_ablations() -> dict[str, Any]:
    """docs/results.md: the offline and online halves alone, and eqs. 12-13 as printed."""
    main, abl = cases_of(load("main")), cases_of(load("ablations"))
    printed = cases_of(load("printed"))
    return {
        "rows": [
            {
                "case": case_number(case),
                "learned": controller(case, "learned"),
                **{k: controller(abl[name], k) for k in ("frozen", "scratch", "offset-only")},
                "printed": controller(printed[name], "learned"),
            }
            for name, case in main.items()
        ]
    }


#: The other arms' experiments, by their tables' names.
OTHER_ARMS = {"UR5e": "ur5e", "UR10": "ur10", "Panda": "panda"}


def block_arms() -> dict[str, Any]:
    """docs/results.md: Table III on the UR5e, the UR10 and the Panda."""
    arms = {arm: cases_of(load(name)) for arm, name in OTHER_ARMS.items()}
    kinds = ("backstepping", "learned")
    return {
        "arms": list(arms),
        "rows": [
            {
                "case": case_number(arms["UR10"][name]),
                "arms": [
                    row({k: controller(cases[name], k) for k in kinds}) for cases in arms.values()
                ],
            }
            for name in arms["UR10"]
        ],
    }


def realistic_table(experiment: str) -> dict[str, Any]:
    """Table III of ``experiment`` on the realistic UR5, every controller."""
    return {
        "kinds": REALISTIC_CONTROLLERS,
        "rows": [
            row({k: controller(case, k) for k in REALISTIC_CONTROLLERS}, case=case_number(case))
            for case in load(experiment)["cases"]
        ],
    }


def block_realistic() -> dict[str, Any]:
    """docs/results.md: Table III on the realistic UR5 at the equal budget's values."""
    return realistic_table("realistic")


def block_realistic_as_shipped() -> dict[str, Any]:
    """docs/results.md: Table III on the realistic UR5 before the equal budget."""
    return realistic_table("realistic-as-shipped")


def trials(kind: str, profile: str = "ur5") -> list[dict[str, str]]:
    """The committed trials of ``kind``'s equal-budget search on ``profile``, best first."""
    with (SEARCHES[profile][1] / f"{kind}.csv").open(newline="") as f:
        return list(csv.DictReader(f))


def study_path(kind: str, profile: str = "ur5") -> Path:
    """``kind``'s equal-budget study on ``profile``."""
    return ROOT / "assets" / "studies" / f"{SEARCHES[profile][0]}_{kind}.toml"


@functools.cache
def searched(kind: str, profile: str = "ur5") -> tuple[str, ...]:
    """The parameters ``kind``'s equal-budget study on ``profile`` searches."""
    import tomllib

    return tuple(tomllib.loads(study_path(kind, profile).read_text())["search"]["space"])


def with_best_params(text: str, profile: str) -> str:
    """``text``, a realism profile's file, with each searched parameter of each
    ``[params.<controller>]`` table set to the best trial of that controller's search on
    ``profile`` (``SEARCHES``), the value written as the trials file has it; every other line
    (comments, the tables' fixed values) as it was."""
    lines = text.splitlines(keepends=True)
    best: dict[str, str] = {}
    for i, line in enumerate(lines):
        if line.startswith("["):
            header = re.fullmatch(r"\[params\.(\w+)\]\s*", line)
            kind = header[1] if header else None
            best = {}
            if kind in TUNED:
                row = trials(kind, profile)[0]
                best = {name: row[name] for name in searched(kind, profile)}
            continue
        key = re.match(r"(\w+) = ", line)
        if key and key[1] in best:
            lines[i] = f"{key[1]} = {best[key[1]]}\n"
    return "".join(lines)


def write_best_params(profile: str) -> None:
    """Writes ``assets/realism/<profile>.toml``'s controller tables from its searches."""
    path = ROOT / "assets" / "realism" / f"{profile}.toml"
    text = path.read_text()
    new = with_best_params(text, profile)
    if new != text:
        path.write_text(new)
        print(f"rewrote {path.relative_to(ROOT)}", file=sys.stderr)


def block_equal_budget() -> dict[str, Any]:
    """docs/record/tuning.md, docs/results.md: the equal budget on the realistic UR5."""
    return equal_budget("ur5")


def block_ur5e_equal_budget() -> dict[str, Any]:
    """docs/record/tuning.md, docs/results.md: the equal budget on the realistic UR5e."""
    return equal_budget("ur5e")


def equal_budget(profile: str) -> dict[str, Any]:
    """Each controller's equal-budget search on ``profile``, its score before and after (the
    geometric mean over cases of the mean RMS tool error, mm) and the values it found."""
    out = []
    for kind in TUNED:
        rows = trials(kind, profile)
        (base,) = [r for r in rows if r["is_base"] == "True"]
        out.append(
            {
                "kind": kind,
                "trials": len(rows),
                "kept": sum(math.isfinite(float(r["score"])) for r in rows),
                "base": float(base["score"]) * MM,
                "best": float(rows[0]["score"]) * MM,
                # a count as it is, a gain to three figures
                "found": {
                    name: rows[0][name] if rows[0][name].isdigit() else sig(float(rows[0][name]))
                    for name in searched(kind, profile)
                },
            }
        )
    return {"controllers": out}


def break_rows(sweep: str) -> list[dict[str, Any]]:
    """One sweep's points: the swept value, and per controller the mean of its cases' mean
    RMS tool errors (mm, over the runs that did not diverge; infinite where every run of a case
    diverged) and its runs lost (diverged or saturating)."""
    _, values, _ = break_points.SWEEPS[sweep]
    out = []
    for value in values:
        cases = load(break_points.experiment(sweep, value))["cases"]
        cells = {k: [controller(c, k) for c in cases] for k in break_points.CONTROLLERS}
        out.append(
            {
                "value": value,
                "error": {k: sum(means_mm(cs)) / len(cs) for k, cs in cells.items()},
                "lost": {k: sum(map(lost, cs)) for k, cs in cells.items()},
                "runs": sum(c["runs"] for c in cells[break_points.CONTROLLERS[0]]),
            }
        )
    return out


def block_break_points() -> dict[str, Any]:
    """docs/results.md: where each controller breaks, one table per sweep."""
    return {
        "kinds": break_points.CONTROLLERS,
        "sweeps": [
            {
                "name": sweep,
                "label": label,
                "nominal": nominal,
                "figure": f"break-points-{sweep}.png",
                "rows": break_rows(sweep),
            }
            for sweep, (label, _, nominal) in break_points.SWEEPS.items()
        ],
    }


def break_finding() -> dict[str, Any]:
    """The findings' line on the break points: which controller has the lowest mean at how
    many points, and where each first loses runs along each sweep."""
    rows = {sweep: break_rows(sweep) for sweep in break_points.SWEEPS}
    winners: dict[str, int] = {}
    for points in rows.values():
        for r in points:
            kind = min(break_points.CONTROLLERS, key=lambda k: r["error"][k])
            winners[kind] = winners.get(kind, 0) + 1
    return {
        "points": sum(map(len, rows.values())),
        "winners": dict(sorted(winners.items(), key=lambda kv: -kv[1])),
        "first_lost": {
            k: {
                sweep: next(r["value"] for r in points if r["lost"][k])
                for sweep, points in rows.items()
                if any(r["lost"][k] for r in points)
            }
            for k in break_points.CONTROLLERS
        },
        "labels": {sweep: label for sweep, (label, _, _) in break_points.SWEEPS.items()},
    }


def plot_break_points() -> None:
    """docs/break-points-<sweep>.png: each sweep's figure, from the committed results."""
    for sweep in break_points.SWEEPS:
        break_points.plot(sweep, break_rows(sweep), ROOT / "docs" / f"break-points-{sweep}.png")


def block_realistic_effects() -> dict[str, Any]:
    """docs/results.md: the learned controller and the observer on each effect alone."""
    experiments = {
        "all": cases_of(load("realistic")),
        **{e: cases_of(load(f"realistic-{e}")) for e in EFFECTS},
    }
    kinds = ("learned", "observer")
    return {
        "effects": list(experiments),
        "rows": [
            {
                "case": case_number(case),
                "effects": [
                    row({k: controller(cases[name], k) for k in kinds})
                    for cases in experiments.values()
                ],
            }
            for name, case in experiments["all"].items()
        ],
    }


def block_realistic_armature() -> dict[str, Any]:
    """docs/results.md: the model-based controllers on the realistic UR5 with the profile's
    armature in their model (as shipped) and without it."""
    return armature_table("realistic", "realistic-unmodelled")


def block_ur5e_armature() -> dict[str, Any]:
    """docs/results.md: the same on the realistic UR5e."""
    return armature_table("ur5e-realistic", "ur5e-unmodelled")


def block_ur5e_realistic() -> dict[str, Any]:
    """docs/results.md: Table III on the realistic UR5e at its equal budget's values."""
    return realistic_table("ur5e-realistic")


def armature_table(given_in: str, withheld_in: str) -> dict[str, Any]:
    """The model-based controllers of ``given_in`` (the profile's armature in their model)
    beside ``withheld_in`` (the same without it)."""
    given, withheld = cases_of(load(given_in)), cases_of(load(withheld_in))
    return {
        "kinds": MODEL_BASED,
        "rows": [
            {
                "case": case_number(case),
                "given": row({k: controller(case, k) for k in MODEL_BASED}),
                "withheld": row({k: controller(withheld[n], k) for k in MODEL_BASED}),
            }
            for n, case in given.items()
        ],
    }


def ladder_row(experiment: str) -> dict[str, Any]:
    """A ladder row: the learned and backstepping summaries of cases 1-5."""
    cases = load(experiment)["cases"]
    return {
        "learned": [controller(c, "learned") for c in cases],
        "backstepping": [controller(c, "backstepping") for c in cases],
    }


def block_ladder_alone() -> dict[str, Any]:
    """docs/results.md: the paper's recipe, then each departure switched on alone."""
    return {
        "paper": ladder_row("paper"),
        "rungs": [
            {"label": label, "flags": flags, **ladder_row(f"ladder-{name}")}
            for name, label, flags, _ in [*LADDER_ALONE, *LADDER]
        ],
    }


def block_ladder_together() -> dict[str, Any]:
    """docs/results.md: the departures switched on one after another, up to the shipped
    defaults."""
    return {
        "paper": ladder_row("paper"),
        "rungs": [
            {"label": label, "flags": flags, **ladder_row(f"ladder-to-{name}")}
            for name, label, flags, _ in LADDER
        ],
        "shipped": ladder_row("main"),
    }


def learned_summary(experiment: str) -> dict[str, Any]:
    """The learned controller's mean over cases 1-5 of its case means (mm), its runs lost
    (diverged or saturating) and its runs."""
    learned = [controller(c, "learned") for c in load(experiment)["cases"]]
    kept = [mean(c) * MM for c in learned if c["rms_tool_error"] is not None]
    return {
        "mean": sum(kept) / len(kept),
        "lost": sum(lost(c) for c in learned),
        "runs": sum(c["runs"] for c in learned),
    }


def calibrated_gain() -> float:
    """Backstepping's calibrated gain ``Kp = Kd``, the main job's."""
    parameters = load("main")["parameters"]
    if parameters["kp"] != parameters["kd"]:
        raise ValueError(f"the main job's Kp {parameters['kp']} is not its Kd {parameters['kd']}")
    gain: float = parameters["kp"]
    return gain


def block_deviations() -> dict[str, Any]:
    """docs/paper-map.md: every departure from the paper, its switch, and what it measures on
    the ladder alone (the paper's recipe with that one departure)."""
    return {
        "paper": learned_summary("paper"),
        "alone": {name: learned_summary(f"ladder-{name}") for name, *_ in [*LADDER_ALONE, *LADDER]},
        "gain": calibrated_gain(),
    }


def block_findings() -> dict[str, Any]:
    """README: the findings, every number computed from the committed results."""
    main, base = cases_of(load("main")), cases_of(load("baselines"))
    names = list(main)
    learned = {n: controller(main[n], "learned") for n in names}
    bs = {n: controller(main[n], "backstepping") for n in names}
    observer = {n: controller(base[n], "observer") for n in names}
    every = {
        n: {
            **{k: controller(main[n], k) for k in ("backstepping", "learned")},
            **{k: controller(base[n], k) for k in ("pid", "adaptive", "observer")},
        }
        for n in names
    }
    winners = {n: best(every[n]) for n in names}
    # the cases where learning gains orders of magnitude: every one but case 1
    hard = [n for n in names if n != "case1"]
    return {
        "wins": sum(learned[n]["against_backstepping"]["wins"] for n in names),
        "paired": sum(learned[n]["against_backstepping"]["n"] for n in names),
        "gain": [mean(bs[n]) / mean(learned[n]) for n in hard],
        "lost": sum(lost(learned[n]) for n in names),
        "observer_ratio": max(mean(observer[n]) / mean(learned[n]) for n in names),
        "observer_level": [
            case_number(main[n])
            for n in names
            if abs(mean(observer[n]) / mean(learned[n]) - 1) < 0.05
        ],
        "observer_better": [
            case_number(main[n]) for n in names if mean(observer[n]) < 0.95 * mean(learned[n])
        ],
        "not_learned": [
            {
                "case": case_number(main[n]),
                "winner": winners[n],
                "winner_mean": mean(every[n][winners[n]]) * MM,
                "learned_mean": mean(learned[n]) * MM,
            }
            for n in names
            if winners[n] != "learned"
        ],
        "stiff": stiff_finding(),
        "paper": paper_finding(),
        "arms": arms_finding(),
        "realistic": realistic_finding(),
        "ur5e": ur5e_finding(),
        "breaks": break_finding(),
        "supervisor": supervisor_finding(),
    }


def stiff_finding() -> dict[str, Any]:
    """The findings' line on backstepping at its own best gain."""
    main, stiff = load("main"), cases_of(load("stiff"))
    cases = cases_of(main)
    names = list(cases)
    calibrated = {n: controller(cases[n], "backstepping") for n in names}
    learned = {n: controller(cases[n], "learned") for n in names}
    stiffer = {n: controller(stiff[n], "backstepping") for n in names}
    lower = [n for n in names if mean(stiffer[n]) < mean(learned[n])]
    hard = [n for n in names if n not in lower]
    return {
        "gain": STIFF_GAIN,
        "calibrated_gain": calibrated_gain(),
        # what the calibration matched: the paper's backstepping error in case 2
        "paper_case2": cases["case2"]["paper"]["backstepping_mean"] * MM,
        "better": [mean(calibrated[n]) / mean(stiffer[n]) for n in names],
        "lowest_in": [case_number(cases[n]) for n in lower],
        "learned_lower": [mean(stiffer[n]) / mean(learned[n]) for n in hard],
        "learned_lower_in": [case_number(cases[n]) for n in hard],
    }


def paper_finding() -> dict[str, Any]:
    """The findings' line on the paper's recipe run whole (the preset ``paper``)."""
    learned = [controller(c, "learned") for c in load("paper")["cases"]]
    means = [mean(c) * MM for c in learned if c["rms_tool_error"] is not None]
    alone = {
        label: learned_summary(f"ladder-{name}") for name, label, _, _ in [*LADDER_ALONE, *LADDER]
    }
    keeps = min(alone, key=lambda label: (alone[label]["lost"], alone[label]["mean"]))
    return {
        "diverged": sum(c["diverged"] for c in learned),
        "runs": sum(c["runs"] for c in learned),
        "means": means,
        "keeps": keeps,
        "keeps_lost": alone[keeps]["lost"],
        "keeps_mean": alone[keeps]["mean"],
        "lowest": min(s["mean"] for s in alone.values()),
        "shipped": learned_summary("main")["mean"],
        "world": block_paper_world(),
    }


def arms_finding() -> list[dict[str, Any]]:
    """The findings' line on the other arms: where backstepping beats the learned controller,
    and the learned runs that diverged."""
    arms = {arm: cases_of(load(name)) for arm, name in OTHER_ARMS.items()}
    kinds = ("backstepping", "learned")
    return [
        {
            "arm": arm,
            "lose": [
                case_number(cases[n])
                for n in cases
                if best({k: controller(cases[n], k) for k in kinds}) != "learned"
            ],
            "diverged": sum(controller(cases[n], "learned")["diverged"] for n in cases),
        }
        for arm, cases in arms.items()
    ]


def case_winners(cases: dict[str, Any]) -> dict[str, list[str]]:
    """The cases (their numbers) in which each realistic controller has the lowest mean."""
    winners: dict[str, list[str]] = {}
    for case in cases.values():
        winner = best({k: controller(case, k) for k in REALISTIC_CONTROLLERS})
        winners.setdefault(winner, []).append(case_number(case))
    return winners


def ur5e_finding() -> dict[str, Any]:
    """The findings' line on the realistic UR5e: who wins there, what the learned controller is
    against the observer and backstepping, and what each controller's search gained."""
    real = cases_of(load("ur5e-realistic"))
    names = list(real)
    learned = {n: controller(real[n], "learned") for n in names}
    searches = equal_budget("ur5e")["controllers"]
    return {
        "winners": case_winners(real),
        "of_observer": [mean(learned[n]) / mean(controller(real[n], "observer")) for n in names],
        "of_backstepping": [
            mean(learned[n]) / mean(controller(real[n], "backstepping")) for n in names
        ],
        "lost": {
            k: sum(lost(controller(real[n], k)) for n in names) for k in REALISTIC_CONTROLLERS
        },
        "runs": sum(c["runs"] for c in learned.values()),
        "search_gain": {c["kind"]: c["base"] / c["best"] for c in searches},
    }


def realistic_finding() -> dict[str, Any]:
    """The findings' line on the realistic UR5: who wins there, and what the learned one loses."""
    real = cases_of(load("realistic"))
    names = list(real)
    learned = {n: controller(real[n], "learned") for n in names}
    observer = {n: controller(real[n], "observer") for n in names}
    bs = {n: controller(real[n], "backstepping") for n in names}
    effects = {e: cases_of(load(f"realistic-{e}")) for e in EFFECTS}
    before = cases_of(load("realistic-as-shipped"))
    return {
        "winners": case_winners(real),
        "winners_before": case_winners(before),
        # each tuned controller's mean before the equal budget over its mean after, per case
        "tuning_gain": {
            k: [mean(controller(before[n], k)) / mean(controller(real[n], k)) for n in names]
            for k in TUNED
        },
        "of_observer": [mean(learned[n]) / mean(observer[n]) for n in names],
        "of_backstepping": [mean(learned[n]) / mean(bs[n]) for n in names],
        "lost": sum(lost(c) for c in learned.values()),
        "lost_seed1": sum(lost(controller(c, "learned")) for c in load("realistic-seed1")["cases"]),
        "runs": sum(c["runs"] for c in learned.values()),
        "observer_wins": sum(
            best({k: controller(cases[n], k) for k in ("learned", "observer")}) == "observer"
            for cases in effects.values()
            for n in names
        ),
        "effect_rows": len(EFFECTS) * len(names),
        "lost_by_effect": {
            e: sum(lost(controller(cases[n], "learned")) for n in names)
            for e, cases in effects.items()
        },
    }


def block_realism_profile() -> dict[str, Any]:
    """docs/realism.md: the UR5 profile's values, as the realistic experiment ran them."""
    return profile_values("realistic")


def block_ur5e_profile() -> dict[str, Any]:
    """docs/realism.md: the UR5e profile's values, as its realistic experiment ran them."""
    return profile_values("ur5e-realistic")


def profile_values(experiment: str) -> dict[str, Any]:
    """The profile ``experiment`` ran, with its control period and what one encoder count
    differentiated over it is."""
    import idlearn

    profile = load(experiment)["realism"]
    dt = profile.get("control_period", idlearn.PAPER_DT)
    counts = profile["sensors"]["counts_per_revolution"]
    # one encoder count differentiated over a control period, and the RMS of that
    # quantisation noise in motion (the difference of two uniform errors: count / sqrt(6))
    count_rate = 2 * math.pi / counts / dt
    return {
        **profile,
        "dt": dt,
        "rate_hz": 1 / dt,
        "count_rate": count_rate,
        "quantisation_rms": count_rate / math.sqrt(6),
    }


def block_realism_params() -> dict[str, Any]:
    """docs/realism.md: each controller's parameters on the realistic UR5 where they differ
    from the ideal arm's (the main job's), as the realistic experiment ran them."""
    return params_rows("realistic", "UR5")


def block_ur5e_params() -> dict[str, Any]:
    """docs/realism.md: the same on the realistic UR5e."""
    return params_rows("ur5e-realistic", "UR5e")


def params_rows(experiment: str, arm: str) -> dict[str, Any]:
    """Each controller's parameters in ``experiment`` where they differ from the ideal arm's
    (the main job's)."""
    ideal, real = load("main")["parameters"], load(experiment)
    if real["parameters"] != ideal:
        raise ValueError(f"the realistic {arm}'s shared parameters are not the ideal arm's")
    rows = [
        {
            "kind": kind,
            "name": name,
            "ideal": ideal[name],
            # a count as it is, a gain to three figures
            "real": value if isinstance(value, int) else sig(value),
        }
        for kind, params in real["controller_parameters"].items()
        for name, value in params.items()
        if value != ideal[name]
    ]
    return {"arm": arm, "rows": rows}


def block_pybullet_options() -> dict[str, Any]:
    """docs/plants.md: the PyBullet plant's options, each one's exact value and PyBullet's
    default, as the plant declares them."""
    from idlearn.plants.pybullet import OPTIONS

    return {
        "options": [
            {"name": name, "exact": option.exact, "default": option.default, "doc": option.doc}
            for name, option in OPTIONS.items()
        ]
    }


def block_cli_help(binary: Path) -> dict[str, Any]:
    """docs/cli.md: ``idlearn --help`` and each command's, as ``binary`` prints them."""
    helps = []
    for command in CLI_COMMANDS:
        done = subprocess.run(
            [str(binary), *command, "--help"],
            capture_output=True,
            text=True,
            check=True,
            timeout=60,
        )
        title = " ".join(("idlearn", *command, "--help"))
        helps.append({"title": title, "text": done.stdout.rstrip()})
    return {"helps": helps}


def block_paper_world() -> dict[str, Any]:
    """docs/paper-recipe.md: the paper's recipe on every engine and trajectory family under
    every reading of its online step, and which of them reach the paper's Table III."""
    rows = []
    for world, label, _ in WORLDS:
        backstepping = [
            controller(c, "backstepping") for c in load(world_experiment(world, "printed"))["cases"]
        ]
        for reading, what, flags, _ in READINGS:
            learned = [
                controller(c, "learned") for c in load(world_experiment(world, reading))["cases"]
            ]
            means = means_mm(learned)
            runs_lost = sum(lost(c) for c in learned)
            rows.append(
                {
                    "key": (world, reading),
                    "world": label,
                    "reading": what,
                    "flags": flags,
                    "learned": learned,
                    "backstepping": backstepping if reading == "printed" else None,
                    "lost": runs_lost,
                    "diverged": sum(c["diverged"] for c in learned),
                    "saturating": sum(c["runs_with_saturation"] for c in learned),
                    "runs": sum(c["runs"] for c in learned),
                    "best": min(means),
                    "worst": max(means),
                    "reaches": max(means) < 1.0 and runs_lost == 0,
                }
            )
    # the lowest worst case among the combinations that lose no run
    clean = min((r for r in rows if r["lost"] == 0), key=lambda r: r["worst"], default=None)
    world, reading = OFFSET_ONLY_WORLD
    offset_only = [controller(c, "offset-only") for c in load("world-offset-only")["cases"]]
    paper_learned = [c["paper"]["learned_mean"] * MM for c in load("paper")["cases"]]
    return {
        "rows": rows,
        "reaching": [r for r in rows if r["reaches"]],
        "below_1mm": [r for r in rows if r["worst"] < 1.0 and not r["reaches"]],
        "printed_loaded": next(
            r for r in rows if r["key"] == ("pybullet-loaded-tool-points", "printed")
        ),
        "exact_printed_lost_min": min(
            r["lost"]
            for r in rows
            if r["key"][1] == "printed" and not r["key"][0].startswith("pybullet-loaded")
        ),
        "clean": clean,
        "paper_learned": paper_learned,
        "offset_only": {
            "world": {w: label for w, label, _ in WORLDS}[world],
            "reading": {r: what for r, what, _, _ in READINGS}[reading],
            "cases": offset_only,
            "lost": sum(lost(c) for c in offset_only),
            "worst": max(means_mm(offset_only)),
        },
        "eta": PYBULLET_AS_LOADED_ETA,
        "preset_eta": load("paper")["parameters"]["offset_rate"],
    }


def block_engines() -> dict[str, Any]:
    """docs/results.md: Table III of backstepping, the learned controller and the observer on
    Rapier, PyBullet and MuJoCo (each at its exact settings), and whether each finding's
    direction holds on every engine."""
    engines = {
        "Rapier": cases_of(load("main")),
        **{label: cases_of(load(f"engine-{e}")) for e, label in ENGINES.items()},
    }
    rapier_observer = cases_of(load("baselines"))
    names = list(cases_of(load("main")))

    def of(engine: str, name: str, kind: str) -> dict[str, Any]:
        if engine == "Rapier" and kind == "observer":
            return controller(rapier_observer[name], kind)
        return controller(engines[engine][name], kind)

    rows = [
        {
            "case": case_number(engines["Rapier"][name]),
            "cells": [of(e, name, k) for e in engines for k in ENGINE_CONTROLLERS],
        }
        for name in names
    ]

    def order(engine: str, name: str) -> list[str]:
        return sorted(ENGINE_CONTROLLERS, key=lambda k: mean(of(engine, name, k)))

    differ = [
        {"case": case_number(engines["Rapier"][name]), "engine": e, "order": order(e, name)}
        for name in names
        for e in ENGINES.values()
        if order(e, name) != order("Rapier", name)
    ]
    return {
        "engines": list(engines),
        "controllers": ENGINE_CONTROLLERS,
        "rows": rows,
        "differ": differ,
        "lost": {
            e: sum(lost(of(e, n, k)) for n in names for k in ENGINE_CONTROLLERS) for e in engines
        },
    }


def lost_runs(c: dict[str, Any]) -> int:
    """A controller's runs lost to the arm: diverged, saturating or in a protective stop."""
    return lost(c) + int(c.get("protective_stops", 0))


def is_lost(run: dict[str, str]) -> bool:
    """Whether a ``runs.csv`` row is a lost run: not finished, or touching a torque limit."""
    return run["status"] != "ok" or int(run["saturated_steps"]) > 0


def supervisor_row(world: str, kind: str) -> dict[str, Any]:
    """One controller on one of the supervisor's worlds, without and with the supervisor."""
    alone, watched = cases_of(load(f"stops-{world}")), cases_of(load(f"supervised-{world}"))
    fallback = load(f"supervised-{world}")["supervisor"]["fallback"]
    names = list(alone)
    cells = {
        n: (
            controller(alone[n], kind),
            controller(watched[n], kind),
            controller(alone[n], fallback),
        )
        for n in names
    }
    # the means over the cases where all three have finished runs
    kept = [n for n in names if all(c["rms_tool_error"] for c in cells[n])]
    means = [
        sum(mean(cells[n][i]) for n in kept) / len(kept) * MM if kept else math.nan
        for i in range(3)
    ]
    runs = {
        (r["case"], r["trajectory"]): r
        for r in load_runs(f"supervised-{world}")
        if r["controller"] == kind
    }
    lost_rows = [r for r in runs.values() if is_lost(r)]
    steps = sum(c[1]["supervision"]["steps"] for c in cells.values())
    summary = {
        "lost_alone": sum(lost_runs(c[0]) for c in cells.values()),
        "stops_alone": sum(c[0].get("protective_stops", 0) for c in cells.values()),
        "lost": len(lost_rows),
        "lost_untripped": sum(r["supervisor_trips"] == "0" for r in lost_rows),
        "runs": sum(c[1]["runs"] for c in cells.values()),
        "tripped": sum(c[1]["supervision"]["runs_tripped"] for c in cells.values()),
        "fallback_share": sum(c[1]["supervision"]["fallback_steps"] for c in cells.values())
        / steps,
        "mean_alone": means[0],
        "mean": means[1],
        "mean_fallback": means[2],
        "cases": [case_number(alone[n]) for n in kept] if len(kept) < len(names) else None,
    }
    better = min(means[0], means[2])
    summary["excess"] = means[1] / better - 1
    summary["met"] = summary["lost"] == 0 and summary["excess"] <= SUPERVISOR_MARGIN
    return summary


def block_supervisor() -> dict[str, Any]:
    """docs/results.md: every controller on every supervisor world, the arm's stops on, without
    and with the supervisor, and the target (no run lost, the mean within the margin of the
    better of the controller and its fallback)."""
    rows = [
        {"world": label, "controller": kind, **supervisor_row(world, kind)}
        for world, (label, _) in SUPERVISOR_WORLDS.items()
        for kind in SUPERVISED_CONTROLLERS
    ]
    settings = load("supervised-ur5")["supervisor"]
    return {"rows": rows, "margin": SUPERVISOR_MARGIN, "settings": settings}


def supervisor_finding() -> dict[str, Any]:
    """The findings' line on the arm's stops and the supervisor."""
    rows = block_supervisor()["rows"]
    # the drives alone stop the arm before any bound can trip (docs/results.md): the rest
    rest = [r for r in rows if not r["world"].endswith("actuators alone")]
    return {
        "rest_lost_alone": sum(r["lost_alone"] for r in rest),
        "rest_lost": sum(r["lost"] for r in rest),
        "rest_runs": sum(r["runs"] for r in rest),
        "runs": sum(r["runs"] for r in rows),
        "stops_alone": sum(r["stops_alone"] for r in rows),
        "lost_alone": sum(r["lost_alone"] for r in rows),
        "lost": sum(r["lost"] for r in rows),
        "lost_untripped": sum(r["lost_untripped"] for r in rows),
        "met": sum(r["met"] for r in rows),
        "rows": len(rows),
        "margin": SUPERVISOR_MARGIN,
    }


BLOCKS: dict[str, Callable[[], dict[str, Any]]] = {
    "table3": block_table3,
    "findings": block_findings,
    "baselines": block_baselines,
    "paper-recipe": block_paper_recipe,
    "paper-world": block_paper_world,
    "engines": block_engines,
    "ladder-alone": block_ladder_alone,
    "ladder-together": block_ladder_together,
    "deviations": block_deviations,
    "ablations": block_ablations,
    "arms": block_arms,
    "realistic": block_realistic,
    "realistic-effects": block_realistic_effects,
    "realistic-armature": block_realistic_armature,
    "realistic-as-shipped": block_realistic_as_shipped,
    "equal-budget": block_equal_budget,
    "ur5e-realistic": block_ur5e_realistic,
    "ur5e-equal-budget": block_ur5e_equal_budget,
    "ur5e-armature": block_ur5e_armature,
    "break-points": block_break_points,
    "supervisor": block_supervisor,
    "realism-profile": block_realism_profile,
    "realism-params": block_realism_params,
    "ur5e-profile": block_ur5e_profile,
    "ur5e-params": block_ur5e_params,
    "pybullet-options": block_pybullet_options,
    "cli-help": lambda: block_cli_help(BINARY),
}
#: The blocks that fill another block's template.
TEMPLATE_OF = {
    "ur5e-realistic": "realistic",
    "ur5e-equal-budget": "equal-budget",
    "ur5e-armature": "realistic-armature",
    "ur5e-params": "realism-params",
}

#: Where the blocks are: each page and its blocks, in the page's order. A marker elsewhere, or
#: one missing (a block deleted and typed over), is stale.
PAGES: dict[str, list[str]] = {
    "README.md": ["table3", "findings"],
    "docs/cli.md": ["cli-help"],
    "docs/paper-map.md": ["deviations"],
    "docs/paper-recipe.md": ["paper-world"],
    "docs/plants.md": ["pybullet-options"],
    "docs/realism.md": ["ur5e-profile", "ur5e-params", "realism-profile", "realism-params"],
    "docs/record/tuning.md": ["ur5e-equal-budget", "equal-budget"],
    "docs/results.md": [
        "table3",
        "ablations",
        "paper-recipe",
        "ladder-alone",
        "ladder-together",
        "baselines",
        "arms",
        "realistic",
        "equal-budget",
        "realistic-as-shipped",
        "realistic-effects",
        "realistic-armature",
        "ur5e-realistic",
        "ur5e-equal-budget",
        "ur5e-armature",
        "break-points",
        "supervisor",
        "engines",
    ],
}

MARKER = re.compile(r"(<!-- generated: ([a-z0-9-]+) -->\n)(.*?)(<!-- /generated -->)", re.S)


@functools.cache
def environment() -> jinja2.Environment:
    """The templates' environment: ``docs/templates/``, a missing value an error, block tags
    on lines of their own leaving no blank line."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=False,
        autoescape=False,
    )
    env.filters.update(FILTERS)
    # metres to the tables' millimetres
    env.globals["mm"] = MM
    env.globals["fail"] = fail
    return env


def block(name: str, blocks: dict[str, Callable[[], dict[str, Any]]] | None = None) -> str:
    """Block ``name``'s text: its template filled with its values (from ``blocks``, default
    ``BLOCKS``), ending in one newline."""
    values = (blocks or BLOCKS)[name]()
    template = TEMPLATE_OF.get(name, name)
    return environment().get_template(f"{template}.md").render(values).rstrip("\n") + "\n"


def documents() -> list[Path]:
    """Every Markdown file a generated block may live in (the templates aside)."""
    docs = sorted(p for p in (ROOT / "docs").rglob("*.md") if TEMPLATES not in p.parents)
    return [ROOT / "README.md", *docs]


def markers(text: str) -> list[str]:
    """The names of the generated blocks in ``text``, in order."""
    return [m.group(2) for m in MARKER.finditer(text)]


def misplaced(texts: dict[str, str]) -> list[str]:
    """What differs between the blocks ``texts`` (page → its text) hold and ``PAGES``."""
    problems = []
    for page, text in texts.items():
        found, expected = markers(text), PAGES.get(page, [])
        if found != expected:
            problems.append(f"{page} has the blocks {found}, not {expected}")
    problems += [f"{page} is missing" for page in PAGES if page not in texts]
    return problems


def render(text: str, cache: dict[str, str], binary: Path = BINARY) -> str:
    """``text`` with every generated block rewritten (``binary`` the ``idlearn`` whose help
    the CLI block shows)."""
    blocks = {**BLOCKS, "cli-help": lambda: block_cli_help(binary)}

    def replace(m: re.Match[str]) -> str:
        name = m.group(2)
        if name not in BLOCKS:
            raise KeyError(f"unknown generated block `{name}` (known: {', '.join(BLOCKS)})")
        if name not in cache:
            cache[name] = block(name, blocks)
        return f"{m.group(1)}{cache[name]}{m.group(4)}"

    return MARKER.sub(replace, text)


def stale(binary: Path = BINARY) -> list[str]:
    """The pages whose generated blocks differ from what their commands print now, or that
    lack or misplace a block (empty if every block is current)."""
    texts = {str(p.relative_to(ROOT)): p.read_text() for p in documents()}
    cache: dict[str, str] = {}
    changed = [page for page, text in texts.items() if render(text, cache, binary) != text]
    return [f"stale generated block in {page}" for page in changed] + misplaced(texts)


def experiments_to_run(names: list[str], start: str | None = None) -> list[str]:
    """The experiments ``--run NAMES`` runs (every one where none is named), from ``start`` on
    if given; an unknown name or a ``start`` outside them is refused."""
    names = names or list(EXPERIMENTS)
    unknown = [name for name in names if name not in EXPERIMENTS]
    if unknown:
        raise SystemExit(f"unknown experiment {', '.join(unknown)}")
    if start is None:
        return names
    if start not in names:
        raise SystemExit(f"--from {start}: not among the experiments to run")
    return names[names.index(start) :]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--run",
        nargs="*",
        metavar="EXPERIMENT",
        help=f"re-run these experiments (default: all of {', '.join(EXPERIMENTS)}) first",
    )
    parser.add_argument(
        "--from",
        dest="start",
        choices=list(EXPERIMENTS),
        metavar="EXPERIMENT",
        help="with --run: its experiments from this one on, in their order (resumes a re-run)",
    )
    parser.add_argument(
        "--check", action="store_true", help="change nothing; exit 1 if a block is stale"
    )
    parser.add_argument(
        "--plots",
        action="store_true",
        help="redraw the break-point figures (docs/break-points-*.png) from the results",
    )
    parser.add_argument(
        "--profile-params",
        nargs="+",
        choices=list(SEARCHES),
        metavar="PROFILE",
        help="first write these realism profiles' [params.<controller>] tables from the best "
        "trials of their searches (docs/results/tuning/)",
    )
    parser.add_argument(
        "--binary", type=Path, default=BINARY, help=f"the idlearn binary (default: {BINARY})"
    )
    args = parser.parse_args(argv)
    for profile in args.profile_params or []:
        write_best_params(profile)
    if args.run is not None:
        names = experiments_to_run(args.run, args.start)
        if any(name in break_points.experiments() for name in names):
            break_points.write_inputs()
        for name in names:
            print(f"running experiment `{name}`", file=sys.stderr)
            start = time.monotonic()
            run_experiment(name, RESULTS / name)
            print(f"  {time.monotonic() - start:.0f} s", file=sys.stderr)
    if args.plots:
        plot_break_points()
    if args.check:
        problems = stale(args.binary)
        for problem in problems:
            print(problem, file=sys.stderr)
        return 1 if problems else 0
    cache: dict[str, str] = {}
    for path in documents():
        text = path.read_text()
        new = render(text, cache, args.binary)
        if new != text:
            path.write_text(new)
            print(f"rewrote {path.relative_to(ROOT)}", file=sys.stderr)
    problems = misplaced({str(p.relative_to(ROOT)): p.read_text() for p in documents()})
    for problem in problems:
        print(problem, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
