"""Writes every results table of README.md and docs/ from the committed benchmark results.

    python python/tools/regenerate_docs.py --run     # re-run every experiment into docs/results/
    python python/tools/regenerate_docs.py           # rewrite the generated blocks from them
    python python/tools/regenerate_docs.py --check   # exit 1 if a generated block is stale

An experiment is one ``idlearn.bench`` call (``EXPERIMENTS``); ``--run`` writes its ``Report``
to ``docs/results/<experiment>/`` exactly as ``idlearn bench --out`` would. A generated block is the
text between ``<!-- generated: NAME -->`` and ``<!-- /generated -->`` in a Markdown file; its
content is a pure function of the committed results (and, for ``cli-help``, of the ``idlearn``
binary's help), so a number changed by hand in a table is found by ``--check``
(``python/tests/test_docs.py`` runs it, and re-runs the experiments to check the results
files).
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
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results"
BINARY = ROOT / "target" / "release" / "idlearn"

#: The controllers of Table III on the realistic UR5 (``assets/realism/ur5.toml``).
REALISTIC_CONTROLLERS = ["backstepping", "learned", "frozen", "pid", "adaptive", "observer"]
#: Backstepping's gain ``Kp = Kd`` for its own best tracking, chosen on seed 1
#: (``python/tools/tune_paper.py --only stiff``), beside the calibrated 21.1.
STIFF_GAIN = 200.0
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
}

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
        {"weights": str(ROOT / "assets/weights/ur5_table1.safetensors")},
    ),
]
#: Rungs the ladder takes alone only: the shipped model's two halves, each on the paper's side
#: of the other (their weights trained for the ladder, assets/weights/README.md).
LADDER_ALONE: list[tuple[str, str, str, dict[str, Any]]] = [
    (
        "data",
        "data recipe: windows, dither, backstepping's feedback (200 epochs, every joint)",
        "--weights assets/weights/ur5_windows_wrist_free.safetensors",
        {"weights": str(ROOT / "assets/weights/ur5_windows_wrist_free.safetensors")},
    ),
    (
        "epochs",
        "40 epochs, best held-out epoch kept (the paper's data)",
        "--weights assets/weights/ur5_paper_early_stop.safetensors",
        {"weights": str(ROOT / "assets/weights/ur5_paper_early_stop.safetensors")},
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

#: The files of an experiment that are committed (``runs.json`` repeats ``runs.csv`` with the
#: trajectories' end points; only the main job's is kept, to check the main job byte for byte).
EXPERIMENT_FILES = ("runs.csv", "summary.json", "table3.md")
MAIN_FILES = ("runs.csv", "runs.json", "summary.json", "table3.md")

#: ``idlearn`` commands whose ``--help`` docs/cli.md shows.
CLI_COMMANDS: tuple[tuple[str, ...], ...] = ((), ("bench",), ("run",), ("collect",), ("calibrate",))

MM = 1e3
LEARNED_KINDS = ("learned", "frozen", "scratch", "offset-only")


def experiment_files(name: str) -> tuple[str, ...]:
    return MAIN_FILES if name == "main" else EXPERIMENT_FILES


def run_experiment(name: str, out: Path, trajectories: int | None = None) -> None:
    """Runs experiment ``name`` (with ``trajectories`` per case instead of 50, if given) into
    ``out``."""
    import idlearn

    options = dict(EXPERIMENTS[name])
    if trajectories is not None:
        options["trajectories"] = trajectories
    report = idlearn.bench(**options)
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


# ---- numbers as the tables print them ------------------------------------------------------


def sig(x: float, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures, without an exponent (``0.00621``, ``27.2``)."""
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    decimals = max(digits - 1 - math.floor(math.log10(abs(x))), 0)
    return f"{x:.{decimals}f}"


def mean_std(stats: dict[str, Any] | None) -> str:
    """``mean ± std`` in mm, the std to the mean's decimals."""
    if stats is None:
        return "-"
    mean = sig(stats["mean"] * MM)
    decimals = len(mean.split(".")[1]) if "." in mean else 0
    return f"{mean} ± {stats['std'] * MM:.{decimals}f}"


def controller(case: dict[str, Any], kind: str) -> dict[str, Any]:
    for c in case["controllers"]:
        if c["controller"] == kind:
            return c
    raise KeyError(f"case {case['case']} has no controller {kind}")


def cases_of(summary: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {case["case"]: case for case in summary["cases"]}


def case_number(case: dict[str, Any]) -> str:
    return case["case"].removeprefix("case")


def lost(c: dict[str, Any]) -> str:
    """``(2 diverged, 3 saturating)``: the runs a mean leaves out, and those at a limit."""
    notes = []
    if c["diverged"]:
        notes.append(f"{c['diverged']} diverged")
    if c["runs_with_saturation"]:
        notes.append(f"{c['runs_with_saturation']} saturating")
    return f" ({', '.join(notes)})" if notes else ""


def cell(c: dict[str, Any], bold: bool = False) -> str:
    text = mean_std(c["rms_tool_error"])
    if bold:
        text = f"**{text}**"
    return text + lost(c)


def mean(c: dict[str, Any]) -> float:
    """A controller's mean RMS tool error over its runs (m)."""
    value: float = c["rms_tool_error"]["mean"]
    return value


def best(cells: dict[str, dict[str, Any]]) -> str:
    """The controller with the lowest mean RMS error among ``cells``."""
    return min(
        (kind for kind, c in cells.items() if c["rms_tool_error"] is not None),
        key=lambda kind: mean(cells[kind]),
    )


def table(header: list[str], rows: Iterable[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


# ---- the blocks -----------------------------------------------------------------------------


def paper_cells(case: dict[str, Any]) -> str:
    p = case["paper"]
    table_improvement = 100 * (1 - p["learned_mean"] / p["backstepping_mean"])
    return (
        f"{p['backstepping_mean'] * MM:g} / {p['learned_mean'] * MM:g}, "
        f"{p['improvement_percent']:g} % ({table_improvement:.0f} %)"
    )


def block_table3() -> str:
    """README: Table III of the main job beside the paper's."""
    rows = []
    for case in load("main")["cases"]:
        bs, learned = controller(case, "backstepping"), controller(case, "learned")
        paired = learned["against_backstepping"]
        winner = best({"backstepping": bs, "learned": learned})
        rows.append(
            [
                f"{case_number(case)}: {case['description']}",
                cell(bs, winner == "backstepping"),
                cell(learned, winner == "learned"),
                f"{learned['improvement_percent']:.1f} %",
                f"{paired['wins']}/{paired['n']}, {paired['wilcoxon']['p_value']:.1e}",
                paper_cells(case),
            ]
        )
    return table(
        [
            "case",
            "backstepping",
            "learned",
            "improvement",
            "learned wins, Wilcoxon p",
            "paper: backstepping / learned, improvement stated (its table's)",
        ],
        rows,
    )


def block_baselines() -> str:
    """docs/results.md: the model-based baselines and a stiff backstepping beside the main
    job's two controllers."""
    main, base, stiff = cases_of(load("main")), cases_of(load("baselines")), cases_of(load("stiff"))
    kinds = ["backstepping", "stiff", "learned", "pid", "adaptive", "observer"]
    rows = []
    for name, case in main.items():
        cells = {
            k: controller(main[name] if k in ("backstepping", "learned") else base[name], k)
            for k in kinds
            if k != "stiff"
        }
        cells["stiff"] = controller(stiff[name], "backstepping")
        winner = best(cells)
        rows.append([case_number(case)] + [cell(cells[k], k == winner) for k in kinds])
    return table(
        ["case", "backstepping", f"backstepping, Kp = Kd = {STIFF_GAIN:g}", *kinds[2:]], rows
    )


def block_paper_recipe() -> str:
    """docs/results.md: Table III of the preset ``paper`` beside the shipped recipe's."""
    main, paper = cases_of(load("main")), cases_of(load("paper"))
    rows = []
    for name, case in main.items():
        ours = {k: controller(case, k) for k in ("backstepping", "learned")}
        theirs = {k: controller(paper[name], k) for k in ("backstepping", "learned")}
        rows.append(
            [
                case_number(case),
                cell(ours["backstepping"]),
                cell(ours["learned"]),
                cell(theirs["backstepping"]),
                cell(theirs["learned"]),
            ]
        )
    return table(
        [
            "case",
            "shipped: backstepping",
            "shipped: learned",
            "paper's: backstepping",
            "paper's: learned",
        ],
        rows,
    )


def block_ablations() -> str:
    """docs/results.md: the offline and online halves alone, and eqs. 12-13 as printed."""
    main, abl, printed = (
        cases_of(load("main")),
        cases_of(load("ablations")),
        cases_of(load("printed")),
    )
    rows = []
    for name, case in main.items():
        rows.append(
            [
                case_number(case),
                cell(controller(case, "learned")),
                *(cell(controller(abl[name], k)) for k in ("frozen", "scratch", "offset-only")),
                cell(controller(printed[name], "learned")),
            ]
        )
    return table(
        ["case", "learned", "frozen", "scratch", "offset-only", "eqs. 12-13 as printed"], rows
    )


def block_arms() -> str:
    """docs/results.md: Table III on the UR10 and the Panda."""
    arms = {"UR10": cases_of(load("ur10")), "Panda": cases_of(load("panda"))}
    header = ["case"]
    for arm in arms:
        header += [f"{arm} backstepping", f"{arm} learned"]
    rows = []
    for name in arms["UR10"]:
        row = [case_number(arms["UR10"][name])]
        for cases in arms.values():
            cells = {k: controller(cases[name], k) for k in ("backstepping", "learned")}
            winner = best(cells)
            row += [cell(cells[k], k == winner) for k in ("backstepping", "learned")]
        rows.append(row)
    return table(header, rows)


def block_realistic() -> str:
    """docs/results.md: Table III on the realistic UR5, every controller."""
    rows = []
    for case in load("realistic")["cases"]:
        cells = {k: controller(case, k) for k in REALISTIC_CONTROLLERS}
        winner = best(cells)
        rows.append(
            [case_number(case)] + [cell(cells[k], k == winner) for k in REALISTIC_CONTROLLERS]
        )
    return table(["case", *REALISTIC_CONTROLLERS], rows)


def block_realistic_effects() -> str:
    """docs/results.md: the learned controller and the observer on each effect alone."""
    experiments = {
        "all": cases_of(load("realistic")),
        **{e: cases_of(load(f"realistic-{e}")) for e in EFFECTS},
    }
    header = ["case"]
    for effect in experiments:
        header += [f"{effect}: learned", f"{effect}: observer"]
    rows = []
    for name, case in experiments["all"].items():
        row = [case_number(case)]
        for cases in experiments.values():
            cells = {k: controller(cases[name], k) for k in ("learned", "observer")}
            winner = best(cells)
            row += [cell(cells[k], k == winner) for k in ("learned", "observer")]
        rows.append(row)
    return table(header, rows)


def ratio_range(ratios: list[float]) -> str:
    lo, hi = min(ratios), max(ratios)
    return f"{sig(lo, 2)}×" if sig(lo, 2) == sig(hi, 2) else f"{sig(lo, 2)}–{sig(hi, 2)}×"


def block_findings() -> str:
    """README: the findings, every number computed from the committed results."""
    main, base = cases_of(load("main")), cases_of(load("baselines"))
    arms = {"UR10": cases_of(load("ur10")), "Panda": cases_of(load("panda"))}
    names = list(main)
    learned = {n: controller(main[n], "learned") for n in names}
    bs = {n: controller(main[n], "backstepping") for n in names}
    wins = sum(learned[n]["against_backstepping"]["wins"] for n in names)
    paired = sum(learned[n]["against_backstepping"]["n"] for n in names)
    hard = [n for n in names if n != "case1"]
    gain = ratio_range([mean(bs[n]) / mean(learned[n]) for n in hard])
    observer = {n: controller(base[n], "observer") for n in names}
    obs_ratio = [mean(observer[n]) / mean(learned[n]) for n in names]
    obs_level = [
        case_number(main[n]) for n in names if abs(mean(observer[n]) / mean(learned[n]) - 1) < 0.05
    ]
    obs_best = [case_number(main[n]) for n in names if mean(observer[n]) < 0.95 * mean(learned[n])]
    every = {
        n: {
            **{k: controller(main[n], k) for k in ("backstepping", "learned")},
            **{k: controller(base[n], k) for k in ("pid", "adaptive", "observer")},
        }
        for n in names
    }
    winners = {n: best(every[n]) for n in names}
    not_learned = [
        f"case {case_number(main[n])} ({winners[n]}, {sig(mean(every[n][winners[n]]) * MM)} "
        f"against {sig(mean(learned[n]) * MM)} mm)"
        for n in names
        if winners[n] != "learned"
    ]
    lost_runs = sum(learned[n]["diverged"] + learned[n]["runs_with_saturation"] for n in names)
    lines = [
        f"- The learned controller beats the paper's baseline: it wins {wins} of {paired} paired "
        f"trajectories against backstepping, with a mean error {gain} lower in cases 2–5; "
        f"{'none' if lost_runs == 0 else lost_runs} of its {paired} runs "
        f"{'diverges or saturates' if lost_runs == 0 else 'diverge or saturate'}.",
        f"- Learning is not needed to beat backstepping by orders of magnitude: the momentum "
        f"observer, a model-based controller with one gain and no data, is within "
        f"{sig(max(obs_ratio), 2)}× of the learned controller in every case"
        + (f", level with it (within 5 %) in case {', '.join(obs_level)}" if obs_level else "")
        + (f", better in case {', '.join(obs_best)}" if obs_best else "")
        + ".",
    ]
    if not_learned:
        lines.append(
            "- Of the learned controller and the baselines, a baseline has the lowest mean in "
            + "; ".join(not_learned)
            + ": with the exact model, feedback on it beats learning."
        )
    lines += [stiff_finding(), paper_finding()]
    arm_notes = []
    for arm, cases in arms.items():
        lose = [
            case_number(cases[n])
            for n in cases
            if best({k: controller(cases[n], k) for k in ("backstepping", "learned")}) != "learned"
        ]
        diverged = sum(controller(cases[n], "learned")["diverged"] for n in cases)
        note = f"on the {arm} " + (
            "in every case"
            if not lose
            else f"in every case but {', '.join(lose)}, where backstepping wins"
        )
        if diverged:
            note += f" ({diverged} learned runs diverged)"
        arm_notes.append(note)
    lines.append(
        "- On the other shipped arms the learned controller beats backstepping "
        + " and ".join(arm_notes)
        + "."
    )
    lines.append(
        "- All of the above holds where the plant is the controllers' model and the sensors "
        "are exact; the results page says what each controller was tuned on."
    )
    lines.append(realistic_finding())
    return "\n".join(lines)


def ladder_row(label: str, flags: str, experiment: str) -> list[str]:
    """A ladder row: the learned and backstepping means of cases 1-5 (mm) and the learned runs
    lost (diverged, saturating) of the 250."""
    cases = list(cases_of(load(experiment)).values())
    learned = [controller(c, "learned") for c in cases]
    bs = [controller(c, "backstepping") for c in cases]

    def means(cs: list[dict[str, Any]]) -> str:
        return " / ".join(sig(mean(c) * MM, 2) if c["rms_tool_error"] else "-" for c in cs)

    lost = (
        f"{sum(c['diverged'] for c in learned)}, {sum(c['runs_with_saturation'] for c in learned)}"
    )
    return [label, f"`{flags}`" if flags else "", means(learned), lost, means(bs)]


LADDER_HEADER = [
    "rung",
    "flags",
    "learned, cases 1-5 (mm)",
    "learned runs diverged, saturating",
    "backstepping, cases 1-5 (mm)",
]


def block_ladder_alone() -> str:
    """docs/results.md: the paper's recipe, then each departure switched on alone."""
    rows = [ladder_row("the paper's recipe", "--preset paper", "paper")]
    rows += [
        ladder_row(label, flags, f"ladder-{name}")
        for name, label, flags, _ in [*LADDER_ALONE, *LADDER]
    ]
    return table(LADDER_HEADER, rows)


def block_ladder_together() -> str:
    """docs/results.md: the departures switched on one after another, up to the shipped
    defaults."""
    rows = [ladder_row("the paper's recipe", "--preset paper", "paper")]
    rows += [
        ladder_row(f"+ {label}", flags, f"ladder-to-{name}") for name, label, flags, _ in LADDER
    ]
    rows.append(ladder_row("the shipped defaults (the main job)", "", "main"))
    return table(LADDER_HEADER, rows)


#: Every departure of the shipped recipe from the paper's: what the paper says, what idlearn
#: does, what reverts it, and the ladder rung that measures it (``None``: no rung).
DEVIATIONS: list[tuple[str, str, str, str | None]] = [
    (
        "offline data from ~65 whole quintics",
        "5000 windows of 60 steps, every 3rd step kept",
        "`collect --trajectories 65 --stride 1 --window 1540`",
        "data",
    ),
    (
        "offline torques from the analytic model, no feedback",
        "backstepping's torque, with feedback",
        "`collect --feedback none`",
        "data",
    ),
    (
        "no acceleration dither in the data",
        "a seeded acceleration dither",
        "`collect --dither 0`",
        "data",
    ),
    (
        "200 epochs, the last kept",
        "40 epochs, the best held-out epoch kept",
        "`python -m idlearn.training --epochs 200 --val-fraction 0`",
        "epochs",
    ),
    (
        "net read at `qdd_d` (eq. 13)",
        "net read at `qdd_ref`, with the outer loop",
        "`--net-input desired`",
        "net-input",
    ),
    (
        "offset driven to `qdd_d` (eq. 12)",
        "offset driven to `qdd_ref`",
        "`--offset-target desired`",
        "offset-target",
    ),
    (
        "one scalar `η`",
        "`η_i = c·M̂_ii`, the nominal inertia at a reference pose",
        "`--offset-scale scalar`",
        "eta",
    ),
    ("plain SGD steps", "each step held to its stochastic Polyak cap", "`--polyak-c 0`", "polyak"),
    (
        "online SGD (rate not given; the preset: Table I's 1e-3, a window sample with the newest)",
        "rate 4e-3 on the newest sample",
        "`--learning-rate 1e-3 --draws 1`",
        "online-sgd",
    ),
    (
        "friction `max(threshold, |tau|/3)`",
        "Coulomb friction, calibrated to case 3",
        '`friction_model = "paper"` in a case file (`assets/cases/paper/`)',
        "friction",
    ),
    ("wrist 3 moves", "the trajectories hold wrist 3 still", "`--hold-joints none`", "wrist"),
    (
        "backstepping gains unstated",
        "`Kp = Kd = 21.1`, calibrated to case 2 (the preset too)",
        "`--kp`, `--kd`",
        None,
    ),
    (
        'Table III\'s "±" called a variance',
        "the sample standard deviation, and the variance in `summary.json`",
        "—",
        None,
    ),
]


def learned_summary(experiment: str) -> tuple[float, int]:
    """The learned controller's mean over cases 1-5 of its case means (mm) and its runs lost
    (diverged or saturating) of the 250."""
    learned = [controller(c, "learned") for c in load(experiment)["cases"]]
    kept = [mean(c) * MM for c in learned if c["rms_tool_error"] is not None]
    lost = sum(c["diverged"] + c["runs_with_saturation"] for c in learned)
    return sum(kept) / len(kept), lost


def block_deviations() -> str:
    """docs/paper-map.md: every departure from the paper, its switch, and what it measures on
    the ladder alone (the paper's recipe with that one departure)."""
    paper_mean, paper_lost = learned_summary("paper")
    rows = []
    for says, does, reverts, rung in DEVIATIONS:
        if rung is None:
            effect = "—"
        else:
            m, lost = learned_summary(f"ladder-{rung}")
            effect = (
                f"{sig(paper_mean, 2)} → {sig(m, 2)} mm, lost {paper_lost} → {lost} "
                f"(`ladder-{rung}`)"
            )
        rows.append([says, does, reverts, effect])
    return table(
        [
            "the paper",
            "idlearn",
            "reverted by",
            "alone on the paper's recipe: learned mean, runs lost of 250",
        ],
        rows,
    )


def stiff_finding() -> str:
    """The findings' line on backstepping at its own best gain."""
    main, stiff = cases_of(load("main")), cases_of(load("stiff"))
    names = list(main)
    calibrated = {n: controller(main[n], "backstepping") for n in names}
    learned = {n: controller(main[n], "learned") for n in names}
    stiffer = {n: controller(stiff[n], "backstepping") for n in names}
    lower = [case_number(main[n]) for n in names if mean(stiffer[n]) < mean(learned[n])]
    hard = [n for n in names if case_number(main[n]) not in lower]
    learned_lower = ratio_range([mean(stiffer[n]) / mean(learned[n]) for n in hard])
    return (
        f"- Backstepping at its own best gain (`Kp = Kd = {STIFF_GAIN:g}`, chosen on seed 1; the "
        f"calibrated 21.1 puts case 2 at the paper's 30 mm) is "
        f"{ratio_range([mean(calibrated[n]) / mean(stiffer[n]) for n in names])} better than "
        f"the calibrated one"
        + (f", the lowest of all in case {', '.join(lower)}" if lower else "")
        + f"; the learned controller stays {learned_lower} lower in "
        f"case{'s' if len(hard) > 1 else ''} {', '.join(case_number(main[n]) for n in hard)}."
    )


def paper_finding() -> str:
    """The findings' line on the paper's recipe run whole (the preset ``paper``)."""
    paper = cases_of(load("paper"))
    learned = [controller(c, "learned") for c in paper.values()]
    lost = sum(c["diverged"] for c in learned)
    runs = sum(c["runs"] for c in learned)
    means = [mean(c) * MM for c in learned if c["rms_tool_error"] is not None]
    alone = {
        label: learned_summary(f"ladder-{name}") for name, label, _, _ in [*LADDER_ALONE, *LADDER]
    }
    keeps = min(alone, key=lambda label: (alone[label][1], alone[label][0]))
    lowest = min(m for m, _ in alone.values())
    shipped = learned_summary("main")[0]
    return (
        f"- The paper's recipe run whole (`bench --preset paper`: its data, Table I's "
        f"training, eqs. 12–13 as printed) loses the arm: {lost} of its {runs} learned runs "
        f"diverge and the others' mean errors are {sig(min(means))}–{sig(max(means))} mm "
        f"([docs/results.md](docs/results.md#the-papers-recipe-run-whole)). Of our departures "
        f"from it, switched on alone "
        f"([the deviation ladder](docs/results.md#the-deviation-ladder)), "
        f"the {keeps} loses the fewest runs ({alone[keeps][1]}) with a mean of "
        f"{sig(alone[keeps][0], 2)} mm; the lowest mean of any single one is "
        f"{sig(lowest, 2)} mm, {sig(lowest / shipped, 2)}× the shipped recipe's "
        f"{sig(shipped, 2)} mm."
    )


def realistic_finding() -> str:
    """The findings' line on the realistic UR5: who wins there, and what the learned one loses."""
    real = cases_of(load("realistic"))
    names = list(real)
    winners = {n: best({k: controller(real[n], k) for k in REALISTIC_CONTROLLERS}) for n in names}
    by_winner: dict[str, list[str]] = {}
    for n in names:
        by_winner.setdefault(winners[n], []).append(case_number(real[n]))
    won = "; ".join(
        f"{kind} in case{'s' if len(cs) > 1 else ''} {', '.join(cs)}"
        for kind, cs in by_winner.items()
    )
    learned = {n: controller(real[n], "learned") for n in names}
    observer = {n: controller(real[n], "observer") for n in names}
    bs = {n: controller(real[n], "backstepping") for n in names}
    seed1 = cases_of(load("realistic-seed1"))
    lost = sum(c["diverged"] + c["runs_with_saturation"] for c in learned.values())
    lost1 = sum(
        controller(c, "learned")["diverged"] + controller(c, "learned")["runs_with_saturation"]
        for c in seed1.values()
    )
    runs = sum(c["runs"] for c in learned.values())
    effects = {e: cases_of(load(f"realistic-{e}")) for e in EFFECTS}
    observer_wins = sum(
        best({k: controller(cases[n], k) for k in ("learned", "observer")}) == "observer"
        for cases in effects.values()
        for n in names
    )
    lost_by_effect = {
        e: sum(
            controller(cases[n], "learned")["diverged"]
            + controller(cases[n], "learned")["runs_with_saturation"]
            for n in names
        )
        for e, cases in effects.items()
    }
    effect_lost = sum(lost_by_effect.values())
    lost_where = ", ".join(f"{n} on {e}" for e, n in lost_by_effect.items() if n) or "none"
    of_observer = ratio_range([mean(learned[n]) / mean(observer[n]) for n in names])
    return (
        f"- On the realistic UR5 ([docs/realism.md](docs/realism.md)) the lowest mean error is "
        f"{won}. The learned controller's mean is {of_observer} "
        f"the observer's and {ratio_range([mean(bs[n]) / mean(learned[n]) for n in names])} "
        f"lower than backstepping's; it loses {lost} of {runs} runs on seed 0 and {lost1} "
        f"on seed 1 (diverged or saturating), with its online step retuned for this arm on "
        f"seed 1. "
        f"Each effect alone, the observer's mean is the lower in {observer_wins} of "
        f"{len(EFFECTS) * len(names)} effect × case rows, and the learned controller loses "
        f"{effect_lost} of {len(EFFECTS) * runs} runs there ({lost_where})."
    )


def cli_help() -> str:
    """docs/cli.md: ``idlearn --help`` and each command's, as the binary prints them."""
    parts = []
    for command in CLI_COMMANDS:
        done = subprocess.run(
            [str(BINARY), *command, "--help"],
            capture_output=True,
            text=True,
            check=True,
            timeout=60,
        )
        title = " ".join(("idlearn", *command, "--help"))
        parts.append(f"### `{title}`\n```text\n{done.stdout.rstrip()}\n```")
    return "\n\n".join(parts)


BLOCKS: dict[str, Callable[[], str]] = {
    "table3": block_table3,
    "findings": block_findings,
    "baselines": block_baselines,
    "paper-recipe": block_paper_recipe,
    "ladder-alone": block_ladder_alone,
    "ladder-together": block_ladder_together,
    "deviations": block_deviations,
    "ablations": block_ablations,
    "arms": block_arms,
    "realistic": block_realistic,
    "realistic-effects": block_realistic_effects,
    "cli-help": cli_help,
}

MARKER = re.compile(r"(<!-- generated: ([a-z0-9-]+) -->\n)(.*?)(<!-- /generated -->)", re.S)


def documents() -> list[Path]:
    """Every Markdown file a generated block may live in."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def render(text: str, cache: dict[str, str]) -> str:
    """``text`` with every generated block rewritten."""

    def replace(m: re.Match[str]) -> str:
        name = m.group(2)
        if name not in BLOCKS:
            raise KeyError(f"unknown generated block `{name}` (known: {', '.join(BLOCKS)})")
        if name not in cache:
            cache[name] = BLOCKS[name]()
        return f"{m.group(1)}{cache[name]}\n{m.group(4)}"

    return MARKER.sub(replace, text)


def stale() -> list[Path]:
    """The documents whose generated blocks differ from what their commands print now."""
    cache: dict[str, str] = {}
    return [p for p in documents() if render(p.read_text(), cache) != p.read_text()]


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
        "--check", action="store_true", help="change nothing; exit 1 if a block is stale"
    )
    args = parser.parse_args(argv)
    if args.run is not None:
        for name in args.run or EXPERIMENTS:
            print(f"running experiment `{name}`", file=sys.stderr)
            run_experiment(name, RESULTS / name)
    if args.check:
        paths = stale()
        for path in paths:
            print(f"stale generated block in {path.relative_to(ROOT)}", file=sys.stderr)
        return 1 if paths else 0
    cache: dict[str, str] = {}
    for path in documents():
        text = path.read_text()
        new = render(text, cache)
        if new != text:
            path.write_text(new)
            print(f"rewrote {path.relative_to(ROOT)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
