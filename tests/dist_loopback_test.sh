#!/usr/bin/env bash
# During a distributed run every socket of ours is bound to 127.0.0.1 (UDP and TCP), and there is
# at least one per process.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
"$bin" run "$src/configs/headon.yaml" --out "$tmp/r" --set scenario.drones=6 --set sim.duration_s=400 \
  --set swarm.rounds=1 > "$tmp/log" 2>&1 &
launcher=$!
wait_lines "$tmp/r/trajectories.csv" 60 60
pids=$(ours "$tmp")
ss -tuanp > "$tmp/ss"
kill -INT "$launcher"; wait "$launcher" || true
total=0; procs=0
for pid in $pids; do
  mine=$(grep "pid=$pid," "$tmp/ss" || true)
  [ -n "$mine" ] || continue
  procs=$((procs + 1))
  total=$((total + $(echo "$mine" | wc -l)))
  off=$(echo "$mine" | awk '{ print $5 }' | grep -v '^127\.0\.0\.1:' || true)
  [ -z "$off" ] || { echo "FAIL: pid $pid has sockets off loopback: $off"; echo "$mine"; exit 1; }
done
# the launcher, world, monitor and 6 planners
[ "$procs" -ge 9 ] || { echo "FAIL: only $procs processes with sockets"; cat "$tmp/ss"; exit 1; }
echo "ok: $total sockets of $procs processes, all bound to 127.0.0.1"
