"""Offline training of the learned inverse-dynamics bank (paper Table I) with PyTorch.

Run ``python -m idlearn.training DATASET --out weights.safetensors``; ``python -m
idlearn.training.synthetic`` writes a dataset to try it on. PyTorch is needed only here and in
the parity tests, never by the Rust crates or the rest of the package.

Dataset file (written by the data-collection command, and by :mod:`.synthetic`)
    safetensors with float64 tensors ``q``, ``qd``, ``qdd``, ``tau``, each ``[N, 6]``: joint
    positions (rad), velocities (rad/s), *actual* accelerations (rad/s², the paper's
    ``q̈_a``, eq. 8) and the applied torques (N·m) of ``N`` samples, in the URDF joint order.
    Its string metadata map (``seed``, ``dt``, ``generator``, ...) is copied into the manifest.

Weights file (read by ``nn::Bank::load`` in Rust)
    safetensors: ``net{k}.layers.{2l}.weight`` float32 ``[out, in]`` and
    ``net{k}.layers.{2l}.bias`` float32 ``[out]`` for net ``k`` and linear layer ``l`` (the
    indices of ``nn.Sequential(Linear, Tanh, ..., Linear)``), float64 ``input_mean``,
    ``input_std`` ``[n_inputs]`` and ``output_mean``, ``output_std`` ``[n_nets]``; metadata
    ``format=idlearn-bank``, ``version=1``, ``inputs=q0,...,qdd4``, ``outputs=tau0,...,tau4``,
    ``activation=tanh``, ``dtype=F32`` and provenance keys. :class:`Bank` is the matching
    ``nn.Module`` (its ``state_dict`` has exactly these keys).
"""

from __future__ import annotations

from .dataset import Dataset, load_dataset, sha256_file
from .model import Bank, BankLayout, StackedBank, load_bank, save_bank
from .train import TrainConfig, train

__all__ = [
    "Bank",
    "BankLayout",
    "Dataset",
    "StackedBank",
    "TrainConfig",
    "load_bank",
    "load_dataset",
    "save_bank",
    "sha256_file",
    "train",
]
