#!/usr/bin/env bash
# SIGINT to the launcher mid-run stops every child, exits 1, and leaves a summary marked
# incomplete with every step computed so far; no process and no shared-memory segment of ours
# is left.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
"$bin" run "$src/configs/headon.yaml" --out "$tmp/r" --set scenario.drones=16 --set sim.duration_s=400 \
  --set swarm.rounds=2 > "$tmp/log" 2>&1 &
launcher=$!
wait_lines "$tmp/r/trajectories.csv" $((16 * 20)) 60
n=$(ours "$tmp" | wc -l)
[ "$n" -ge 19 ] || { echo "FAIL: expected the launcher and 18 children, found $n processes"; exit 1; }
kill -INT "$launcher"
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 1 ] || { echo "FAIL: exit $rc, want 1"; cat "$tmp/log"; exit 1; }
s="$tmp/r/summary.json"
grep -q '"complete": false' "$s" || { echo "FAIL: summary not marked incomplete"; exit 1; }
steps=$(json_number "$s" steps)
rows=$(($(wc -l < "$tmp/r/trajectories.csv") - 1))
[ "$steps" -gt 0 ] && [ "$rows" -eq $((steps * 16)) ] || { echo "FAIL: $rows rows for $steps steps"; exit 1; }
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: interrupted after $steps steps, $rows rows kept, summary incomplete, nothing left"
