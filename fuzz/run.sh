#!/usr/bin/env bash
# Run every fuzz target for a fixed time budget each (default 60 s) and print, per target, the
# executions and the crashes found (inputs saved under fuzz/artifacts/TARGET/).
#
#   fuzz/run.sh [SECONDS]
#
# Needs `cargo install cargo-fuzz`. The machine has only stable Rust: RUSTC_BOOTSTRAP=1 lets
# cargo-fuzz pass its nightly-only flags, and the address sanitizer is off (`-s none`): the
# core has no `unsafe`, and without it the targets run several times faster.
set -uo pipefail
cd "$(dirname "$0")"
seconds="${1:-60}"
targets=(robot_file solve correct)
export RUSTC_BOOTSTRAP=1
flags=(--sanitizer none --release --debug-assertions)

cargo fuzz build "${flags[@]}" >/dev/null || { echo "fuzz build failed" >&2; exit 1; }

status=0
summary=()
for target in "${targets[@]}"; do
    mkdir -p "corpus/$target" "artifacts/$target"
    before=$(find "artifacts/$target" -type f | wc -l)
    log="$(mktemp)"
    # New inputs go to corpus/TARGET; seeds/TARGET (kept in the repository) is read as well.
    dirs=("corpus/$target")
    if [ -d "seeds/$target" ]; then dirs+=("seeds/$target"); fi
    cargo fuzz run "${flags[@]}" "$target" "${dirs[@]}" -- \
        -max_total_time="$seconds" -print_final_stats=1 -max_len=4096 >"$log" 2>&1
    rc=$?
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    after=$(find "artifacts/$target" -type f | wc -l)
    crashes=$((after - before))
    if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
        status=1
        grep -E 'panicked|ERROR|SUMMARY|Test unit written' "$log" | head -5 >&2
    fi
    summary+=("$(printf '%-12s executions %12s   crashes %d   (exit %d)' "$target" "${runs:-?}" "$crashes" "$rc")")
    rm -f "$log"
done
printf '%s\n' "${summary[@]}"
exit "$status"
