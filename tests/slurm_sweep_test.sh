#!/usr/bin/env bash
# scripts/slurm_sweep.sh as Slurm runs it, emulated: two array tasks (the SLURM_ARRAY_* variables
# set by hand) make two shards that merge into the unsharded sweep's table, a task run again
# (or submitted again with RESUME=1) resumes its shard; no arguments, a
# missing array variable, a task outside the array and a stepped array are refused with exit 2
# and one line on stderr.
set -u
bin=$1; src=$(cd "$2" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
printf 'base: %s/configs/headon.yaml\nset:\n  scenario.drones: 4\n  sim.duration_s: 1\nseeds: [1, 2, 3]\n' "$src" > "$tmp/s.yaml"
task() {  # task ID MIN MAX COUNT [ARGS...]
  local id=$1 min=$2 max=$3 count=$4; shift 4
  SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=$min SLURM_ARRAY_TASK_MAX=$max SLURM_ARRAY_TASK_COUNT=$count \
    DRONEGAME=$bin bash "$src/scripts/slurm_sweep.sh" "$@"
}
for k in 5 6; do task "$k" 5 6 2 "$tmp/s.yaml" "$tmp/out" > /dev/null 2>&1 || { echo "FAIL: task $k"; fail=1; }; done
"$bin" merge "$tmp/out"/shard_* --out "$tmp/merged" > /dev/null 2>&1 || { echo "FAIL: merge"; fail=1; }
"$bin" sweep "$tmp/s.yaml" --out "$tmp/all" > /dev/null 2>&1 || { echo "FAIL: the unsharded sweep"; fail=1; }
keep=$(head -1 "$tmp/all/table.csv" | tr ',' '\n' | grep -nv '^wall' | cut -d: -f1 | paste -sd,)
cmp <(cut -d, -f"$keep" "$tmp/all/table.csv") <(cut -d, -f"$keep" "$tmp/merged/table.csv") &&
  [ "$(ls "$tmp/merged/runs" | wc -l)" -eq 3 ] && echo "ok: two array tasks (ids 5-6) merge into the unsharded table" ||
  { echo "FAIL: the merged table"; fail=1; }
# A task run again (requeued) resumes its shard: its completed runs are kept, the table the same.
SLURM_RESTART_COUNT=1 task 5 5 6 2 "$tmp/s.yaml" "$tmp/out" > "$tmp/requeued.log" 2>&1 || { echo "FAIL: the requeued task"; cat "$tmp/requeued.log"; fail=1; }
grep -q "run 0000 kept, it completed before" "$tmp/requeued.log" && ! grep -q " done (" "$tmp/requeued.log" &&
  echo "ok: a requeued task resumes its shard, its runs kept" || { echo "FAIL: the requeued task ran again"; cat "$tmp/requeued.log"; fail=1; }
# The array submitted again with RESUME=1 (a time limit: Slurm requeues nothing) resumes too;
# without it the shard starts anew.
RESUME=1 task 6 5 6 2 "$tmp/s.yaml" "$tmp/out" > "$tmp/resubmitted.log" 2>&1 || { echo "FAIL: the resubmitted task"; cat "$tmp/resubmitted.log"; fail=1; }
grep -q "kept, it completed before" "$tmp/resubmitted.log" && ! grep -q " done (" "$tmp/resubmitted.log" &&
  echo "ok: a task submitted again with RESUME=1 resumes its shard" || { echo "FAIL: RESUME=1 ran the shard again"; cat "$tmp/resubmitted.log"; fail=1; }
task 6 5 6 2 "$tmp/s.yaml" "$tmp/out" > "$tmp/anew.log" 2>&1 && grep -q " done (" "$tmp/anew.log" &&
  echo "ok: a new submission starts its shard anew" || { echo "FAIL: a new submission"; cat "$tmp/anew.log"; fail=1; }
refused() {  # refused WHAT PATTERN COMMAND...
  local what=$1 pattern=$2; shift 2
  local rc=0
  "$@" > "$tmp/o" 2> "$tmp/e" || rc=$?
  if [ "$rc" -eq 2 ] && [ "$(wc -l < "$tmp/e")" -eq 1 ] && grep -q "$pattern" "$tmp/e" && [ ! -s "$tmp/o" ]; then
    echo "ok: $what refused"
  else
    echo "FAIL: $what: exit $rc"; cat "$tmp/o" "$tmp/e"; fail=1
  fi
}
refused "no arguments" "usage:" bash "$src/scripts/slurm_sweep.sh"
refused "no array" "SLURM_ARRAY_TASK_ID is not set" env -u SLURM_ARRAY_TASK_ID bash "$src/scripts/slurm_sweep.sh" "$tmp/s.yaml" "$tmp/x"
refused "a task outside the array" "task id 9 is outside the array 1-2" task 9 1 2 2 "$tmp/s.yaml" "$tmp/x"
refused "a stepped array" "must be contiguous" task 1 1 5 3 "$tmp/s.yaml" "$tmp/x"
refused "RESUME=yes" "RESUME must be 0 or 1" env RESUME=yes bash -c 'SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=1 SLURM_ARRAY_TASK_COUNT=1 DRONEGAME=$0 bash "$1" "$2" "$3"' "$bin" "$src/scripts/slurm_sweep.sh" "$tmp/s.yaml" "$tmp/x"
refused "SLURM_RESTART_COUNT=x" "SLURM_RESTART_COUNT must be a whole number" env SLURM_RESTART_COUNT=x bash -c 'SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=1 SLURM_ARRAY_TASK_COUNT=1 DRONEGAME=$0 bash "$1" "$2" "$3"' "$bin" "$src/scripts/slurm_sweep.sh" "$tmp/s.yaml" "$tmp/x"
refused "no binary" "no build/bin/dronegame under" env -C "$tmp" PATH=/usr/bin:/bin SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=1 SLURM_ARRAY_TASK_COUNT=1 bash "$src/scripts/slurm_sweep.sh" "$tmp/s.yaml" "$tmp/x"
exit $fail
