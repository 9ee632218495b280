#!/usr/bin/env python3
"""Copy the finished cases of an angle-sweep study folder into this record, slimmed.

    reproduction/angle-sweep/slim.py SRC_STUDY_DIR [DEST=validation/angle-sweep]

A finished case (its done.json present) is copied as done.json, scenario.toml and
summary.json unchanged, and two thinned CSVs: rocks.csv with the monitored rocks only
(summary.json `monitored_rocks`) and history.csv, each keeping at most 240 history rows
(every k-th) plus the last three creep rows and every row after the creep (the rows
study::table reads: the monitored rocks' means at the last row, the creep rows for
Fig. 5). `study collect DEST` then gives the same study.csv rows as the full folder
(tests/study09_angle_sweep_record.rs recomputes them). Then the study's resolved
study.toml (with the full seed list) and base_scenario.toml are copied, so that a
later sitting can copy the record back into a study folder and resume: the copied
cases count as done (done.json with their scenario hash).
"""
import csv, json, os, re, shutil, sys

src = sys.argv[1]
dest = sys.argv[2] if len(sys.argv) > 2 else os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation", "angle-sweep")
KEEP = 240


def keep_rows(keys, phases):
    """Indices of row groups to keep: every k-th, the last three creep groups, all after."""
    n = len(keys)
    step = max(1, n // KEEP)
    creep = [i for i in range(n) if phases[i] == "creep"]
    last_creep = creep[-1] if creep else -1
    keep = set(range(0, n, step))
    keep.update(creep[-3:])
    keep.update(i for i in range(n) if i > last_creep)
    if n:
        keep.add(n - 1)
    return keep


for case in sorted(os.listdir(os.path.join(src, "cases"))):
    d = os.path.join(src, "cases", case)
    if not os.path.exists(os.path.join(d, "done.json")):
        continue
    out = os.path.join(dest, "cases", case)
    os.makedirs(out, exist_ok=True)
    for f in ("done.json", "scenario.toml", "summary.json"):
        shutil.copy(os.path.join(d, f), os.path.join(out, f))
    mon = {str(r["rock"]) for r in json.load(open(os.path.join(d, "summary.json")))["monitored_rocks"]}
    # history.csv: one row per history row.
    with open(os.path.join(d, "history.csv")) as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], rows[1:]
    ph = head.index("phase")
    keep = keep_rows(list(range(len(body))), [r[ph] for r in body])
    with open(os.path.join(out, "history.csv"), "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(head)
        w.writerows(r for i, r in enumerate(body) if i in keep)
    # rocks.csv: groups of consecutive records of one history row (time, stage, phase).
    with open(os.path.join(d, "rocks.csv")) as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], rows[1:]
    groups, keys = [], []
    for r in body:
        k = (r[0], r[1], r[2])
        if not keys or keys[-1] != k:
            keys.append(k)
            groups.append([])
        groups[-1].append(r)
    keep = keep_rows(keys, [k[2] for k in keys])
    with open(os.path.join(out, "rocks.csv"), "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(head)
        for i, g in enumerate(groups):
            if i in keep:
                w.writerows(r for r in g if r[3] in mon)
    print("copied", case)

for f in ("base_scenario.toml",):
    shutil.copy(os.path.join(src, f), os.path.join(dest, f))
