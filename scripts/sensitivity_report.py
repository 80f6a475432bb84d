#!/usr/bin/env python3
"""The group sensitivities (configs/sweeps/sensitivity_*.yaml) as one Markdown table: the minimum
distance between the groups against T, R and beta0, both proximity scalings, with the steps whose
Nash gap is above tolerance, and the paper's value at the defaults where it gives one.

usage: /usr/bin/python3 scripts/sensitivity_report.py runs/sensitivity_headon runs/sensitivity_crossing runs/sensitivity_bottleneck
Standard library only.
"""
import csv
import os
import sys

# The paper's minimum distances at the defaults (T = 5, R = 0.1, beta0 = 10), as docs/method.md and
# issue 11 quote them: head-on 100 drones 0.44, crossing 200 0.43, bottleneck 100 0.35.
PAPER = {"headon": 0.44, "crossing": 0.43, "bottleneck": 0.35}
DEFAULTS = {"game.horizon_s": "5", "game.d0_m": "0.1", "game.beta0": "10"}
LABEL = {"game.horizon_s": "T [s]", "game.d0_m": "R = d0 [m]", "game.beta0": "beta0"}


def main(dirs):
    out = ["| scenario | parameter | value | paper | as_written [m] | paper_tables [m] | steps with Nash gap > tolerance (as_written / paper_tables) | wall [s] (as_written / paper_tables) |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for d in dirs:
        rows = list(csv.DictReader(open(os.path.join(d, "table.csv"))))
        # An interrupted sweep's table marks its runs (complete = false; a run never begun has no
        # figures): a report of it would compare unlike runs.
        partial = [r["run"] for r in rows if r.get("complete") != "true"]
        if partial:
            sys.exit(f"{d}/table.csv: {len(partial)} runs did not complete (first: {partial[0]}); run the sweep again")
        scenario = rows[0].get("scenario", os.path.basename(d.rstrip("/")).replace("sensitivity_", ""))
        for axis in ("game.horizon_s", "game.d0_m", "game.beta0"):
            for value in sorted({r[axis] for r in rows}, key=float):
                cells, unconv, wall = [], [], []
                for grad in ("as_written", "paper_tables"):
                    sel = [r for r in rows if r["game.proximity_gradient"] == grad and r[axis] == value
                           and all(r[k] == v for k, v in DEFAULTS.items() if k != axis)]
                    if not sel:
                        cells.append("-"); unconv.append("-"); wall.append("-")
                        continue
                    r = sel[0]
                    cells.append(f"{float(r['min_distance_between_groups_m']):.3f}")
                    unconv.append(str(int(float(r["gap_unconverged_steps"])) + int(float(r["diverged_steps"]))))
                    wall.append(f"{float(r['wall_time_s']):.1f}")
                paper = PAPER.get(scenario) if value == DEFAULTS[axis] else None
                out.append(f"| {scenario} | {LABEL[axis]} | {value} | {paper if paper is not None else '-'} | "
                           f"{cells[0]} | {cells[1]} | {' / '.join(unconv)} | {' / '.join(wall)} |")
    print("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
