#!/usr/bin/env bash
# Two distributed runs with the same seed write identical trajectories (practical mode, where
# nothing but the protocol orders the rounds), and a different seed writes different ones.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
set -- --set scenario.drones=12 --set sim.duration_s=6 --set swarm.rounds=2 --set swarm.drones_per_process=2
for r in a b; do
  "$bin" run "$src/configs/headon.yaml" --out "$tmp/$r" "$@" > "$tmp/$r.log" 2>&1 ||
    { echo "FAIL: run $r exited $?"; cat "$tmp/$r.log"; exit 1; }
done
"$bin" run "$src/configs/headon.yaml" --out "$tmp/c" "$@" --set scenario.seed=2 > "$tmp/c.log" 2>&1
cmp "$tmp/a/trajectories.csv" "$tmp/b/trajectories.csv" || { echo "FAIL: same seed, different trajectories"; exit 1; }
cmp "$tmp/a/crossings.csv" "$tmp/b/crossings.csv"
if cmp -s "$tmp/a/trajectories.csv" "$tmp/c/trajectories.csv"; then echo "FAIL: seed has no effect"; exit 1; fi
echo "ok: same seed, byte-identical trajectories ($(wc -l < "$tmp/a/trajectories.csv") lines); another seed differs"
