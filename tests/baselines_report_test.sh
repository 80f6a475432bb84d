#!/usr/bin/env bash
# The baselines comparison in one command, at a small scale: a sweep over cases x algorithms x
# fault settings (the format of configs/sweeps/baselines.yaml) and its report (a table and
# DIR/plots/baselines.png). The shipped sweep itself is validated in full (all 180 runs
# expand) and only its first run is run.
set -u
bin=$1; src=$(cd "$2" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
"$bin" sweep "$src/configs/sweeps/baselines.yaml" --out "$tmp/full" --shard 1/100000 --jobs 1 > "$tmp/full.log" 2>&1 ||
  { echo "FAIL: the shipped baselines sweep"; tail -3 "$tmp/full.log"; fail=1; }
grep -q "sweep of 180 runs" "$tmp/full.log" && echo "ok: configs/sweeps/baselines.yaml has 180 valid runs" || { echo "FAIL: not 180 runs"; fail=1; }
cat > "$tmp/small.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  sim.duration_s: 2
cases:
  headon10: {scenario.name: headon, scenario.drones: 10}
  bottleneck8: {scenario.name: bottleneck, scenario.drones: 8}
grid:
  planner.algorithm: [game, orca, social_force]
vary:
  comm.loss: [0, 0.2]
  comm.delay_s: [0.5]
seeds: [1, 2]
SWEEP
"$bin" sweep "$tmp/small.yaml" --out "$tmp/s" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: small sweep"; exit 1; }
/usr/bin/python3 "$src/scripts/baselines_report.py" "$tmp/s" > "$tmp/report.md" 2> "$tmp/report.err" || { echo "FAIL: report"; cat "$tmp/report.err"; exit 1; }
rows=$(grep -c '^| headon10\|^| bottleneck8' "$tmp/report.md")
[ "$rows" -eq 18 ] && echo "ok: 2 cases x 3 fault settings x 3 algorithms in the report" || { echo "FAIL: $rows rows"; cat "$tmp/report.md"; fail=1; }
[ -s "$tmp/s/plots/baselines.png" ] && echo "ok: the figure" || { echo "FAIL: no figure"; fail=1; }
exit $fail
