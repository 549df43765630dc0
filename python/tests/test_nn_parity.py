"""The Rust MLP crate (`idlearn-nn`) against PyTorch: forward, SGD and Adam steps, weights
round trip, and the trainer that writes the weights.

The Rust side is reached through the `nn_parity` example of `idlearn-nn` (built once per
session); torch is the reference and is needed only here.
"""

from __future__ import annotations

import io
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import safetensors.numpy as safetensors_numpy
import torch

from idlearn.training import Bank, StackedBank, TrainConfig, load_bank, sha256_file, train
from idlearn.training.dataset import Dataset
from idlearn.training.synthetic import generate

ROOT = Path(__file__).resolve().parents[2]
PARITY = ROOT / "target" / "release" / "examples" / "nn_parity"
#: Relative tolerance of the parity checks (the issue's 1e-5).
RTOL = 1e-5


@pytest.fixture(scope="session")
def parity_bin() -> Path:
    # built as part of the workspace, as `cargo test --workspace --release` built it (with
    # `-p idlearn-nn` its dependencies' features differ, and a clean clone compiles them again)
    done = subprocess.run(
        ["cargo", "build", "-q", "--workspace", "--release", "--example", "nn_parity"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return PARITY


def rust(parity_bin: Path, *args: object) -> None:
    done = subprocess.run(
        [str(parity_bin), *map(str, args)], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr


@pytest.fixture(scope="session")
def trained(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small bank (5 nets, 17 -> 32 -> 32 -> 1) trained for a few epochs on synthetic data."""
    directory = tmp_path_factory.mktemp("trained")
    dataset = directory / "data.safetensors"
    generate(4000, seed=1).save(dataset)
    weights = directory / "bank.safetensors"
    config = TrainConfig(epochs=3, batch_size=128, seed=2, hidden=(32, 32), threads=1, split="row")
    train(dataset, weights, config=config, log=io.StringIO())
    return weights


def random_inputs(bank: Bank, n: int, seed: int) -> np.ndarray:
    """Inputs spread like the training data (its mean and std), a few beyond it."""
    rng = np.random.default_rng(seed)
    mean = bank.get_buffer("input_mean").numpy()
    std = bank.get_buffer("input_std").numpy()
    return mean + std * rng.normal(scale=1.5, size=(n, len(mean)))


def max_rel(a: np.ndarray, b: np.ndarray, floor: float) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), floor)))


def assert_rust_forward_is_torchs(
    parity_bin: Path, weights: Path, bank: Bank, x: np.ndarray, tmp_path: Path
) -> None:
    """The Rust bank of ``weights`` predicts what torch's ``bank`` predicts at ``x``."""
    safetensors_numpy.save_file({"input": x}, str(tmp_path / "x.safetensors"))
    rust(parity_bin, "forward", weights, tmp_path / "x.safetensors", tmp_path / "tau.safetensors")
    tau_rust = safetensors_numpy.load_file(str(tmp_path / "tau.safetensors"))["tau"]
    with torch.no_grad():
        tau_torch = bank.predict(torch.from_numpy(x)).numpy()
    assert tau_rust.shape == tau_torch.shape
    # relative to the torque, floored at the torque's scale (output_std) near zero crossings
    floor = float(bank.get_buffer("output_std").min())
    assert max_rel(tau_rust, tau_torch, floor) < RTOL


def test_rust_forward_equals_torch_forward(parity_bin: Path, trained: Path, tmp_path: Path) -> None:
    bank, _ = load_bank(trained)
    assert_rust_forward_is_torchs(
        parity_bin, trained, bank, random_inputs(bank, 500, seed=3), tmp_path
    )


def window(bank: Bank, batch: int, seed: int, path: Path) -> tuple[np.ndarray, np.ndarray]:
    x = random_inputs(bank, batch, seed)
    rng = np.random.default_rng(seed + 1)
    mean = bank.get_buffer("output_mean").numpy()
    std = bank.get_buffer("output_std").numpy()
    target = mean + std * rng.normal(size=(batch, len(mean)))
    safetensors_numpy.save_file({"input": x, "target": target}, str(path))
    return x, target


def torch_steps(
    bank: Bank, x: np.ndarray, target: np.ndarray, optimizer: str, lr: float, steps: int
) -> None:
    """`steps` steps of torch.optim.SGD/Adam on the window, loss = sum over nets of MSELoss."""
    params = list(bank.parameters())
    opt = torch.optim.SGD(params, lr=lr) if optimizer == "sgd" else torch.optim.Adam(params, lr=lr)
    x_norm = bank.normalize_input(torch.from_numpy(x))
    t_norm = bank.normalize_output(torch.from_numpy(target))
    mse = torch.nn.MSELoss()
    for _ in range(steps):
        opt.zero_grad()
        y = bank(x_norm)
        loss = sum(mse(y[:, k], t_norm[:, k]) for k in range(y.shape[1]))
        loss.backward()
        opt.step()


@pytest.mark.parametrize(
    ("optimizer", "lr", "batch", "steps"),
    [
        ("sgd", 0.05, 1, 1),
        ("sgd", 0.05, 32, 1),
        ("adam", 1e-3, 1, 1),
        ("adam", 1e-3, 8, 1),
        ("adam", 1e-3, 8, 4),
    ],
)
def test_optimizer_steps_equal_torch(
    parity_bin: Path,
    trained: Path,
    tmp_path: Path,
    optimizer: str,
    lr: float,
    batch: int,
    steps: int,
) -> None:
    before, _ = load_bank(trained)
    reference, _ = load_bank(trained)
    x, target = window(reference, batch, seed=batch + steps, path=tmp_path / "window.safetensors")
    rust(
        parity_bin,
        "step",
        trained,
        tmp_path / "window.safetensors",
        optimizer,
        lr,
        steps,
        tmp_path / "new.safetensors",
    )
    after_rust, _ = load_bank(tmp_path / "new.safetensors")
    torch_steps(reference, x, target, optimizer, lr, steps)
    old = before.state_dict()
    expected = reference.state_dict()
    for name, value in after_rust.state_dict().items():
        got, want, start = value.numpy(), expected[name].numpy(), old[name].numpy()
        scale = float(np.max(np.abs(want)))
        # the new weights, relative to the tensor's magnitude
        assert float(np.max(np.abs(got - want))) <= RTOL * scale, name
        # the step itself: it moves the weights far beyond that tolerance, and Rust's step
        # equals torch's to a small fraction of its size
        step_torch, step_rust = want - start, got - start
        step_size = float(np.max(np.abs(step_torch)))
        if name.endswith(("weight", "bias")):
            assert step_size > 100 * RTOL * scale, name
            assert float(np.max(np.abs(step_rust - step_torch))) <= 1e-3 * step_size, name


def test_rust_save_torch_load_round_trip(parity_bin: Path, trained: Path, tmp_path: Path) -> None:
    rust(parity_bin, "resave", trained, tmp_path / "resaved.safetensors")
    original, provenance = load_bank(trained)
    resaved, resaved_provenance = load_bank(tmp_path / "resaved.safetensors")
    assert resaved_provenance == provenance
    for name, value in original.state_dict().items():
        assert torch.equal(resaved.state_dict()[name], value), name


def test_stacked_adam_steps_equal_separate_nets(trained: Path) -> None:
    separate, _ = load_bank(trained)
    stacked_source, _ = load_bank(trained)
    stacked = StackedBank(stacked_source)
    x, target = random_inputs(separate, 64, seed=9), np.random.default_rng(9).normal(size=(64, 5))
    x_norm = separate.normalize_input(torch.from_numpy(x))
    t_norm = separate.normalize_output(torch.from_numpy(target))
    opt_separate = torch.optim.Adam(separate.parameters(), lr=1e-3)
    opt_stacked = torch.optim.Adam(stacked.parameters(), lr=1e-3, fused=True)
    for _ in range(3):
        opt_separate.zero_grad()
        y = separate(x_norm)
        sum(torch.nn.functional.mse_loss(y[:, k], t_norm[:, k]) for k in range(5)).backward()
        opt_separate.step()
        opt_stacked.zero_grad()
        ((stacked(x_norm) - t_norm.T.unsqueeze(2)) ** 2).mean(dim=(1, 2)).sum().backward()
        opt_stacked.step()
    stacked.copy_to(stacked_source)
    for name, value in separate.state_dict().items():
        assert torch.allclose(stacked_source.state_dict()[name], value, rtol=0, atol=2e-6), name


def test_trainer_is_deterministic_and_its_manifest_describes_the_run(tmp_path: Path) -> None:
    dataset = tmp_path / "data.safetensors"
    generate(2000, seed=4).save(dataset)
    # rows of one long path held out at random: the loss the old trainer reported
    config = TrainConfig(epochs=4, batch_size=64, seed=5, hidden=(16, 16), threads=1, split="row")
    sink = io.StringIO()
    first = train(dataset, tmp_path / "a.safetensors", config=config, log=sink)
    second = train(dataset, tmp_path / "b.safetensors", config=config, log=sink)
    assert first["weights"]["sha256"] == second["weights"]["sha256"]
    assert first["weights"]["sha256"] == sha256_file(tmp_path / "a.safetensors")
    manifest = json.loads((tmp_path / "a.json").read_text())
    assert manifest["dataset"]["sha256"] == sha256_file(dataset)
    assert manifest["dataset"]["metadata"]["generator"] == "idlearn.training.synthetic"
    assert manifest["torch_version"] == torch.__version__
    assert manifest["n_train"] + manifest["n_val"] == 2000
    assert len(manifest["train_loss"]) == len(manifest["val_loss"]) == 4
    assert manifest["train_loss"][-1] < manifest["train_loss"][0]
    assert manifest["val_loss"][-1] < manifest["val_loss"][0]
    bank, provenance = load_bank(tmp_path / "a.safetensors")
    assert provenance["dataset_sha256"] == manifest["dataset"]["sha256"]
    # the normalisation is that of the training split: standardised training targets
    std = bank.get_buffer("output_std").numpy()
    assert np.all(std > 0)
    other = train(
        dataset,
        tmp_path / "c.safetensors",
        config=TrainConfig(
            epochs=4, batch_size=64, seed=6, hidden=(16, 16), threads=1, split="row"
        ),
        log=sink,
    )
    assert other["weights"]["sha256"] != first["weights"]["sha256"]


def test_trajectory_split_holds_out_whole_trajectories_and_keeps_the_best_epoch(
    tmp_path: Path,
) -> None:
    dataset, unseen = tmp_path / "data.safetensors", tmp_path / "test.safetensors"
    generate(3000, seed=4, trajectories=30).save(dataset)
    generate(600, seed=9, trajectories=6).save(unseen)
    sink = io.StringIO()
    config = TrainConfig(
        epochs=6, batch_size=64, seed=5, hidden=(16, 16), threads=1, lr=3e-2, patience=2
    )
    manifest = train(dataset, tmp_path / "w.safetensors", config=config, log=sink, test_path=unseen)
    split = manifest["split"]
    assert split["kind"] == "trajectory" and split["rows_per_trajectory"] == 100
    held = split["validation_trajectories"]
    assert len(held) == 3 and manifest["n_val"] == 300 and manifest["n_train"] == 2700
    # the kept weights are the best validation epoch's: re-evaluate them on the held-out
    # trajectories (rebuilt from the recorded indices) and on the test set
    data = generate(3000, seed=4, trajectories=30)
    rows = np.concatenate([np.arange(t * 100, (t + 1) * 100) for t in held])
    bank, _ = load_bank(tmp_path / "w.safetensors")
    layout = bank.layout

    def loss(d: Dataset, index: np.ndarray) -> float:
        x = torch.from_numpy(layout.features(d)[index])
        y = bank.normalize_output(torch.from_numpy(layout.targets(d)[index]))
        with torch.no_grad():
            return float(((bank(bank.normalize_input(x)) - y) ** 2).mean(dim=0).mean())

    best = manifest["best_epoch"]
    assert manifest["val_loss"][best - 1] == min(v for v in manifest["val_loss"])
    assert loss(data, rows) == pytest.approx(manifest["val_loss"][best - 1], rel=1e-5)
    per_trajectory = split["validation_loss_per_trajectory"]
    assert [t for t, _ in per_trajectory] == held
    for t, value in per_trajectory:
        assert loss(data, np.arange(t * 100, (t + 1) * 100)) == pytest.approx(value, rel=1e-5)
    test = generate(600, seed=9, trajectories=6)
    assert loss(test, np.arange(600)) == pytest.approx(manifest["test_loss"][best - 1], rel=1e-5)
    assert manifest["test"]["n_samples"] == 600
    # patience: stopped once 2 epochs passed without a lower validation loss, or ran them all
    ran = manifest["epochs_run"]
    assert ran == len(manifest["val_loss"]) and (ran == 6 or ran - best == 2)
    with pytest.raises(ValueError, match="trajectories"):
        train(
            _without_trajectories(tmp_path),
            tmp_path / "x.safetensors",
            config=TrainConfig(epochs=1, hidden=(4,), threads=1),
            log=sink,
        )


def _without_trajectories(tmp_path: Path) -> Path:
    """A dataset whose metadata does not say how many trajectories it holds."""
    data = generate(200, seed=1)
    del data.metadata["trajectories"]
    path = tmp_path / "bare.safetensors"
    data.save(path)
    return path


def test_a_seven_joint_arm_trains_its_robot_files_nets_end_to_end(
    parity_bin: Path, tmp_path: Path
) -> None:
    """`idlearn --robot panda collect` -> the trainer builds the Panda file's nets (q, qd of 7
    joints, qdd of the 6 with a net: 20 inputs, 6 nets) -> Rust predicts what torch predicts and
    the learned controller runs on the Panda from those weights."""
    binary = ROOT / "target" / "release" / "idlearn"
    dataset = tmp_path / "panda.safetensors"
    done = subprocess.run(
        [str(binary), "--robot", "panda", "collect", "--trajectories", "4", "--out", str(dataset)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    weights = tmp_path / "bank.safetensors"
    config = TrainConfig(
        epochs=2, batch_size=64, seed=3, hidden=(16, 16), threads=1, val_fraction=0.25
    )
    manifest = train(dataset, weights, config=config, log=io.StringIO())
    bank, _ = load_bank(weights)
    joints = range(7)
    assert bank.layout.inputs == tuple(
        [f"q{j}" for j in joints] + [f"qd{j}" for j in joints] + [f"qdd{j}" for j in range(6)]
    )
    assert bank.layout.output_joints == (0, 1, 2, 3, 4, 5)
    assert manifest["layout"]["output_joints"] == [0, 1, 2, 3, 4, 5]
    assert_rust_forward_is_torchs(
        parity_bin, weights, bank, random_inputs(bank, 200, seed=5), tmp_path
    )
    import idlearn

    # the learned controller on the Panda from these nets: six joints predicted, the seventh's
    # torque is the offset alone, zero before any step (a two-epoch model tracks nothing)
    controller = idlearn.Controller("frozen", 1, robot="panda", weights=weights)
    q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    tau = controller.torque(q, np.zeros(7), q, np.zeros(7), np.zeros(7))
    assert tau.shape == (7,) and tau[6] == 0 and np.all(tau[:6] != 0)
    # the UR5 has six joints, so a bank that reads a seventh is refused there
    with pytest.raises(idlearn.WeightsError):
        idlearn.run_case(1, "frozen", weights=weights)
