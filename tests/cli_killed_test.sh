#!/usr/bin/env bash
# SIGKILL mid-run (nothing gets to clean up): every CSV in the run directory still parses, with
# whole rows only, and summary.json is the last checkpoint's, marked incomplete (complete false,
# checkpoint true) with figures up to that moment.
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/r" --set scenario.drones=40 \
  --set sim.duration_s=400 --set solver.threads=1 --set monitor.checkpoint_every_s=1 >"$tmp/log" 2>&1 &
pid=$!
# past a few checkpoints (timeseries.csv: one row per control instant of 0.1 s)
for _ in $(seq 1 300); do
  [ -s "$tmp/r/timeseries.csv" ] && [ "$(wc -l < "$tmp/r/timeseries.csv")" -gt 35 ] && break
  sleep 0.1
done
kill -KILL "$pid"
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" -eq 137 ] || { echo "FAIL: exit $rc, want 137 (killed)"; cat "$tmp/log"; exit 1; }
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/r" --expect-incomplete
sim=$(sed -n 's/.*"sim_time_s": \([0-9.]*\).*/\1/p' "$tmp/r/summary.json" | head -1)
awk -v s="$sim" 'BEGIN { exit !(s >= 3) }' || { echo "FAIL: last checkpoint at $sim s"; exit 1; }
rows=$(($(wc -l < "$tmp/r/trajectories.csv") - 1))
[ $((rows % 40)) -eq 0 ] || { echo "FAIL: $rows trajectory rows: not whole steps of 40 drones"; exit 1; }
echo "ok: killed after $((rows / 40)) steps; files parse; summary incomplete at t = $sim s"
