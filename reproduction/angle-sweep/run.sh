#!/bin/bash
# The angle sweep's record (issue 29), over sittings:
#   reproduction/angle-sweep/run.sh STUDY_DIR [JOBS]
# Seed-blocked: every angle of seed s before seed s+1 (the cases and their scenario
# hashes do not depend on the seed list), so an interrupted sweep holds balanced seeds.
# A case already in the record (validation/angle-sweep/) is copied into STUDY_DIR first
# and counts as done. After each block the finished cases are copied into the record
# slimmed (slim.py), the record is re-aggregated (`study collect`) with the full
# study's study.toml, and its entry in validation/records.json is rewritten with the
# physics fingerprint (record.py; refused if the physics changed mid-sweep).
# Commit validation/ after each block: a sitting's processes end with it.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rec=$root/validation/angle-sweep
dir=$1
jobs=${2:-1}
bin=${BIN:-$root/target/release/backfill-creep}
mkdir -p "$dir/cases"
st=$(cd "$root" && cargo run --release --quiet --example validation -- status 2>/dev/null || true)
fp=$(echo "$st" | sed -n 1p | awk '{print $NF}')
fit=$(echo "$st" | sed -n 2p | awk '{print $NF}')
for c in "$rec"/cases/*/; do
    [[ -d $c ]] || continue
    n=$(basename "$c")
    [[ -e $dir/cases/$n/done.json ]] || { mkdir -p "$dir/cases/$n"; cp "$c"/* "$dir/cases/$n/"; }
done
for s in 1 2 3 4 5 6 7 8 9 10; do
    sed "s/^seeds = .*/seeds = [$s]/" "$root/examples/study_angle_sweep.toml" > "$dir/sweep_seed.toml"
    "$bin" study "$dir/sweep_seed.toml" --out "$dir" --jobs "$jobs" --status-every 30min || true
    python3 "$here/slim.py" "$dir" "$rec"
    sed "s/^seeds = .*/seeds = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]/" "$dir/study.toml" > "$rec/study.toml"
    "$bin" study collect "$rec" || true
    python3 "$here/record.py" "$fp" "$fit"
done
