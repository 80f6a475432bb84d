#!/usr/bin/env python3
"""Formats the Table 1 sweep (configs/sweeps/table1.yaml) next to the paper's values, as Markdown.

usage: python3 scripts/table1_report.py runs/table1/table.csv > docs/table1.md
Standard library only.
"""
import csv
import statistics
import sys

PAPER = {  # docs/method.md, Table 1: one-on-one minimum distance [m]
    ("game.horizon_s", "2.5"): 0.21, ("game.horizon_s", "5"): 0.34, ("game.horizon_s", "10"): 0.41,
    ("game.d0_m", "0.05"): 0.18, ("game.d0_m", "0.1"): 0.34, ("game.d0_m", "0.2"): 0.68,
    ("game.beta0", "1"): 0.16, ("game.beta0", "10"): 0.34, ("game.beta0", "100"): 0.55,
}
DEFAULTS = {"game.horizon_s": "5", "game.d0_m": "0.1", "game.beta0": "10"}
LABEL = {"game.horizon_s": "T [s]", "game.d0_m": "R = d0 [m]", "game.beta0": "beta0"}


def main(path):
    rows = list(csv.DictReader(open(path)))
    # An interrupted sweep's table marks its runs (complete = false; a run never begun has no
    # figures): a report of it would compare unlike runs.
    partial = [r["run"] for r in rows if r.get("complete") != "true"]
    if partial:
        sys.exit(f"{path}: {len(partial)} runs did not complete (first: {partial[0]}); run the sweep again")
    methods = sorted({r.get("solver.method", "paper") for r in rows}) if rows and "solver.method" in rows[0] else [None]
    combos = [(g, m) for m in methods for g in ("as_written", "paper_tables")]
    name = lambda g, m: g if m is None else f"{g}, {m}"
    out = ["| parameter | value | paper | " + " | ".join(f"{name(g, m)} (mean ± sd over seeds)" for g, m in combos)
           + " | steps with Nash gap > tolerance (" + " / ".join(name(g, m) for g, m in combos) + ") |",
           "| --- | --- | --- | " + " | ".join("---" for _ in combos) + " | --- |"]
    for axis in ("game.horizon_s", "game.d0_m", "game.beta0"):
        for value in sorted({r[axis] for r in rows}, key=float):
            cells = []
            unconv = []
            for grad, method in combos:
                sel = [r for r in rows if r["game.proximity_gradient"] == grad and r[axis] == value
                       and (method is None or r["solver.method"] == method)
                       and all(r[k] == v for k, v in DEFAULTS.items() if k != axis)]
                d = [float(r["min_distance_m"]) for r in sel]
                if not d:
                    cells.append("-")
                    unconv.append("-")
                    continue
                sd = statistics.stdev(d) if len(d) > 1 else 0.0
                cells.append(f"{statistics.mean(d):.3f} ± {sd:.3f}")
                key = "gap_unconverged_steps" if "gap_unconverged_steps" in sel[0] else "unconverged_steps"
                unconv.append(str(sum(int(float(r[key])) + int(float(r["diverged_steps"])) for r in sel)))
            paper = PAPER.get((axis, value))
            out.append(f"| {LABEL[axis]} | {value} | {paper if paper is not None else '-'} | " + " | ".join(cells)
                       + f" | {' / '.join(unconv)} |")
    print("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
