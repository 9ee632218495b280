#!/bin/bash
# Copy a finished run of run.sh into the committed record validation/own-backfill/ and
# stamp its entry in validation/records.json with the physics fingerprint of the code:
#   examples/own-backfill/record.sh OUT        (OUT: the folder run.sh wrote)
# tests/calibrate05_worked_example.rs checks the record and records the numbers that
# VALIDATION.md and the README quote; `validation -- render` then rewrites them.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=$1
rec=$root/validation/own-backfill
rm -rf "$rec"
mkdir -p "$rec"/{cement,phyllite,calibrate-psc,study}
for m in cement phyllite; do
    cp "$out/$m"/{calibration.json,trials.csv,material.toml} "$rec/$m/"
done
cp "$out/calibrate-psc"/{calibration.json,trials.csv,calibrated_scenario.toml} "$rec/calibrate-psc/"
cp "$out/study"/{study.csv,study.toml} "$rec/study/"
# `status` fails while this record's new files are unlisted: its first line is all we need.
st=$(cd "$root" && cargo run --release --quiet --example validation -- status 2>/dev/null || true)
fp=$(echo "$st" | sed -n 1p | awk '{print $NF}')
python3 - "$root" "$fp" <<'PY'
import datetime, json, os, sys
root, fp = sys.argv[1], sys.argv[2]
path = os.path.join(root, "validation", "records.json")
m = json.load(open(path))
files = []
for d, _, fs in os.walk(os.path.join(root, "validation", "own-backfill")):
    files += [os.path.relpath(os.path.join(d, f), root).replace(os.sep, "/") for f in fs]
entry = {
    "id": "own-backfill",
    "files": sorted(files),
    "command": "examples/own-backfill/run.sh DIR 2, then examples/own-backfill/record.sh DIR",
    "fingerprint": fp,
    "date": datetime.date.today().isoformat(),
    "made": "regenerated",
}
m["records"] = [r for r in m["records"] if r["id"] != "own-backfill"] + [entry]
with open(path, "w") as fh:
    json.dump(m, fh, indent=2, ensure_ascii=False)
    fh.write("\n")
print(f"own-backfill: {len(files)} files, fingerprint {fp}")
PY
