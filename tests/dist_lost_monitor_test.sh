#!/usr/bin/env bash
# The monitor killed with SIGKILL mid-run: the launcher names it and exits 3, stops the world and
# the planners, which end by themselves within its 8 s grace (none is killed, none is reported as
# failed: they were stopped; the world waits at most 3 + 1 s for the dead monitor's
# acknowledgements and 0.5 s for the planners'), the summary is the monitor's last checkpoint marked incomplete, its
# trajectories whole periods, and nothing of ours is left behind.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
drones=10
# signal_monitor DIR LOG SIGNAL: a 2400 s run (the signal lands mid-run: 600 s took about 6 s
# with the best-effort control topics, less than the SIGTERM case's 6-7 s to stop), its monitor sent SIGNAL
# once 2 s are simulated (checkpointed); sets victim, rc and took (seconds from the signal to the
# launcher's exit).
signal_monitor() {
  "$bin" run "$src/configs/headon.yaml" --out "$1" --set scenario.drones=$drones --set sim.duration_s=2400 \
    --set monitor.checkpoint_every_s=1 > "$2" 2>&1 &
  local launcher=$!
  wait_lines "$1/trajectories.csv" 200 60
  victim=$(pgrep -f -- "dronegame-monitor.*--out $1")
  kill "-$3" "$victim"
  local at; at=$(date +%s.%N)
  set +e; wait "$launcher"; rc=$?; set -e
  took=$(awk -v a="$at" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
}
signal_monitor "$tmp/r" "$tmp/log" KILL
[ "$rc" -eq 3 ] || { echo "FAIL: exit $rc, want 3"; cat "$tmp/log"; exit 1; }
grep -q "monitor (pid $victim) failed: killed by signal 9" "$tmp/log" || { echo "FAIL: the monitor not named"; cat "$tmp/log"; exit 1; }
grep -q "the monitor process failed" "$tmp/log" || { echo "FAIL: no cause line"; cat "$tmp/log"; exit 1; }
if grep -q "did not stop and was killed" "$tmp/log"; then echo "FAIL: a child had to be killed"; cat "$tmp/log"; exit 1; fi
if grep "failed:" "$tmp/log" | grep -vq "^dronegame: monitor "; then
  echo "FAIL: a child the launcher stopped is reported as failed"; cat "$tmp/log"; exit 1
fi
grep -q "world: stopped after" "$tmp/r/logs/world.log" || { echo "FAIL: the world did not end by itself"; tail "$tmp/r/logs/world.log"; exit 1; }
s="$tmp/r/summary.json"
grep -q '"complete": false' "$s" || { echo "FAIL: the summary is not marked incomplete"; cat "$s"; exit 1; }
grep -q '"checkpoint": true' "$s" || { echo "FAIL: the summary is not the monitor's checkpoint"; cat "$s"; exit 1; }
# (with the distributed section a distributed run's summary has: the deliveries up to then)
/usr/bin/python3 -c "import json, sys; d = json.load(open(sys.argv[1]))['distributed']; assert d['planner_processes'] == $drones and d['deliveries']['frames'] > 0" "$s" ||
  { echo "FAIL: the checkpoint has no distributed section"; cat "$s"; exit 1; }
# (the summary the monitor writes at its start says both as well: a checkpoint has steps)
steps=$(json_number "$s" steps)
[ "$steps" -ge 1 ] || { echo "FAIL: the checkpoint has $steps steps"; cat "$s"; exit 1; }
rows=$(($(wc -l < "$tmp/r/trajectories.csv") - 1))
[ "$rows" -ge 200 ] && [ $((rows % drones)) -eq 0 ] || { echo "FAIL: $rows trajectory rows, want whole periods of $drones drones"; exit 1; }
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: the monitor killed, exit 3 after $took s, the others stopped by themselves, $rows trajectory rows kept, nothing left"

# SIGTERM to the monitor, not from the launcher: the monitor ends as interrupted (exit 1), and so
# does the run, at once, as when the world is stopped so (it had gone on without a monitor, to
# the end, unrecorded).
signal_monitor "$tmp/t" "$tmp/tlog" TERM
[ "$rc" -eq 1 ] || { echo "FAIL: monitor SIGTERMed: exit $rc, want 1"; cat "$tmp/tlog"; exit 1; }
grep -q "the monitor (pid $victim) stopped before the run ended" "$tmp/tlog" || { echo "FAIL: the monitor not named"; cat "$tmp/tlog"; exit 1; }
grep -q "INCOMPLETE (interrupted)" "$tmp/tlog" || { echo "FAIL: not reported as interrupted"; cat "$tmp/tlog"; exit 1; }
grep -q '"complete": false' "$tmp/t/summary.json" || { echo "FAIL: the summary is not marked incomplete"; exit 1; }
# (at once: the world's progress shows it computing on, so it is stopped without the 6 s kept
# for a world that ends by itself; a run with less than that to go completed unrecorded, its
# monitor called failed)
awk -v t="$took" 'BEGIN { exit !(t < 5) }' || { echo "FAIL: the run went on $took s without its monitor"; cat "$tmp/tlog"; exit 1; }
grep -q "world: stopped after" "$tmp/t/logs/world.log" || { echo "FAIL: the world was not stopped"; tail "$tmp/t/logs/world.log"; exit 1; }
if grep -q "failed:" "$tmp/tlog"; then echo "FAIL: a process reported as failed"; cat "$tmp/tlog"; exit 1; fi
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: the monitor stopped from outside, exit 1 after $took s"

# Started by hand (no launcher to notice), the monitor killed mid-run: the world stops once DDS
# gives up the monitor's participant (its lease, 10 s), tells the planners the run ended and
# exits 3 naming it; it computed every period on with nobody recording them and exited 0
# (20000 s simulated: about a minute without the monitor to write).
"$bin" check "$src/configs/headon.yaml" --set scenario.drones=4 --set swarm.drones_per_process=2 \
  --set sim.duration_s=20000 > "$tmp/hand.yaml"
hold_domain 59 50; d=$held_domain; prof="$(dirname "$bin")/../share/dronegame/dds/loopback.xml"
child() { exec "$(dirname "$bin")/dronegame-$1" --config "$tmp/hand.yaml" --domain "$d" --profile "$prof" "${@:2}"; }
child monitor --out "$tmp/hand" > "$tmp/hand_monitor.log" 2>&1 & monitor_pid=$!
child world > "$tmp/hand_world.log" 2>&1 & world_pid=$!
child planner --process 0 > "$tmp/hand_p0.log" 2>&1 & p0=$!
child planner --process 1 > "$tmp/hand_p1.log" 2>&1 & p1=$!
wait_lines "$tmp/hand/trajectories.csv" 80 60
kill -9 "$monitor_pid"; wait "$monitor_pid" 2>/dev/null || true
killed_at=$SECONDS
rc=0; wait "$world_pid" || rc=$?
took=$((SECONDS - killed_at))
prc=0; wait "$p0" || prc=$?; wait "$p1" || prc=$((prc + $?))
[ "$rc" -eq 3 ] && [ "$prc" -eq 0 ] && [ "$took" -lt 30 ] &&
  grep -q "world: the monitor is gone at step [0-9]* (DDS gave up its participant" "$tmp/hand_world.log" ||
  { echo "FAIL: by hand, the monitor killed: world exit $rc after $took s (want 3 within 30 s), planners $prc"; tail -3 "$tmp/hand_world.log"; exit 1; }
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: by hand, the monitor killed: the world stopped $took s after, exit 3, the planners told"
