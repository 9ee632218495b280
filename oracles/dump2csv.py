#!/usr/bin/env python3
"""Convert a LAMMPS/LIGGGHTS `dump custom` text file into one CSV (written for
backfill-creep's cross-checks). Columns: step, then the dump's per-atom columns in
the dump's order. Usage: dump2csv.py DUMP CSV"""
import sys

def main(src, dst):
    rows, header, step = [], None, None
    with open(src) as f:
        lines = iter(f)
        for line in lines:
            if line.startswith("ITEM: TIMESTEP"):
                step = int(next(lines).split()[0])
            elif line.startswith("ITEM: ATOMS"):
                cols = line.split()[2:]
                if header is None:
                    header = cols
                continue
            elif line.startswith("ITEM:"):
                # NUMBER OF ATOMS / BOX BOUNDS: skip their value lines
                n = 1 if "NUMBER" in line else 3
                for _ in range(n):
                    next(lines)
            else:
                rows.append([str(step)] + line.split())
    with open(dst, "w") as out:
        out.write(",".join(["step"] + header) + "\n")
        for r in rows:
            out.write(",".join(r) + "\n")

if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
