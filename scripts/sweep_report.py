#!/usr/bin/python3
"""Figures of merit of a sweep per value of its swept keys: mean, min and max over the seeds, as
a Markdown table (the README's demand-sweep readings are this script's output). The sweep must
be whole: every run complete, not one shard of it (exit 2 otherwise).

usage: /usr/bin/python3 scripts/sweep_report.py SWEEP_DIR FIGURE [FIGURE ...]
FIGURE: a column of DIR/table.csv (docs/outputs.md), e.g. min_distance_between_groups_m.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, distinct_runs, read_table, run_main  # noqa: E402


def order(point):
    """Numbers by value (1e-05 before 0.001), texts after them by name."""
    def one(v):
        try:
            return (0, float(v), "")
        except ValueError:
            return (1, 0.0, v)
    return tuple(one(v) for v in point)


def main():
    if len(sys.argv) < 3:
        raise BadInput("usage: sweep_report.py SWEEP_DIR FIGURE [FIGURE ...]")
    d, figures = sys.argv[1], sys.argv[2:]
    _, header, rows = read_table(d, figures, "reported")
    keys = header[1:header.index("seed")]
    rows = distinct_runs(header, rows)
    # (a sweep of seeds alone has no key columns: the table starts with its runs)
    print("| " + " | ".join(keys + ["runs"] + [f"{f} mean (min-max)" for f in figures]) + " |")
    print("| " + " | ".join("---" for _ in keys + ["runs"] + figures) + " |")
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    for point in sorted(groups, key=order):
        sel = groups[point]
        cells = []
        for f in figures:
            try:
                v = [float(r[f]) for r in sel if r[f] != ""]
            except ValueError:
                raise BadInput(f"{d}/table.csv: column {f} holds '{next(r[f] for r in sel if r[f] != '')}', not numbers")
            cells.append(f"{sum(v) / len(v):.4g} ({min(v):.4g}-{max(v):.4g})" if v else "-")
        print("| " + " | ".join(list(point) + [str(len(sel))] + cells) + " |")


if __name__ == "__main__":
    run_main("sweep_report", main)
