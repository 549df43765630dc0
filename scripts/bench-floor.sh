#!/usr/bin/env bash
# The main job and the five-controller benchmark against their floors, all measured here in one
# run: the criterion benches of the parts (each case's plant, the nets' weight passes, the
# controllers' steps and the closed loop with one and two runs at once), both jobs timed, and
# the parts again; then `python/tools/bench_floor.py` prints every part per control step and
# each job's wall / floor, against the floor of either round (a VM's speed drifts within
# minutes; the two rounds show by how much). Needs an otherwise idle machine; takes about ten
# minutes on two cores.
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
    'bank_weights_(read|update)_pass$|bank_sgd_step_then_predict_window1_polyak_unbound$'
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
for job in default:backstepping,learned five:backstepping,learned,pid,adaptive,observer; do
  name="${job%%:*}"
  step "the $name job, timed (--controllers ${job#*:})"
  start=$EPOCHREALTIME
  target/release/idlearn bench --controllers "${job#*:}" --out "$out/$name" >/dev/null
  end=$EPOCHREALTIME
  jobs+=(--job "$name=$out/$name:$(python3 -c "print($end - $start)")")
done

parts after
step "report"
python3 python/tools/bench_floor.py --criterion target/criterion --rounds before,after "${jobs[@]}"
