#!/usr/bin/env bash
# A run stopped mid-way keeps what it computed.
# SIGINT: the run stops, exits 1, and leaves a summary marked incomplete with every step computed
# so far in trajectories.csv.
# SIGKILL (nothing gets to clean up): every CSV still parses, with whole rows only, and
# summary.json is the last checkpoint's, marked incomplete (complete false, checkpoint true).
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# starts a long 40-drone run into $tmp/$1 and waits until $1/$2 has more than $3 lines
start() {
  "$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/$1" --set scenario.drones=40 \
    --set sim.duration_s=400 --set solver.threads=1 --set monitor.checkpoint_every_s=1 >"$tmp/$1.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 300); do
    [ -s "$tmp/$1/$2" ] && [ "$(wc -l < "$tmp/$1/$2")" -gt "$3" ] && return 0
    sleep 0.1
  done
}
stop() {  # sends $1 and expects exit code $2
  kill "-$1" "$pid"
  set +e; wait "$pid" 2>/dev/null; rc=$?; set -e
  [ "$rc" -eq "$2" ] || { echo "FAIL: SIG$1: exit $rc, want $2"; exit 1; }
}

start int trajectories.csv 200
stop INT 1
grep -q '"complete": false' "$tmp/int/summary.json" || { echo "FAIL: summary not incomplete"; exit 1; }
steps=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$tmp/int/summary.json")
rows=$(($(wc -l < "$tmp/int/trajectories.csv") - 1))
[ "$rows" -eq $((steps * 40)) ] || { echo "FAIL: $rows rows for $steps steps"; exit 1; }
[ "$steps" -gt 0 ] && [ "$steps" -lt 4000 ]
echo "ok: interrupted after $steps steps, summary incomplete, $rows rows kept"

# past a few checkpoints (timeseries.csv: one row per control instant of 0.1 s)
start kill timeseries.csv 35
stop KILL 137
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/kill" --expect-incomplete
sim=$(sed -n 's/.*"sim_time_s": \([0-9.]*\).*/\1/p' "$tmp/kill/summary.json" | head -1)
awk -v s="$sim" 'BEGIN { exit !(s >= 3) }' || { echo "FAIL: last checkpoint at $sim s"; exit 1; }
rows=$(($(wc -l < "$tmp/kill/trajectories.csv") - 1))
[ $((rows % 40)) -eq 0 ] || { echo "FAIL: $rows trajectory rows: not whole steps of 40 drones"; exit 1; }
echo "ok: killed after $((rows / 40)) steps; files parse; summary incomplete at t = $sim s"
