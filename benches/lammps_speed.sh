#!/usr/bin/env bash
# Speed against LAMMPS serial: the same bonded packing of about N balls
# (examples/lammps_speed.rs: packing::dense_packing(N, 1 mm, 42), N = 20 000 by default,
# radii x 0.95, pairs within 0.05 mm bonded, no damping) compressed by a top wall at
# 0.05 m/s for STEPS steps, natively and in LAMMPS (exported by io::peers::lammps, one
# rank, OMP_NUM_THREADS=1). Runs alternate, RUNS of each; prints the median time per
# particle-step of each code and their ratio.
#
#   benches/lammps_speed.sh [STEPS] [RUNS] [N]    (defaults 400, 3, 20000)
#
# N sets the size (e.g. 1000 and 100000: how each code's cost per particle-step grows
# with the size, VALIDATION "Scaling").
#
# Needs the LAMMPS venv of oracles/regenerate.sh (it is created here if missing).
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS=${1:-400}
RUNS=${2:-3}
N=${3:-20000}
VENV=oracles/.peers/venv
if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/pip" show lammps 2>/dev/null | grep -q '^Version: 2025.7.22.4.0'; then
    python3 -m venv "$VENV" && "$VENV/bin/pip" install -q lammps==2025.7.22.4.0 mpich
fi
PYVER=$("$VENV/bin/python" -c 'import sys; print(f"python{sys.version_info[0]}.{sys.version_info[1]}")')
LMP="$(pwd)/$VENV/lib/$PYVER/site-packages/lammps/lmp"
LIB="$(pwd)/$VENV/lib"
cargo build --release -q --example lammps_speed
BIN=./target/release/examples/lammps_speed
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
$BIN export "$DIR" "$STEPS" "$N"
native=(); lammps=()
for r in $(seq "$RUNS"); do
    out=$($BIN run "$STEPS" "$N"); echo "$out"
    native+=("$(sed -n 's/.*: \([0-9.]*\) ns per particle-step.*/\1/p' <<<"$out")")
    (cd "$DIR" && LD_LIBRARY_PATH="$LIB" OMP_NUM_THREADS=1 "$LMP" -in in.lammps -log log.lammps -screen none)
    read -r loop atoms < <(sed -n 's/^Loop time of \([0-9.e+-]*\) on 1 procs for [0-9]* steps with \([0-9]*\) atoms/\1 \2/p' "$DIR/log.lammps")
    ns=$(python3 -c "print(f'{$loop*1e9/($STEPS*$atoms):.1f}')")
    echo "lammps: $atoms atoms, $STEPS steps in $loop s: $ns ns per particle-step"
    sed -n '/^Section/,/^Modify/p' "$DIR/log.lammps" | sed 's/^/    /'
    lammps+=("$ns")
done
python3 - "${native[*]}" "${lammps[*]}" <<'PY'
import sys, statistics as st
n = [float(x) for x in sys.argv[1].split()]; l = [float(x) for x in sys.argv[2].split()]
mn, ml = st.median(n), st.median(l)
print(f"median native {mn:.1f} ns, LAMMPS serial {ml:.1f} ns per particle-step; "
      f"LAMMPS/native = {ml/mn:.2f} (native is {ml/mn:.2f}x as fast)")
PY
