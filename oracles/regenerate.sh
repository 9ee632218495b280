#!/usr/bin/env bash
# Rerun every peer cross-check input and rewrite (default) or verify (--check) the
# committed references under oracles/lammps/ and oracles/liggghts/.
#
#   oracles/regenerate.sh            rerun and rewrite the reference CSVs
#   oracles/regenerate.sh --check    rerun into a scratch folder and compare with the
#                                    committed CSVs (relative tolerance CHECK_RTOL,
#                                    default 1e-9 of each column's largest magnitude)
#
# Installs its own peers: LAMMPS 22 Jul 2025 from PyPI (pinned lammps==2025.7.22.4.0,
# with the mpich wheel) in a venv at oracles/.peers/venv, and Debian's liggghts 3.8 with
# apt when /usr/bin/liggghts is missing (skipped with a message if apt is not allowed).
# The compression case (L6) is exported from examples/xcheck_compression.toml by the
# native exporter (cargo run --release -- export lammps) before LAMMPS runs it; so is
# the specimen modulus case (L7: the test-resolution Type-I specimen, built by genesis).
# `cargo test` never needs any of this: it reads the committed CSVs.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
MODE=write
[[ "${1:-}" == "--check" ]] && MODE=check
RTOL=${CHECK_RTOL:-1e-9}
VENV=$ROOT/oracles/.peers/venv
FAIL=0

# --- peers ---------------------------------------------------------------------------
if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/pip" show lammps 2>/dev/null | grep -q '^Version: 2025.7.22.4.0'; then
    echo "== installing LAMMPS 2025.7.22.4.0 (PyPI) into $VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q lammps==2025.7.22.4.0 mpich
fi
PYVER=$("$VENV/bin/python" -c 'import sys; print(f"python{sys.version_info[0]}.{sys.version_info[1]}")')
LMP=("env" "LD_LIBRARY_PATH=$VENV/lib" "OMP_NUM_THREADS=1" "$VENV/lib/$PYVER/site-packages/lammps/lmp")
HAVE_LIGGGHTS=1
if ! command -v liggghts >/dev/null 2>&1; then
    echo "== installing Debian's liggghts with apt"
    if ! { apt-get install -y liggghts >/dev/null 2>&1 || { apt-get update >/dev/null 2>&1 && apt-get install -y liggghts >/dev/null 2>&1; }; }; then
        echo "!! apt could not install liggghts (no permission or no network): LIGGGHTS cases skipped" >&2
        HAVE_LIGGGHTS=0
    fi
fi

SCRATCH=$(mktemp -d)
trap 'rm -rf "$SCRATCH"' EXIT

# compare NEW against the committed REF column by column
compare() {
    python3 - "$1" "$2" "$RTOL" <<'PY'
import sys
new, ref, rtol = sys.argv[1], sys.argv[2], float(sys.argv[3])
def read(p):
    lines = [l for l in open(p).read().splitlines() if l.strip()]
    return lines[0].split(","), [[float(x) for x in l.split(",")] for l in lines[1:]]
hn, rn = read(new); hr, rr = read(ref)
if hn != hr or len(rn) != len(rr):
    print(f"   FAIL {ref}: header or row count differs"); sys.exit(1)
worst = 0.0
for c, name in enumerate(hr):
    scale = max(abs(r[c]) for r in rr) or 1.0
    err = max(abs(a[c] - b[c]) for a, b in zip(rn, rr)) / scale
    worst = max(worst, err)
ok = worst <= rtol
print(f"   {'ok  ' if ok else 'FAIL'} {ref}: largest column difference {worst:.3e} (tolerance {rtol:g})")
sys.exit(0 if ok else 1)
PY
}

finish() { # finish NEWCSV REFCSV
    if [[ $MODE == write ]]; then
        cp "$1" "$2"; echo "   wrote $2"
    else
        compare "$1" "$2" || FAIL=1
    fi
}

# --- LAMMPS ---------------------------------------------------------------------------
echo "== LAMMPS: $("${LMP[@]}" -h 2>/dev/null | sed -n 's/^Large-scale.*//; 2p' | head -1)"
for case in head_on sliding oblique_pair wall_impact bonded_pair; do
    echo "-- lammps/$case"
    d=$SCRATCH/lammps/$case; mkdir -p "$d"; cp "oracles/lammps/$case.in" "$d/"
    (cd "$d" && "${LMP[@]}" -in "$case.in" -log none -screen none)
    if [[ -f "$d/$case.dump" ]]; then
        python3 oracles/dump2csv.py "$d/$case.dump" "$d/$case.csv"
    fi
    finish "$d/$case.csv" "oracles/lammps/$case.csv"
done

echo "-- lammps/compression (exported by backfill-creep)"
cargo build --release -q
d=$SCRATCH/lammps/compression
./target/release/backfill-creep export lammps --scenario examples/xcheck_compression.toml \
    --out "$d" --steps 20000 --output-every 200 2>/dev/null
if [[ $MODE == write ]]; then
    mkdir -p oracles/lammps/compression
    cp "$d/in.lammps" "$d/data.lammps" oracles/lammps/compression/
elif ! diff -q "$d/in.lammps" oracles/lammps/compression/in.lammps >/dev/null ||
     ! diff -q "$d/data.lammps" oracles/lammps/compression/data.lammps >/dev/null; then
    echo "   FAIL the exporter no longer writes the committed oracles/lammps/compression inputs"; FAIL=1
fi
(cd "$d" && "${LMP[@]}" -in in.lammps -log none -screen none)
finish "$d/walls.csv" oracles/lammps/compression.csv

for kind in flat tilted; do
    echo "-- lammps/clump_drop_$kind (exported by backfill-creep)"
    d=$SCRATCH/lammps/clump_drop_$kind
    steps=$(sed -n 's/^steps = //p' "examples/xcheck_clump_drop_$kind.toml")
    ./target/release/backfill-creep export lammps --scenario "examples/xcheck_clump_drop_$kind.toml" \
        --out "$d" --steps "$steps" --output-every 100 --dump-every 100 2>/dev/null
    (cd "$d" && "${LMP[@]}" -in in.lammps -log none -screen none)
    python3 oracles/dump2csv.py "$d/balls.dump" "$d/clump_drop_$kind.csv"
    finish "$d/clump_drop_$kind.csv" "oracles/lammps/clump_drop_$kind.csv"
done

echo "-- lammps/specimen_modulus (test-resolution Type-I specimen exported by backfill-creep)"
d=$SCRATCH/lammps/specimen_modulus
./target/release/backfill-creep export lammps --type I --resolution test --seed 1 \
    --max-strain 1e-4 --output-every 20 --max-radius-classes 14 --out "$d" 2>/dev/null
(cd "$d" && "${LMP[@]}" -in in.lammps -log none -screen none)
finish "$d/walls.csv" oracles/lammps/specimen_modulus.csv

# --- LIGGGHTS -------------------------------------------------------------------------
if [[ $HAVE_LIGGGHTS == 1 ]]; then
    for case in head_on oblique_pair wall_impact; do
        echo "-- liggghts/$case"
        d=$SCRATCH/liggghts/$case; mkdir -p "$d"; cp "oracles/liggghts/$case.in" "$d/"
        # LIGGGHTS 3.8 is happier with its screen redirected than with -screen none
        (cd "$d" && liggghts -in "$case.in" -log none > screen.txt 2>&1)
        python3 oracles/dump2csv.py "$d/$case.dump" "$d/$case.csv"
        finish "$d/$case.csv" "oracles/liggghts/$case.csv"
    done
fi

if [[ $MODE == check ]]; then
    if [[ $FAIL == 0 ]]; then echo "== all references reproduced"; else echo "== some references differ" >&2; exit 1; fi
fi
