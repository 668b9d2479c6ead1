#!/usr/bin/env bash
# Run a benchmark command only while the machine is unloaded.
#
#   benches/when_unloaded.sh [-t NS] [-n TRIES] -- COMMAND [ARGS...]
#
# Waits until the reference timing (`cargo run --release -p trunk-kinematics-benches --bin
# reference_timing`, the six-link `end_effector` in ns per call) is below NS (default 58; set it a little
# above what the timing reads on this machine without other work), runs COMMAND, and takes the
# timing again. If it is not below NS after the run too, other work competed during the run,
# and COMMAND is run again, up to TRIES times (default 4); exits 1 if no run had the timing
# below NS on both sides.
# Each run's output goes to standard output, the timings to standard error. COMMAND runs in the
# repository's root. For example:
#
#   benches/when_unloaded.sh -- cargo bench -p trunk-kinematics-benches --bench fk -- 'fk/.*/6$'
#   benches/when_unloaded.sh -t 70 -- python benches/bench_python.py
set -euo pipefail
threshold=58
tries=4
while getopts "t:n:" opt; do
  case $opt in
    t) threshold=$OPTARG ;;
    n) tries=$OPTARG ;;
    *) echo "usage: $0 [-t NS] [-n TRIES] -- COMMAND [ARGS...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
if [ $# -eq 0 ]; then
  echo "usage: $0 [-t NS] [-n TRIES] -- COMMAND [ARGS...]" >&2
  exit 2
fi
cd "$(dirname "$0")/.."
cargo build --release -q -p trunk-kinematics-benches --bin reference_timing
timer=$(cargo metadata --format-version 1 --no-deps | python3 -c \
  'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/reference_timing
unloaded() { python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < float(sys.argv[2]) else 1)" "$1" "$threshold"; }
for try in $(seq "$tries"); do
  before=$("$timer")
  while ! unloaded "$before"; do
    sleep 4
    before=$("$timer")
  done
  "$@"
  after=$("$timer")
  echo "when_unloaded.sh: try $try, reference timing $before ns before, $after ns after" >&2
  if unloaded "$after"; then
    exit 0
  fi
done
echo "when_unloaded.sh: no run had the reference timing below $threshold ns on both sides in $tries tries" >&2
exit 1
