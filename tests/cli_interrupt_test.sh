#!/usr/bin/env bash
# A run stopped mid-way keeps what it computed.
# SIGINT: the run stops, exits 1, and leaves a summary marked incomplete with every step computed
# so far in trajectories.csv.
# SIGKILL (nothing gets to clean up): every CSV still parses, with whole rows only, and
# summary.json is the last checkpoint's, marked incomplete (complete false, checkpoint true), its
# communication counts those of comm.csv's rows up to it (the runs lose 10% of the messages).
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# starts a long 40-drone run into $tmp/$1 and waits until $1/$2 has more than $3 lines
start() {
  "$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/$1" --set scenario.drones=40 \
    --set sim.duration_s=400 --set solver.threads=1 --set monitor.checkpoint_every_s=1 \
    --set comm.loss=0.1 >"$tmp/$1.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 300); do
    [ -s "$tmp/$1/$2" ] && [ "$(wc -l < "$tmp/$1/$2")" -gt "$3" ] && return 0
    sleep 0.1
  done
}
stop() {  # sends $1 and expects exit code $2
  kill "-$1" "$pid"
  set +e; wait "$pid" 2>/dev/null; rc=$?; set -e
  [ "$rc" -eq "$2" ] || { echo "FAIL: SIG$1: exit $rc, want $2"; exit 1; }
}

start int trajectories.csv 200
stop INT 1
grep -q '"complete": false' "$tmp/int/summary.json" || { echo "FAIL: summary not incomplete"; exit 1; }
steps=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$tmp/int/summary.json")
rows=$(($(wc -l < "$tmp/int/trajectories.csv") - 1))
[ "$rows" -eq $((steps * 40)) ] || { echo "FAIL: $rows rows for $steps steps"; exit 1; }
[ "$steps" -gt 0 ] && [ "$steps" -lt 4000 ]
echo "ok: interrupted after $steps steps, summary incomplete, $rows rows kept"

# past a few checkpoints (timeseries.csv: one row per control instant of 0.1 s)
start kill timeseries.csv 35
stop KILL 137
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/kill" --expect-incomplete
sim=$(sed -n 's/.*"sim_time_s": \([0-9.]*\).*/\1/p' "$tmp/kill/summary.json" | head -1)
awk -v s="$sim" 'BEGIN { exit !(s >= 3) }' || { echo "FAIL: last checkpoint at $sim s"; exit 1; }
# A checkpoint's steps and simulated time agree as the final summary's do (steps x 0.1 s; its
# time was the last step's start, a period short).
csteps=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$tmp/kill/summary.json" | head -1)
awk -v s="$sim" -v n="$csteps" 'BEGIN { d = s - n * 0.1; exit !(d < 1e-6 && d > -1e-6) }' ||
  { echo "FAIL: the checkpoint says $csteps steps and $sim s"; exit 1; }
rows=$(($(wc -l < "$tmp/kill/trajectories.csv") - 1))
[ $((rows % 40)) -eq 0 ] || { echo "FAIL: $rows trajectory rows: not whole steps of 40 drones"; exit 1; }
echo "ok: killed after $((rows / 40)) steps; files parse; summary incomplete at t = $sim s"

# A sweep stopped (SIGINT, SIGTERM, SIGHUP: a terminal or ssh session gone): the running runs end at their last whole period, none other
# begins, and table.csv is written, every run not completed marked so; exit 1.
cat > "$tmp/sweep.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  scenario.drones: 10
  sim.duration_s: 20000
  solver.threads: 1
seeds: [1, 2, 3, 4]
SWEEP
for sig in INT TERM HUP; do
  "$bin" sweep "$tmp/sweep.yaml" --out "$tmp/sw$sig" --jobs 2 >"$tmp/sw$sig.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 300); do
    [ -s "$tmp/sw$sig/runs/0001/timeseries.csv" ] && [ "$(wc -l < "$tmp/sw$sig/runs/0001/timeseries.csv")" -gt 20 ] && break
    sleep 0.1
  done
  sleep 0.5
  stop "$sig" 1
  t=$tmp/sw$sig/table.csv
  [ -s "$t" ] || { echo "FAIL: SIG$sig: no table.csv"; cat "$tmp/sw$sig.log"; exit 1; }
  [ "$(wc -l < "$t")" -eq 5 ] || { echo "FAIL: SIG$sig: $(wc -l < "$t") lines in table.csv"; exit 1; }
  fields=$(head -1 "$t" | tr -cd ',' | wc -c)
  col=$(head -1 "$t" | tr ',' '\n' | grep -nx complete | cut -d: -f1)
  for r in 0 1 2 3; do
    row=$(sed -n "$((r + 2))p" "$t")
    [ "$(tr -cd ',' <<<"$row" | wc -c)" -eq "$fields" ] || { echo "FAIL: SIG$sig: run $r's row: $row"; exit 1; }
    [ "$(cut -d, -f"$col" <<<"$row")" = false ] || { echo "FAIL: SIG$sig: run $r not marked incomplete"; exit 1; }
  done
  for r in 0000 0001; do
    grep -q '"complete": false' "$tmp/sw$sig/runs/$r/summary.json" || { echo "FAIL: SIG$sig: run $r's summary"; exit 1; }
    /usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/sw$sig/runs/$r" > /dev/null || { echo "FAIL: SIG$sig: run $r's files"; exit 1; }
    grep -q '"checkpoint": false' "$tmp/sw$sig/runs/$r/summary.json" || { echo "FAIL: SIG$sig: run $r's summary is a checkpoint, not its end"; exit 1; }
  done
  [ ! -e "$tmp/sw$sig/runs/0002" ] && [ ! -e "$tmp/sw$sig/runs/0003" ] || { echo "FAIL: SIG$sig: a run begun after the signal"; exit 1; }
  grep -q "run 0000 interrupted after" "$tmp/sw$sig.log" && grep -q "4 runs, 4 incomplete (interrupted)" "$tmp/sw$sig.log" ||
    { echo "FAIL: SIG$sig: the sweep's messages"; cat "$tmp/sw$sig.log"; exit 1; }
  echo "ok: sweep stopped by SIG$sig: exit 1, table.csv with the 4 runs marked incomplete, 2 begun and kept"
done

# Under nohup a hang-up stays ignored: the run goes on, and Ctrl-C still stops it.
nohup "$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/nohup" --set scenario.drones=6 \
  --set sim.duration_s=4000 > "$tmp/nohup.log" 2>&1 &
pid=$!
sleep 1
kill -HUP "$pid"
sleep 0.5
kill -0 "$pid" 2>/dev/null || { echo "FAIL: a run under nohup ended on SIGHUP"; exit 1; }
stop INT 1
echo "ok: under nohup a hang-up is ignored; SIGINT still stops the run (exit 1)"
# A reader of the output that goes away (`| head`, `| true`) stops nothing: no death by SIGPIPE
# (exit 141), the run completes with its files, in-process and distributed, and a sweep writes its
# table.
rc=$( ( "$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/pipe_in" --set sim.duration_s=4 2>&1; echo $? >"$tmp/pipe_in.rc" ) | true; cat "$tmp/pipe_in.rc")
[ "$rc" -eq 0 ] && grep -q '"complete": true' "$tmp/pipe_in/summary.json" ||
  { echo "FAIL: an in-process run whose output reader went away: exit $rc"; exit 1; }
for helper in view plot; do
  rc=$( ( "$bin" "$helper" "$tmp/pipe_in" 2>&1; echo $? >"$tmp/pipe_$helper.rc" ) | true; cat "$tmp/pipe_$helper.rc")
  [ "$rc" -eq 0 ] || { echo "FAIL: dronegame $helper whose output reader went away: exit $rc"; exit 1; }
done
rc=$( ( "$bin" run "$src/configs/headon.yaml" --out "$tmp/pipe_dist" --set scenario.drones=4 --set sim.duration_s=4 2>&1; echo $? >"$tmp/pipe_dist.rc" ) | head -1 >/dev/null; for _ in $(seq 1 300); do [ -s "$tmp/pipe_dist.rc" ] && break; sleep 0.2; done; cat "$tmp/pipe_dist.rc" 2>/dev/null || echo timeout)
[ "$rc" -eq 0 ] && grep -q '"complete": true' "$tmp/pipe_dist/summary.json" ||
  { echo "FAIL: a distributed run whose output reader went away: exit $rc"; exit 1; }
cat > "$tmp/pipe_sweep.yaml" <<YAML
base: $src/configs/oneonone.yaml
set:
  sim.duration_s: 2
seeds: [1, 2]
vary:
  game.beta0: [10]
YAML
rc=$( ( "$bin" sweep "$tmp/pipe_sweep.yaml" --out "$tmp/pipe_sweep" --jobs 1 2>&1; echo $? >"$tmp/pipe_sweep.rc" ) | true; cat "$tmp/pipe_sweep.rc")
[ "$rc" -eq 0 ] && [ -s "$tmp/pipe_sweep/table.csv" ] ||
  { echo "FAIL: a sweep whose output reader went away: exit $rc"; exit 1; }
echo "ok: a reader of the output that goes away stops nothing (in-process, distributed, sweep: exit 0, files whole)"
# Killed before its first checkpoint: the summary of the start says the fault model is on, with a
# class for every ordered pair of groups and no traffic (it said off, no classes, mean age 0).
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/early" --set scenario.drones=40 \
  --set sim.duration_s=400 --set solver.threads=1 --set monitor.checkpoint_every_s=400 \
  --set comm.loss=0.1 > "$tmp/early.log" 2>&1 &
pid=$!
for _ in $(seq 1 300); do [ -s "$tmp/early/trajectories.csv" ] && break; sleep 0.05; done
stop KILL 137
/usr/bin/python3 - "$tmp/early/summary.json" <<'PY' || { echo "FAIL: the start's summary"; cat "$tmp/early/summary.json"; exit 1; }
import json, sys
s = json.load(open(sys.argv[1]))
c = s["comm"]
assert s["complete"] is False and s["checkpoint"] is True, (s["complete"], s["checkpoint"])
assert c["active"] is True and c["sent"] == 0 and c["mean_prediction_age_s"] is None, c
assert sorted((k["from_group"], k["to_group"]) for k in c["by_link_class"]) == [(0, 0), (0, 1), (1, 0), (1, 1)], c["by_link_class"]
PY
echo "ok: killed before its first checkpoint, the summary says the fault model is on"
