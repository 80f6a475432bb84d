#!/usr/bin/env bash
# SIGINT to the launcher mid-run stops every child, exits 1, and leaves a summary marked
# incomplete with every step computed so far; no process and no shared-memory segment of ours
# is left.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
# A failure shows what the run said and how each process ended.
fail() {
  echo "FAIL: $*"; tail -20 "$tmp/log"
  [ -f "$tmp/r/logs/processes.csv" ] && cat "$tmp/r/logs/processes.csv"
  for f in "$tmp"/r/logs/*.log; do [ -f "$f" ] && echo "$(basename "$f"): $(tail -n 1 "$f")"; done
  exit 1
}
shm_list > "$tmp/shm.before"
"$bin" run "$src/configs/headon.yaml" --out "$tmp/r" --set scenario.drones=16 --set sim.duration_s=400 \
  --set swarm.rounds=2 > "$tmp/log" 2>&1 &
launcher=$!
wait_lines "$tmp/r/trajectories.csv" $((16 * 20)) 60
n=$(ours "$tmp" | wc -l)
[ "$n" -ge 19 ] || fail "expected the launcher and 18 children, found $n processes"
kill -INT "$launcher"
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 1 ] || fail "exit $rc, want 1"
s="$tmp/r/summary.json"
grep -q '"complete": false' "$s" || fail "summary not marked incomplete"
steps=$(json_number "$s" steps)
rows=$(($(wc -l < "$tmp/r/trajectories.csv") - 1))
[ "$steps" -gt 0 ] && [ "$rows" -eq $((steps * 16)) ] || fail "$rows rows for $steps steps"
assert_clean "$tmp" "$tmp/shm.before" || fail "something of the run was left"
echo "ok: interrupted after $steps steps, $rows rows kept, summary incomplete, nothing left"
