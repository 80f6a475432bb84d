#!/usr/bin/python3
"""Congestion in a sweep's flow windows (docs/outputs.md flow.csv), per run: drones that passed,
and over the whole, occupied windows denser than --dense drones/m the space-mean speed range and
the largest density, upstream of the plane (cells ending before it) and in the cell at the plane.
The README's bottleneck reading is this script's output.

usage: /usr/bin/python3 scripts/flow_report.py SWEEP_DIR [--dense K]
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, check_ends_whole, load_json, read_table, run_main  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep")
    ap.add_argument("--dense", type=float, default=4.0)
    a = ap.parse_args()
    sweep, _, rows = read_table(a.sweep, [], "flow")  # (the directory, also given its table.csv)
    print("| run | drones | seed | passed | upstream: speed [m/s], max density [1/m] | at the plane: speed [m/s], max density [1/m] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for row in rows:
        d = os.path.join(sweep, "runs", row["run"])
        for f in ("summary.json", "flow.csv"):
            if not os.path.isfile(os.path.join(d, f)):
                raise BadInput(f"{os.path.join(d, f)}: no such file (the sweep's run directories are needed beside its table)")
        s = load_json(os.path.join(d, "summary.json"))
        up, at = [], []
        check_ends_whole(os.path.join(d, "flow.csv"))
        for w in csv.DictReader(open(os.path.join(d, "flow.csv"))):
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
