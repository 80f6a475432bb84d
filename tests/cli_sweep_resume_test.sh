#!/usr/bin/env bash
# `sweep --resume` continues a sweep that was stopped or killed: the runs that completed are kept
# (their row.csv and a complete summary), the others run anew, and the table is the sweep's
# (byte for byte but the wall-clock columns); resuming another sweep, another shard, or a
# directory with nothing to resume exits 2 and changes nothing.
set -u
bin=$1; src=$(cd "$2" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
cat > "$tmp/sweep.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  scenario.drones: 4
  sim.duration_s: 2
seeds: [1, 2]
vary:
  comm.loss: [0.1, 0.3]
SWEEP
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/all" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the sweep"; exit 1; }
# but the wall-clock columns (wall_*), which differ between any two runs
keep=$(head -1 "$tmp/all/table.csv" | tr ',' '\n' | grep -nv '^wall' | cut -d: -f1 | paste -sd,)
same_table() { cmp <(cut -d, -f"$keep" "$tmp/all/table.csv") <(cut -d, -f"$keep" "$1/table.csv"); }

# A sweep killed after two runs (SIGKILL leaves no table): run 0001 part-way (its summary a
# checkpoint), run 0002 never begun.
cp -r "$tmp/all" "$tmp/killed"
rm -f "$tmp/killed/table.csv" "$tmp/killed/runs/0001/row.csv"
sed -i 's/"checkpoint": false/"checkpoint": true/; s/"complete": true/"complete": false/' "$tmp/killed/runs/0001/summary.json"
rm -rf "$tmp/killed/runs/0002"
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/killed" --jobs 2 --resume > "$tmp/resume.log" 2>&1 ||
  { echo "FAIL: --resume exited $?"; cat "$tmp/resume.log"; exit 1; }
[ "$(grep -c 'kept, it completed before' "$tmp/resume.log")" -eq 2 ] && grep -q "run 0001 done" "$tmp/resume.log" &&
  grep -q "run 0002 done" "$tmp/resume.log" && echo "ok: runs 0000 and 0003 kept, 0001 and 0002 run again" ||
  { echo "FAIL: which runs were kept"; cat "$tmp/resume.log"; fail=1; }
same_table "$tmp/killed" && echo "ok: the resumed sweep's table is the sweep's" || { echo "FAIL: the resumed table differs"; fail=1; }
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/killed/runs/0001" > /dev/null || { echo "FAIL: run 0001's files"; fail=1; }
# A row that is not this run's (a sweep file edited in between would be refused below; a row
# of another run copied in is not kept).
cp "$tmp/all/runs/0000/row.csv" "$tmp/killed/runs/0003/row.csv"
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/killed" --jobs 2 --resume > "$tmp/resume2.log" 2>&1 || fail=1
grep -q "run 0003 done" "$tmp/resume2.log" && same_table "$tmp/killed" && echo "ok: a row not the run's own is run again" ||
  { echo "FAIL: another run's row was kept"; cat "$tmp/resume2.log"; fail=1; }

# A row of another build's columns (a figure fewer) is run again, not mixed into the table.
sed -i '1s/,[^,]*$//; 2s/,[^,]*$//' "$tmp/killed/runs/0000/row.csv"
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/killed" --jobs 2 --resume > "$tmp/resume3.log" 2>&1 || fail=1
grep -q "run 0000 done" "$tmp/resume3.log" && same_table "$tmp/killed" && echo "ok: a row of other columns is run again" ||
  { echo "FAIL: a row of other columns was kept"; cat "$tmp/resume3.log"; fail=1; }

# A resume stopped in turn (SIGINT while it reruns a long run 0000; a requeued Slurm task that
# hits its time limit again): the completed run 0001 after it stays complete in the table (it was
# written as never begun); a resume killed (SIGKILL) leaves no stale table.csv for a merge.
cat > "$tmp/long.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  scenario.drones: 4
seeds: [1]
vary:
  sim.duration_s: [4000, 2]
SWEEP
wait_for() {  # wait_for FILE: up to 20 s
  local _
  for _ in $(seq 1 200); do [ -e "$1" ] && return 0; sleep 0.1; done
  echo "FAIL: $1 never came"; return 1
}
"$bin" sweep "$tmp/long.yaml" --out "$tmp/long" --jobs 2 > /dev/null 2>&1 &
pid=$!; wait_for "$tmp/long/runs/0001/row.csv" || fail=1; sleep 0.5
kill -INT "$pid"; wait "$pid" 2>/dev/null || true
"$bin" sweep "$tmp/long.yaml" --out "$tmp/long" --jobs 1 --resume > "$tmp/long.log" 2>&1 &
pid=$!; sleep 1.5; kill -INT "$pid"; wait "$pid" 2>/dev/null || true
grep -q '^0001,.*,true,' "$tmp/long/table.csv" && grep -q '^0000,.*,false' "$tmp/long/table.csv" &&
  echo "ok: a resume stopped while it reruns a run keeps the completed runs after it" ||
  { echo "FAIL: the stopped resume's table"; cat "$tmp/long.log" "$tmp/long/table.csv"; fail=1; }
"$bin" sweep "$tmp/long.yaml" --out "$tmp/long" --jobs 1 --resume > /dev/null 2>&1 &
pid=$!; sleep 1.5; kill -KILL "$pid"; wait "$pid" 2>/dev/null || true
[ ! -e "$tmp/long/table.csv" ] && echo "ok: a killed resume leaves no stale table.csv" ||
  { echo "FAIL: a killed resume left the earlier table.csv"; fail=1; }

refused() {  # refused WHAT PATTERN ARGS...: exit 2 with PATTERN, the directory as it was
  local what=$1 pattern=$2; shift 2
  local before rc=0
  before=$(find "$tmp/all" -type f ! -name .dronegame.lock | sort | xargs md5sum 2>/dev/null | md5sum)
  "$bin" sweep "$@" > "$tmp/out" 2>&1 || rc=$?
  if [ "$rc" -eq 2 ] && grep -q -- "$pattern" "$tmp/out" &&
     [ "$before" = "$(find "$tmp/all" -type f ! -name .dronegame.lock | sort | xargs md5sum 2>/dev/null | md5sum)" ]; then
    echo "ok: $what refused"
  else
    echo "FAIL: $what: exit $rc"; cat "$tmp/out"; fail=1
  fi
}
sed 's/comm.loss: \[0.1, 0.3\]/comm.loss: [0.1, 0.4]/' "$tmp/sweep.yaml" > "$tmp/other.yaml"
refused "another sweep" "holds another sweep" "$tmp/other.yaml" --out "$tmp/all" --resume
# keep_runs changed: the runs kept would lack the trajectories the others have (it was resumed).
printf 'keep_runs: true\n' | cat "$tmp/sweep.yaml" - > "$tmp/kept.yaml"
refused "keep_runs changed" "holds another sweep" "$tmp/kept.yaml" --out "$tmp/all" --resume
refused "another shard" "holds shard 1/1 of this sweep, not 1/2" "$tmp/sweep.yaml" --out "$tmp/all" --resume --shard 1/2
refused "--resume with --replace" "give one of them" "$tmp/sweep.yaml" --out "$tmp/all" --resume --replace
mkdir "$tmp/empty"
refused "an empty directory" "holds no earlier run of this sweep to resume" "$tmp/sweep.yaml" --out "$tmp/empty" --resume
exit $fail
