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
# Another planner.algorithm is a row of its own (constant_velocity's runs were left out with no
# word), and another swept key is refused (runs of two speeds were averaged as seeds).
cat > "$tmp/other.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  sim.duration_s: 1
cases:
  headon6: {scenario.name: headon, scenario.drones: 6}
grid:
  planner.algorithm: [game, constant_velocity]
seeds: [1, 2]
SWEEP
"$bin" sweep "$tmp/other.yaml" --out "$tmp/o" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the sweep of two algorithms"; fail=1; }
/usr/bin/python3 "$src/scripts/baselines_report.py" "$tmp/o" > "$tmp/o.md" 2> "$tmp/o.err" &&
  grep -q "^| headon6 | fault-free | game | 2 |" "$tmp/o.md" && grep -q "^| headon6 | fault-free | constant_velocity | 2 |" "$tmp/o.md" &&
  echo "ok: another algorithm is a row of its own" || { echo "FAIL: another algorithm"; cat "$tmp/o.md" "$tmp/o.err"; fail=1; }
grep -q "losses of separation < 0.1 m" "$tmp/o.md" || { echo "FAIL: the threshold is not the runs'"; head -1 "$tmp/o.md"; fail=1; }
sed '/^seeds/i\  game.v0_mps: [1.0, 1.5]' "$tmp/other.yaml" > "$tmp/wide.yaml"
"$bin" sweep "$tmp/wide.yaml" --out "$tmp/w" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the sweep of drones"; fail=1; }
rc=0; /usr/bin/python3 "$src/scripts/baselines_report.py" "$tmp/w" > "$tmp/w.md" 2> "$tmp/w.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "swept game.v0_mps, which the baselines report does not tell apart" "$tmp/w.err" &&
  echo "ok: another swept key refused" || { echo "FAIL: another swept key: exit $rc"; cat "$tmp/w.err"; fail=1; }
exit $fail
