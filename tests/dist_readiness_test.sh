#!/usr/bin/env bash
# A run whose members do not all come ends at the readiness barrier, and the user is told who is
# missing: the world's "not ready: planner-1", after swarm.startup_timeout_s, not a monitor
# failure (the monitor, started first, waits longer than the world for that reason). Planner 1
# never comes (the world makes its endpoints without it after half the timeout): the launcher runs from a copy of the build whose dronegame-planner sleeps for
# process 1 and is the real planner for the others. Every process is stopped after.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
wrapped_build "$tmp" "$bin" <<'SCRIPT'
case "$*" in
  *"--process 1") exec sleep 300 ;;
esac
exec "$REAL/dronegame-planner" "$@"
SCRIPT
wrapped_run_fails_readiness "$tmp" "$src"
grep -q "the world process failed" "$tmp/run.log" ||
  { echo "FAIL: the launcher did not name the world's failure"; cat "$tmp/run.log"; exit 1; }
# (under load planner-0 may not have announced itself within the timeout either)
grep -q "not ready: \(planner-0, \)\{0,1\}planner-1 (never heard from)" "$tmp/run.log" ||
  { echo "FAIL: the user is not told that planner-1 is missing"; cat "$tmp/run.log"; exit 1; }
grep -q "not ready: .*planner-1" "$tmp/run/logs/world.log" ||
  { echo "FAIL: the world's log does not name planner-1"; cat "$tmp/run/logs/world.log"; exit 1; }
# The world waited half the timeout for planner-1's participant before it made its endpoints
# (world_main.cc), then made them for the members there; the barrier still gave up
# startup_timeout_s after the world's start, not that long after the wait.
grep -q "^world: [12] of 3 members not discovered within 3 s (first: planner-[01]); making the endpoints without them" \
  "$tmp/run/logs/world.log" ||
  { echo "FAIL: the world's log does not say whom it made its endpoints without"; cat "$tmp/run/logs/world.log"; exit 1; }
gave_up=$(sed -n "s/.*readiness barrier timed out \([0-9.]*\) s after the world's start.*/\1/p" "$tmp/run/logs/world.log" | head -1)
awk -v t="$gave_up" 'BEGIN { exit !(t >= 6 && t < 7) }' ||
  { echo "FAIL: the barrier gave up ${gave_up:-never} s after the world's start, want 6 (+ a poll)"; cat "$tmp/run/logs/world.log"; exit 1; }
if grep -q "the monitor process failed" "$tmp/run.log"; then
  echo "FAIL: the monitor was blamed"; cat "$tmp/run.log"; exit 1
fi
grep -q '"complete": false' "$tmp/run/summary.json" || { echo "FAIL: the summary is not marked incomplete"; exit 1; }
# and the summary says why (the monitor, stopped by the launcher, is told)
grep -q '"stop_reason": "the world process failed (exit code 3); its log ends: .*not ready: .*planner-1' "$tmp/run/summary.json" ||
  { echo "FAIL: the summary does not say why the run stopped"; grep stop_reason "$tmp/run/summary.json"; exit 1; }
echo "ok: a member that never comes is named by the world ($(grep -o 'not ready: [^;]*' "$tmp/run/logs/world.log" | head -1))"
# A monitor started by hand whose members never come (no launcher to stop it): exit 3, and its
# summary's failure names them (it was "", as for a run that ended normally).
"$bin" check "$src/configs/headon.yaml" --set scenario.drones=2 --set swarm.startup_timeout_s=2 > "$tmp/alone.yaml"
rc=0
hold_domain 59 50
"$(dirname "$bin")/dronegame-monitor" --config "$tmp/alone.yaml" --domain "$held_domain" \
  --profile "$(dirname "$bin")/../share/dronegame/dds/loopback.xml" --out "$tmp/alone" > "$tmp/alone.log" 2>&1 || rc=$?
[ "$rc" -eq 3 ] || { echo "FAIL: a monitor alone exited $rc, want 3"; cat "$tmp/alone.log"; exit 1; }
grep -q '"failure": "not ready within 7 s: world (not announced), planner-0 (not announced), planner-1 (not announced)"' \
  "$tmp/alone/summary.json" || { echo "FAIL: the monitor's summary does not say who never came"; grep failure "$tmp/alone/summary.json"; exit 1; }
echo "ok: a monitor alone says who never came, in its summary"
# A world alone (by hand: no launcher either) discovers nobody at all, the sign of a profile that
# does not reach the other hosts: its failure says so (it said only "never heard from").
rc=0
hold_domain 59 50
"$(dirname "$bin")/dronegame-world" --config "$tmp/alone.yaml" --domain "$held_domain" \
  --profile "$(dirname "$bin")/../share/dronegame/dds/loopback.xml" > "$tmp/alone_world.log" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && grep -q "never heard from) (no other participant discovered at all: across hosts, --profile must be" "$tmp/alone_world.log" ||
  { echo "FAIL: a world alone: exit $rc, no hint at the profile"; cat "$tmp/alone_world.log"; exit 1; }
echo "ok: a world that discovered nobody points at the profile"
# Started by hand, a planner process that is ready when the barrier fails (its peer planner-1
# never came) is sent `end` and exits 0 at once: it waited startup_timeout_s + 30 s for the
# world's first message, holding its ports (a host's planners could not be started again).
"$bin" check "$src/configs/headon.yaml" --set scenario.drones=4 --set swarm.drones_per_process=2 \
  --set swarm.startup_timeout_s=4 > "$tmp/hand.yaml"
hold_domain 59 50; d=$held_domain; prof="$(dirname "$bin")/../share/dronegame/dds/loopback.xml"
"$(dirname "$bin")/dronegame-monitor" --config "$tmp/hand.yaml" --domain "$d" --profile "$prof" --out "$tmp/hand" \
  > "$tmp/hand_monitor.log" 2>&1 &
monitor_pid=$!
"$(dirname "$bin")/dronegame-world" --config "$tmp/hand.yaml" --domain "$d" --profile "$prof" > "$tmp/hand_world.log" 2>&1 &
world_pid=$!
"$(dirname "$bin")/dronegame-planner" --config "$tmp/hand.yaml" --domain "$d" --profile "$prof" \
  --process 0 > "$tmp/hand_planner.log" 2>&1 &
planner_pid=$!
rc=0; wait "$world_pid" || rc=$?
world_end=$SECONDS
prc=0; wait "$planner_pid" || prc=$?
after=$((SECONDS - world_end))
wait "$monitor_pid" || true
[ "$rc" -eq 3 ] && [ "$prc" -eq 0 ] && [ "$after" -le 8 ] ||
  { echo "FAIL: by hand, the barrier failed (world exit $rc): the ready planner exited $prc, $after s after the world"; cat "$tmp/hand_planner.log"; exit 1; }
echo "ok: by hand, a ready planner process ends with the failed barrier (sent end)"
# The world or the monitor stopped from outside (SIGSTOP) before it is ready: the run is ended
# by the one that waits for it and can name it (the world names the monitor; the monitor, the
# world), never by a planner (they wait 10 s longer than the world), and the launcher says
# which process was stopped. A planner had been named as the failed process.
frozen_at_start() {
  local role=$1 other=$2 dir=$tmp/frozen_$1 rc=0
  wrapped_build "$dir" "$bin" "$role" <<'SCRIPT'
kill -STOP $$
exec "$REAL/$(basename "$0")" "$@"
SCRIPT
  "$dir/inst/bin/dronegame" run "$src/configs/headon.yaml" --out "$dir/run" --set scenario.drones=4 \
    --set swarm.drones_per_process=2 --set swarm.startup_timeout_s=6 > "$dir/run.log" 2>&1 || rc=$?
  [ "$rc" -eq 3 ] || { echo "FAIL: $role stopped at start: exit $rc, want 3"; cat "$dir/run.log"; exit 1; }
  grep -q "the $other process failed" "$dir/run.log" && ! grep -q "the planner-[0-9]* process failed" "$dir/run.log" ||
    { echo "FAIL: $role stopped at start: the $other is not the one named"; cat "$dir/run.log"; exit 1; }
  grep -q "dronegame: note: $role (pid [0-9]*) had been stopped from outside (SIGSTOP)" "$dir/run.log" ||
    { echo "FAIL: $role stopped at start: the launcher does not say it was stopped"; cat "$dir/run.log"; exit 1; }
  [ -z "$(ours "$dir")" ] || { echo "FAIL: $role stopped at start: processes left"; ps -o pid,stat,args -p $(ours "$dir"); exit 1; }
  echo "ok: the $role stopped at start: the $other named it ($(grep -o "not ready[^;]*" "$dir/run.log" | head -1))"
}
frozen_at_start monitor world
frozen_at_start world monitor
# A world that fails at once: the launcher stops starting planner processes (it started all 100
# before, each then waiting for a world that was gone) and names the world.
wrapped_build "$tmp/dead" "$bin" world <<'SCRIPT'
echo "world: cannot start (this test's wrapper)"
exit 3
SCRIPT
rc=0
"$tmp/dead/inst/bin/dronegame" run "$src/configs/headon.yaml" --out "$tmp/dead/run" --set scenario.drones=100 \
  > "$tmp/dead/run.log" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && grep -q "the world process failed" "$tmp/dead/run.log" ||
  { echo "FAIL: a world that failed at once: exit $rc, want 3 and the world named"; cat "$tmp/dead/run.log"; exit 1; }
not_started=$(sed -n 's/.*planner processes were being started: \([0-9]*\) of 100 not started/\1/p' "$tmp/dead/run.log")
[ "${not_started:-0}" -ge 1 ] ||
  { echo "FAIL: a world that failed at once: ${not_started:-no} planner processes left unstarted"; cat "$tmp/dead/run.log"; exit 1; }
[ -z "$(ours "$tmp/dead")" ] || { echo "FAIL: processes left"; exit 1; }
echo "ok: a world that failed at once: $not_started of 100 planner processes not started"
# The world stopped from outside (SIGTERM) before the run began (planner-1 of the wrapped build
# never comes): it tells nobody to end, so the launcher stops the others at once (it waited 30 s
# for them and then called every planner failed) and says why, in the summary too.
rc=0
start=$(date +%s)
"$tmp/inst/bin/dronegame" run "$src/configs/headon.yaml" --out "$tmp/term" --set scenario.drones=4 \
  --set swarm.drones_per_process=2 --set swarm.startup_timeout_s=30 > "$tmp/term.log" 2>&1 &
launcher=$!
world=""
for _ in $(seq 100); do
  world=$(pgrep -f -- "dronegame-world .*$tmp/term" || true)
  [ -n "$world" ] && grep -q "^world: " "$tmp/term/logs/world.log" 2>/dev/null && break
  sleep 0.1
done
[ -n "$world" ] || { echo "FAIL: no world started"; kill "$launcher"; exit 1; }
kill -TERM "$world"
wait "$launcher" || rc=$?
took=$(( $(date +%s) - start ))
[ "$rc" -eq 1 ] && [ "$took" -lt 20 ] ||
  { echo "FAIL: the world stopped before the run began: exit $rc after $took s, want 1 within 20 s"; cat "$tmp/term.log"; exit 1; }
grep -q "dronegame: world (pid $world) was stopped from outside" "$tmp/term.log" && ! grep -q "planner-[0-9]* (pid [0-9]*) failed" "$tmp/term.log" ||
  { echo "FAIL: the world stopped before the run began: not named, or a planner called failed"; cat "$tmp/term.log"; exit 1; }
grep -q '"stop_reason": "the world process was stopped from outside .* before the run began"' "$tmp/term/summary.json" ||
  { echo "FAIL: the summary does not say why"; grep stop_reason "$tmp/term/summary.json"; exit 1; }
echo "ok: the world stopped before the run began: the run ended in $took s, the world named"
assert_clean "$tmp" "$tmp/shm.before"
