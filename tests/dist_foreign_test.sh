#!/usr/bin/env bash
# A foreign participant joins the run's domain mid-run and publishes samples on every topic as if
# it were one of the run's processes (tests/rogue_participant.cc): a Status claiming to be
# planner-0, commands, trajectories and plans of drone 0 (well-formed, NaN, 1e300, wrong sizes),
# negotiations (end; iterate with a one-point prediction or 50 empty ones), frames, progress.
# The run drops and counts every sample (by who sent it: only the world negotiates and frames,
# only a drone's own planner process commands it), completes, and writes what it writes alone:
# the in-process run's files, and a clean distributed run's delivery counts.
set -eu
bin=$1; src=$2; rogue=$3
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup_with_peers "$tmp"' EXIT
shm_list > "$tmp/shm.before"
cfg=$src/configs/headon.yaml
# 600 s simulated: the distributed run lasts several seconds, so the rogue joins well before its
# end (at 20 s it was over in 0.6 s, and a loaded CI machine started the rogue after it; 200 s
# took about 2-3 s once the control topics were best effort).
# (the plan feed on: the rogue writes malformed plans on it, which the monitor drops and counts)
set_args=(--set scenario.drones=6 --set sim.duration_s=600 --set swarm.plan_feed=true)
"$bin" run "$cfg" --inprocess --out "$tmp/ref" "${set_args[@]}" > "$tmp/ref.log" 2>&1
"$bin" run "$cfg" --out "$tmp/clean" "${set_args[@]}" > "$tmp/clean.log" 2>&1
"$bin" run "$cfg" --out "$tmp/run" "${set_args[@]}" > "$tmp/run.log" 2>&1 &
run_pid=$!
domain=
for i in $(seq 1 100); do
  domain=$(run_domain "$tmp/run.log")
  [ -n "$domain" ] && break
  sleep 0.1
done
[ -n "$domain" ] || { echo "FAIL: no domain in the launcher's output"; cat "$tmp/run.log"; exit 1; }
wait_lines "$tmp/run/trajectories.csv" 13 60  # mid-run: two control steps written
# 51 points (5 s horizon, 0.1 s grid), 1 grid step per control period, as configs/headon.yaml.
"$rogue" "$domain" "$src/configs/dds/loopback.xml" 60 6 51 1 > "$tmp/rogue.log" 2>&1 &
rogue_pid=$!
peers+=("$rogue_pid")
wait_peer_ready "$tmp/rogue.log"
still_running_with_peer "$run_pid" "$tmp/run/trajectories.csv" 60  # 10 control steps
rc=0; wait "$run_pid" || rc=$?
kill -TERM "$rogue_pid" 2>/dev/null || true  # it writes until the run is over
wait "$rogue_pid" || true
[ "$rc" -eq 0 ] || { echo "FAIL: the run exited $rc"; cat "$tmp/run.log"; tail -n 5 "$tmp/run/logs/"*; exit 1; }
cat "$tmp/rogue.log"
grep -q "rogue: [1-9]" "$tmp/rogue.log" || { echo "FAIL: the rogue sent nothing"; exit 1; }
same_run_files "$tmp/ref" "$tmp/run"
cmp <(cut -d, -f1-7 "$tmp/clean/dds.csv") <(cut -d, -f1-7 "$tmp/run/dds.csv") ||
  { echo "FAIL: the foreign samples changed dds.csv's deliveries"; exit 1; }
per_period=$(awk -F, 'NR > 1 { s += $8 } END { print s + 0 }' "$tmp/run/dds.csv")
for k in frames trajectories_to_world commands_to_world trajectory_samples command_samples negotiation_messages; do
  [ "$(json_number "$tmp/clean/summary.json" $k)" = "$(json_number "$tmp/run/summary.json" $k)" ] ||
    { echo "FAIL: $k differs from the clean run's"; exit 1; }
done
world=$(json_number "$tmp/run/summary.json" samples_dropped_by_world)
monitor=$(json_number "$tmp/run/summary.json" samples_dropped_by_monitor)
echo "dropped: world $world (dds.csv: $per_period over the periods), monitor $monitor"
[ "$per_period" -gt 0 ] && [ "$per_period" -le "$world" ] || { echo "FAIL: dds.csv does not count the drops"; exit 1; }
[ "$world" -gt 0 ] && [ "$monitor" -gt 0 ] || { echo "FAIL: the foreign samples were not counted"; exit 1; }
grep -q "no member of this run" "$tmp/run/logs/world.log" "$tmp/run/logs/planner-0.log" ||
  { echo "FAIL: the drops were not logged with their sender"; tail -n 5 "$tmp/run/logs/"*; exit 1; }
grep -q "dropped a sample on dronegame/plan" "$tmp/run/logs/monitor.log" ||
  { echo "FAIL: the monitor did not drop the rogue's plans"; tail -n 5 "$tmp/run/logs/monitor.log"; exit 1; }
echo "ok: a foreign participant's samples were dropped, the run wrote its own trajectories"
assert_clean "$tmp" "$tmp/shm.before"
