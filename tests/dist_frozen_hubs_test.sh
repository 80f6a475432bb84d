#!/usr/bin/env bash
# The world and the monitor both stopped from outside (SIGSTOP) mid-run: nobody else would end
# the run (the planners wait for the world, the world's peers for it), so the launcher fails it
# once they have been stopped for longer than the monitor's frame timeout plus 10 s (70 s at the
# default planner_timeout_s), names them, stops every child (SIGKILL for the stopped ones), exits
# 3 and leaves the files the monitor had written, the stop reason in logs/stop_reason.txt. With
# both stopped it had waited for ever (checked by hand until 2026-12-18). About 80 s.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
"$bin" run "$src/configs/headon.yaml" --out "$tmp/r" --set scenario.drones=4 --set sim.duration_s=4000 \
  > "$tmp/log" 2>&1 &
launcher=$!
wait_lines "$tmp/r/trajectories.csv" 40 60
world=$(pgrep -f -- "dronegame-world --config $tmp/r/config.yaml" | head -1)
monitor=$(pgrep -f -- "dronegame-monitor --config $tmp/r/config.yaml" | head -1)
[ -n "$world" ] && [ -n "$monitor" ] || { echo "FAIL: world or monitor not found"; exit 1; }
t0=$SECONDS
kill -STOP "$world" "$monitor"
rc=0
wait "$launcher" || rc=$?
took=$((SECONDS - t0))
fail() { echo "FAIL: $*"; tail -5 "$tmp/log"; exit 1; }
[ "$rc" -eq 3 ] || fail "exit $rc, want 3"
[ "$took" -ge 70 ] && [ "$took" -le 100 ] || fail "ended $took s after the stop, want 70-100 s"
grep -q "dronegame: the \(world\|monitor\) process was stopped from outside (SIGSTOP) for more than 70 s" "$tmp/log" ||
  fail "the launcher does not name the stopped process"
grep -q "stopped from outside (SIGSTOP) for more than 70 s" "$tmp/r/logs/stop_reason.txt" || fail "no stop reason"
[ "$(wc -l < "$tmp/r/trajectories.csv")" -gt 40 ] || fail "the trajectories written are gone"
grep -q '"complete": false' "$tmp/r/summary.json" || fail "the summary is not marked incomplete"
for _ in $(seq 1 50); do [ -z "$(ours "$tmp/r")" ] && break; sleep 0.1; done
assert_clean "$tmp" "$tmp/shm.before" || fail "something of the run was left"
echo "ok: the world and the monitor stopped from outside: the run failed after $took s, exit 3, files kept"
