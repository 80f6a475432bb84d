#!/usr/bin/python3
"""A run's encounter over time (the README's head-on readings are this script's output): the
minimum distance between the groups at the start and its smallest value, and the lane index of
the recent crossings (timeseries.csv) every half second where it is defined, with the number
of crossings it is taken over.

usage: /usr/bin/python3 scripts/run_report.py RUN_DIR
"""
import csv
import json
import os
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    s = json.load(open(os.path.join(d, "summary.json")))
    ts = list(csv.DictReader(open(os.path.join(d, "timeseries.csv"))))
    print(f"min distance between groups: {float(ts[0]['min_distance_between_groups_m']):.2f} m at t = 0, "
          f"smallest {s['min_distance_between_groups_m']:.3f} m; lane index at the crossings "
          f"{s['lane_index_at_crossings']:.3f}; loss-of-separation events {s['separation_events']}; "
          f"mean delay {s['mean_delay_s']:.3f} s, worst {s['max_delay_s']:.3f} s")
    print("| t [s] | crossings in the window | lane index |")
    print("| --- | --- | --- |")
    for r in ts:
        t = float(r["time_s"])
        if r["lane_index"] != "" and abs(t * 2 - round(t * 2)) < 1e-9:
            print(f"| {t:g} | {r['lane_crossings']} | {float(r['lane_index']):.2f} |")


if __name__ == "__main__":
    main()
