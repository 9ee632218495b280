#!/bin/bash
# The worked example of a user's own backfill (issue 31, point 3), end to end:
#   examples/own-backfill/run.sh [OUT] [JOBS]      (default out/own-backfill, all cores)
# 1. calibrate-static for the matrix (UCS, E, Poisson's ratio) and the rock (UCS, E);
# 2. calibrate-psc from the three composite creep tests (beta2 and beta1), and the
#    0.8 test's creep curve compared by shape with the verification's runs;
# 3. a Type-I/Type-II study at the pillar stress with the calibrated scenario.
# Every number the commands calibrate to is in lab.toml and creep_tests.csv.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/out/own-backfill}
jobs=${2:-$(nproc)}
bin=${BIN:-$root/target/release/backfill-creep}
[[ -x $bin ]] || (cd "$root" && cargo build --release --quiet)
mkdir -p "$out"
cp "$here/scenario.toml" "$here/study.toml" "$out/"
t0=$(date +%s)
stamp() { echo "[$(( $(date +%s) - t0 )) s] $*"; }

stamp "1a. the matrix: UCS 3.5 MPa, E 1.2 GPa, Poisson 0.2"
"$bin" calibrate-static --material cement --ucs 3.5MPa --modulus 1.2GPa --poisson 0.2 \
    --resolution test --seeds 2 --jobs "$jobs" --out "$out/cement"
stamp "1b. the rock: UCS 60 MPa, E 25 GPa"
"$bin" calibrate-static --material phyllite --ucs 60MPa --modulus 25GPa \
    --resolution test --seeds 2 --jobs "$jobs" --out "$out/phyllite"
stamp "2. the PSC time scale from the creep tests (Type-I composite with both materials)"
"$bin" calibrate-psc --scenario "$out/scenario.toml" --lab "$here/creep_tests.csv" \
    --lab-curve "$here/creep_curve_0.8.csv" --seeds 2 --jobs "$jobs" --out "$out/calibrate-psc"
stamp "3. Type-I and Type-II at the pillar stress, 2.4 MPa"
"$bin" study "$out/study.toml" --out "$out/study" --jobs "$jobs"
"$bin" study report "$out/study" --report "$out/study/REPORT.md" || true
stamp "done: $out/{cement,phyllite}/material.toml, $out/calibrate-psc/{calibration.json,lab.svg,lab_curve.svg,calibrated_scenario.toml}, $out/study/study.csv"
