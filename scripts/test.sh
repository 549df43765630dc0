#!/usr/bin/env bash
# The project's whole test suite: lint gates, Rust tests, the Python package and pytest.
# Installs what it needs by itself (a venv under .venv with the test requirements, PyTorch
# included for the parity tests, Ray for the sweep tests, PyBullet and MuJoCo for the plant
# tests, and the package built by
# `maturin develop`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
step() { printf '\n== %s\n' "$*"; }

step "python environment (.venv)"
bash scripts/setup-venv.sh torch sweep plants
export PATH="$root/.venv/bin:$PATH"

step "ruff format --check, ruff check (python/, examples/)"
ruff format --check python examples
ruff check python examples

step "cargo fmt --check"
cargo fmt --all -- --check

# Every cargo step builds with the release profile, so the build scripts and proc macros that
# clippy and rustdoc need are the ones the tests and the extension link (built once).
step "cargo clippy (all targets, warnings are errors)"
cargo clippy --workspace --all-targets --release --locked -- -D warnings

step "cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --release --locked

# The whole workspace, the extension crate included: its dependencies' features (numpy's
# turn on some of nalgebra's) are then the ones maturin builds with, so maturin reuses this build.
step "cargo test"
cargo test --workspace --release --locked

if [ -f pyproject.toml ]; then
  step "maturin develop (release) into .venv"
  maturin develop --release --locked --quiet
fi

step "pytest"
python -m pytest -q -rs --durations=10 python/tests
