#!/usr/bin/python3
"""Congestion in a sweep's flow windows (docs/outputs.md flow.csv), per run: drones that passed,
and over the whole, occupied windows denser than --dense drones/m the space-mean speed range and
the largest density, upstream of the plane (cells ending before it) and in the cell at the plane.
The README's bottleneck reading is this script's output.

usage: /usr/bin/python3 scripts/flow_report.py SWEEP_DIR [--dense K]
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, load_summary, read_csv_dicts, read_table, run_main  # noqa: E402


def density(text):
    """--dense: a finite number >= 0 (nan compared false with every density: every window kept)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'")
    if not math.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got '{text}'")
    return v


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep")
    ap.add_argument("--dense", type=density, default=4.0)
    a = ap.parse_args()
    sweep, _, rows = read_table(a.sweep, [], "flow")  # (the directory, also given its table.csv)
    print("| run | drones | seed | passed | upstream: speed [m/s], max density [1/m] | at the plane: speed [m/s], max density [1/m] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for row in rows:
        d = os.path.join(sweep, "runs", row["run"])
        for f in ("summary.json", "flow.csv"):
            if not os.path.isfile(os.path.join(d, f)):
                raise BadInput(f"{os.path.join(d, f)}: no such file (the sweep's run directories are needed beside its table)")
        s = load_summary(os.path.join(d, "summary.json"), ["seed", "crossings"])
        up, at = [], []
        flow = read_csv_dicts(os.path.join(d, "flow.csv"),
                              ["density_per_m", "space_mean_speed_mps", "cell_start_m", "region_m"])
        for w in flow:
            k = float(w["density_per_m"])
            if w["partial"] != "0" or k <= a.dense:
                continue
            v = float(w["space_mean_speed_mps"])
            if float(w["cell_start_m"]) + float(w["region_m"]) <= 0.0:
                up.append((v, k))
            elif w["crossings"] != "":
                at.append((v, k))

        def cell(p):
            if not p:
                return "-"
            return f"{min(v for v, _ in p):.2f}-{max(v for v, _ in p):.2f}, {max(k for _, k in p):.1f}"
        print(f"| {row['run']} | {s['drones']} | {s['seed']} | {s['crossings']} | {cell(up)} | {cell(at)} |")


if __name__ == "__main__":
    run_main("flow_report", main)
