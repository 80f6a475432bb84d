#!/usr/bin/python3
"""A run's encounter over time (the README's head-on readings are this script's output): the
minimum distance between the groups at the start and its smallest value, and the lane index of
the recent crossings (timeseries.csv) every half second where it is defined, with the number
of crossings it is taken over.

usage: /usr/bin/python3 scripts/run_report.py RUN_DIR
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, load_summary, read_csv_dicts, run_main  # noqa: E402


def fig(v, fmt):
    """A summary figure, or what its null means (no crossing: no lane index, no delay)."""
    return "none" if v is None else fmt.format(v)


def main():
    if len(sys.argv) != 2:
        raise BadInput("usage: run_report.py RUN_DIR")
    d = sys.argv[1]
    for f in ("summary.json", "timeseries.csv"):
        if not os.path.isfile(os.path.join(d, f)):
            raise BadInput(f"{os.path.join(d, f)}: no such file (not a run directory)")
    s = load_summary(os.path.join(d, "summary.json"),
                     ["min_distance_between_groups_m", "lane_index_at_crossings", "separation_events", "mean_delay_s",
                      "max_delay_s"])
    ts = read_csv_dicts(os.path.join(d, "timeseries.csv"),
                        ["time_s", "min_distance_between_groups_m", "lane_index"])
    if not ts:
        raise BadInput(f"{d}/timeseries.csv: no instants")
    # (a run stopped by a signal wrote its summary at the stop; a killed one left its last checkpoint)
    note = ("" if s["complete"] else " (an incomplete run: figures up to its last checkpoint)" if s.get("checkpoint")
            else " (an incomplete run: figures up to where it stopped)")
    obstacles = s.get("obstacle_events") or {}
    print(f"min distance between groups: {float(ts[0]['min_distance_between_groups_m']):.2f} m at t = 0, "
          f"smallest {fig(s['min_distance_between_groups_m'], '{:.3f}')} m; lane index at the crossings "
          f"{fig(s['lane_index_at_crossings'], '{:.3f}')}; loss-of-separation events "
          f"{'not looked for (monitor.separation_m 0)' if s['separation_events'] is None else s['separation_events']}; "
          + (f"obstacle events {obstacles['events']}; " if obstacles.get("events") is not None else "")
          + ("no delay (no drone crossed)" if s["mean_delay_s"] is None else
             f"mean delay {s['mean_delay_s']:.3f} s, worst {s['max_delay_s']:.3f} s") + note)
    print("| t [s] | crossings in the window | lane index |")
    print("| --- | --- | --- |")
    for r in ts:
        t = float(r["time_s"])
        if r["lane_index"] != "" and abs(t * 2 - round(t * 2)) < 1e-9:
            print(f"| {t:g} | {r['lane_crossings']} | {float(r['lane_index']):.2f} |")


if __name__ == "__main__":
    run_main("run_report", main)
