"""A parameter search with Ray Tune: which controller parameters track best, and were the
defaults the best ones?

The study's ``[search]`` table names the space and the budget::

    [search]
    samples = 24          # configurations drawn, besides the study's base configuration
    seed = 0              # the draws' random state: the same seed draws the same configurations
    [search.space]        # each: loguniform, uniform, randint = [low, high], or choice = [...]
    learning_rate = { loguniform = [5e-4, 1e-2] }
    offset_rate = { uniform = [0.02, 0.6] }

Each trial runs the study's cases and seeds (tune on seed 1, never on seed 0) under one
configuration and scores it by the geometric mean over cases of the mean RMS tool error, a
figure each case moves in proportion (case 1's errors are 30x smaller than case 5's, so an
arithmetic mean would weigh case 5 alone); a lost run (diverged, failed, stopped) or one that
saturated a joint's torque scores the trial infinity, so a search cannot buy tracking with
saturation. The search is Ray
Tune's random search (``BasicVariantGenerator`` with a fixed random state), and the first trial
is the base configuration (the defaults under ``[params]``), so the result says whether the
defaults were beaten. Written to ``out``: ``trials.csv`` (every trial, best first) and
``best.toml``, a parameter file that ``idlearn bench --params best.toml`` replays.
"""

from __future__ import annotations

import csv
import io
import math
import os
import statistics
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import _native
from .study import Study, load_study

DISTRIBUTIONS = ("loguniform", "uniform", "randint", "choice")


def lost(row: dict[str, str]) -> bool:
    """Whether a ``runs.csv`` row counts as lost in a search: not ``ok``, or saturated."""
    return row["status"] != "ok" or int(row["saturated_steps"]) > 0


def score(bench_csv_rows: list[dict[str, str]]) -> tuple[float, dict[str, float]]:
    """The trial's score and each case's mean RMS tool error (m), from ``runs.csv`` rows."""
    by_case: dict[str, list[float]] = {}
    for row in bench_csv_rows:
        value = math.inf if lost(row) else float(row["rms_tool_error_m"])
        by_case.setdefault(row["case"], []).append(value)
    means = {case: statistics.fmean(v) for case, v in by_case.items()}
    if any(math.isinf(m) for m in means.values()):
        return math.inf, means
    return math.exp(statistics.fmean(math.log(m) for m in means.values())), means


def evaluate(
    study: dict[str, Any], configuration: dict[str, Any]
) -> tuple[float, dict[str, float], int]:
    """Runs every case and seed of ``study`` under ``configuration``: its score, each case's
    mean and the runs lost."""
    description = load_study(study)
    rows: list[dict[str, str]] = []
    for seed in description.seeds:
        report = _native.bench(
            cases=list(description.cases), seed=seed, **description.bench_kwargs(configuration)
        )
        rows += list(csv.DictReader(io.StringIO(report.runs_csv())))
    return (*score(rows), sum(map(lost, rows)))


def _space(search: Mapping[str, Any]) -> dict[str, Any]:
    from ray import tune

    space = search.get("space")
    if not isinstance(space, dict) or not space:
        raise _native.InputError("study: [search.space] must name at least one parameter")
    out: dict[str, Any] = {}
    for name, spec in space.items():
        if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
            choices = " | ".join(DISTRIBUTIONS)
            raise _native.InputError(
                f"study: search space `{name}` must be one of {{{choices} = [...]}}"
            )
        kind, args = next(iter(spec.items()))
        if kind == "choice":
            out[name] = tune.choice(list(args))
        elif not isinstance(args, list) or len(args) != 2 or not args[0] < args[1]:
            raise _native.InputError(
                f"study: search space `{name}`: {kind} needs [low, high], low < high"
            )
        else:
            out[name] = getattr(tune, kind)(*args)
    return out


def _plain(config: Mapping[str, Any]) -> dict[str, Any]:
    """``config`` with numpy scalars (Tune's samplers may draw them) as Python numbers, which
    the parameter type takes."""
    return {k: v.item() if hasattr(v, "item") else v for k, v in config.items()}


@dataclass(frozen=True)
class TuneResult:
    """What :func:`tune` found."""

    best: dict[str, Any]
    best_score: float
    base_score: float
    trials: Path
    best_file: Path


def tune(
    study: Study | dict[str, Any] | str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    samples: int | None = None,
    address: str | None = None,
    workers: int | None = None,
) -> TuneResult:
    """Runs the study's ``[search]`` with Ray Tune and writes ``trials.csv`` and ``best.toml``
    into ``out``. ``address`` as in :func:`idlearn.sweep.run_study` (default: a local Ray
    instance with ``workers`` CPUs); ``samples`` overrides ``[search] samples``."""
    try:
        import ray
        from ray import tune as ray_tune
        from ray.tune.search.basic_variant import BasicVariantGenerator
    except ImportError:
        raise _native.InputError("tuning needs Ray Tune: pip install 'idlearn[sweep]'") from None
    if not isinstance(study, Study):
        study = load_study(study)
    if not study.search:
        raise _native.InputError("study: tuning needs a [search] table")
    if study.grid or study.configurations_list:
        raise _native.InputError("study: a search takes no `grid` or `configurations`")
    space = _space(study.search)
    count = samples if samples is not None else int(study.search.get("samples", 16))
    base = study.configurations()[0]
    description = study.to_dict()

    def trial(config: dict[str, Any]) -> None:
        value, means, runs_lost = evaluate(description, {**base, **_plain(config)})
        ray_tune.report(
            {"score": value, "lost": runs_lost, **{f"mean_{c}": m for c, m in means.items()}}
        )

    root = Path(out).resolve()
    root.mkdir(parents=True, exist_ok=True)
    started = False
    if not ray.is_initialized():
        if address in (None, "local"):
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
        started = True
    try:
        searcher = BasicVariantGenerator(
            points_to_evaluate=[{name: base[name] for name in space}],
            random_state=int(study.search.get("seed", 0)),
        )
        tuner = ray_tune.Tuner(
            ray_tune.with_resources(trial, {"cpu": study.threads}),
            param_space=space,
            tune_config=ray_tune.TuneConfig(
                metric="score", mode="min", num_samples=count + 1, search_alg=searcher
            ),
            run_config=ray_tune.RunConfig(name="search", storage_path=str(root / "ray"), verbose=0),
        )
        grid = tuner.fit()
        results = [
            (r.metrics or {}, _plain(r.config or {})) for r in (grid[i] for i in range(len(grid)))
        ]
    finally:
        if started:
            ray.shutdown()
    names = list(space)
    points = [[c[n] for n in names] for _, c in results]
    base_point = [base[n] for n in names]
    # the base trial is the first evaluated; a later draw of the same values is a draw
    base_index = points.index(base_point) if base_point in points else None
    rows = sorted(
        (
            (float(m.get("score", math.inf)), point, m, i == base_index)
            for i, ((m, _), point) in enumerate(zip(results, points, strict=True))
        ),
        key=lambda r: (r[0], repr(r[1]), not r[3]),
    )
    base_score = next((s for s, _, _, is_base in rows if is_base), math.nan)
    case_columns = sorted({k for _, _, m, _ in rows for k in m if k.startswith("mean_")})
    trials = root / "trials.csv"
    with open(trials, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["score", *names, *case_columns, "lost", "is_base"])
        for value, point, metrics, is_base in rows:
            writer.writerow(
                [
                    repr(value),
                    *map(repr, point),
                    *(repr(metrics.get(c, math.nan)) for c in case_columns),
                    metrics.get("lost", ""),
                    is_base,
                ]
            )
    best_score, best_point, _, _ = rows[0]
    best = {**base, **dict(zip(names, best_point, strict=True))}
    best_file = root / "best.toml"
    best_file.write_text(_native.parameters_toml(**best))
    return TuneResult(
        best=best, best_score=best_score, base_score=base_score, trials=trials, best_file=best_file
    )
