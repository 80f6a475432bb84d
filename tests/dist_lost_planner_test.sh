#!/usr/bin/env bash
# A planner killed with SIGKILL mid-run: the world declares its drone lost after
# swarm.planner_timeout_s, the run completes with the others, the summary records the event, the
# launcher exits 4 naming the planner, and nothing of ours is left behind.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
drones=10 seconds=30  # headon.yaml's 0.1 s period: 10 rows per drone and simulated second
"$bin" run "$src/configs/headon.yaml" --out "$tmp/r" --set scenario.drones=$drones --set sim.duration_s=$seconds \
  --set swarm.rounds=2 --set swarm.planner_timeout_s=1 > "$tmp/log" 2>&1 &  # 30 s: the kill lands mid-run
launcher=$!
wait_lines "$tmp/r/trajectories.csv" 200 60   # 2 s simulated
victim=$(pgrep -f -- "dronegame-planner --config $tmp/r/config.yaml .*--process 3$")
kill_t=$(tail -n 1 "$tmp/r/trajectories.csv" | cut -d, -f1)
kill -9 "$victim"
after_t=$(tail -n 1 "$tmp/r/trajectories.csv" | cut -d, -f1)
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 4 ] || { echo "FAIL: exit $rc, want 4"; cat "$tmp/log"; exit 1; }
grep -q "planner-3 (pid $victim) failed: killed by signal 9" "$tmp/log" || { echo "FAIL: launcher did not name planner-3"; cat "$tmp/log"; exit 1; }
s="$tmp/r/summary.json"
grep -q '"complete": true' "$s" || { echo "FAIL: run did not complete"; exit 1; }
grep -A3 '"lost_drones"' "$s" | grep -q '"drone": 3' || { echo "FAIL: no lost event for drone 3"; cat "$s"; exit 1; }
grep -q '"participant": "planner-' "$s" || { echo "FAIL: the lost drone does not name its planner process"; cat "$s"; exit 1; }
grep -q '"participant": "planner-3"' "$s"
lost_t=$(json_number "$s" time_s)
# Lockstep: simulated time stands still while the world waits for the dead planner, so the loss
# is declared within a few steps of the simulated time the kill happened at.
awk -v k="$kill_t" -v a="$after_t" -v l="$lost_t" 'BEGIN { exit !(l >= k && l <= a + 0.3) }' ||
  { echo "FAIL: killed at t = $kill_t..$after_t s, declared lost at t = $lost_t s"; exit 1; }
grep -q "drone 3 (planner-3) declared lost" "$tmp/r/logs/world.log"
rows=$(($(wc -l < "$tmp/r/trajectories.csv") - 1))
want=$((drones * seconds * 10))
[ "$rows" -eq "$want" ] || { echo "FAIL: $rows trajectory rows, want $want ($drones drones, $((seconds * 10)) steps)"; exit 1; }
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: planner-3 killed at t = $kill_t s, declared lost at t = $lost_t s, run completed, nothing left"

# A planner frozen (SIGSTOP) past planner_timeout_s is declared lost; running again, it reads the
# `end` the world sent it as it declared it lost and exits 0 while the run goes on, instead of
# waiting out its silence timer (30 s: a run that went on longer had it exit 3, a failure) while
# the launcher waits for it.
"$bin" run "$src/configs/headon.yaml" --out "$tmp/f" --set scenario.drones=6 --set sim.duration_s=120 \
  --set swarm.rounds=2 --set swarm.planner_timeout_s=1 > "$tmp/flog" 2>&1 &
launcher=$!
wait_lines "$tmp/f/trajectories.csv" 120 60
frozen=$(pgrep -f -- "dronegame-planner --config $tmp/f/config.yaml .*--process 2$")
kill -STOP "$frozen"
for _ in $(seq 1 100); do grep -qs "drone 2 (planner-2) declared lost" "$tmp/f/logs/world.log" && break; sleep 0.1; done
kill -CONT "$frozen"
grep -qs "drone 2 (planner-2) declared lost" "$tmp/f/logs/world.log" || { echo "FAIL: the frozen planner was not declared lost"; exit 1; }
for _ in $(seq 1 50); do grep -qs "planner-2: end of run after" "$tmp/f/logs/planner-2.log" && break; sleep 0.1; done
grep -qs "world: complete" "$tmp/f/logs/world.log" && { echo "FAIL: the run ended before the test could see the lost planner end"; exit 1; }
grep -qs "planner-2: end of run after" "$tmp/f/logs/planner-2.log" ||
  { echo "FAIL: the lost planner did not end within 5 s of running again, mid-run"; tail -n 3 "$tmp/f/logs/planner-2.log"; exit 1; }
while ! grep -qs "world: complete" "$tmp/f/logs/world.log"; do
  kill -0 "$launcher" 2>/dev/null || break
  sleep 0.1
done
world_done=$SECONDS
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 4 ] || { echo "FAIL: frozen planner: exit $rc, want 4"; cat "$tmp/flog"; exit 1; }
[ $((SECONDS - world_done)) -le 8 ] || { echo "FAIL: the launcher ended $((SECONDS - world_done)) s after the world"; exit 1; }
grep -q "no word from the world" "$tmp/f/logs/planner-2.log" && { echo "FAIL: the lost planner waited out its silence timer"; exit 1; }
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: a frozen planner declared lost exits 0 mid-run, on the end sent as it was lost; the launcher ended $((SECONDS - world_done)) s after the world"

# Every planner process killed at once (a host lost): each was waited for the timeout in its own
# colour class's round, one after another (6 x 10 s in one period), so the monitor's frame
# timeout (60 s) failed the run first; a round whose unanswered processes DDS gave up as silent
# for the timeout (their leases, 10 s) now ends at once, and the run completes without them.
# (Thousands of periods after such a loss, Fast DDS once refused a frame at once, a timeout
# before its blocking time: the world failed; it writes it again, WriteWithin.)
"$bin" run "$src/configs/headon.yaml" --out "$tmp/all" --set scenario.drones=20 --set sim.duration_s=300 \
  > "$tmp/alllog" 2>&1 &
launcher=$!
wait_lines "$tmp/all/trajectories.csv" 400 60   # 2 s simulated
kill -9 $(pgrep -f -- "dronegame-planner --config $tmp/all/config.yaml .*--process [0-9]*$")
killed_at=$SECONDS
set +e; wait "$launcher"; rc=$?; set -e
took=$((SECONDS - killed_at))
[ "$rc" -eq 4 ] && grep -q '"complete": true' "$tmp/all/summary.json" ||
  { echo "FAIL: every planner killed: exit $rc, want 4 and a complete summary"; tail -5 "$tmp/alllog"; exit 1; }
[ "$(grep -c '"drone": ' "$tmp/all/summary.json")" -ge 20 ] && [ "$took" -lt 40 ] ||
  { echo "FAIL: every planner killed: the run ended $took s after the kill (want < 40), lost $(grep -c '"drone": ' "$tmp/all/summary.json")"; exit 1; }
grep -q "its participant silent for over 10 s (given up by DDS)" "$tmp/all/logs/world.log" ||
  { echo "FAIL: no process lost as given up by DDS"; grep "declared lost" "$tmp/all/logs/world.log" | head -3; exit 1; }
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: every planner process killed at once: all 20 drones lost, the run completed $took s after the kill"

# A planner process killed after the fault model crashed its drone (comm.crash): exit 4, but the
# launcher's line says no drone was lost by it (it said "drones were lost": the fault model's
# crash, the experiment's, is in lost_drones).
"$bin" run "$src/configs/headon.yaml" --out "$tmp/cr" --set scenario.drones=6 --set sim.duration_s=30 \
  --set swarm.planner_timeout_s=1 --set comm.crash=3@0.5 > "$tmp/crlog" 2>&1 &
launcher=$!
wait_lines "$tmp/cr/trajectories.csv" 60 60   # 1 s simulated: drone 3 crashed at 0.5 s
kill -9 $(pgrep -f -- "dronegame-planner --config $tmp/cr/config.yaml .*--process 3$")
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 4 ] && grep -q "complete, but a process failed (no drone was lost by it)" "$tmp/crlog" &&
  ! grep -q "drones were lost" "$tmp/crlog" ||
  { echo "FAIL: a crashed drone's planner killed: exit $rc, the launcher's line:"; tail -3 "$tmp/crlog"; exit 1; }
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: the planner of a drone the fault model crashed killed: exit 4, no drone lost by it"
