#!/usr/bin/python3
"""Formats the Table 1 sweep (configs/sweeps/table1.yaml) next to the paper's values, as Markdown.

usage: python3 scripts/table1_report.py runs/table1/table.csv > docs/table1.md
       (the sweep's directory will do too)
Standard library only. The sweep must be whole (every run complete, every cell of the table,
both proximity scalings at each of the paper's nine values, each with as many seeds, not a
shard, its run directories beside the table) and sweep nothing but those keys and
solver.method: anything else is refused with exit 2. The `vary` axes each run the base point
(T = 5, R = 0.1, beta0 = 10) again; those copies count once.
"""
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, read_sweep, run_main, steps_above  # noqa: E402

PAPER = {  # docs/method.md, Table 1: one-on-one minimum distance [m]
    ("game.horizon_s", "2.5"): 0.21, ("game.horizon_s", "5"): 0.34, ("game.horizon_s", "10"): 0.41,
    ("game.d0_m", "0.05"): 0.18, ("game.d0_m", "0.1"): 0.34, ("game.d0_m", "0.2"): 0.68,
    ("game.beta0", "1"): 0.16, ("game.beta0", "10"): 0.34, ("game.beta0", "100"): 0.55,
}
DEFAULTS = {"game.horizon_s": "5", "game.d0_m": "0.1", "game.beta0": "10"}
LABEL = {"game.horizon_s": "T [s]", "game.d0_m": "R = d0 [m]", "game.beta0": "beta0"}
REQUIRED = ["game.proximity_gradient", "game.horizon_s", "game.d0_m", "game.beta0", "min_distance_m",
            "gap_unconverged_steps", "diverged_steps"]
NUMERIC = REQUIRED[1:]


def main():
    if len(sys.argv) != 2:
        raise BadInput("usage: table1_report.py SWEEP_DIR_OR_TABLE_CSV (the Table 1 sweep)")
    path = sys.argv[1]
    rows, summary = read_sweep(path, REQUIRED, "Table 1",
                               ["game.proximity_gradient", "solver.method", "game.horizon_s", "game.d0_m", "game.beta0"],
                               NUMERIC)
    if summary.get("scenario") != "oneonone":
        raise BadInput(f"{path}: a sweep of the {summary.get('scenario')} scenario: Table 1 is one-on-one "
                       "(configs/sweeps/table1.yaml)")
    methods = sorted({r["solver.method"] for r in rows}) if "solver.method" in rows[0] else [None]
    combos = [(g, m) for m in methods for g in ("as_written", "paper_tables")]
    name = lambda g, m: g if m is None else f"{g}, {m}"
    out = ["| parameter | value | paper | " + " | ".join(f"{name(g, m)} (mean ± sd over seeds)" for g, m in combos)
           + " | steps with Nash gap > tolerance (" + " / ".join(name(g, m) for g, m in combos) + ") |",
           "| --- | --- | --- | " + " | ".join("---" for _ in combos) + " | --- |"]
    seeds = None
    for axis in ("game.horizon_s", "game.d0_m", "game.beta0"):
        values = sorted({r[axis] for r in rows} | {v for (a, v) in PAPER if a == axis}, key=float)
        for value in values:
            cells = []
            unconv = []
            for grad, method in combos:
                sel = [r for r in rows if r["game.proximity_gradient"] == grad and r[axis] == value
                       and (method is None or r["solver.method"] == method)
                       and all(r[k] == v for k, v in DEFAULTS.items() if k != axis)]
                if not sel:
                    raise BadInput(f"{path}: no run of {LABEL[axis]} = {value} with {name(grad, method)}: "
                                   "not the whole Table 1 sweep")
                if seeds is None:
                    seeds = len(sel)
                elif len(sel) != seeds:
                    raise BadInput(f"{path}: {len(sel)} runs of {LABEL[axis]} = {value} with {name(grad, method)} "
                                   f"against {seeds} in another cell: not the whole Table 1 sweep")
                d = [float(r["min_distance_m"]) for r in sel]
                sd = statistics.stdev(d) if len(d) > 1 else 0.0
                cells.append(f"{statistics.mean(d):.3f} ± {sd:.3f}")
                unconv.append(steps_above(sel))
            paper = PAPER.get((axis, value))
            out.append(f"| {LABEL[axis]} | {value} | {paper if paper is not None else '-'} | " + " | ".join(cells)
                       + f" | {' / '.join(unconv)} |")
    print("\n".join(out))


if __name__ == "__main__":
    run_main("table1_report", main)
