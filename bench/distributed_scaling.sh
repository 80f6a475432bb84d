#!/usr/bin/env bash
# Cost of the distributed simulator against the in-process run, head-on scenario (T = 5,
# h = 0.1, control period 0.1), for each drone count given (default 10 25 50 100 200). Prints a
# Markdown table: startup until all matched, wall and CPU seconds per simulated second, DDS
# deliveries per control period (control samples: trajectories, negotiations, commands, frames), distributed / in-process wall time for the same run (same
# swarm.rounds in both), and whether the two wrote the same trajectories.
#   bash bench/distributed_scaling.sh [N ...]
# Environment: BIN (the dronegame binary, default build/bin/dronegame: e.g. an older build to
# compare), METHOD (solver.method, default newton), ROUNDS (swarm.rounds, default 2),
# DURATION (simulated seconds, default 40),
# PER_PROCESS_ABOVE_100 (drones per planner process beyond 100 drones, default 50), OUT,
# FOREIGN=1: a Cyclone DDS reader of every topic (build/bin/cyclone_peer) on the run's domain,
# started before each distributed run (the run then takes a fixed free domain from 100 down).
set -euo pipefail
cd "$(dirname "$0")/.."
. tests/dist_lib.sh  # free_domain, wait_peer_ready
bin=${BIN:-build/bin/dronegame}
out=${OUT:-runs/bench_distributed}
rounds=${ROUNDS:-2}
method=${METHOD:-newton}
duration=${DURATION:-40}
big=${PER_PROCESS_ABOVE_100:-50}
foreign=${FOREIGN:-0}
peer_pid=
# The foreign reader of a run, if any: stopped after the run, and on exit.
stop_peer() { if [ -n "$peer_pid" ]; then kill "$peer_pid" 2>/dev/null || true; wait "$peer_pid" || true; peer_pid=; fi; }
trap stop_peer EXIT
counts=("$@"); [ ${#counts[@]} -eq 0 ] && counts=(10 25 50 100 200)
echo "Head-on, solver.method=$method, swarm.rounds=$rounds, $duration s simulated; machine: $(nproc) cores$([ "$foreign" = 1 ] && echo "; a Cyclone DDS reader of every topic on the domain from before the start")"
echo
echo "| drones | planner processes | startup [s] | wall / sim s | CPU s / sim s | DDS deliveries / period | distributed wall [s] | in-process wall [s] | ratio | same trajectories | min distance [m] | avg speed along desired [m/s] |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for n in "${counts[@]}"; do
  per=1; [ "$n" -gt 100 ] && per=$big
  set -- --set scenario.drones="$n" --set sim.duration_s="$duration" --set swarm.rounds="$rounds" \
    --set solver.method="$method"
  $bin run configs/headon.yaml --inprocess --out "$out/inprocess_$n" --replace "$@" >/dev/null 2>&1
  if [ "$foreign" = 1 ]; then
    domain=$(free_domain 100 80)
    build/bin/cyclone_peer read --domain "$domain" --seconds 3600 > "$out/foreign_$n.log" 2>&1 &
    peer_pid=$!
    wait_peer_ready "$out/foreign_$n.log" >&2
    set -- "$@" --set swarm.domain="$domain"
  fi
  t0=$(date +%s.%N)
  rc=0
  $bin run configs/headon.yaml --out "$out/distributed_$n" --replace "$@" \
    --set swarm.drones_per_process="$per" >"$out/distributed_$n.out" 2>"$out/distributed_$n.log" || rc=$?
  if [ "$rc" -ne 0 ]; then
    # Kept apart: the next pass of the same count overwrites the run and its log.
    kept=$out/failed_${n}_$(date +%Y%m%d-%H%M%S)
    mkdir -p "$kept" && cp -r "$out/distributed_$n.log" "$out/distributed_$n.out" "$out/distributed_$n/logs" "$kept/" 2>/dev/null || true
    echo "| $n | run failed (exit $rc): see $kept |"
    stop_peer
    continue
  fi
  t1=$(date +%s.%N)
  stop_peer
  same=no; cmp -s "$out/inprocess_$n/trajectories.csv" "$out/distributed_$n/trajectories.csv" && same=yes
  PYTHONPATH="$PWD/bench" /usr/bin/env python3 - "$out" "$n" "$t0" "$t1" "$same" <<'PY'
import json, sys
from process_cpu import process_cpu
out, n, t0, t1, same = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
d = json.load(open(f"{out}/distributed_{n}/summary.json"))
r = json.load(open(f"{out}/inprocess_{n}/summary.json"))
cpu, _ = process_cpu(f"{out}/distributed_{n}")
dist = d["distributed"]; dv = dist["deliveries"]
sim = d["sim_time_s"]; steps = d["steps"]; wall = t1 - t0
# Samples: a planner process's trajectories and commands come in one sample per message
# (trajectory_samples, command_samples); builds before 2026-12-17 sent one per drone, and before
# 2026-12-16 commands to the monitor too.
deliveries = (dv.get("trajectory_samples", dv["trajectories_to_world"]) + dv["negotiation_messages"]
              + dv.get("command_samples", dv["commands_to_world"])
              + dv.get("commands_to_monitor", 0) + dv["frames"]) / steps
startup = dist["startup_s"]
print(f"| {n} | {dist['planner_processes']} | {startup:.1f} | {(wall - startup) / sim:.3f} | {cpu / sim:.2f} | "
      f"{deliveries:.0f} | {wall:.1f} | {r['wall_time_s']:.1f} | {wall / r['wall_time_s']:.2f} | "
      f"{same} | {d['min_distance_m']:.3f} | {d['avg_speed_desired_mps']:.4f} |")
PY
done
