"""The bank of per-joint tanh MLPs (paper Table I) in PyTorch, in the layout of the Rust
``nn::Bank`` weights file, and a stacked equivalent for fast training."""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import torch
from safetensors import safe_open
from safetensors.torch import load_file
from torch import nn

from .dataset import Dataset, write_safetensors

FORMAT = "idlearn-bank"
VERSION = "1"
FORMAT_KEYS = ("format", "version", "inputs", "outputs", "activation", "dtype")
_FEATURE = re.compile(r"^(q|qd|qdd)(\d+)$")


@dataclass(frozen=True)
class BankLayout:
    """Which features the nets read (``q0``, ``qd3``, ``qdd4``, 0-based joints), which joint
    each net predicts, and the hidden widths."""

    inputs: tuple[str, ...]
    output_joints: tuple[int, ...]
    hidden: tuple[int, ...]

    @staticmethod
    def table_i(hidden: tuple[int, ...] = (200, 200, 200), n_nets: int = 5) -> BankLayout:
        """Table I: q (6) + qd (6) + qdd of joints 1-5 (5) = 17 inputs, nets for joints 1-5."""
        inputs = (
            [f"q{j}" for j in range(6)]
            + [f"qd{j}" for j in range(6)]
            + [f"qdd{j}" for j in range(5)]
        )
        return BankLayout(tuple(inputs), tuple(range(n_nets)), hidden)

    @staticmethod
    def joint_space(
        n_joints: int, net_joints: tuple[int, ...], hidden: tuple[int, ...] = (200, 200, 200)
    ) -> BankLayout:
        """Table I's rule on any arm: ``q`` and ``qd`` of every joint and ``qdd`` of the joints
        with a net, one net per joint in ``net_joints``; the UR5's joints 1-5 give Table I."""
        inputs = (
            [f"q{j}" for j in range(n_joints)]
            + [f"qd{j}" for j in range(n_joints)]
            + [f"qdd{j}" for j in net_joints]
        )
        return BankLayout(tuple(inputs), tuple(net_joints), hidden)

    @staticmethod
    def of_dataset(data: Dataset, hidden: tuple[int, ...] = (200, 200, 200)) -> BankLayout:
        """The layout the dataset's robot file asks for (its ``net_joints`` metadata, written by
        ``idlearn collect``), or Table I for a dataset without it."""
        names = data.metadata.get("net_joints")
        if names is None:
            return BankLayout.table_i(hidden)
        net_joints = tuple(int(j) for j in names.split(",") if j)
        n_joints = data.q.shape[1]
        if not net_joints or any(not 0 <= j < n_joints for j in net_joints):
            raise ValueError(f"the dataset's net_joints {names!r} do not fit its {n_joints} joints")
        return BankLayout.joint_space(n_joints, net_joints, hidden)

    @property
    def widths(self) -> tuple[int, ...]:
        """``(n_inputs, hidden..., 1)`` of every net."""
        return (len(self.inputs), *self.hidden, 1)

    def features(self, data: Dataset) -> npt.NDArray[np.float64]:
        """The ``[N, n_inputs]`` float64 input matrix of a dataset."""
        columns = []
        for name in self.inputs:
            m = _FEATURE.match(name)
            if m is None:
                raise ValueError(f"unknown input feature {name!r}")
            columns.append(data.signal(m.group(1))[:, int(m.group(2))])
        return np.stack(columns, axis=1)

    def targets(self, data: Dataset) -> npt.NDArray[np.float64]:
        """The ``[N, n_nets]`` float64 torques of the predicted joints."""
        return np.ascontiguousarray(data.tau[:, list(self.output_joints)])

    def metadata(self) -> dict[str, str]:
        """The format keys of the weights file's metadata."""
        return {
            "format": FORMAT,
            "version": VERSION,
            "inputs": ",".join(self.inputs),
            "outputs": ",".join(f"tau{j}" for j in self.output_joints),
            "activation": "tanh",
            "dtype": "F32",
        }


class Mlp(nn.Module):
    """``Linear, Tanh, ..., Linear`` of the given widths (linear layers at even indices)."""

    def __init__(self, widths: tuple[int, ...]) -> None:
        super().__init__()
        modules: list[nn.Module] = []
        for i, (n_in, n_out) in enumerate(itertools.pairwise(widths)):
            modules.append(nn.Linear(n_in, n_out))
            if i + 2 < len(widths):
                modules.append(nn.Tanh())
        self.layers = nn.Sequential(*modules)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out: torch.Tensor = self.layers(x)
        return out

    def linears(self) -> list[nn.Linear]:
        """The linear layers, input first."""
        return [m for m in self.layers if isinstance(m, nn.Linear)]


class Bank(nn.Module):
    """Independent nets ``net0, net1, ...`` reading standardised inputs and predicting
    standardised torques; the normalisation is stored as float64 buffers."""

    def __init__(self, layout: BankLayout) -> None:
        super().__init__()
        self.layout = layout
        for k in range(len(layout.output_joints)):
            self.add_module(f"net{k}", Mlp(layout.widths))
        n_in, n_out = len(layout.inputs), len(layout.output_joints)
        self.register_buffer("input_mean", torch.zeros(n_in, dtype=torch.float64))
        self.register_buffer("input_std", torch.ones(n_in, dtype=torch.float64))
        self.register_buffer("output_mean", torch.zeros(n_out, dtype=torch.float64))
        self.register_buffer("output_std", torch.ones(n_out, dtype=torch.float64))

    def nets(self) -> list[Mlp]:
        """The nets in output order."""
        return [self.get_submodule(f"net{k}") for k in range(len(self.layout.output_joints))]  # type: ignore[misc]

    def forward(self, x_norm: torch.Tensor) -> torch.Tensor:
        """Standardised ``[B, n_inputs]`` float32 to standardised ``[B, n_nets]``."""
        return torch.cat([net(x_norm) for net in self.nets()], dim=1)

    def normalize_input(self, x: torch.Tensor) -> torch.Tensor:
        """``(x - mean) / std`` in float64, then float32 (as the Rust crate does)."""
        mean, std = self.get_buffer("input_mean"), self.get_buffer("input_std")
        return ((x.to(torch.float64) - mean) / std).to(torch.float32)

    def normalize_output(self, tau: torch.Tensor) -> torch.Tensor:
        """``(tau - mean) / std`` in float64, then float32."""
        mean, std = self.get_buffer("output_mean"), self.get_buffer("output_std")
        return ((tau.to(torch.float64) - mean) / std).to(torch.float32)

    def predict(self, x: torch.Tensor) -> torch.Tensor:
        """Physical ``[B, n_inputs]`` inputs to physical ``[B, n_nets]`` float64 torques."""
        y = self.forward(self.normalize_input(x)).to(torch.float64)
        return y * self.get_buffer("output_std") + self.get_buffer("output_mean")

    def set_normalization(
        self,
        input_mean: npt.NDArray[np.float64],
        input_std: npt.NDArray[np.float64],
        output_mean: npt.NDArray[np.float64],
        output_std: npt.NDArray[np.float64],
    ) -> None:
        """Sets the four normalisation buffers."""
        for name, values in (
            ("input_mean", input_mean),
            ("input_std", input_std),
            ("output_mean", output_mean),
            ("output_std", output_std),
        ):
            self.get_buffer(name).copy_(torch.from_numpy(np.asarray(values, dtype=np.float64)))


class StackedBank(nn.Module):
    """The nets of a :class:`Bank` stacked along a leading net axis: layer ``l`` is one
    ``[K, out, in]`` weight applied with ``baddbmm``. Same function and, with a loss summed
    over nets, the same gradients and Adam steps as separate nets (Adam is element-wise), at a
    fraction of the per-module overhead."""

    def __init__(self, bank: Bank) -> None:
        super().__init__()
        layers = list(zip(*(net.linears() for net in bank.nets()), strict=True))
        self.weights = nn.ParameterList(
            [
                nn.Parameter(torch.stack([lin.weight.detach() for lin in group]).clone())
                for group in layers
            ]
        )
        self.biases = nn.ParameterList(
            [
                nn.Parameter(torch.stack([lin.bias.detach() for lin in group]).unsqueeze(1).clone())
                for group in layers
            ]
        )

    def forward(self, x_norm: torch.Tensor) -> torch.Tensor:
        """Standardised ``[B, n_inputs]`` to standardised ``[K, B, 1]``."""
        h = x_norm.unsqueeze(0).expand(len(self.weights[0]), -1, -1)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = torch.baddbmm(b, h, w.transpose(1, 2))
            if i < last:
                h = torch.tanh(h)
        return h

    @torch.no_grad()
    def copy_to(self, bank: Bank) -> None:
        """Writes the stacked parameters back into the separate nets of ``bank``."""
        for k, net in enumerate(bank.nets()):
            for lin, w, b in zip(net.linears(), self.weights, self.biases, strict=True):
                lin.weight.copy_(w[k])
                lin.bias.copy_(b[k, 0])


def save_bank(bank: Bank, path: Path, provenance: dict[str, str] | None = None) -> None:
    """Writes ``bank`` in the format ``nn::Bank::load`` reads."""
    metadata = dict(provenance or {})
    reserved = set(metadata) & set(FORMAT_KEYS)
    if reserved:
        raise ValueError(f"provenance keys {sorted(reserved)} are reserved for the format")
    metadata.update(bank.layout.metadata())
    tensors: dict[str, npt.NDArray[np.generic]] = {
        name: t.detach().cpu().numpy() for name, t in bank.state_dict().items()
    }
    write_safetensors(path, tensors, metadata)


def load_bank(path: Path) -> tuple[Bank, dict[str, str]]:
    """Reads a weights file (strict: every tensor present, no other) and its metadata."""
    with safe_open(str(path), framework="pt") as f:
        metadata = dict(f.metadata() or {})
    for key, expected in (
        ("format", FORMAT),
        ("version", VERSION),
        ("activation", "tanh"),
        ("dtype", "F32"),
    ):
        if metadata.get(key) != expected:
            raise ValueError(f"{path}: metadata {key}={metadata.get(key)!r}, expected {expected!r}")
    tensors = load_file(str(path))
    inputs = tuple(metadata["inputs"].split(","))
    outputs = tuple(int(o.removeprefix("tau")) for o in metadata["outputs"].split(","))
    n_layers = sum(1 for name in tensors if name.startswith("net0.") and name.endswith(".weight"))
    hidden = tuple(
        int(tensors[f"net0.layers.{2 * i}.weight"].shape[0]) for i in range(n_layers - 1)
    )
    bank = Bank(BankLayout(inputs, outputs, hidden))
    bank.load_state_dict(tensors, strict=True)
    return bank, {k: v for k, v in metadata.items() if k not in FORMAT_KEYS}
