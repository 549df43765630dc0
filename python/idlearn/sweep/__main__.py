"""``python -m idlearn.sweep``: run a study, tune, or plot a study's summary.

    python -m idlearn.sweep STUDY.toml --out DIR [--realism P] [--workers N] [--address ...]
    python -m idlearn.sweep tune STUDY.toml --out DIR [--realism P] [--samples N] [--workers N]
    python -m idlearn.sweep plot DIR --x PARAM [--panel PARAM] [--png FILE]

Exit codes: 0 success, 1 an idlearn error, 2 a usage error, 130 interrupted (the finished
chunks are kept; the same command resumes).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from collections.abc import Sequence

from .. import _native
from .engine import run_study
from .study import Chunk, Study, load_study

COMMANDS = ("run", "tune", "plot")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m idlearn.sweep", description="Parameter studies over the benchmark."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    engine = argparse.ArgumentParser(add_help=False)
    engine.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker threads, or the CPUs of a local Ray instance (default: one per core)",
    )
    engine.add_argument(
        "--address",
        metavar="ADDRESS",
        help="run on Ray: `local` (start one here), `auto` (the running "
        "cluster) or ray://host:10001",
    )
    engine.add_argument(
        "--realism",
        metavar="PROFILE",
        help="the arm the runs meet, as idlearn bench --realism (over the study's `realism`)",
    )
    run = commands.add_parser("run", parents=[engine], help="run a study (the default command)")
    run.add_argument("study", help="the study's TOML file")
    run.add_argument("--out", required=True, metavar="DIR", help="the study's output folder")
    tune = commands.add_parser("tune", parents=[engine], help="Ray Tune search of [search]")
    tune.add_argument("study", help="the study's TOML file, with a [search] table")
    tune.add_argument("--out", required=True, metavar="DIR")
    tune.add_argument("--samples", type=int, metavar="N", help="override [search] samples")
    plot = commands.add_parser("plot", help="plot a study's summary.csv")
    plot.add_argument("out", metavar="DIR", help="the study's output folder")
    plot.add_argument("--x", required=True, metavar="PARAM", help="the horizontal axis")
    plot.add_argument("--panel", metavar="PARAM", help="one panel per value of this parameter")
    plot.add_argument("--png", metavar="FILE", help="default: DIR/summary.png")
    return parser


def _progress(chunk: Chunk, done: int, total: int) -> None:
    print(
        f"[{done}/{total}] configuration {chunk.configuration}, case {chunk.case}, "
        f"seed {chunk.seed}",
        file=sys.stderr,
        flush=True,
    )


def _study(path: str, realism: str | None) -> Study:
    """The study at ``path``, on the profile ``realism`` where one is given."""
    study = load_study(path)
    return study if realism is None else dataclasses.replace(study, realism=realism)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] not in COMMANDS and not args[0].startswith("-"):
        args.insert(0, "run")
    parsed = _parser().parse_args(args)
    try:
        if parsed.command == "run":
            start = time.perf_counter()
            result = run_study(
                _study(parsed.study, parsed.realism),
                parsed.out,
                workers=parsed.workers,
                address=parsed.address,
                progress=_progress,
            )
            print(
                f"{result.chunks_run} chunks run, {result.chunks_resumed} resumed, in "
                f"{time.perf_counter() - start:.1f} s: {result.runs}, {result.summary}"
            )
        elif parsed.command == "tune":
            from .tune import tune

            found = tune(
                _study(parsed.study, parsed.realism),
                parsed.out,
                samples=parsed.samples,
                address=parsed.address,
                workers=parsed.workers,
            )
            print(
                f"best score {found.best_score:.4e} (base configuration {found.base_score:.4e})"
                f": {found.best_file}; every trial: {found.trials}"
            )
        else:
            from .plot import plot_summary

            print(plot_summary(parsed.out, parsed.x, parsed.panel, parsed.png))
    except KeyboardInterrupt:
        print(
            "interrupted: the finished chunks are kept; run the same command to resume",
            file=sys.stderr,
        )
        return 130
    except (_native.Error, ValueError, TypeError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
