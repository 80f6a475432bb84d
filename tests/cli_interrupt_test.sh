#!/usr/bin/env bash
# SIGINT mid-run: the run stops, exits 1, and leaves a summary marked incomplete with every step
# computed so far in trajectories.csv.
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/r" --set scenario.drones=40 \
  --set sim.duration_s=400 --set solver.threads=1 >"$tmp/log" 2>&1 &
pid=$!
for _ in $(seq 1 100); do
  [ -s "$tmp/r/trajectories.csv" ] && [ "$(wc -l < "$tmp/r/trajectories.csv")" -gt 200 ] && break
  sleep 0.1
done
kill -INT "$pid"
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" -eq 1 ] || { echo "FAIL: exit $rc, want 1"; cat "$tmp/log"; exit 1; }
grep -q '"complete": false' "$tmp/r/summary.json" || { echo "FAIL: summary not incomplete"; exit 1; }
steps=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$tmp/r/summary.json")
rows=$(($(wc -l < "$tmp/r/trajectories.csv") - 1))
[ "$rows" -eq $((steps * 40)) ] || { echo "FAIL: $rows rows for $steps steps"; exit 1; }
[ "$steps" -gt 0 ] && [ "$steps" -lt 4000 ]
echo "ok: interrupted after $steps steps, summary incomplete, $rows rows kept"
