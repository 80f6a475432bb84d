#!/usr/bin/env bash
# The game against the reactive baselines (planner.algorithm: game | orca | social_force), in
# one run of this script, in-process, fault-free, seed 1, 40 s simulated (SIM_S to change):
#   1. quality on the shipped scenarios (head-on 100 and 200, crossing 200, bottleneck 100):
#      separation between groups, losses of separation below 0.1 m, obstacle events, average speed
#      along the desired direction, mean delay against a lone flight, clipped commands, lane index;
#   2. cost per drone-step of every algorithm at 100, 200 and 1000 drones (head-on; 1000 with
#      scenario.keep_density, so the density is the 100-drone run's).
# Prints Markdown tables. Several minutes (the game at 1000 drones dominates).
#   bash bench/baselines.sh            # COST_ONLY=1: the second table only
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin/dronegame
out=${OUT:-runs/bench/baselines}
sim=${SIM_S:-40}
algorithms=(game orca social_force)
summary() {  # summary DIR NAME ALGORITHM DRONES
  /usr/bin/env python3 - "$@" <<'PY'
import csv, json, sys
d, name, alg, n = sys.argv[1:5]
s = json.load(open(f"{d}/summary.json"))
events = list(csv.DictReader(open(f"{d}/events.csv")))
obst = list(csv.DictReader(open(f"{d}/obstacle_events.csv")))
below = sum(1 for e in events if float(e["min_distance_m"]) < 0.1)
def f(v, fmt="{:.3f}"):
    return "n/a" if v is None else fmt.format(v)
us = 1e6 * s["wall_time_s"] / s["steps"] / int(n)
print(f"| {name} | {alg} | {f(s.get('min_distance_between_groups_m'))} | {below} | {len(obst)} | "
      f"{f(s.get('avg_speed_desired_mps'))} | {f(s.get('mean_delay_s'), '{:.2f}')} | "
      f"{s['solver']['clipped_drone_steps']} | {f(s.get('lane_index_at_crossings'), '{:.2f}')} | {us:.1f} |")
PY
}
if [ -z "${COST_ONLY:-}" ]; then
  echo "| scenario | algorithm | min distance between groups [m] | losses of separation < 0.1 m | obstacle events | avg speed along desired [m/s] | mean delay [s] | clipped drone-steps | lane index at crossings | whole run, wall us per drone-step |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  for sc in "headon100 configs/headon.yaml 100" "headon200 configs/headon.yaml 200" \
            "crossing200 configs/crossing.yaml 200" "bottleneck100 configs/bottleneck.yaml 100"; do
    set -- $sc
    for alg in "${algorithms[@]}"; do
      $bin run "$2" --inprocess --out "$out/$1_$alg" --replace --set scenario.drones="$3" \
        --set sim.duration_s="$sim" --set planner.algorithm="$alg" --set monitor.separation_m=0.1 > /dev/null 2>&1
      summary "$out/$1_$alg" "$1" "$alg" "$3"
    done
  done
  echo
fi
echo "Cost per drone-step [us]: planning (the period's negotiation, solver.csv solve_s) / the whole run (outputs and metrics included)."
echo
echo "| algorithm | 100 drones | 200 | 1000 (density kept) |"
echo "| --- | --- | --- | --- |"
for alg in "${algorithms[@]}"; do
  row="| $alg"
  for n in 100 200 1000; do
    extra=(); [ "$n" -eq 1000 ] && extra=(--set scenario.keep_density=true)
    $bin run configs/headon.yaml --inprocess --out "$out/cost_${alg}_$n" --replace --set scenario.drones="$n" \
      --set sim.duration_s="$sim" --set planner.algorithm="$alg" "${extra[@]}" > /dev/null 2>&1
    us=$(/usr/bin/env python3 - "$out/cost_${alg}_$n" "$n" <<'PY'
import csv, json, sys
d, n = sys.argv[1], int(sys.argv[2])
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/solver.csv")))
plan = sum(float(r["solve_s"]) for r in rows) / len(rows)
print(f"{1e6 * plan / n:.1f} / {1e6 * s['wall_time_s'] / s['steps'] / n:.1f}")
PY
)
    row="$row | $us"
  done
  echo "$row |"
done
