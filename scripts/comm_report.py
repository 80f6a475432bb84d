#!/usr/bin/env python3
"""Curves of the communication sweeps (configs/sweeps/comm_loss.yaml, comm_delay.yaml): minimum
distance between the groups, overall minimum distance and average speed along the desired
direction against loss and against delay, mean and spread (min..max) over the seeds.

usage: /usr/bin/python3 scripts/comm_report.py LOSS_SWEEP_DIR DELAY_SWEEP_DIR [PNG]
Prints a Markdown table; writes the picture (default docs/img/comm_sweeps.png) with matplotlib
(Debian's python3-matplotlib, headless).
"""
import csv
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIGS = [("min_distance_between_groups_m", "min distance between groups [m]"),
        ("min_distance_m", "min distance, any pair [m]"),
        ("avg_speed_desired_mps", "avg speed along desired [m/s]")]
# In the tables only: the loss-of-separation events (monitor.separation_m) and the delay.
EXTRA = [("separation_events", "loss-of-separation events (mean, max)"),
         ("mean_delay_s", "mean delay [s] (mean ± sd)")]


def load(directory, axis):
    rows = list(csv.DictReader(open(os.path.join(directory, "table.csv"))))
    levels = sorted({float(r[axis]) for r in rows})
    out = []
    for x in levels:
        sel = [r for r in rows if float(r[axis]) == x]
        entry = {"x": x, "runs": len(sel), "complete": all(r["complete"] == "true" for r in sel)}
        for key, _ in FIGS + EXTRA + [("comm_dropped_share", ""), ("comm_mean_prediction_age_s", "")]:
            v = [float(r[key]) for r in sel if r[key] != ""]
            # (no value in any run, e.g. no prediction used or nobody crossed: not applicable)
            entry[key] = ((statistics.mean(v), min(v), max(v), statistics.stdev(v) if len(v) > 1 else 0.0) if v
                          else (math.nan,) * 4)
        out.append(entry)
    return out


def table(name, unit, data):
    lines = [f"| {name} | runs | dropped share | mean prediction age [s] | "
             + " | ".join(f"{label} (mean ± sd)" for _, label in FIGS) + " | "
             + " | ".join(label for _, label in EXTRA) + " |",
             "| --- | --- | --- | --- | " + " | ".join("---" for _ in FIGS + EXTRA) + " |"]
    for e in data:
        cells = [f"{e[k][0]:.4f} ± {e[k][3]:.4f}" for k, _ in FIGS]
        cells.append(f"{e['separation_events'][0]:.1f}, {e['separation_events'][2]:g}")
        cells.append(f"{e['mean_delay_s'][0]:.3f} ± {e['mean_delay_s'][3]:.3f}")
        lines.append(f"| {e['x']:g}{unit} | {e['runs']}{'' if e['complete'] else ' (incomplete!)'} | "
                     f"{e['comm_dropped_share'][0]:.3f} | {e['comm_mean_prediction_age_s'][0]:.3f} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(loss_dir, delay_dir, png):
    loss = load(loss_dir, "comm.loss")
    delay = load(delay_dir, "comm.delay_s")
    fig, axes = plt.subplots(len(FIGS), 2, figsize=(10, 9), sharex="col")
    for col, (data, xlabel) in enumerate([(loss, "comm.loss (probability)"), (delay, "comm.delay_s [s]")]):
        xs = [e["x"] for e in data]
        for row, (key, label) in enumerate(FIGS):
            ax = axes[row][col]
            mean = [e[key][0] for e in data]
            lo = [e[key][0] - e[key][1] for e in data]
            hi = [e[key][2] - e[key][0] for e in data]
            ax.errorbar(xs, mean, yerr=[lo, hi], marker="o", capsize=3)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
            if row == len(FIGS) - 1:
                ax.set_xlabel(xlabel)
    fig.suptitle("100-drone head-on, 2 rounds per period, 5 seeds (bars: min..max over seeds)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(png) or ".", exist_ok=True)
    fig.savefig(png, dpi=90)
    print(table("comm.loss", "", loss))
    print()
    print(table("comm.delay_s", " s", delay))
    print(f"\n(picture: {png})")


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) == 4 else "docs/img/comm_sweeps.png")
