#!/usr/bin/env bash
# Runs that share their DDS domain with participants of another vendor (tests/cyclone_peer.c,
# Cyclone DDS), and with each other:
#  1. a Cyclone reader of every topic, started on the domain before the run (it takes participant
#     index 0, which the run then leaves to it);
#  2. the same reader joining mid-run;
#  3. a Cyclone writer publishing bogus samples on the run's topics mid-run (reliable writers,
#     which our best-effort readers match): the world, planner process 0 and the monitor drop
#     them, count them and log them;
#  4. two runs started at the same instant on swarm.domain auto.
# Every run completes within its startup budget and writes the in-process run's files, byte for
# byte; the readers read the run's samples; nothing of ours is left behind.
set -eu
bin=$1; src=$2; peer=$3
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup_with_peers "$tmp"' EXIT
shm_list > "$tmp/shm.before"
cfg=$src/configs/headon.yaml
# Long enough (several seconds: 120 s simulated took 2.5 s) for a peer to join well before the end.
# (the plan feed on: a foreign reader reads it, a foreign writer writes on it)
set_args=(--set scenario.drones=6 --set sim.duration_s=240 --set swarm.plan_feed=true)
"$bin" run "$cfg" --inprocess --out "$tmp/ref" "${set_args[@]}" > "$tmp/ref.log" 2>&1

same_as_ref() { same_run_files "$tmp/ref" "$1"; }
samples() {  # topic $2 in a reader's output $1
  awk -v t="$2" '$1 == "topic" && $2 == t { print $4; found = 1 } END { if (!found) print 0 }' "$1"
}
domain=$(free_domain 100 80)

# 1. A reader first.
"$peer" read --domain "$domain" --seconds 120 --out "$tmp/before.txt" > "$tmp/before.log" 2>&1 &
peers+=($!); reader=$!
wait_peer_ready "$tmp/before.log"
# It holds participant index 0's discovery port, the one the world took by convention before.
port=$((7400 + 250 * domain + 10))
ss -uanp | grep -q ":$port .*cyclone_peer" ||
  { echo "FAIL: the Cyclone reader does not hold index 0 (port $port)"; ss -uanp | grep ":$port " || true; exit 1; }
"$bin" run "$cfg" --out "$tmp/run1" "${set_args[@]}" --set swarm.domain="$domain" \
  --set swarm.startup_timeout_s=20 > "$tmp/run1.log" 2>&1 ||
  { echo "FAIL: the run with a Cyclone reader started before it failed"; cat "$tmp/run1.log"; tail -n 5 "$tmp/run1/logs/"*; exit 1; }
kill -TERM "$reader"; wait "$reader" || true
cat "$tmp/before.txt"
same_as_ref "$tmp/run1"
for t in dronegame/trajectory dronegame/command dronegame/frame dronegame/plan; do
  [ "$(samples "$tmp/before.txt" $t)" -gt 0 ] || { echo "FAIL: the reader read nothing on $t"; exit 1; }
done
startup=$(json_number "$tmp/run1/summary.json" startup_s)
awk -v s="$startup" 'BEGIN { exit !(s < 5) }' || { echo "FAIL: startup took $startup s"; exit 1; }
grep -q "ignoring participant .*no member of this run" "$tmp/run1/logs/world.log" ||
  { echo "FAIL: the world did not log the foreign reader"; cat "$tmp/run1/logs/world.log"; exit 1; }
echo "ok 1: a Cyclone reader before the run: startup $startup s, same files"

# 2. A reader joining mid-run.
"$bin" run "$cfg" --out "$tmp/run2" "${set_args[@]}" --set swarm.domain="$domain" > "$tmp/run2.log" 2>&1 &
run_pid=$!
wait_lines "$tmp/run2/trajectories.csv" 13 60
"$peer" read --domain "$domain" --seconds 120 --out "$tmp/during.txt" > "$tmp/during.log" 2>&1 &
peers+=($!); reader=$!
rc=0; wait "$run_pid" || rc=$?
kill -TERM "$reader"; wait "$reader" || true
[ "$rc" -eq 0 ] || { echo "FAIL: the run a reader joined exited $rc"; cat "$tmp/run2.log"; exit 1; }
same_as_ref "$tmp/run2"
[ "$(samples "$tmp/during.txt" dronegame/trajectory)" -gt 0 ] || { echo "FAIL: the late reader read nothing"; cat "$tmp/during.txt"; exit 1; }
echo "ok 2: a Cyclone reader joining mid-run read $(samples "$tmp/during.txt" dronegame/trajectory) trajectory samples, same files"

# 3. A foreign writer mid-run.
"$bin" run "$cfg" --out "$tmp/run3" "${set_args[@]}" --set swarm.domain="$domain" > "$tmp/run3.log" 2>&1 &
run_pid=$!
wait_lines "$tmp/run3/trajectories.csv" 13 60
"$peer" write --domain "$domain" --seconds 120 --drones 6 > "$tmp/writer.log" 2>&1 &
peers+=($!); writer=$!
rc=0; wait "$run_pid" || rc=$?
kill -TERM "$writer"; wait "$writer" || true
[ "$rc" -eq 0 ] || { echo "FAIL: the run a writer joined exited $rc"; cat "$tmp/run3.log"; exit 1; }
grep -q "^written [1-9]" "$tmp/writer.log" || { echo "FAIL: the Cyclone writer wrote nothing"; cat "$tmp/writer.log"; exit 1; }
same_as_ref "$tmp/run3"
dropped=$(json_number "$tmp/run3/summary.json" samples_dropped_by_monitor)
[ "$dropped" -gt 0 ] || { echo "FAIL: the monitor counted no foreign plan"; exit 1; }
grep -q "dropped a sample on dronegame/plan from participant .* (no member of this run)" "$tmp/run3/logs/monitor.log" ||
  { echo "FAIL: the monitor did not log the foreign plans"; cat "$tmp/run3/logs/monitor.log"; exit 1; }
by_world=$(json_number "$tmp/run3/summary.json" samples_dropped_by_world)
[ "$by_world" -gt 0 ] || { echo "FAIL: the world counted no foreign trajectory or command"; exit 1; }
grep -q "dropped a sample on dronegame/\(command\|trajectory\) from participant .* (no member of this run)" "$tmp/run3/logs/world.log" ||
  { echo "FAIL: the world did not log the foreign answers"; cat "$tmp/run3/logs/world.log"; exit 1; }
grep -q "dropped a sample on dronegame/negotiation/0 from participant .*: a negotiation not from the world" "$tmp/run3/logs/planner-0.log" ||
  { echo "FAIL: planner 0 did not log the foreign negotiations"; cat "$tmp/run3/logs/planner-0.log"; exit 1; }
echo "ok 3: a Cyclone writer mid-run: $(sed -n 's/^written //p' "$tmp/writer.log") written, the world dropped $by_world, the monitor $dropped, same files"

# 4. Two runs at the same instant on swarm.domain auto.
"$bin" run "$cfg" --out "$tmp/a" "${set_args[@]}" --set swarm.domain=auto > "$tmp/a.log" 2>&1 &
a=$!
"$bin" run "$cfg" --out "$tmp/b" "${set_args[@]}" --set swarm.domain=auto > "$tmp/b.log" 2>&1 &
b=$!
rc_a=0; wait "$a" || rc_a=$?
rc_b=0; wait "$b" || rc_b=$?
[ "$rc_a" -eq 0 ] && [ "$rc_b" -eq 0 ] || { echo "FAIL: simultaneous runs exited $rc_a and $rc_b"; cat "$tmp/a.log" "$tmp/b.log"; exit 1; }
da=$(run_domain "$tmp/a.log")
db=$(run_domain "$tmp/b.log")
[ -n "$da" ] && [ "$da" != "$db" ] || { echo "FAIL: the runs took domains '$da' and '$db'"; exit 1; }
same_as_ref "$tmp/a"
same_as_ref "$tmp/b"
echo "ok 4: two runs at once on domain auto took domains $da and $db, same files"
assert_clean "$tmp" "$tmp/shm.before"
