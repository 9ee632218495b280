#!/usr/bin/env bash
# Wall time of each test binary of `cargo test`, one at a time, as a Markdown table
# (VALIDATION.md, "Test wall times"). Builds first, so the times are the runs alone.
#   benches/test_times.sh [OUT.md]     (each binary's output in $LOG_DIR, default /tmp)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-/dev/stdout}"
cargo test --no-run --quiet 2>/dev/null
rows=()
total=0
run() { # label, cargo test arguments...
    local label=$1; shift
    local t0 t1
    t0=$(date +%s.%N)
    local st=ok
    cargo test --quiet "$@" >"${LOG_DIR:-/tmp}/test-$(echo "${label%% *}" | tr / -).log" 2>&1 || { echo "FAILED: $label" >&2; st=FAILED; failed=1; }
    t1=$(date +%s.%N)
    local s
    s=$(awk -v a="$t0" -v b="$t1" "BEGIN{print b-a}")
    total=$(awk -v a="$total" -v b="$s" "BEGIN{print a+b}")
    rows+=("$(printf "| %s | %.0f | %s |" "$label" "$s" "$st")")
}
run "lib (unit tests)" --lib
run "examples/validation (unit tests)" --example validation
run "doc tests" --doc
run "bin (unit tests)" --bins
for f in tests/*.rs; do
    name=$(basename "$f" .rs)
    run "$name" --test "$name"
done
{
    echo "| test binary | wall time (s) | result |"
    echo "|---|---|---|"
    printf '%s\n' "${rows[@]}" | sort -t'|' -k3 -n -r
    printf '| **total** | %.0f | |\n' "$total"
    echo
    echo "$(date -u +%Y-%m-%d), build $(git rev-parse --short HEAD), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at the end"
} > "$out"
exit "${failed:-0}"
