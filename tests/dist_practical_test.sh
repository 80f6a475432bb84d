#!/usr/bin/env bash
# Practical mode: a 20-drone head-on run with 3 negotiation rounds per control period completes,
# its min_distance_m and avg_speed_desired_mps are within 10% of the in-process reference (the
# exact joint solve), and it writes the same trajectories as the in-process run in the same mode.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
set -- --set scenario.drones=20 --set sim.duration_s=16
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/ref" "$@" --set swarm.rounds=exact > "$tmp/ref.log" 2>&1
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/ref3" "$@" --set swarm.rounds=3 > "$tmp/ref3.log" 2>&1
"$bin" run "$src/configs/headon.yaml" --out "$tmp/dist" --set swarm.rounds=3 "$@" > "$tmp/dist.log" 2>&1 ||
  { echo "FAIL: distributed run exited $?"; cat "$tmp/dist.log"; exit 1; }
grep -q '"complete": true' "$tmp/dist/summary.json"
for key in min_distance_m avg_speed_desired_mps; do
  ref=$(json_number "$tmp/ref/summary.json" $key)
  got=$(json_number "$tmp/dist/summary.json" $key)
  awk -v r="$ref" -v g="$got" -v k=$key 'BEGIN {
    d = (g - r) / r; if (d < 0) d = -d
    printf "%s: in-process %.6g, distributed (3 rounds) %.6g, relative difference %.4f\n", k, r, g, d
    exit !(d <= 0.10) }' || { echo "FAIL: $key off by more than 10%"; exit 1; }
done
rows=$(($(wc -l < "$tmp/dist/trajectories.csv") - 1))
[ "$rows" -eq $((160 * 20)) ] || { echo "FAIL: $rows trajectory rows"; exit 1; }
same_bytes "$tmp/ref3/trajectories.csv" "$tmp/dist/trajectories.csv" "trajectories.csv"
same_bytes <(cut -d, -f1-8,10-11,14- "$tmp/ref3/solver.csv") <(cut -d, -f1-8,10-11,14- "$tmp/dist/solver.csv") "solver.csv"
echo "ok: practical mode within 10% of the exact in-process run, equal to the in-process practical mode"
