#!/usr/bin/env bash
# A sweep in 3 shards (`sweep --shard K/3`), merged (`dronegame merge`), gives a table.csv
# byte-identical to the unsharded sweep's; the shards' run directories carry the unsharded run
# numbers and the same files; a merge that lacks a shard, or has one twice, exits 2.
set -u
bin=$1; src=$(cd "$2" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
cat > "$tmp/sweep.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  scenario.drones: 6
  sim.duration_s: 3
seeds: [1, 2, 3, 4]
vary:
  planner.algorithm: [game, orca]
SWEEP
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/all" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: unsharded sweep"; exit 1; }
for k in 1 2 3; do
  "$bin" sweep "$tmp/sweep.yaml" --out "$tmp/s$k" --jobs 2 --shard $k/3 > /dev/null 2>&1 || { echo "FAIL: shard $k"; fail=1; }
done
"$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/merged" > /dev/null || { echo "FAIL: merge"; fail=1; }
# Byte for byte, apart from the wall-clock columns (wall_*), which differ between any two runs.
col=$(head -1 "$tmp/all/table.csv" | tr ',' '\n' | grep -nx wall_time_s | cut -d: -f1)
keep=$(head -1 "$tmp/all/table.csv" | tr ',' '\n' | grep -nv '^wall' | cut -d: -f1 | paste -sd,)
[ -n "$col" ] || { echo "FAIL: no wall_time_s column"; fail=1; }
cmp <(cut -d, -f"$keep" "$tmp/all/table.csv") <(cut -d, -f"$keep" "$tmp/merged/table.csv") &&
  echo "ok: 3 shards merged == the unsharded table ($(($(wc -l < "$tmp/all/table.csv") - 1)) runs, all but the wall-clock columns byte for byte)" || fail=1
# Run 0004 (seed 1, orca) lives in shard 2 (4 % 3 = 1), with the unsharded run's files.
cmp "$tmp/all/runs/0004/timeseries.csv" "$tmp/s2/runs/0004/timeseries.csv" &&
  cmp "$tmp/all/runs/0004/drones.csv" "$tmp/s2/runs/0004/drones.csv" &&
  echo "ok: run 0004 in shard 2 as unsharded" || { echo "FAIL: run 0004"; fail=1; }
[ ! -e "$tmp/s1/runs/0004" ] || { echo "FAIL: run 0004 in shard 1 too"; fail=1; }
out=$("$bin" merge "$tmp/s1" "$tmp/s3" --out "$tmp/m2" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "2 of the 3 shards" <<<"$out" && echo "ok: a missing shard is refused" || { echo "FAIL: missing shard: $rc $out"; fail=1; }
out=$("$bin" merge "$tmp/s1" "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/m3" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "is there twice" <<<"$out" && echo "ok: a shard twice is refused" || { echo "FAIL: doubled shard: $rc $out"; fail=1; }
# A shard of another sweep (same axes, another base value) is refused; so is --out in a shard.
sed 's/sim.duration_s: 3/sim.duration_s: 2/' "$tmp/sweep.yaml" > "$tmp/other.yaml"
"$bin" sweep "$tmp/other.yaml" --out "$tmp/o2" --jobs 2 --shard 2/3 > /dev/null 2>&1
out=$("$bin" merge "$tmp/s1" "$tmp/o2" "$tmp/s3" --out "$tmp/m4" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "a shard of another sweep" <<<"$out" && echo "ok: a shard of another sweep is refused" || { echo "FAIL: other sweep: $rc $out"; fail=1; }
out=$("$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/s1" --replace 2>&1); rc=$?
[ "$rc" -eq 2 ] && [ -s "$tmp/s1/table.csv" ] && echo "ok: --out in a shard is refused, the shard kept" || { echo "FAIL: out in shard: $rc $out"; fail=1; }
out=$("$bin" sweep "$tmp/sweep.yaml" --out "$tmp/bad" --shard 4/3 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q -- "--shard expects K/N" <<<"$out" && echo "ok: --shard 4/3 refused" || { echo "FAIL: --shard 4/3: $rc"; fail=1; }
exit $fail
