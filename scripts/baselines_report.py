"""The baselines sweep side by side (configs/sweeps/baselines.yaml): for each case and fault
setting, every algorithm's mean and standard deviation over the seeds of separation, losses of
separation, obstacle events, speed, delay, peak acceleration, lane index and planning cost; a
Markdown table on stdout and a figure, DIR/plots/baselines.png.
  /usr/bin/python3 scripts/baselines_report.py runs/baselines"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, distinct_runs, load_summary, read_table, run_main  # noqa: E402

METRICS = [
    ("min_distance_between_groups_m", "min distance between groups [m]"),
    ("separation_events", "losses of separation"),  # (< the runs' monitor.separation_m: main())
    ("obstacle_events", "obstacle events"),
    ("avg_speed_desired_mps", "avg speed along desired [m/s]"),
    ("mean_delay_s", "mean delay [s]"),
    ("peak_accel_mps2", "peak acceleration [m/s^2]"),
    ("lane_index_at_crossings", "lane index at crossings"),
    ("wall_us_per_drone_step", "planning [us / drone-step]"),
]
ALGORITHMS = ["game", "orca", "social_force"]  # (their order; any other planner.algorithm after them)
COLOURS = {"game": "tab:blue", "orca": "tab:orange", "social_force": "tab:green"}
OTHER_COLOURS = ["tab:red", "tab:purple", "tab:brown", "tab:grey"]
# The swept keys the report tells apart: cases, the algorithm and the fault settings (each
# setting a row). Any other swept key would put runs of different configs in one row as seeds.
TOLD_APART = ["case", "planner.algorithm", "comm.loss", "comm.delay_s"]


def num(v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def main():
    if len(sys.argv) != 2:
        raise BadInput("usage: baselines_report.py SWEEP_DIR")
    d = sys.argv[1]
    d, header, rows = read_table(d, ["case", "planner.algorithm"] + [m for m, _ in METRICS], "baselines")
    unknown = [k for k in header[1:header.index("seed")] if k not in TOLD_APART]
    if unknown:
        raise BadInput(f"{d}/table.csv: swept {unknown[0]}, which the baselines report does not tell apart "
                       f"(it sweeps only {', '.join(TOLD_APART)} and seeds)")
    rows = distinct_runs(header, rows)
    present = {r["planner.algorithm"].strip('"') for r in rows}
    algorithms = [a for a in ALGORITHMS if a in present] + sorted(present - set(ALGORITHMS))
    colours = dict(COLOURS)
    for k, a in enumerate(sorted(present - set(ALGORITHMS))):
        colours[a] = OTHER_COLOURS[k % len(OTHER_COLOURS)]
    # (the runs' threshold, where their directories are here: one for all, or none named; a
    # case may set monitor.separation_m)
    thresholds = set()
    for r in rows:
        f = os.path.join(d, "runs", r["run"], "summary.json")
        thresholds.add(load_summary(f)["separation"].get("threshold_m") if os.path.isfile(f) else None)
    threshold = thresholds.pop() if len(thresholds) == 1 else None
    metrics = [(m, f"{label} < {threshold:g} m" if m == "separation_events" and threshold else label) for m, label in METRICS]
    def fault(r):
        loss, delay = num(r.get("comm.loss")) or 0.0, num(r.get("comm.delay_s")) or 0.0
        return "fault-free" if loss == 0 and delay == 0 else (f"loss {loss:g}" if loss else f"delay {delay:g} s")
    groups = {}
    for r in rows:
        key = (r["case"], fault(r), r["planner.algorithm"].strip('"'))
        groups.setdefault(key, []).append(r)
    settings = sorted({(c, f) for c, f, _ in groups}, key=lambda cf: (cf[0], cf[1] != "fault-free", cf[1]))
    def stat(rs, m):
        xs = [num(r[m]) for r in rs if num(r[m]) is not None]
        if not xs:
            return None, None
        mean = sum(xs) / len(xs)
        sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0
        return mean, sd
    print("| case | faults | algorithm | runs | " + " | ".join(label for _, label in metrics) + " |")
    print("| --- | --- | --- | --- | " + " | ".join("---" for _ in metrics) + " |")
    for c, f in settings:
        for a in algorithms:
            rs = groups.get((c, f, a), [])
            if not rs:
                continue
            cells = []
            for m, _ in METRICS:
                mean, sd = stat(rs, m)
                cells.append("n/a" if mean is None else f"{mean:.3g} ± {sd:.2g}")
            print(f"| {c} | {f} | {a} | {len(rs)} | " + " | ".join(cells) + " |")
    fig, axes = plt.subplots(len(metrics), 1, figsize=(max(8, 1.2 * len(settings)), 2.2 * len(metrics)), sharex=True)
    width = 0.8 / len(algorithms)
    for ax, (m, label) in zip(axes, metrics):
        for k, a in enumerate(algorithms):
            xs, ys, es = [], [], []
            for i, (c, f) in enumerate(settings):
                mean, sd = stat(groups.get((c, f, a), []), m)
                if mean is not None:
                    xs.append(i + (k - (len(algorithms) - 1) / 2) * width)
                    ys.append(mean)
                    es.append(sd)
            ax.bar(xs, ys, width, yerr=es, color=colours[a], label=a, capsize=2)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(ncol=len(algorithms), fontsize=8)
    axes[-1].set_xticks(range(len(settings)))
    axes[-1].set_xticklabels([f"{c}\n{f}" for c, f in settings], fontsize=7)
    out = os.path.join(d, "plots")
    os.makedirs(out, exist_ok=True)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "baselines.png"), dpi=100)
    print(f"\nfigure: {os.path.join(out, 'baselines.png')}", file=sys.stderr)


if __name__ == "__main__":
    run_main("baselines_report", main)
