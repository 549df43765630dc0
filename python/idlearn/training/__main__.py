"""``python -m idlearn.training DATASET --out WEIGHTS``: train the bank offline."""

from __future__ import annotations

import argparse
from pathlib import Path

from .train import TrainConfig, train


def main(argv: list[str] | None = None) -> None:
    """Parses the command line and trains."""
    defaults = TrainConfig()
    parser = argparse.ArgumentParser(prog="python -m idlearn.training", description=__doc__)
    parser.add_argument(
        "dataset",
        type=Path,
        help="dataset .safetensors (q, qd, qdd, tau float64 [N, nq]) from idlearn collect",
    )
    parser.add_argument("--out", type=Path, required=True, help="weights .safetensors to write")
    parser.add_argument(
        "--manifest", type=Path, help="JSON manifest to write (default: OUT with .json)"
    )
    parser.add_argument("--epochs", type=int, default=defaults.epochs)
    parser.add_argument("--batch-size", type=int, default=defaults.batch_size)
    parser.add_argument("--lr", type=float, default=defaults.lr)
    parser.add_argument("--seed", type=int, default=defaults.seed)
    parser.add_argument("--val-fraction", type=float, default=defaults.val_fraction)
    parser.add_argument(
        "--hidden",
        default=",".join(map(str, defaults.hidden)),
        help="hidden widths, e.g. 200,200,200",
    )
    parser.add_argument(
        "--nets",
        type=int,
        default=defaults.n_nets,
        help=(
            "nets for joints 0..NETS-1 with Table I's 17 inputs "
            "(default: the dataset's robot's net joints)"
        ),
    )
    parser.add_argument("--threads", type=int, help="torch threads (default: torch's choice)")
    parser.add_argument(
        "--no-fused-adam", action="store_true", help="use Adam's default single-tensor kernel"
    )
    parser.add_argument(
        "--split",
        choices=("trajectory", "row"),
        default=defaults.split,
        help="hold out whole trajectories (default) or rows at random",
    )
    parser.add_argument(
        "--patience",
        type=int,
        default=defaults.patience,
        help="stop after N epochs without a lower validation loss (0: never stop early)",
    )
    parser.add_argument(
        "--test", type=Path, help="an independent dataset (another seed) whose loss is recorded"
    )
    args = parser.parse_args(argv)
    config = TrainConfig(
        epochs=args.epochs,
        batch_size=args.batch_size,
        lr=args.lr,
        seed=args.seed,
        val_fraction=args.val_fraction,
        hidden=tuple(int(h) for h in args.hidden.split(",")),
        n_nets=args.nets,
        threads=args.threads,
        fused_adam=not args.no_fused_adam,
        split=args.split,
        patience=args.patience or None,
    )
    train(args.dataset, args.out, args.manifest, config, test_path=args.test)


if __name__ == "__main__":
    main()
