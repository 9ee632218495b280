#!/usr/bin/env bash
# Speed against LAMMPS serial on the specimens users run: the Type-I specimen at the
# default and the fine resolution (seed 1), built once per build of the source by
# `backfill-creep specimen` and cached under target/bench-specimens/<source hash>/ (a
# preset change, such as the fine preset's spatial ball order, is then benched on the
# specimen it gives), exported with `export lammps --specimen` (rock
# clumps as fix rigid, bonds as bpm/rotational, both platens closing at the UCS rate),
# and the same STEPS loading steps timed natively (examples/specimen_speed.rs: same
# platens, no local damping, since LAMMPS has none) and in LAMMPS (one rank,
# OMP_NUM_THREADS=1). Runs alternate, RUNS of each; prints the median time per
# particle-step of each code and their ratio, per resolution.
#
#   benches/specimen_speed.sh [STEPS] [RUNS] [RESOLUTIONS]   (defaults 400, 3, "default fine")
#
# Needs the LAMMPS venv of oracles/regenerate.sh (it is created here if missing). The
# first call builds the fine specimen (about 2 min of genesis).
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS=${1:-400}
RUNS=${2:-3}
RESOLUTIONS=${3:-default fine}
VENV=oracles/.peers/venv
if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/pip" show lammps 2>/dev/null | grep -q '^Version: 2025.7.22.4.0'; then
    python3 -m venv "$VENV" && "$VENV/bin/pip" install -q lammps==2025.7.22.4.0 mpich
fi
PYVER=$("$VENV/bin/python" -c 'import sys; print(f"python{sys.version_info[0]}.{sys.version_info[1]}")')
LMP="$(pwd)/$VENV/lib/$PYVER/site-packages/lammps/lmp"
LIB="$(pwd)/$VENV/lib"
cargo build --release -q --bin backfill-creep --example specimen_speed
CLI=./target/release/backfill-creep
BIN=./target/release/examples/specimen_speed
CACHE=target/bench-specimens/$("$CLI" --version | sed -n 's/.*(source \([0-9a-f]*\)).*/\1/p')
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
echo "machine: $(nproc) cores, $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
summary=()
for res in $RESOLUTIONS; do
    spec="$CACHE/type-I-$res/specimen.json"
    if [[ ! -f "$spec" ]]; then
        echo "building the Type-I $res specimen (cached in $CACHE/type-I-$res)"
        "$CLI" specimen --type I --resolution "$res" --seed 1 --out "$CACHE/type-I-$res" >/dev/null
    fi
    lmpdir="$DIR/$res"
    "$CLI" export lammps --specimen "$spec" --steps "$STEPS" --output-every "$STEPS" --out "$lmpdir"
    native=(); lammps=()
    for r in $(seq "$RUNS"); do
        out=$("$BIN" "$spec" "$STEPS"); echo "$res $out"
        native+=("$(sed -n 's/.*: \([0-9.]*\) ns per particle-step.*/\1/p' <<<"$out")")
        (cd "$lmpdir" && LD_LIBRARY_PATH="$LIB" OMP_NUM_THREADS=1 "$LMP" -in in.lammps -log log.lammps -screen none)
        read -r loop atoms < <(sed -n 's/^Loop time of \([0-9.e+-]*\) on 1 procs for [0-9]* steps with \([0-9]*\) atoms/\1 \2/p' "$lmpdir/log.lammps")
        ns=$(python3 -c "print(f'{$loop*1e9/($STEPS*$atoms):.1f}')")
        echo "$res lammps: $atoms atoms, $STEPS steps in $loop s: $ns ns per particle-step"
        sed -n '/^Section/,/^Modify/p' "$lmpdir/log.lammps" | sed 's/^/    /'
        lammps+=("$ns")
    done
    summary+=("$(python3 - "$res" "${native[*]}" "${lammps[*]}" <<'PY'
import sys, statistics as st
res = sys.argv[1]
n = [float(x) for x in sys.argv[2].split()]; l = [float(x) for x in sys.argv[3].split()]
mn, ml = st.median(n), st.median(l)
print(f"{res}: median native {mn:.1f} ns, LAMMPS serial {ml:.1f} ns per particle-step; "
      f"LAMMPS/native = {ml/mn:.2f}")
PY
)")
done
printf '%s\n' "${summary[@]}"
