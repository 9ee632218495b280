#!/usr/bin/env python3
"""Write the angle sweep's entry of validation/records.json (id `angle-sweep`): every
file under validation/angle-sweep/, the physics fingerprint given, today's date.

    reproduction/angle-sweep/record.py FINGERPRINT FIT_FINGERPRINT

(the physics and the creep-law fit fingerprints, `validation -- status`'s first two
lines: the cases' summary.json and study.csv hold fitted numbers).

Refuses when the entry exists with another fingerprint and cases are committed: the
cases of a sweep must all come from one physics (their done.json holds the scenario's
hash, which a physics change does not move), so a changed physics restarts the sweep
(remove validation/angle-sweep/cases/ and run again).
"""
import datetime, json, os, sys

root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
fp, fit = sys.argv[1], sys.argv[2]
path = os.path.join(root, "validation", "records.json")
m = json.load(open(path))
files = []
base = os.path.join(root, "validation", "angle-sweep")
for d, _, fs in os.walk(base):
    for f in fs:
        files.append(os.path.relpath(os.path.join(d, f), root).replace(os.sep, "/"))
files.sort()
entry = {
    "id": "angle-sweep",
    "files": files,
    "command": "reproduction/angle-sweep/run.sh DIR [JOBS] (seed blocks of 8 cases, "
    "2-4 h each on one core; over sittings: the record's cases are copied into DIR and "
    "skipped), then `study report validation/angle-sweep --report "
    "reproduction/angle-sweep/REPRODUCTION.md`",
    "fingerprint": fp,
    "fit_fingerprint": fit,
    "date": datetime.date.today().isoformat(),
    "made": "regenerated",
}
old = [r for r in m["records"] if r["id"] == "angle-sweep"]
has_cases = old and any("/cases/" in f for f in old[0].get("files", []))
if has_cases and old[0]["fingerprint"] != fp:
    sys.exit(
        f"angle-sweep: the record's cases were made by physics {old[0]['fingerprint']}, "
        f"the code's is {fp}: restart the sweep (remove validation/angle-sweep/cases/)"
    )
if has_cases and old[0].get("fit_fingerprint", fit) != fit:
    sys.exit(
        f"angle-sweep: the record's cases were fitted by the creep-law fit "
        f"{old[0]['fit_fingerprint']}, the code's is {fit}: refit them or restart the sweep"
    )
m["records"] = [r for r in m["records"] if r["id"] != "angle-sweep"] + [entry]
with open(path, "w") as fh:
    json.dump(m, fh, indent=2, ensure_ascii=False)
    fh.write("\n")
print(f"angle-sweep: {len(files)} files, fingerprint {fp}")
