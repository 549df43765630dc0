#!/usr/bin/env bash
# The main job, the five-controller benchmark and the realistic UR5's benchmark against their
# floors, all measured here in one run: the criterion benches of the parts (each case's plant,
# the nets' weight passes and their online steps, one sample and the realistic profile's
# minibatch, the controllers' steps and the closed loop with one and two runs at once), the
# jobs timed, and the parts again; then `python/tools/bench_floor.py` prints every part per
# control step, each job's wall / floor against the floor of either round (a VM's speed
# drifts within minutes; the two rounds show by how much) and each job's wall against the main
# job's. Needs an otherwise idle machine; takes about a quarter of an hour on two cores.
#
#   bash scripts/bench-floor.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
quick=(--warm-up-time 1 --measurement-time 4)
step() { printf '\n== %s\n' "$*" >&2; }

step "build"
cargo build --release --locked -p idlearn-cli
# the parts, each criterion bench saved under a baseline of its round's name
parts() {
  local save=(--save-baseline "$1")
  step "benches of the parts ($1 the jobs)"
  cargo bench --locked -p idlearn-nn --bench bank -- "${quick[@]}" "${save[@]}" \
    'bank_(predict|weights_(read|update)_pass|sgd_step_then_predict_window1_polyak_unbound|sgd_steps3_then_predict_batch2_polyak_unbound)$'
  cargo bench --locked -p idlearn-sim --bench step -- "${quick[@]}" "${save[@]}" \
    'plant_step/ur5_4_substeps'
  cargo bench --locked -p idlearn-controllers --bench control_step -- "${quick[@]}" \
    "${save[@]}" '^(backstepping_step|learned_step)$'
  cargo bench --locked -p idlearn-harness --bench closed_loop -- "${quick[@]}" "${save[@]}" \
    'plant_alone|closed_loop_concurrent'
}
parts before

out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
jobs=()
# NAME:ARGUMENTS of `idlearn bench`, the main job first
for job in 'default:--controllers backstepping,learned' \
  'five:--controllers backstepping,learned,pid,adaptive,observer' \
  'realistic:--controllers backstepping,learned --realism ur5'; do
  name="${job%%:*}"
  read -r -a args <<<"${job#*:}"
  step "the $name job, timed (${args[*]})"
  start=$EPOCHREALTIME
  target/release/idlearn bench "${args[@]}" --out "$out/$name" >/dev/null
  end=$EPOCHREALTIME
  jobs+=(--job "$name=$out/$name:$(python3 -c "print($end - $start)")")
done

parts after
step "report"
python3 python/tools/bench_floor.py --criterion target/criterion --rounds before,after "${jobs[@]}"
