#!/usr/bin/env bash
# In-process cost of the head-on scenario (T = 5, h = 0.1, control period 0.1, 40 s simulated,
# the exact joint solve: swarm.rounds=exact)
# for each drone count given (default 100 200): wall time, simulated seconds per wall second,
# mean solver iterations per control step, cost per drone-step. Prints a Markdown table.
#   bash bench/headon_scaling.sh [N ...]
# METHOD: solver.method (default: the config's, newton; METHOD=paper for docs/performance.md's
# "Before issue 11" table).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin/dronegame
out=${OUT:-runs/bench}
counts=("$@"); [ ${#counts[@]} -eq 0 ] && counts=(100 200)
echo "| drones | wall [s] | sim s / wall s | mean iterations / step | unconverged steps | ms per step | us per drone-step | min distance [m] | avg speed along desired [m/s] |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for n in "${counts[@]}"; do
  $bin run configs/headon.yaml --inprocess --out "$out/headon_$n" --replace --set scenario.drones="$n" \
    --set sim.duration_s=40 --set swarm.rounds=exact ${METHOD:+--set solver.method="$METHOD"} >/dev/null 2>&1
  /usr/bin/env python3 - "$out/headon_$n/summary.json" "$n" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); n = int(sys.argv[2])
steps = s["steps"]; w = s["wall_time_s"]
print(f"| {n} | {w:.1f} | {s['sim_seconds_per_wall_second']:.2f} | {s['solver']['mean_iterations']:.1f} | "
      f"{s['solver']['unconverged_steps']} | {1e3*w/steps:.1f} | {1e6*w/steps/n:.0f} | {s['min_distance_m']:.3f} | {s['avg_speed_desired_mps']:.3f} |")
PY
done
