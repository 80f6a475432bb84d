#!/usr/bin/python3
"""Figures of merit of a sweep per value of its swept key: mean, min and max over the seeds, as a
Markdown table (the README's demand-sweep readings are this script's output).

usage: /usr/bin/python3 scripts/sweep_report.py SWEEP_DIR FIGURE [FIGURE ...]
FIGURE: a column of DIR/table.csv (docs/outputs.md), e.g. min_distance_between_groups_m.
"""
import csv
import os
import sys


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    d, figures = sys.argv[1], sys.argv[2:]
    rows = list(csv.DictReader(open(os.path.join(d, "table.csv"))))
    header = list(rows[0].keys())
    keys = header[1:header.index("seed")]
    for f in figures:
        if f not in header:
            sys.exit(f"sweep_report: no column {f} in {d}/table.csv")
    print("| " + " | ".join(keys) + " | runs | " + " | ".join(f"{f} mean (min-max)" for f in figures) + " |")
    print("| " + " | ".join("---" for _ in keys + ["runs"] + figures) + " |")
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    def order(point):
        return tuple(float(v) if v.replace(".", "", 1).replace("-", "", 1).isdigit() else v for v in point)
    for point in sorted(groups, key=order):
        sel = groups[point]
        cells = []
        for f in figures:
            v = [float(r[f]) for r in sel if r[f] != ""]
            cells.append(f"{sum(v) / len(v):.4g} ({min(v):.4g}-{max(v):.4g})" if v else "-")
        print("| " + " | ".join(point) + f" | {len(sel)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
