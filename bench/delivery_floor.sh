#!/usr/bin/env bash
# What a distributed run's DDS samples cost, and the floor they set: one config run in-process
# and distributed (the same rounds), and the distributed run again for 0.1 s simulated (the
# processes' fixed cost: loading, participants, discovery, teardown). Prints the CPU of each,
# the control samples (negotiations, trajectories, commands, frames), the CPU the distributed
# run spends beyond the in-process one per sample (both ends of it: written, sent, received,
# taken; the fixed cost set apart; everything else the distributed run does is in it too, so an
# upper bound on what a sample costs), and what that implies:
#   - the wall time the distributed run cannot go below on CORES cores (its CPU / CORES), as a
#     ratio to the in-process wall time;
#   - for a goal ratio GOAL: the extra CPU per sample the goal would allow if every core were
#     busy all along (GOAL x in-process wall x CORES, less the in-process CPU and the fixed cost,
#     over the samples);
#   - CPU per drone and control period.
#   bash bench/delivery_floor.sh                  # 200 drones in 4 processes, exact rounds
#   bash bench/delivery_floor.sh configs/headon.yaml                           # the main job
#   GOAL=1.3 bash bench/delivery_floor.sh configs/headon.yaml --set swarm.drones_per_process=25
# Environment: BIN (default build/bin/dronegame), OUT (default runs/bench/delivery_floor),
# CORES (default nproc), GOAL (default 1.5).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/bin/dronegame}
out=${OUT:-runs/bench/delivery_floor}
cores=${CORES:-$(nproc)}
goal=${GOAL:-1.5}
if [ $# -eq 0 ]; then
  set -- configs/headon.yaml --set scenario.drones=200 --set swarm.drones_per_process=50 --set swarm.rounds=exact
fi
config=$1; shift
mkdir -p "$out"
/usr/bin/time -f "%U %S" -o "$out/inprocess.time" \
  "$bin" run "$config" --inprocess --out "$out/inprocess" --replace "$@" >/dev/null 2>"$out/inprocess.log"
# (timed from outside, start and teardown included, as bench/distributed_scaling.sh times the
# ratio the goal is about; summary.json's wall time is the monitor's, from the first frame)
t0=$(date +%s.%N)
"$bin" run "$config" --out "$out/distributed" --replace "$@" >/dev/null 2>"$out/distributed.log"
t1=$(date +%s.%N)
"$bin" run "$config" --out "$out/short" --replace "$@" --set sim.duration_s=0.1 >/dev/null 2>"$out/short.log"
same=no; cmp -s "$out/inprocess/trajectories.csv" "$out/distributed/trajectories.csv" && same=yes
PYTHONPATH="$PWD/bench" /usr/bin/env python3 - "$out" "$cores" "$goal" "$same" "$config $*" "$t0" "$t1" <<'PY'
import json, sys
from process_cpu import process_cpu
out, cores, goal, same, args = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5]
wall_d = float(sys.argv[7]) - float(sys.argv[6])

def cpu_of(d):
    return process_cpu(f"{out}/{d}")

i = json.load(open(f"{out}/inprocess/summary.json"))
d = json.load(open(f"{out}/distributed/summary.json"))
u, s = (float(x) for x in open(f"{out}/inprocess.time").read().split()[:2])
cpu_i, wall_i = u + s, i["wall_time_s"]
cpu_d, by_d = cpu_of("distributed")
cpu_f, _ = cpu_of("short")
dist = d["distributed"]; dv = dist["deliveries"]
control = dv["negotiation_messages"] + dv["trajectory_samples"] + dv["command_samples"]
samples = control + dv["frames"]
periods, drones, procs = d["steps"], d["drones"], dist["planner_processes"]
extra = (cpu_d - cpu_f - cpu_i) / samples
floor_wall = cpu_d / cores
allowed = (goal * wall_i * cores - cpu_i - cpu_f) / samples
print(f"{args}: {drones} drones in {procs} planner processes, {periods} control periods, {cores} cores; same trajectories: {same}")
print()
print("| quantity | value |")
print("| --- | --- |")
print(f"| in-process: wall / CPU [s] | {wall_i:.2f} / {cpu_i:.2f} |")
print(f"| distributed: wall (start to end, timed from outside) / CPU [s] (ratio of walls) | {wall_d:.2f} / {cpu_d:.2f} ({wall_d / wall_i:.2f}x) |")
print("| distributed CPU by process [s] | " + ", ".join(f"{k} {v:.2f}" for k, v in sorted(by_d.items())) + " |")
print(f"| fixed cost: the same run for 0.1 s simulated, CPU [s] | {cpu_f:.2f} |")
print(f"| samples (negotiations + trajectories + commands, + frames) | {control} + {dv['frames']} ({samples / periods:.1f} a period, {control / periods / procs:.2f} control samples a planner process and period) |")
print(f"| distributed CPU beyond the in-process run's and the fixed cost, per sample [us] (an upper bound on what a sample costs: everything else the distributed run does is in it) | {1e6 * extra:.0f} |")
print(f"| CPU-bound floor of the distributed wall: CPU / cores [s] (as a ratio) | {floor_wall:.2f} ({floor_wall / wall_i:.2f}x) |")
print(f"| CPU per sample a {goal:g}x goal would leave beyond the in-process run's and the fixed cost, every core busy from start to end [us] | {1e6 * allowed:.0f} |")
print(f"| CPU per drone and control period [ms] (without the fixed cost) | {1e3 * cpu_d / drones / periods:.3f} ({1e3 * (cpu_d - cpu_f) / drones / periods:.3f}) |")
PY
