#!/usr/bin/env bash
# A newcomer's check: clone the committed repository into a temporary folder and run the two
# README commands exactly as README.md writes them (the first ```-block after each heading).
#   scripts/fresh-clone-check.sh            both commands
#   scripts/fresh-clone-check.sh test       only the test command
#   scripts/fresh-clone-check.sh bench      only the main job
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
which="${1:-all}"
work="$(mktemp -d -t idlearn-fresh-XXXXXX)"
trap 'echo "fresh clone left at $work"' EXIT
git clone -q "$root" "$work/idlearn"
cd "$work/idlearn"
# The command is the first line of the fenced block that follows the given README heading.
readme_command() {
  awk -v head="$1" '
    index($0, head) == 1 { found = 1; next }
    found && /^```/ { if (inblock) exit; inblock = 1; next }
    found && inblock { print; exit }
  ' README.md
}
run() {
  local cmd
  cmd="$(readme_command "$1")"
  [ -n "$cmd" ] || { echo "README.md has no command under '$1'" >&2; exit 1; }
  echo "== $1: $cmd"
  bash -c "$cmd"
}
case "$which" in
  all) run "## Run the benchmark"; run "## Run every test" ;;
  bench) run "## Run the benchmark" ;;
  test) run "## Run every test" ;;
  *) echo "usage: $0 [all|test|bench]" >&2; exit 2 ;;
esac
