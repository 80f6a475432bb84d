#!/usr/bin/env bash
# Children die with their launcher, whatever ends it: SIGKILL of `dronegame run` mid-run, and every
# child (world, monitor, planners) is gone within 3 s, the monitor having marked the summary
# incomplete. The run's DDS domain stays taken while any of them lives (they inherit the lock),
# and a run started on that domain right away never joins the orphans: it either finds the
# domain taken (exit 2) or runs alone after they are gone, complete, with the reference's
# trajectories. The world answers SIGTERM within 2 s.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
cfg=$src/configs/headon.yaml
"$bin" run "$cfg" --out "$tmp/a" --set scenario.drones=6 --set sim.duration_s=400 > "$tmp/a.log" 2>&1 &
launcher=$!
wait_lines "$tmp/a/trajectories.csv" 30 60
domain=$(run_domain "$tmp/a.log")
kill -KILL "$launcher"
wait "$launcher" 2>/dev/null || true
# The orphans still hold the run directory's claim: --replace must not empty it under them.
if [ -n "$(ours "$tmp/a")" ]; then
  set +e
  "$bin" run "$cfg" --out "$tmp/a" --replace --set scenario.drones=2 --set sim.duration_s=1 > "$tmp/a2.log" 2>&1
  rc_a2=$?
  set -e
  if [ -n "$(ours "$tmp/a/config.yaml")" ]; then  # still there after that run tried
    [ "$rc_a2" -eq 2 ] && grep -q "another run is writing into this directory" "$tmp/a2.log" ||
      { echo "FAIL: --replace on a directory orphans still write into: exit $rc_a2"; cat "$tmp/a2.log"; exit 1; }
  fi
fi
# At once: a second run on the same domain must not mix with what is left of the first.
set +e
"$bin" run "$cfg" --out "$tmp/b" --set scenario.drones=6 --set sim.duration_s=4 --set swarm.domain="$domain" > "$tmp/b.log" 2>&1
rc_b=$?
set -e
for i in $(seq 1 30); do
  [ -z "$(ours "$tmp/a")" ] && break
  sleep 0.1
done
[ -z "$(ours "$tmp/a")" ] || { echo "FAIL: children outlived their launcher by 3 s:"; ps -o pid,args -p $(ours "$tmp/a"); exit 1; }
grep -q '"complete": false' "$tmp/a/summary.json" || { echo "FAIL: the orphaned run's summary is not marked incomplete"; exit 1; }
if [ "$rc_b" -eq 2 ]; then
  grep -q "is in use by another dronegame run" "$tmp/b.log" || { echo "FAIL: exit 2 but not the domain"; cat "$tmp/b.log"; exit 1; }
  echo "ok: the domain was still taken by the dying children"
else
  [ "$rc_b" -eq 0 ] || { echo "FAIL: the second run exited $rc_b"; cat "$tmp/b.log"; tail -n 3 "$tmp/b/logs/"*; exit 1; }
  "$bin" run "$cfg" --inprocess --out "$tmp/ref" --set scenario.drones=6 --set sim.duration_s=4 > /dev/null 2>&1
  cmp "$tmp/ref/trajectories.csv" "$tmp/b/trajectories.csv"
  echo "ok: the second run ran alone"
fi
# SIGTERM to the world of a running swarm: it ends the run within 2 s (its waits wake for it).
"$bin" run "$cfg" --out "$tmp/c" --set scenario.drones=6 --set sim.duration_s=400 > "$tmp/c.log" 2>&1 &
launcher=$!
wait_lines "$tmp/c/trajectories.csv" 30 60
world=$(pgrep -f -- "dronegame-world.*$tmp/c" | head -1)
t0=$(date +%s%N)
kill -TERM "$world"
while kill -0 "$world" 2>/dev/null; do sleep 0.05; done
ms=$((($(date +%s%N) - t0) / 1000000))
set +e; wait "$launcher"; rc=$?; set -e
[ "$ms" -le 2000 ] || { echo "FAIL: the world took $ms ms to answer SIGTERM"; exit 1; }
[ "$rc" -eq 1 ] || { echo "FAIL: launcher exit $rc after the world was stopped, want 1"; cat "$tmp/c.log"; exit 1; }
# (the monitor ends by itself after the stopped world's last frame: not a monitor stopped from outside)
if grep -q "stopped before the run ended\|monitor.*stopped from outside\|monitor.*failed" "$tmp/c.log"; then echo "FAIL: the monitor blamed"; cat "$tmp/c.log"; exit 1; fi
# (the world is named as stopped from outside, not as failed)
grep -q "dronegame: world (pid $world) was stopped from outside" "$tmp/c.log" && ! grep -q "world.*failed" "$tmp/c.log" ||
  { echo "FAIL: the world stopped from outside not named so"; cat "$tmp/c.log"; exit 1; }
echo "ok: children gone with their launcher; the world stopped $ms ms after SIGTERM"
# Started with stdin and stdout closed (`<&- >&-`), the launcher's locks still pass to the children:
# they had taken descriptors 0 and 1, which the children's /dev/null and log replaced, and the
# domain's lock was free while the run's processes lived.
( exec <&- >&-; exec "$bin" run "$cfg" --out "$tmp/d" --set scenario.drones=2 --set sim.duration_s=400 ) 2> "$tmp/d.log" &
launcher=$!
wait_lines "$tmp/d/trajectories.csv" 10 60
domain=$(run_domain "$tmp/d.log")
planner=$(pgrep -f -- "dronegame-planner.*$tmp/d" | head -1)
held=$(ls -l "/proc/$planner/fd" 2>/dev/null)
echo "$held" | grep -q "/tmp/dronegame-dds-domain-$domain.lock" && echo "$held" | grep -q "$tmp/d/.dronegame.lock" ||
  { echo "FAIL: with stdin and stdout closed, planner $planner holds not both locks:"; echo "$held"; kill -TERM "$launcher"; exit 1; }
kill -TERM "$launcher"
set +e; wait "$launcher"; rc=$?; set -e
[ "$rc" -eq 1 ] || { echo "FAIL: launcher exit $rc after SIGTERM, want 1"; cat "$tmp/d.log"; exit 1; }
echo "ok: with stdin and stdout closed the children hold the domain's and the directory's locks"
assert_clean "$tmp" "$tmp/shm.before"
