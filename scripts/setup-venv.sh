#!/usr/bin/env bash
# Creates (or updates) the repository's virtual environment at .venv and installs a requirement set.
#   scripts/setup-venv.sh            base: maturin, numpy, pytest
#   scripts/setup-venv.sh test       + Pinocchio, safetensors, mcap, gymnasium, matplotlib, mypy
#   scripts/setup-venv.sh torch      + PyTorch (training and torch parity tests)
#   scripts/setup-venv.sh sweep      + Ray and Ray Tune (idlearn.sweep on Ray, its tests)
#   scripts/setup-venv.sh plants     + PyBullet and MuJoCo (idlearn.plants, their tests)
# Each set is installed once; a stamp file holding the requirement file's hash skips reinstalls.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
python="${PYTHON:-python3}"
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
install_set() {
  local name="$1" req="$root/python/requirements/$1.txt"
  local stamp="$venv/.installed-$name"
  local hash
  hash="$(cat "$root"/python/requirements/*.txt | sha256sum | cut -d' ' -f1)"
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$hash" ]; then
    echo "setup-venv: installing python/requirements/$name.txt into .venv"
    "$venv/bin/python" -m pip install --disable-pip-version-check -q -r "$req"
    echo "$hash" > "$stamp"
  fi
}
install_set base
for extra in "$@"; do
  case "$extra" in
    test) install_set test ;;
    torch) install_set test; install_set torch ;;
    sweep) install_set sweep ;;
    plants) install_set plants ;;
    *) echo "setup-venv: unknown requirement set '$extra' (base, test, torch, sweep, plants)" >&2; exit 2 ;;
  esac
done
