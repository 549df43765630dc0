"""The offline training loop: normalisation, a seeded split by whole trajectories, Adam, model
selection on the held-out trajectories (early stopping), the loss on an independent test set,
and the manifest.

Holding out rows of the same trajectories measures memorisation, not generalisation: rows 3 ms
apart on one path are nearly the same sample, so the shipped model of the row split scored
3.8e-4 on held-out rows and about 0.1 on trajectories it never saw. The default split holds out
whole trajectories (the dataset's ``trajectories`` metadata gives their count; rows are stored
trajectory by trajectory), and ``test`` adds a data set collected with another seed."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import torch

from .dataset import load_dataset, sha256_file
from .model import Bank, BankLayout, StackedBank, save_bank

#: Standard deviations below this are replaced by 1 (a constant feature, e.g. an unused qdd).
MIN_STD = 1e-12


@dataclass(frozen=True)
class TrainConfig:
    """Hyperparameters; the defaults are the paper's Table I (Adam 1e-3, 200 epochs)."""

    epochs: int = 200
    batch_size: int = 256
    lr: float = 1e-3
    seed: int = 0
    val_fraction: float = 0.1
    hidden: tuple[int, ...] = (200, 200, 200)
    #: Nets for joints ``0..n_nets-1`` with Table I's 17 inputs; ``None``: the layout the
    #: dataset's robot asks for (its ``net_joints`` metadata), Table I without it.
    n_nets: int | None = None
    threads: int | None = None
    #: Adam's fused CPU kernel (same algorithm as the default single-tensor one, faster).
    fused_adam: bool = True
    #: ``trajectory`` (hold out whole trajectories) or ``row`` (hold out rows at random).
    split: str = "trajectory"
    #: Stop after this many epochs without a lower validation loss (``None``: run every epoch);
    #: either way the weights of the epoch with the lowest validation loss are kept.
    patience: int | None = 30


def _std(values: np.ndarray[Any, np.dtype[np.float64]]) -> np.ndarray[Any, np.dtype[np.float64]]:
    std = values.std(axis=0)
    return np.where(std < MIN_STD, 1.0, std)


def split_rows(
    n: int, metadata: dict[str, str], config: TrainConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """Training and validation row indices, and what the manifest records of the split."""
    if config.split == "row":
        order = rng.permutation(n)
        n_val = round(config.val_fraction * n)
        return np.sort(order[n_val:]), np.sort(order[:n_val]), {"kind": "row"}
    if config.split != "trajectory":
        raise ValueError(f"split must be 'trajectory' or 'row', not {config.split!r}")
    count = int(metadata.get("trajectories", "0"))
    if count <= 0 or n % count:
        raise ValueError(
            f"a trajectory split needs the dataset's `trajectories` metadata dividing its {n} rows "
            f"(found {metadata.get('trajectories')!r}); use split='row' for other data"
        )
    length = n // count
    order = rng.permutation(count)
    val_trajectories = np.sort(order[: round(config.val_fraction * count)])
    held = np.zeros(n, dtype=bool)
    for t in val_trajectories:
        held[t * length : (t + 1) * length] = True
    record = {
        "kind": "trajectory",
        "rows_per_trajectory": length,
        "validation_trajectories": [int(t) for t in val_trajectories],
    }
    return np.flatnonzero(~held), np.flatnonzero(held), record


def train(
    dataset_path: Path,
    weights_path: Path,
    manifest_path: Path | None = None,
    config: TrainConfig = TrainConfig(),
    log: TextIO = sys.stderr,
    test_path: Path | None = None,
) -> dict[str, Any]:
    """Trains a bank on ``dataset_path``, writes the weights of the epoch with the lowest
    validation loss and the JSON manifest and returns the manifest; ``test_path`` is an
    independent data set whose loss is recorded each epoch (never used to choose anything).
    Deterministic for a given seed, thread count and machine."""
    start = time.perf_counter()
    manifest_path = manifest_path or weights_path.with_suffix(".json")
    if config.threads is not None:
        torch.set_num_threads(config.threads)
    torch.set_flush_denormal(True)
    torch.use_deterministic_algorithms(True)

    data = load_dataset(dataset_path)
    layout = (
        BankLayout.of_dataset(data, config.hidden)
        if config.n_nets is None
        else BankLayout.table_i(config.hidden, config.n_nets)
    )
    x = layout.features(data)
    y = layout.targets(data)
    n = len(data)
    rng = np.random.default_rng(config.seed)
    train_idx, val_idx, split = split_rows(n, data.metadata, config, rng)
    n_val = len(val_idx)
    if len(train_idx) == 0:
        raise ValueError("no training samples left after the validation split")

    torch.manual_seed(config.seed)
    bank = Bank(layout)
    bank.set_normalization(
        x[train_idx].mean(axis=0), _std(x[train_idx]), y[train_idx].mean(axis=0), _std(y[train_idx])
    )
    x_train = bank.normalize_input(torch.from_numpy(x[train_idx]))
    y_train = bank.normalize_output(torch.from_numpy(y[train_idx])).T.unsqueeze(2).contiguous()
    x_val = bank.normalize_input(torch.from_numpy(x[val_idx]))
    y_val = bank.normalize_output(torch.from_numpy(y[val_idx])).T.unsqueeze(2).contiguous()
    test = load_dataset(test_path) if test_path is not None else None
    if test is not None:
        x_test = bank.normalize_input(torch.from_numpy(layout.features(test)))
        y_test = (
            bank.normalize_output(torch.from_numpy(layout.targets(test)))
            .T.unsqueeze(2)
            .contiguous()
        )

    model = StackedBank(bank)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr, fused=config.fused_adam)
    generator = torch.Generator().manual_seed(config.seed)
    n_train = len(train_idx)
    history: dict[str, list[Any]] = {
        "train_loss": [],
        "val_loss": [],
        "train_loss_per_net": [],
        "val_loss_per_net": [],
        "test_loss": [],
        "test_loss_per_net": [],
        "epoch_time_s": [],
    }
    best_epoch, best_val, best_state = 0, float("inf"), None
    for epoch in range(1, config.epochs + 1):
        epoch_start = time.perf_counter()
        permutation = torch.randperm(n_train, generator=generator)
        sums = torch.zeros(len(layout.output_joints), dtype=torch.float64)
        for start_index in range(0, n_train, config.batch_size):
            batch = permutation[start_index : start_index + config.batch_size]
            # per-net MSELoss (mean over the batch), summed over the independent nets
            per_net = ((model(x_train[batch]) - y_train[:, batch]) ** 2).mean(dim=(1, 2))
            optimizer.zero_grad(set_to_none=True)
            per_net.sum().backward()
            optimizer.step()
            sums += per_net.detach().to(torch.float64) * len(batch)
        train_per_net = (sums / n_train).tolist()
        with torch.no_grad():
            val_per_net = ((model(x_val) - y_val) ** 2).mean(dim=(1, 2)).tolist() if n_val else []
            test_per_net = (
                ((model(x_test) - y_test) ** 2).mean(dim=(1, 2)).tolist()
                if test is not None
                else []
            )
        elapsed = time.perf_counter() - epoch_start
        history["train_loss"].append(float(np.mean(train_per_net)))
        history["val_loss"].append(float(np.mean(val_per_net)) if n_val else None)
        history["train_loss_per_net"].append(train_per_net)
        history["val_loss_per_net"].append(val_per_net)
        history["test_loss"].append(float(np.mean(test_per_net)) if test is not None else None)
        history["test_loss_per_net"].append(test_per_net)
        history["epoch_time_s"].append(elapsed)
        val_text = f"{history['val_loss'][-1]:.4e}" if n_val else "-"
        test_text = f"  test {history['test_loss'][-1]:.4e}" if test is not None else ""
        print(
            f"epoch {epoch}/{config.epochs}  train {history['train_loss'][-1]:.4e}  "
            f"val {val_text}{test_text}  ({elapsed:.2f} s)",
            file=log,
            flush=True,
        )
        # model selection on the held-out trajectories; without them, the last epoch
        score = history["val_loss"][-1] if n_val else -epoch
        if score < best_val:
            best_epoch, best_val = epoch, score
            best_state = {k: v.detach().clone() for k, v in model.state_dict().items()}
        elif config.patience is not None and epoch - best_epoch >= config.patience:
            print(
                f"early stop: no lower validation loss for {config.patience} epochs",
                file=log,
                flush=True,
            )
            break

    if best_state is not None:
        model.load_state_dict(best_state)
    model.copy_to(bank)
    # each held-out trajectory's loss with the kept weights, so that a reader can check any of
    # them by regenerating that one trajectory
    per_trajectory: list[list[float]] = []
    if split["kind"] == "trajectory" and n_val:
        length = split["rows_per_trajectory"]
        with torch.no_grad():
            errors = ((model(x_val) - y_val) ** 2).mean(dim=0).squeeze(1)  # mean over nets, per row
        for k, t in enumerate(split["validation_trajectories"]):
            per_trajectory.append([t, float(errors[k * length : (k + 1) * length].mean())])
    split["validation_loss_per_trajectory"] = per_trajectory
    dataset_sha = sha256_file(dataset_path)
    provenance = {
        "trainer": "idlearn.training",
        "dataset_sha256": dataset_sha,
        "seed": str(config.seed),
        "torch_version": torch.__version__,
    }
    save_bank(bank, weights_path, provenance)
    manifest: dict[str, Any] = {
        "dataset": {
            "path": str(dataset_path),
            "sha256": dataset_sha,
            "n_samples": n,
            "metadata": data.metadata,
        },
        "weights": {"path": str(weights_path), "sha256": sha256_file(weights_path)},
        "hyperparameters": {
            **asdict(config),
            "optimizer": "Adam",
            "loss": "MSE of standardised torque (eq. 8)",
        },
        "layout": {
            "inputs": list(layout.inputs),
            "output_joints": list(layout.output_joints),
            "widths": list(layout.widths),
            "activation": "tanh",
        },
        "seed": config.seed,
        "torch_version": torch.__version__,
        "threads": torch.get_num_threads(),
        "n_train": n_train,
        "n_val": n_val,
        "split": split,
        "best_epoch": best_epoch,
        "epochs_run": len(history["train_loss"]),
        "test": None
        if test is None or test_path is None
        else {
            "path": str(test_path),
            "sha256": sha256_file(test_path),
            "n_samples": len(test),
            "metadata": test.metadata,
        },
        **history,
        "wall_time_s": time.perf_counter() - start,
    }
    manifest_path.write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest
