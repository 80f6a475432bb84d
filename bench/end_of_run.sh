#!/usr/bin/env bash
# How often the end of a distributed run fails: N short runs of the main job's shape (100
# planner processes, head-on, 3 s simulated) with a 1 s participant lease instead of 10 s, so
# that the lease timers whose race with an announced removal aborts a peer (Fast DDS 2.9.1,
# PDP.cpp:1140; docs/distributed.md "How a process ends") fire ten times as often. With BEFORE
# (another build's dronegame, its share/ next to its bin/) the two builds alternate, run by run.
# Prints a Markdown table: runs, failed runs, the failed processes and how they ended (from
# DIR/logs/processes.csv), median wall time.
#   bash bench/end_of_run.sh
#   N=20 BEFORE=/tmp/old/build/bin/dronegame bash bench/end_of_run.sh
# Environment: N (runs per build, default 10), DRONES (default 100), DURATION (simulated s,
# default 3), BIN (this build's dronegame), OUT (default runs/bench/end_of_run).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/bin/dronegame}
out=${OUT:-runs/bench/end_of_run}
n=${N:-10}
drones=${DRONES:-100}
duration=${DURATION:-3}
mkdir -p "$out"
builds=(this); [ -n "${BEFORE:-}" ] && builds+=(before)
binary() { if [ "$1" = before ]; then echo "$BEFORE"; else echo "$bin"; fi; }
for b in "${builds[@]}"; do
  # Each build's own default profile, the lease and its announcements shortened.
  profile=$(dirname "$(binary "$b")")/../share/dronegame/dds/loopback.xml
  [ -f "$profile" ] || { echo "end_of_run.sh: no $profile (a build's share/ must be next to its bin/)" >&2; exit 2; }
  sed 's#<leaseDuration><sec>10</sec></leaseDuration>#<leaseDuration><sec>1</sec></leaseDuration>#;
       s#<leaseAnnouncement><sec>3</sec></leaseAnnouncement>#<leaseAnnouncement><sec>0</sec><nanosec>300000000</nanosec></leaseAnnouncement>#' \
    "$profile" > "$out/lease1_$b.xml"
  grep -q '<leaseDuration><sec>1</sec>' "$out/lease1_$b.xml" || { echo "end_of_run.sh: $profile has no 10 s lease to shorten" >&2; exit 2; }
  : > "$out/results_$b.txt"
done
for i in $(seq 1 "$n"); do
  for b in "${builds[@]}"; do
    dir=$out/run_$b
    t0=$(date +%s.%N)
    rc=0
    "$(binary "$b")" run configs/headon.yaml --out "$dir" --replace --set scenario.drones="$drones" \
      --set sim.duration_s="$duration" --set swarm.dds_profile="$out/lease1_$b.xml" > "$out/run_$b.log" 2>&1 || rc=$?
    t1=$(date +%s.%N)
    failed=$(tail -n +2 "$dir/logs/processes.csv" | awk -F, '$3 != "exit code 0" && $3 != "running" {printf "%s %s; ", $1, $3}')
    echo "$rc|$(echo "$t1 - $t0" | bc)|$failed" >> "$out/results_$b.txt"
  done
done
echo "$n runs per build, $drones drones in $drones planner processes, $duration s simulated, 1 s lease; machine: $(nproc) cores"
echo
echo "| build | runs | failed runs | failed processes (how they ended) | median wall [s] |"
echo "| --- | --- | --- | --- | --- |"
for b in "${builds[@]}"; do
  /usr/bin/env python3 - "$out/results_$b.txt" "$([ "$b" = before ] && echo "BEFORE ($BEFORE)" || echo "this build")" <<'PY'
import statistics, sys
rows = [l.rstrip("\n").split("|", 2) for l in open(sys.argv[1]) if l.strip()]
failed = [r for r in rows if r[0] != "0"]
how = "; ".join(f"exit {r[0]}: {r[2].strip('; ')}" for r in failed) or "-"
wall = statistics.median(float(r[1]) for r in rows)
print(f"| {sys.argv[2]} | {len(rows)} | {len(failed)} | {how} | {wall:.1f} |")
PY
done
