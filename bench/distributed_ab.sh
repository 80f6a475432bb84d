#!/usr/bin/env bash
# Two builds (or one build with two settings) on the same distributed run, alternated: wall
# time, startup and the CPU of each kind of process (DIR/logs/processes.csv), per run and as
# each side's median. A distributed run's wall and CPU vary by 10-20% from one run to the next
# on this machine, so a change is judged by alternated runs, not by one of each. Made for the
# QoS and protocol changes of issue 13 (docs/performance.md).
#
#   BEFORE=/tmp/old/bin/dronegame bash bench/distributed_ab.sh      # the main job, 3 each
#   N=4 BEFORE=... bash bench/distributed_ab.sh configs/headon.yaml --set scenario.drones=200 \
#       --set swarm.drones_per_process=50 --set swarm.rounds=exact
#   BEFORE=build/bin/dronegame BEFORE_SET="swarm.rounds=exact" bash bench/distributed_ab.sh
#                             # one build, two settings (space-separated KEY=VALUE per side)
# A build is a bin directory with its share/ beside it (share/dronegame/dds/ holds the QoS
# profiles), e.g. a copy of build/bin and build/share. Prints a Markdown table.
set -euo pipefail
ab_repo=$(cd "$(dirname "$0")/.." && pwd)
source "$ab_repo/bench/ab_lib.sh"
n=${N:-3}
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "distributed_ab.sh: N must be a positive integer (got '$n')" >&2; exit 2; }
ab_setup distributed_ab.sh "$ab_repo/runs/bench/distributed_ab" 1 "$ab_repo/configs/headon.yaml" -- "$@"


echo "side 0: $(ab_label 0)"
echo "side 1: $(ab_label 1)"
echo "run: $ab_config ${ab_args[*]+"${ab_args[*]}"}; $n alternated runs each"
echo
echo "| side | pass | exit | wall [s] | startup [s] | CPU all [s] | world [s] | planners [s] | monitor [s] |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
rows=$ab_out/rows.tsv
: > "$rows"
for pass in $(seq 1 "$n"); do
  for q in 0 1; do
    ab_command "$q" distributed
    t0=$(date +%s.%N)
    rc=0
    "${ab_cmd[@]}" > "$ab_out/log.$q" 2>&1 || rc=$?
    t1=$(date +%s.%N)
    PYTHONPATH="$ab_repo/bench" /usr/bin/env python3 - "$ab_out/run.$q" "$q" "$pass" "$rc" "$t0" "$t1" "$rows" <<'PY'
import json, sys
from process_cpu import process_cpu
run, q, p, rc, t0, t1, rows = sys.argv[1:]
wall = float(t1) - float(t0)
try:
    total, cpu = process_cpu(run)
    cpu["all"] = total
except (OSError, KeyError, ValueError):
    cpu = None
startup = None
try:
    with open(run + "/summary.json") as f:
        startup = json.load(f)["distributed"]["startup_s"]
except (OSError, KeyError, ValueError, TypeError):
    pass
fmt = lambda x: "-" if x is None else f"{x:.2f}"
c = cpu or {}
print(f"| {q} | {p} | {rc} | {wall:.1f} | {fmt(startup)} | {fmt(c.get('all'))} | {fmt(c.get('world'))} | {fmt(c.get('planners'))} | {fmt(c.get('monitor'))} |")
if rc == "0" and cpu is not None:
    with open(rows, "a") as f:
        f.write("\t".join([q, f"{wall}", f"{startup if startup is not None else 'nan'}"] + [f"{cpu[k]}" for k in ("all", "world", "planners", "monitor")]) + "\n")
PY
  done
done
echo
/usr/bin/env python3 - "$rows" <<'PY'
import statistics, sys
by = {"0": [], "1": []}
for line in open(sys.argv[1]):
    f = line.rstrip("\n").split("\t")
    by[f[0]].append([float(x) for x in f[1:]])
print("| side | runs | median wall [s] | median startup [s] | median CPU all [s] | world [s] | planners [s] | monitor [s] |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for q in ("0", "1"):
    rs = by[q]
    if not rs:
        print(f"| {q} | 0 | no completed run |"); continue
    med = [statistics.median(col) for col in zip(*rs)]
    print(f"| {q} | {len(rs)} | " + " | ".join(f"{m:.2f}" for m in med) + " |")
PY
ab_compare_trajectories
