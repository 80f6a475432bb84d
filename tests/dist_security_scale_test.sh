#!/usr/bin/env bash
# A secured run of 60 planner processes on one host starts in three waves and writes the
# in-process run's files: the launcher starts secured planners 25 at a time, each wave once the
# one before is authenticated (Fast DDS 2.9.1 holds at most 100 handshakes in flight per
# participant, and the world, the monitor and the launcher each shake hands with every planner
# process: docs/distributed.md, "How many processes"), and the world makes its endpoints once all
# are. 60, not 100: 100 start in 23-43 s on a quiet 2-core machine (bench/distributed_ab.sh,
# docs/performance.md), but 2 of 3 attempts failed on one loaded with other runs, too often for
# a test. Run alone (RUN_SERIAL): it fills both cores for ~15 s.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
cfg=$src/configs/headon.yaml
set_args=(--set scenario.drones=60 --set sim.duration_s=0.2)
"$bin" run "$cfg" --inprocess --out "$tmp/ref" "${set_args[@]}" > "$tmp/ref.log" 2>&1
t0=$(date +%s.%N)
rc=0
"$bin" run "$cfg" --out "$tmp/sec" "${set_args[@]}" --set swarm.security=on \
  > "$tmp/sec.log" 2>&1 || rc=$?
t1=$(date +%s.%N)
[ "$rc" -eq 0 ] || { echo "FAIL: the secured run of 60 planner processes exited $rc"; cat "$tmp/sec.log"; tail -n 3 "$tmp/sec/logs/world.log"; exit 1; }
grep -q "starting the 60 planner processes 25 at a time" "$tmp/sec.log" ||
  { echo "FAIL: the launcher did not start the planners in waves"; cat "$tmp/sec.log"; exit 1; }
grep -q "^world: all 61 members discovered after" "$tmp/sec/logs/world.log" ||
  { echo "FAIL: the world made its endpoints before every member was authenticated"; cat "$tmp/sec/logs/world.log"; exit 1; }
if grep -l "cannot add the CacheChange_t" "$tmp/sec.log" "$tmp/sec/logs/"*.log; then
  echo "FAIL: a handshake history overflowed (above)"; exit 1
fi
same_run_files "$tmp/ref" "$tmp/sec"
echo "ok: 60 secured planner processes started (3 waves) and ran in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s, the in-process run's files"
assert_clean "$tmp" "$tmp/shm.before"
