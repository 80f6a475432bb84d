#!/usr/bin/env bash
# `dronegame plot` on a 100-drone head-on run and on a sweep directory writes every figure it
# documents (scripts/plot.py), each a non-empty PNG; bad input exits 2 with a message.
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/run" >/dev/null 2>&1
"$bin" plot "$tmp/run" > "$tmp/run.list"
check_pngs() {
  local dir=$1; shift
  local f
  for f in "$@"; do
    local p="$dir/plots/$f.png"
    [ -s "$p" ] || { echo "FAIL: $p missing or empty"; exit 1; }
    [ "$(head -c 8 "$p" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || { echo "FAIL: $p is not a PNG"; exit 1; }
    [ "$(stat -c %s "$p")" -gt 10000 ] || { echo "FAIL: $p is suspiciously small"; exit 1; }
  done
}
check_pngs "$tmp/run" snapshots_xy snapshots_xz crossings min_distance speed lanes flow delay solver
echo "ok: run directory: $(wc -l < "$tmp/run.list") figures"
# chosen snapshot times
"$bin" plot "$tmp/run" --times 10,20 >/dev/null
# a sweep directory: one key over two values and two seeds
cat > "$tmp/sweep.yaml" <<YAML
base: $src/configs/headon.yaml
set:
  sim.duration_s: 20
  monitor.flow_window_s: 2
seeds: [1, 2]
vary:
  scenario.drones: [10, 30]
YAML
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/sweep" --jobs 2 >/dev/null 2>&1
"$bin" plot "$tmp/sweep" > "$tmp/sweep.list"
check_pngs "$tmp/sweep" sweep_scenario_drones fundamental_diagram
echo "ok: sweep directory: $(wc -l < "$tmp/sweep.list") figures"
# An interrupted sweep's run (complete = false) is no result: left out, and said (its partial
# figures were averaged in as if complete).
cp -r "$tmp/sweep" "$tmp/isweep"
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "complete") c = i } NR == 2 { $c = "false" } { print }' \
  "$tmp/sweep/table.csv" > "$tmp/isweep/table.csv"
"$bin" plot "$tmp/isweep" > /dev/null 2> "$tmp/iplot.err" || { echo "FAIL: plot of an interrupted sweep"; cat "$tmp/iplot.err"; exit 1; }
grep -q "1 of .* runs did not complete (complete = false): left out of the figures" "$tmp/iplot.err" ||
  { echo "FAIL: the incomplete run is not said: $(cat "$tmp/iplot.err")"; exit 1; }
check_pngs "$tmp/isweep" sweep_scenario_drones fundamental_diagram
echo "ok: an incomplete run of a sweep is left out of its figures, and said"
# A completed run whose directory is not here (a merge that could not copy it): its windows were
# left out of the fundamental diagram with no word, the title counting it.
cp -r "$tmp/sweep" "$tmp/msweep" && rm -r "$tmp/msweep/runs/0001"
"$bin" plot "$tmp/msweep" > /dev/null 2> "$tmp/mplot.err" || { echo "FAIL: plot of a sweep without a run"; cat "$tmp/mplot.err"; exit 1; }
grep -q "1 completed runs have no runs/NNNN/flow.csv here (first: 0001): left out of the fundamental diagram" "$tmp/mplot.err" ||
  { echo "FAIL: the missing run is not said: $(cat "$tmp/mplot.err")"; exit 1; }
echo "ok: a sweep's run that is not here is said, not counted"
# A grid axis crossed with two vary axes that leave out the base value (loss 0, delay 0): no run
# holds both at their own most common values, yet the grid axis has its figure, at a point
# runs have (each key's most common value, combined, had left it out as "no completed run").
cat > "$tmp/vsweep.yaml" <<YAML
base: $src/configs/headon.yaml
set:
  scenario.drones: 6
  sim.duration_s: 2
  monitor.flow_window_s: 1
seeds: [1]
grid:
  comm.burst_enter: [0, 0.2]
vary:
  comm.loss: [0.1, 0.3]
  comm.delay_s: [0.2, 0.4]
YAML
"$bin" sweep "$tmp/vsweep.yaml" --out "$tmp/vsweep" --jobs 2 >/dev/null 2>&1
"$bin" plot "$tmp/vsweep" > /dev/null 2> "$tmp/vplot.err" || { echo "FAIL: plot of the vary sweep"; cat "$tmp/vplot.err"; exit 1; }
! grep -q "no completed run" "$tmp/vplot.err" || { echo "FAIL: $(cat "$tmp/vplot.err")"; exit 1; }
check_pngs "$tmp/vsweep" sweep_comm_burst_enter sweep_comm_loss sweep_comm_delay_s
echo "ok: a grid axis with two vary axes off the base has its figure"
# bad input
expect2() {
  set +e; "$bin" plot "$@" > "$tmp/out" 2>&1; local rc=$?; set -e
  [ "$rc" -eq 2 ] || { echo "FAIL: plot $* exited $rc, want 2"; cat "$tmp/out"; exit 1; }
  grep -q "error" "$tmp/out" || { echo "FAIL: plot $*: no error message"; exit 1; }
}
expect2 "$tmp/nothing"
expect2 "$tmp/run" --times 10,abc
expect2 "$tmp/run" --times 1_0
expect2 "$tmp/run" --times 1000
# The run's end (40 s) starts no period, so trajectories.csv has no row there: said so
expect2 "$tmp/run" --times 40
grep -q "the run's end, 40 s, starts no control period" "$tmp/out" || { echo "FAIL: --times 40: $(cat "$tmp/out")"; exit 1; }
mkdir "$tmp/empty"; expect2 "$tmp/empty"
[ ! -e "$tmp/empty/plots" ] || { echo "FAIL: a refused plot made $tmp/empty/plots"; exit 1; }
# A file cut short since the run wrote it (its rows are whole, a killed run's too): its torn last
# row still parsed, padded with NaN or as a number cut in its digits, and plot and view drew it.
cp -r "$tmp/run" "$tmp/torn"
head -c -17 "$tmp/run/trajectories.csv" > "$tmp/torn/trajectories.csv"
expect2 "$tmp/torn"
grep -q "trajectories.csv: does not end with a whole line" "$tmp/out" || { echo "FAIL: torn trajectories: $(cat "$tmp/out")"; exit 1; }
set +e; "$bin" view "$tmp/torn" > "$tmp/out" 2>&1; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "does not end with a whole line" "$tmp/out" ||
  { echo "FAIL: view of a torn run exited $rc, want 2"; cat "$tmp/out"; exit 1; }
cp "$tmp/run/trajectories.csv" "$tmp/torn/trajectories.csv"
printf '1,2\n' >> "$tmp/torn/drones.csv"
expect2 "$tmp/torn"
grep -q "drones.csv: line .* has 2 fields" "$tmp/out" || { echo "FAIL: short row: $(cat "$tmp/out")"; exit 1; }
# A cell that is no number (plot drew it as a category axis, exit 0) and a drone-instant missing
# from trajectories.csv (view drew that drone at the origin, exit 0).
cp -r "$tmp/run" "$tmp/cell"
sed -i '3s/^[^,]*,/x,/' "$tmp/cell/timeseries.csv"
expect2 "$tmp/cell"
grep -q "timeseries.csv: line 3: time_s is 'x', not a number" "$tmp/out" || { echo "FAIL: a bad cell: $(cat "$tmp/out")"; exit 1; }
cp -r "$tmp/run" "$tmp/gap"
sed -i '1000d' "$tmp/gap/trajectories.csv"
set +e; "$bin" view "$tmp/gap" > "$tmp/out" 2>&1; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "has 99 rows of 100 drones: damaged" "$tmp/out" ||
  { echo "FAIL: view of a run with a drone-instant missing exited $rc, want 2"; cat "$tmp/out"; exit 1; }
# Files every run writes at its start, gone or emptied since: plot and view drew the run without
# them (no obstacles, no events) and exited 0; view read an empty CSV as one without rows.
expect2_both() {  # DIR PATTERN: plot and view exit 2 and say PATTERN
  local tool rc
  for tool in plot view; do
    set +e; "$bin" "$tool" "$1" > "$tmp/out" 2>&1; rc=$?; set -e
    [ "$rc" -eq 2 ] && grep -q "$2" "$tmp/out" ||
      { echo "FAIL: $tool of $1 exited $rc, want 2 and '$2'"; cat "$tmp/out"; exit 1; }
  done
}
cp -r "$tmp/run" "$tmp/noevents" && rm "$tmp/noevents/events.csv"
expect2_both "$tmp/noevents" "events.csv: no such file"
cp -r "$tmp/run" "$tmp/noobst" && : > "$tmp/noobst/obstacles.csv"
expect2_both "$tmp/noobst" "obstacles.csv: empty file (no header)"
cp -r "$tmp/run" "$tmp/noobstev" && rm "$tmp/noobstev/obstacle_events.csv"
set +e; "$bin" view "$tmp/noobstev" > "$tmp/out" 2>&1; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "obstacle_events.csv: no such file" "$tmp/out" ||
  { echo "FAIL: view without obstacle_events.csv exited $rc"; cat "$tmp/out"; exit 1; }
# drones.csv cut at a line boundary (the delay figure left the missing drones out), and a run
# whose fault model was on without its comm.csv (no comm figure, no word).
cp -r "$tmp/run" "$tmp/fewdrones" && sed -i '$d' "$tmp/fewdrones/drones.csv"
expect2 "$tmp/fewdrones"
grep -q "drones.csv: 99 rows for the summary's 100 drones: damaged" "$tmp/out" || { echo "FAIL: drones.csv cut: $(cat "$tmp/out")"; exit 1; }
cp -r "$tmp/run" "$tmp/nocomm"
/usr/bin/python3 -c 'import json, sys; p = sys.argv[1]; s = json.load(open(p)); s["comm"]["active"] = True; json.dump(s, open(p, "w"))' "$tmp/nocomm/summary.json"
expect2 "$tmp/nocomm"
grep -q "comm.csv: no such file" "$tmp/out" || { echo "FAIL: comm.csv missing: $(cat "$tmp/out")"; exit 1; }
echo "ok: files a run writes at its start, missing or emptied, and a cut drones.csv refused by plot and view"
# NaN and inf cells (dronegame writes neither: an empty cell is "not applicable") were numbers to
# plot (exit 0, a NaN window counted, a delay histogram of 9 of 10 drones), in the tables read
# whole and in the large ones alike; and a refusal half-way left some figures written over the
# run's earlier plots/ (they are now made aside and moved in once all are made).
cp -r "$tmp/run" "$tmp/nan"
sed -i '30s/^\([^,]*\),[^,]*/\1,nan/' "$tmp/nan/timeseries.csv"
expect2_both "$tmp/nan" "timeseries.csv.*30.*'nan'.*finite"
cp -r "$tmp/run" "$tmp/inf"
sed -i '500s/^\([^,]*,[^,]*,[^,]*\),[^,]*/\1,inf/' "$tmp/inf/trajectories.csv"
expect2 "$tmp/inf"
grep -q "trajectories.csv: line 500: .* is inf, not a finite number" "$tmp/out" || { echo "FAIL: inf in trajectories: $(cat "$tmp/out")"; exit 1; }
before=$(cd "$tmp/run/plots" && ls -l --time-style=+%s.%N | md5sum)
cp "$tmp/run/solver.csv" "$tmp/solver.keep" && rm "$tmp/run/solver.csv"
expect2 "$tmp/run"
grep -q "solver.csv: no such file" "$tmp/out" || { echo "FAIL: no solver.csv: $(cat "$tmp/out")"; exit 1; }
[ "$(cd "$tmp/run/plots" && ls -l --time-style=+%s.%N | md5sum)" = "$before" ] && [ -z "$(ls -A "$tmp/run" | grep '^\.plots-')" ] ||
  { echo "FAIL: a plot refused half-way changed plots/ or left its work directory"; ls -la "$tmp/run" "$tmp/run/plots"; exit 1; }
mv "$tmp/solver.keep" "$tmp/run/solver.csv"
# A summary.json of another shape (separation null): the file and the field named (it was "a
# file is damaged or truncated (AttributeError ...)").
cp -r "$tmp/run" "$tmp/nosep"
/usr/bin/python3 -c 'import json, sys; p = sys.argv[1]; s = json.load(open(p)); s["separation"] = None; json.dump(s, open(p, "w"))' "$tmp/nosep/summary.json"
expect2_both "$tmp/nosep" "nosep/summary.json: separation is null, not an object"
echo "ok: NaN and inf cells, a summary of another shape refused naming file and field; a refused plot leaves plots/ as it was"
# view of damage that was drawn or raised (a probe): a cylinder row of empty cells (drawn at the
# origin with no radius), brackets nested 100,000 deep in summary.json (RecursionError), and a
# lost drone's time of 401 digits (OverflowError): one line, exit 2.
expect2_view() {  # DIR PATTERN
  local rc
  set +e; "$bin" view "$1" > "$tmp/out" 2>&1; rc=$?; set -e
  [ "$rc" -eq 2 ] && grep -q "$2" "$tmp/out" && ! grep -q Traceback "$tmp/out" ||
    { echo "FAIL: view of $1 exited $rc, want 2 and '$2'"; cat "$tmp/out"; exit 1; }
}
cp -r "$tmp/run" "$tmp/cyl" && echo "cylinder,,,," >> "$tmp/cyl/obstacles.csv"
expect2_view "$tmp/cyl" "obstacles.csv:3: no x_m: damaged"
cp -r "$tmp/run" "$tmp/deep" && /usr/bin/python3 -c 'import sys; open(sys.argv[1], "w").write("[" * 100000 + "]" * 100000)' "$tmp/deep/summary.json"
expect2_view "$tmp/deep" "summary.json: not valid JSON: damaged or truncated (RecursionError"
cp -r "$tmp/run" "$tmp/bigtime"
/usr/bin/python3 -c 'import json, sys; p = sys.argv[1]; s = json.load(open(p)); s["lost_drones"] = [{"drone": 1, "time_s": 10 ** 400, "reason": "x"}]; json.dump(s, open(p, "w"))' "$tmp/bigtime/summary.json"
expect2_view "$tmp/bigtime" "lost_drones: .* is not finite: damaged"
echo "ok: view refuses a cylinder of empty cells, JSON nested too deep, a time beyond any float"
# A sweep where no run completed: nothing to plot (exit 0 with an empty fundamental diagram
# before); --times on a sweep (ignored before); a sweep with no table yet (running, or killed).
cp -r "$tmp/sweep" "$tmp/nosweep" && rm -rf "$tmp/nosweep/plots"
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "complete") c = i } NR > 1 { $c = "false" } { print }' \
  "$tmp/sweep/table.csv" > "$tmp/nosweep/table.csv"
expect2 "$tmp/nosweep"
grep -q "none of its 4 runs completed" "$tmp/out" && [ ! -e "$tmp/nosweep/plots" ] || { echo "FAIL: no run completed: $(cat "$tmp/out")"; exit 1; }
expect2 "$tmp/sweep" --times 5
grep -q "is a sweep directory" "$tmp/out" || { echo "FAIL: --times on a sweep: $(cat "$tmp/out")"; exit 1; }
mkdir "$tmp/running" && cp "$tmp/sweep/shard.json" "$tmp/running/"
expect2 "$tmp/running"
grep -q "a sweep with no table.csv yet" "$tmp/out" || { echo "FAIL: a sweep with no table: $(cat "$tmp/out")"; exit 1; }
# One shard of a sweep: plotted, and said to be one shard.
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/shard" --shard 1/2 --jobs 2 >/dev/null 2>&1
"$bin" plot "$tmp/shard" > /dev/null 2> "$tmp/splot.err" && grep -q "shard 1 of 2 of a sweep: its runs only" "$tmp/splot.err" ||
  { echo "FAIL: plot of a shard: $(cat "$tmp/splot.err")"; exit 1; }
echo "ok: a sweep with no completed run, --times on a sweep, a sweep with no table refused; a shard said"
head -c -5 "$tmp/sweep/table.csv" > "$tmp/table.csv" && cp "$tmp/table.csv" "$tmp/sweep/table.csv"
expect2 "$tmp/sweep"
echo "ok: bad input exits 2"
