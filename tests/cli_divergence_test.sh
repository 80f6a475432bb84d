#!/usr/bin/env bash
# Relaxation 0.5 on the one-on-one scenario diverges: no NaN or inf anywhere in the outputs, and
# the summary counts the diverged steps.
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/r" \
  --set solver.method=paper --set solver.relaxation=0.5 --set solver.retries=0 >/dev/null
if grep -qiE 'nan|inf' "$tmp"/r/*.csv "$tmp"/r/summary.json; then
  echo "FAIL: non-finite values in the outputs:"; grep -iE -m3 'nan|inf' "$tmp"/r/*.csv "$tmp"/r/summary.json; exit 1
fi
diverged=$(sed -n 's/.*"diverged_steps": \([0-9]*\).*/\1/p' "$tmp/r/summary.json")
[ -n "$diverged" ] && [ "$diverged" -gt 0 ] || { echo "FAIL: diverged_steps=$diverged"; cat "$tmp/r/summary.json"; exit 1; }
grep -q '"complete": true' "$tmp/r/summary.json"
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/r" > /dev/null  # every file still parses
echo "ok: $diverged diverged steps counted, outputs finite"
# A reactive planner whose every command is not finite (a social-force range of 1e9 m) flies
# constant velocity at every step: the run completes, and its console line says so.
line=$("$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/sf" --set planner.algorithm=social_force \
  --set social_force.radius_m=1e9 --set sim.duration_s=2 2>/dev/null | tail -n 1)
grep -q "; 20 steps with a drone flying a fallback" <<<"$line" || { echo "FAIL: no fallback note: $line"; exit 1; }
# (and says how many drones crossed, and a reactive planner's clipped commands, not solver counts)
grep -qE "; [0-9]+ of 2 drones crossed their plane; social_force: [0-9]+ drone-steps clipped" <<<"$line" ||
  { echo "FAIL: no crossings or clipped counts: $line"; exit 1; }
grep -q '"fallback_steps": 20' "$tmp/sf/summary.json"
echo "ok: a run of fallbacks says so on the console"
