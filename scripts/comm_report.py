#!/usr/bin/python3
"""Curves of the communication sweeps (configs/sweeps/comm_loss.yaml, comm_delay.yaml): minimum
distance between the groups, overall minimum distance and average speed along the desired
direction against loss and against delay, mean and spread (min..max) over the seeds.

usage: /usr/bin/python3 scripts/comm_report.py LOSS_SWEEP_DIR DELAY_SWEEP_DIR [PNG]
Prints a Markdown table; writes the picture (default LOSS_SWEEP_DIR/comm_sweeps.png; the README's
is docs/img/comm_sweeps.png, named as the third argument) with matplotlib
(Debian's python3-matplotlib, headless). Each sweep must be whole (every run complete, not a
shard) and sweep its axis alone over seeds; its title says what the runs were (scenario, drones,
solver, rounds, seeds, from the runs' own files). Bad input: a one-line error, exit 2.
"""
import math
import os
import statistics
import sys

import matplotlib
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, read_sweep, run_main  # noqa: E402

FIGS = [("min_distance_between_groups_m", "min distance between groups [m]"),
        ("min_distance_m", "min distance, any pair [m]"),
        ("avg_speed_desired_mps", "avg speed along desired [m/s]")]
# In the tables only: the loss-of-separation events (monitor.separation_m) and the delay.
EXTRA = [("separation_events", "loss-of-separation events (mean, max)"),
         ("mean_delay_s", "mean delay [s] (mean ± sd)")]


def load(directory, axis):
    """The sweep's levels of `axis`, each with its figures' (mean, min, max, sd) over the seeds,
    and a description of its runs for the title."""
    keys = [k for k, _ in FIGS + EXTRA] + ["comm_dropped_share", "comm_mean_prediction_age_s"]
    rows, summary = read_sweep(directory, [axis] + keys, "communication", [axis], [axis] + keys)
    levels = sorted({float(r[axis]) for r in rows})
    out = []
    for x in levels:
        sel = [r for r in rows if float(r[axis]) == x]
        entry = {"x": x, "runs": len(sel)}
        for key in keys:
            v = [float(r[key]) for r in sel if r[key] != ""]
            # (no value in any run, e.g. no prediction used or nobody crossed: not applicable)
            entry[key] = ((statistics.mean(v), min(v), max(v), statistics.stdev(v) if len(v) > 1 else 0.0) if v
                          else (math.nan,) * 4)
        out.append(entry)
    d = directory if os.path.isdir(directory) else os.path.dirname(directory) or "."  # (or its table.csv)
    config_file = os.path.join(d, "runs", rows[0]["run"], "config.yaml")
    try:
        with open(config_file) as f:
            config = yaml.safe_load(f)
        method, rounds = config["solver"]["method"], config["swarm"]["rounds"]
    except (yaml.YAMLError, TypeError, KeyError) as e:
        why = " ".join(str(e).split())  # (yaml's messages run over several lines)
        raise BadInput(f"{config_file}: damaged: not a run's config ({type(e).__name__}: {why[:120]})")
    seeds = len({r["seed"] for r in rows})
    about = (f"{summary['drones']}-drone {summary['scenario']}, {method} solver, "
             f"rounds per period: {rounds}, {seeds} seed{'s' if seeds != 1 else ''}")
    return out, about


def cell(e, key, fmt):
    """mean ± sd, or "-" where no run had a value."""
    m, _, _, sd = e[key]
    return "-" if math.isnan(m) else f"{fmt.format(m)} ± {fmt.format(sd)}"


def table(name, unit, data):
    lines = [f"| {name} | runs | dropped share | mean prediction age [s] | "
             + " | ".join(f"{label} (mean ± sd)" for _, label in FIGS) + " | "
             + " | ".join(label for _, label in EXTRA) + " |",
             "| --- | --- | --- | --- | " + " | ".join("---" for _ in FIGS + EXTRA) + " |"]
    def one(e, key, fmt):
        return "-" if math.isnan(e[key][0]) else fmt.format(e[key][0])

    for e in data:
        cells = [cell(e, k, "{:.4f}") for k, _ in FIGS]
        cells.append(one(e, "separation_events", "{:.1f}") + ("" if math.isnan(e["separation_events"][2])
                                                                else f", {e['separation_events'][2]:g}"))
        cells.append(cell(e, "mean_delay_s", "{:.3f}"))
        lines.append(f"| {e['x']:g}{unit} | {e['runs']} | "
                     f"{one(e, 'comm_dropped_share', '{:.3f}')} | {one(e, 'comm_mean_prediction_age_s', '{:.3f}')} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    if len(sys.argv) not in (3, 4):
        raise BadInput("usage: comm_report.py LOSS_SWEEP_DIR DELAY_SWEEP_DIR [PNG]")
    loss_dir, delay_dir = sys.argv[1], sys.argv[2]
    png = sys.argv[3] if len(sys.argv) == 4 else os.path.join(loss_dir, "comm_sweeps.png")
    loss, loss_about = load(loss_dir, "comm.loss")
    delay, delay_about = load(delay_dir, "comm.delay_s")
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
    about = loss_about if loss_about == delay_about else f"loss: {loss_about}; delay: {delay_about}"
    fig.suptitle(f"{about} (bars: min..max over seeds)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(png) or ".", exist_ok=True)
    fig.savefig(png, dpi=90)
    print(f"Runs: {about}\n")
    print(table("comm.loss", "", loss))
    print()
    print(table("comm.delay_s", " s", delay))
    print(f"\n(picture: {png})")


if __name__ == "__main__":
    run_main("comm_report", main)
