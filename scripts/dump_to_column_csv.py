#!/usr/bin/env python3
"""A `runout simulate --dump` frame (OUT/dump/grains_t<t>.txt, a LAMMPS text dump, docs/CASE.md) as the
grain list that column.from_file and `runout fluid permeability --column` read: CSV x,y,r in metres.

The frame at t = 0 of a dry run is the prepared column (deposited, compacted, trimmed, relaxed; the gate at
L_i still closed), so `runout simulate CASE --out DIR --dump` with a short t_end_tau_c exports it:

    scripts/dump_to_column_csv.py DIR/dump/grains_t000.000.txt column.csv
"""
import sys


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: dump_to_column_csv.py FRAME.txt OUT.csv\n")
        return 2
    with open(argv[1]) as f:
        lines = f.read().splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    except StopIteration:
        sys.stderr.write(f"{argv[1]}: no 'ITEM: ATOMS' line: not a dump frame\n")
        return 2
    names = lines[start].split()[2:]
    for need in ("x", "y", "radius"):
        if need not in names:
            sys.stderr.write(f"{argv[1]}: the ATOMS line has no column '{need}'\n")
            return 2
    ix, iy, ir = names.index("x"), names.index("y"), names.index("radius")
    rows = []
    for n, line in enumerate(lines[start + 1:], start + 2):
        if not line.strip():
            continue
        v = line.split()
        if len(v) != len(names):
            sys.stderr.write(f"{argv[1]} line {n}: {len(v)} values, expected {len(names)}\n")
            return 2
        rows.append(f"{v[ix]},{v[iy]},{v[ir]}")
    with open(argv[2], "w") as out:
        out.write("x,y,r\n" + "\n".join(rows) + "\n")
    print(f"wrote {len(rows)} grains to {argv[2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
