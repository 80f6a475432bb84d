#!/usr/bin/env bash
# SIGINT to the launcher mid-run stops every child, exits 1, and leaves a summary marked
# incomplete with every step computed so far (its communication counts those of comm.csv's
# rows); no process and no shared-memory segment of ours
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
# (with communication faults: the summary's counts must be of the steps recorded, comm.csv's,
# not of the period the stopped world had begun; check_run_dir.py compares them)
"$bin" run "$src/configs/headon.yaml" --out "$tmp/r" --set scenario.drones=16 --set sim.duration_s=400 \
  --set swarm.rounds=2 --set comm.loss=0.2 --set comm.delay_s=0.2 > "$tmp/log" 2>&1 &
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
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/r" > "$tmp/check.log" || { cat "$tmp/check.log"; fail "the interrupted run's files"; }
assert_clean "$tmp" "$tmp/shm.before" || fail "something of the run was left"
echo "ok: interrupted after $steps steps, $rows rows kept, summary incomplete, nothing left"

# A stop that comes once the run has completed (the world ended it and the monitor wrote the
# summary; here a planner lingers after its end, DRONEGAME_TEST_LINGER_S): the exit code is the
# completed run's, 0, as summary.json says, not "interrupted".
DRONEGAME_TEST_LINGER_S=30 "$bin" run "$src/configs/headon.yaml" --out "$tmp/late" --set scenario.drones=4 \
  --set sim.duration_s=2 > "$tmp/log" 2>&1 &
launcher=$!
for _ in $(seq 1 600); do
  grep -qs '"checkpoint": false' "$tmp/late/summary.json" && grep -qs "world: complete" "$tmp/late/logs/world.log" && break
  sleep 0.1
done
grep -qs "world: complete" "$tmp/late/logs/world.log" || fail "the late-stop run did not complete"
sleep 0.5
kill -0 "$launcher" 2>/dev/null || fail "the launcher ended before the stop (no planner lingered)"
kill -INT "$launcher"
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 0 ] || fail "a stop after the run completed: exit $rc, want 0"
grep -q '"complete": true' "$tmp/late/summary.json" || fail "the late-stop run's summary is not complete"
grep -q "$tmp/late: complete in" "$tmp/log" || fail "the launcher did not say complete"
assert_clean "$tmp" "$tmp/shm.before" || fail "something of the late-stop run was left"
echo "ok: a stop after the run completed: exit 0, summary complete, nothing left"

# Stopped while starting, before the first step: every file the run would have is there, with
# its header (planners.csv, dds.csv and comm.csv were made at the first step's rows: a script
# reading an interrupted run found them missing).
"$bin" run "$src/configs/headon.yaml" --out "$tmp/early" --set scenario.drones=10 --set comm.loss=0.2 \
  > "$tmp/log" 2>&1 &
launcher=$!
# (dds.csv: the monitor's, opened at its start; summary.json is there from the launcher's claim on)
for _ in $(seq 1 300); do [ -s "$tmp/early/dds.csv" ] && break; sleep 0.02; done
kill -INT "$launcher"
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 1 ] || fail "stopped while starting: exit $rc, want 1"
if [ "$(json_number "$tmp/early/summary.json" steps)" -eq 0 ]; then
  for f in planners dds comm trajectories solver; do
    [ "$(head -c 5 "$tmp/early/$f.csv" 2>/dev/null)" = "$(head -c 5 "$tmp/r/$f.csv")" ] ||
      fail "stopped before its first step: $f.csv missing or without its header"
  done
  grep -q '"complete": false' "$tmp/early/summary.json" || fail "stopped while starting: summary not marked incomplete"
  /usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/early" > "$tmp/check.log" ||
    { cat "$tmp/check.log"; fail "the files of a run stopped while starting"; }
  echo "ok: stopped before its first step, every file is there with its header"
else
  fail "the run had recorded steps when stopped (the monitor had just started): the case before the first step not exercised"
fi
assert_clean "$tmp" "$tmp/shm.before" || fail "something of the run stopped while starting was left"

# Stopped while its DDS Security material is being made (a copy of the build whose key script
# takes 5 s): the run directory has a summary that says the run did not complete (it had none,
# and `plot` and `view` called it no run), and no private key.
wrapped_build "$tmp/slow" "$bin" planner <<'SCRIPT'
exec "$REAL/dronegame-planner" "$@"
SCRIPT
rm "$tmp/slow/inst/share"
cp -r "$(dirname "$bin")/../share" "$tmp/slow/inst/share"
keys=$tmp/slow/inst/share/dronegame/security/make-run-keys.sh
sed -i '1a [ "${1:-}" = --check ] || sleep 5' "$keys"
"$tmp/slow/inst/bin/dronegame" run "$src/configs/headon.yaml" --out "$tmp/sec" --set scenario.drones=4 \
  --set swarm.security=on > "$tmp/seclog" 2>&1 &
launcher=$!
for _ in $(seq 1 100); do [ -s "$tmp/sec/manifest.json" ] && break; sleep 0.05; done
sleep 0.5
kill -INT "$launcher"
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 1 ] && grep -q "interrupted before the run started" "$tmp/seclog" ||
  fail "stopped while the security material was made: exit $rc"
grep -q '"complete": false' "$tmp/sec/summary.json" ||
  fail "stopped while the security material was made: no summary marked incomplete"
left=$(find "$tmp/sec" \( -name key.pem -o -name ca.key \) 2>/dev/null)
[ -z "$left" ] || fail "a private key was left: $left"
echo "ok: stopped while its security material was made: a summary marked incomplete, no private key"
