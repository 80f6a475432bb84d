#!/usr/bin/env bash
# A complete run's children end without tearing their DDS participants down (dds/protocol.h
# EndWithoutTeardown: Debian's Fast DDS 2.9.1 can spin or abort in that teardown,
# docs/distributed.md "How a process ends"): each says so in the last line of its log, and
# nothing of ours is left. With a profile that has shared memory they are torn down as before,
# since only that removes their segments: their logs do not say it, and no segment is left.
# (That run's teardown is Fast DDS's as before, with its rare failures: with 3 planner
# processes for 1 s, far rarer than the main job's.)
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
children="world monitor planner-0 planner-1 planner-2"
run() {
  local name=$1; shift
  "$bin" run "$src/configs/headon.yaml" --out "$tmp/$name" --set scenario.drones=6 --set sim.duration_s=1 \
    --set swarm.drones_per_process=2 "$@" > "$tmp/$name.log" 2>&1
}

rc=0; run open || rc=$?
[ "$rc" -eq 0 ] || { echo "FAIL: exit $rc"; cat "$tmp/open.log"; exit 1; }
for c in $children; do
  last=$(tail -n 1 "$tmp/open/logs/$c.log")
  [ "$last" = "$c: ended without DDS teardown" ] || { echo "FAIL: $c's log ends with '$last'"; exit 1; }
done
# Nobody waited for a process that had gone: every end confirmed, every last sample acknowledged.
if grep -h "did not confirm the end\|not acknowledged" "$tmp"/open/logs/*.log; then
  echo "FAIL: a peer waited at the end"; exit 1
fi
assert_clean "$tmp" "$tmp/shm.before"

# The installed default profile with a shared-memory transport added and no explicit user
# locators (so that user data may go over shared memory).
/usr/bin/python3 - "$(dirname "$bin")/../share/dronegame/dds/loopback.xml" "$tmp/shm.xml" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
s = s.replace("<transport_descriptors>", "<transport_descriptors><transport_descriptor>"
              "<transport_id>test.shm</transport_id><type>SHM</type></transport_descriptor>", 1)
s = s.replace("<userTransports>", "<userTransports><transport_id>test.shm</transport_id>", 1)
s = re.sub(r"<defaultUnicastLocatorList>.*?</defaultUnicastLocatorList>", "", s, flags=re.S)
open(sys.argv[2], "w").write(s)
PY
grep -q "test.shm" "$tmp/shm.xml" || { echo "FAIL: the shared-memory profile was not made"; exit 1; }
run shm --set swarm.dds_profile="$tmp/shm.xml" &
launcher=$!
seen=0
while kill -0 "$launcher" 2>/dev/null; do
  comm -13 "$tmp/shm.before" <(shm_list) | grep -q fastrtps && seen=1
  sleep 0.05
done
rc=0; wait "$launcher" || rc=$?
[ "$rc" -eq 0 ] || { echo "FAIL: shared-memory run exit $rc"; cat "$tmp/shm.log"; exit 1; }
[ "$seen" -eq 1 ] || { echo "FAIL: no shared-memory segment while the run ran: the profile did not use it"; exit 1; }
for c in $children; do
  if grep -q "ended without DDS teardown" "$tmp/shm/logs/$c.log"; then
    echo "FAIL: $c skipped its teardown with shared memory"; exit 1
  fi
done
assert_clean "$tmp" "$tmp/shm.before"
echo "ok: every child ended without teardown on the default profile, and tore down with shared memory; nothing left"
