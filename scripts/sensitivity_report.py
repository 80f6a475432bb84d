#!/usr/bin/python3
"""The group sensitivities (configs/sweeps/sensitivity_*.yaml) as one Markdown table: the minimum
distance between the groups against T, R and beta0, both proximity scalings, with the steps whose
Nash gap is above tolerance, and the paper's value at the defaults where it gives one.

usage: /usr/bin/python3 scripts/sensitivity_report.py runs/sensitivity_headon runs/sensitivity_crossing runs/sensitivity_bottleneck
Standard library only. Each sweep must be whole (every run complete, every cell with as many
seeds, not a shard): anything else is refused with exit 2. The scenario and the drone count are
read from its runs' summary.json; the paper's value is printed only at the paper's drone count.
With several seeds a cell is their mean (min-max); the base point's copies count once.
"""
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import BadInput, read_sweep, run_main, steps_above  # noqa: E402

# The paper's minimum distances at the defaults (T = 5, R = 0.1, beta0 = 10) and its drone counts,
# as docs/method.md and issue 11 quote them: head-on 100 drones 0.44, crossing 200 0.43,
# bottleneck 100 0.35.
PAPER = {"headon": (0.44, 100), "crossing": (0.43, 200), "bottleneck": (0.35, 100)}
DEFAULTS = {"game.horizon_s": "5", "game.d0_m": "0.1", "game.beta0": "10"}
LABEL = {"game.horizon_s": "T [s]", "game.d0_m": "R = d0 [m]", "game.beta0": "beta0"}
REQUIRED = ["game.proximity_gradient", "game.horizon_s", "game.d0_m", "game.beta0",
            "min_distance_between_groups_m", "gap_unconverged_steps", "diverged_steps", "wall_time_s"]


def figure(values, fmt):
    if len(values) == 1:
        return fmt.format(values[0])
    return (fmt + " ({}-{})").format(statistics.mean(values), fmt.format(min(values)), fmt.format(max(values)))


def main():
    if len(sys.argv) < 2:
        raise BadInput("usage: sensitivity_report.py SWEEP_DIR [SWEEP_DIR ...] (the sensitivity sweeps)")
    out = ["| scenario | parameter | value | paper | as_written [m] | paper_tables [m] | steps with Nash gap > tolerance (as_written / paper_tables) | wall [s] (as_written / paper_tables) |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for d in sys.argv[1:]:
        rows, summary = read_sweep(d, REQUIRED, "sensitivity",
                                   ["game.proximity_gradient", "game.horizon_s", "game.d0_m", "game.beta0"], REQUIRED[1:])
        scenario, drones = summary.get("scenario"), summary.get("drones")
        if scenario not in PAPER:
            raise BadInput(f"{d}: a sweep of the {scenario} scenario: the sensitivities are head-on, crossing "
                           "or bottleneck (configs/sweeps/sensitivity_*.yaml)")
        paper_value, paper_drones = PAPER[scenario]
        if drones != paper_drones:
            print(f"sensitivity_report: {d}: {drones} drones, the paper's {scenario} value is of {paper_drones}: "
                  "not printed", file=sys.stderr)
        seeds = None
        for axis in ("game.horizon_s", "game.d0_m", "game.beta0"):
            for value in sorted({r[axis] for r in rows}, key=float):
                cells, unconv, wall = [], [], []
                for grad in ("as_written", "paper_tables"):
                    sel = [r for r in rows if r["game.proximity_gradient"] == grad and r[axis] == value
                           and all(r[k] == v for k, v in DEFAULTS.items() if k != axis)]
                    if not sel:
                        raise BadInput(f"{d}: no run of {LABEL[axis]} = {value} with {grad}: not the whole sweep")
                    if seeds is None:
                        seeds = len(sel)
                    elif len(sel) != seeds:
                        raise BadInput(f"{d}: {len(sel)} runs of {LABEL[axis]} = {value} with {grad} against "
                                       f"{seeds} in another cell: not the whole sweep")
                    cells.append(figure([float(r["min_distance_between_groups_m"]) for r in sel], "{:.3f}"))
                    unconv.append(steps_above(sel))
                    wall.append(figure([float(r["wall_time_s"]) for r in sel], "{:.1f}"))
                paper = paper_value if value == DEFAULTS[axis] and drones == paper_drones else None
                out.append(f"| {scenario} | {LABEL[axis]} | {value} | {paper if paper is not None else '-'} | "
                           f"{cells[0]} | {cells[1]} | {' / '.join(unconv)} | {' / '.join(wall)} |")
    print("\n".join(out))


if __name__ == "__main__":
    run_main("sensitivity_report", main)
