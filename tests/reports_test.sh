#!/usr/bin/env bash
# The report scripts (table1, sensitivity, comm, sweep, flow, baselines, run) at a small
# scale: the base point that each `vary` axis runs again counts once; a shard, another
# scenario's sweep, an incomplete or missing table are refused with exit 2 and one line; the
# sensitivity report names the scenario from the runs, not the directory, and prints the
# paper's value only at the paper's drone count.
set -u
bin=$1; src=$(cd "$2" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
refused() {  # refused WHAT PATTERN COMMAND...: exit 2, a one-line error matching PATTERN, no output
  local what=$1 pattern=$2; shift 2
  local rc=0
  "$@" > "$tmp/out" 2> "$tmp/err" || rc=$?
  if [ "$rc" -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "$pattern" "$tmp/err" && [ ! -s "$tmp/out" ]; then
    echo "ok: $what refused"
  else
    echo "FAIL: $what: exit $rc"; cat "$tmp/err"; fail=1
  fi
}
# Table 1's shape, one-on-one for 1 s with one iteration of the paper scheme: every step's gap
# is above tolerance, 10 per run, 20 per cell of two seeds.
cat > "$tmp/t1.yaml" <<SWEEP
base: $src/configs/oneonone.yaml
seeds: [1, 2]
set:
  sim.duration_s: 1
  solver.method: paper
  solver.max_iterations: 1
  solver.tolerance: 1e-12
grid:
  game.proximity_gradient: [as_written, paper_tables]
vary:
  game.horizon_s: [2.5, 5, 10]
  game.d0_m: [0.05, 0.1, 0.2]
  game.beta0: [1, 10, 100]
SWEEP
"$bin" sweep "$tmp/t1.yaml" --out "$tmp/t1" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the Table 1 sweep"; exit 1; }
python3 "$src/scripts/table1_report.py" "$tmp/t1/table.csv" > "$tmp/t1.md" 2> "$tmp/t1.err" ||
  { echo "FAIL: table1_report"; cat "$tmp/t1.err"; exit 1; }
counts=$(awk -F'|' '/^\| (T|R|beta0)/ { gsub(/ /, "", $7); print $7 }' "$tmp/t1.md" | sort -u)
[ "$counts" = "20/20" ] && echo "ok: every Table 1 cell, the base point's too, counts 2 seeds x 10 steps" ||
  { echo "FAIL: the cells' counts: $counts"; cat "$tmp/t1.md"; fail=1; }
grep -q '^| T \[s\] | 5 | 0.34 |' "$tmp/t1.md" && echo "ok: the paper's value beside the base point" ||
  { echo "FAIL: no paper value"; fail=1; }
refused "a missing table" "no such file" python3 "$src/scripts/table1_report.py" "$tmp/none/table.csv"
"$bin" sweep "$tmp/t1.yaml" --out "$tmp/shard" --shard 1/2 --jobs 2 > /dev/null 2>&1
refused "a shard" "merge the shards first" python3 "$src/scripts/table1_report.py" "$tmp/shard"
"$bin" sweep "$tmp/t1.yaml" --out "$tmp/shard2" --shard 2/2 --jobs 2 > /dev/null 2>&1
"$bin" merge "$tmp/shard" "$tmp/shard2" --out "$tmp/merged" > /dev/null 2>&1
python3 "$src/scripts/table1_report.py" "$tmp/merged" > "$tmp/merged.md" 2> "$tmp/merged.err" &&
  cmp -s "$tmp/merged.md" "$tmp/t1.md" && echo "ok: the merged shards' report is the unsharded sweep's" ||
  { echo "FAIL: the merged sweep's report"; cat "$tmp/merged.err"; fail=1; }
# Steps that diverge (the paper scheme undamped, no retries: every step of these runs) are
# counted in gap_unconverged_steps too: a cell counts each step once, its diverged steps beside
# (the report added the two: 40 of a cell's 20 steps).
sed -e 's/  solver.max_iterations: 1/  solver.relaxation: 1/' -e 's/  solver.tolerance: 1e-12/  solver.retries: 0/' \
  "$tmp/t1.yaml" > "$tmp/dv.yaml"
"$bin" sweep "$tmp/dv.yaml" --out "$tmp/dv" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the diverging sweep"; exit 1; }
python3 "$src/scripts/table1_report.py" "$tmp/dv" > "$tmp/dv.md" 2> "$tmp/dv.err" ||
  { echo "FAIL: table1_report of the diverging sweep"; cat "$tmp/dv.err"; exit 1; }
over=$(awk -F'|' '/^\| (T|R|beta0)/ { n = split($7, c, "/"); for (i = 1; i <= n; i++) if (c[i] + 0 > 20) print c[i] }' "$tmp/dv.md")
[ -z "$over" ] && grep -q '^| T \[s\] | 5 | .* 20 (20 diverged) ' "$tmp/dv.md" &&
  echo "ok: a diverged step counts once, its cell saying how many diverged" ||
  { echo "FAIL: the diverged steps' counts (${over:-none over 20})"; cat "$tmp/dv.md"; fail=1; }
head -1 "$tmp/t1/table.csv" > "$tmp/empty.csv"
refused "a table without runs" "no runs" python3 "$src/scripts/table1_report.py" "$tmp/empty.csv"
# A group sensitivity's shape: head-on, 4 drones, two seeds.
cat > "$tmp/s.yaml" <<SWEEP
base: $src/configs/headon.yaml
seeds: [1, 2]
set:
  scenario.drones: 4
  sim.duration_s: 1
grid:
  game.proximity_gradient: [as_written, paper_tables]
vary:
  game.horizon_s: [2.5, 5]
  game.d0_m: [0.1, 0.2]
  game.beta0: [10, 100]
SWEEP
"$bin" sweep "$tmp/s.yaml" --out "$tmp/renamed_sweep" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the sensitivity sweep"; exit 1; }
/usr/bin/python3 "$src/scripts/sensitivity_report.py" "$tmp/renamed_sweep" > "$tmp/s.md" 2> "$tmp/s.err" ||
  { echo "FAIL: sensitivity_report"; cat "$tmp/s.err"; exit 1; }
[ "$(grep -c '^| headon |' "$tmp/s.md")" -eq 6 ] && echo "ok: the scenario read from the runs" ||
  { echo "FAIL: the scenario"; cat "$tmp/s.md"; fail=1; }
grep -q '^| headon | T \[s\] | 5 | - | [0-9.]* ([0-9.]*-[0-9.]*) |' "$tmp/s.md" &&
  grep -q "4 drones, the paper's headon value is of 100" "$tmp/s.err" &&
  echo "ok: two seeds as mean (min-max), no paper value at 4 drones" ||
  { echo "FAIL: the seeds or the paper's value"; cat "$tmp/s.md" "$tmp/s.err"; fail=1; }
sed 's/^grid:/grid:\n  scenario.box_width_m: [2, 6]/' "$tmp/s.yaml" > "$tmp/s2.yaml"
"$bin" sweep "$tmp/s2.yaml" --out "$tmp/wide" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the sweep with another key"; exit 1; }
refused "a sweep of a key the report does not tell apart" "swept scenario.box_width_m" \
  /usr/bin/python3 "$src/scripts/sensitivity_report.py" "$tmp/wide"
refused "Table 1's sweep as a sensitivity" "the oneonone scenario" /usr/bin/python3 "$src/scripts/sensitivity_report.py" "$tmp/t1"
refused "a sensitivity as Table 1" "Table 1 is one-on-one" python3 "$src/scripts/table1_report.py" "$tmp/renamed_sweep"
# The communication report (scripts/comm_report.py): its title from the runs (it was the README
# sweeps' text whatever was given), a level where no run had a value as "-" (it was nan ± nan),
# an incomplete sweep refused (its partial figures were averaged in).
for axis in loss delay_s; do
  cat > "$tmp/c_$axis.yaml" <<SWEEP
base: $src/configs/headon.yaml
seeds: [1, 2]
set:
  scenario.drones: 4
  sim.duration_s: 1
  swarm.rounds: 1
vary:
  comm.$axis: [0.1, 0.3]
SWEEP
  "$bin" sweep "$tmp/c_$axis.yaml" --out "$tmp/c_$axis" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the comm.$axis sweep"; exit 1; }
done
/usr/bin/python3 "$src/scripts/comm_report.py" "$tmp/c_loss" "$tmp/c_delay_s" "$tmp/c.png" > "$tmp/c.md" 2> "$tmp/c.err" ||
  { echo "FAIL: comm_report"; cat "$tmp/c.err"; exit 1; }
[ -s "$tmp/c.png" ] && ! grep -q nan "$tmp/c.md" && grep -q '^| 0.3 | 2 | ' "$tmp/c.md" &&
  echo "ok: comm_report: every level, two seeds, no nan" || { echo "FAIL: comm_report's table"; cat "$tmp/c.md"; fail=1; }
grep -q "^Runs: 4-drone headon, newton solver, rounds per period: 1, 2 seeds" "$tmp/c.md" &&
  echo "ok: comm_report's title from the runs" || { echo "FAIL: comm_report's title"; cat "$tmp/c.md"; fail=1; }
cp -r "$tmp/c_loss" "$tmp/c_partial"
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "complete") c = i } NR == 2 { $c = "false" } { print }' \
  "$tmp/c_loss/table.csv" > "$tmp/c_partial/table.csv"
/usr/bin/python3 "$src/scripts/comm_report.py" "$tmp/c_loss/table.csv" "$tmp/c_delay_s/table.csv" "$tmp/c3.png" > "$tmp/c3.md" 2>&1 &&
  cmp -s "$tmp/c.md" <(sed "s|c3.png|c.png|" "$tmp/c3.md") && echo "ok: comm_report takes the sweeps' table.csv paths too" ||
  { echo "FAIL: comm_report with table.csv paths"; cat "$tmp/c3.md"; fail=1; }
refused "an incomplete communication sweep" "runs did not complete" \
  /usr/bin/python3 "$src/scripts/comm_report.py" "$tmp/c_partial" "$tmp/c_delay_s" "$tmp/c2.png"
# The sweep, flow, baselines and run reports (sweep_report.py, flow_report.py,
# baselines_report.py, run_report.py): an incomplete sweep or a shard refused (they averaged a
# run stopped before its encounter, or never begun, with the others), a swept value in
# scientific notation ordered by value (sorting 1e-05 against texts raised TypeError), the base
# point of several vary axes counted once, a run where no drone crossed reported (null delays
# raised TypeError).
cat > "$tmp/g.yaml" <<SWEEP
base: $src/configs/headon.yaml
seeds: [1, 2]
set:
  scenario.drones: 4
  sim.duration_s: 1
vary:
  solver.tolerance: [0.00001, 0.001]
  game.beta0: [10, 100]
SWEEP
"$bin" sweep "$tmp/g.yaml" --out "$tmp/g" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the tolerance sweep"; exit 1; }
/usr/bin/python3 "$src/scripts/sweep_report.py" "$tmp/g" min_distance_m > "$tmp/g.md" 2> "$tmp/g.err" ||
  { echo "FAIL: sweep_report"; cat "$tmp/g.err"; exit 1; }
# (rows: beta0 10 / 100 at the base tolerance, then the tolerances at the base beta0; numbers by value)
[ "$(awk -F'|' 'NR > 2 { gsub(/ /, ""); print $2 "/" $3 "/" $4 }' "$tmp/g.md" | tr '\n' ' ')" = "1e-05/10/2 0.001/10/2 0.001/100/2 " ] &&
  echo "ok: sweep_report: scientific notation by value, the base point's two seeds once" ||
  { echo "FAIL: sweep_report's rows"; cat "$tmp/g.md"; fail=1; }
# (--help still prints: the output is held back only until the report returns or exits)
/usr/bin/python3 "$src/scripts/flow_report.py" --help | grep -q "^usage: flow_report.py" &&
  echo "ok: a report's --help prints" || { echo "FAIL: flow_report.py --help printed nothing"; fail=1; }
# (a figure that is no number is refused before any row: never half a table on stdout)
refused "a column of text by sweep_report.py" "column complete holds 'true', not numbers" \
  /usr/bin/python3 "$src/scripts/sweep_report.py" "$tmp/g" min_distance_m complete
cp -r "$tmp/g" "$tmp/g_partial"
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "complete") c = i } NR == 3 { $c = "false" } { print }' \
  "$tmp/g/table.csv" > "$tmp/g_partial/table.csv"
for script in "sweep_report.py" "flow_report.py"; do
  extra=; [ "$script" = sweep_report.py ] && extra=min_distance_m
  refused "an incomplete sweep by $script" "runs did not complete" /usr/bin/python3 "$src/scripts/$script" "$tmp/g_partial" $extra
  refused "a shard by $script" "merge the shards first" /usr/bin/python3 "$src/scripts/$script" "$tmp/shard" $extra
  refused "a missing sweep by $script" "no such file or directory" /usr/bin/python3 "$src/scripts/$script" "$tmp/nowhere" $extra
done
/usr/bin/python3 "$src/scripts/flow_report.py" "$tmp/g" > "$tmp/flow.md" 2> "$tmp/flow.err" && [ "$(grep -c '^| 000' "$tmp/flow.md")" -eq 8 ] &&
  echo "ok: flow_report: a row per run" || { echo "FAIL: flow_report"; cat "$tmp/flow.md" "$tmp/flow.err"; fail=1; }
cat > "$tmp/b.yaml" <<SWEEP
base: $src/configs/headon.yaml
seeds: [1]
set:
  scenario.drones: 4
  sim.duration_s: 1
cases:
  h4: {scenario.name: headon}
  c4: {scenario.name: crossing}
grid:
  planner.algorithm: [game, orca]
vary:
  comm.loss: [0, 0.2]
SWEEP
"$bin" sweep "$tmp/b.yaml" --out "$tmp/b" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the cases sweep"; exit 1; }
cp -r "$tmp/b" "$tmp/b_partial"
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "complete") c = i } NR == 2 { $c = "false" } { print }' \
  "$tmp/b/table.csv" > "$tmp/b_partial/table.csv"
refused "an incomplete baselines sweep" "runs did not complete" /usr/bin/python3 "$src/scripts/baselines_report.py" "$tmp/b_partial"
refused "a sweep without cases as baselines" "no column case" /usr/bin/python3 "$src/scripts/baselines_report.py" "$tmp/g"
/usr/bin/python3 "$src/scripts/baselines_report.py" "$tmp/b" > "$tmp/b.md" 2> "$tmp/b.err" && grep -q '^| h4 | fault-free | orca | 1 |' "$tmp/b.md" && grep -q '^| c4 | loss 0.2 | game | 1 |' "$tmp/b.md" &&
  echo "ok: baselines_report on a whole sweep" || { echo "FAIL: baselines_report"; cat "$tmp/b.md" "$tmp/b.err"; fail=1; }
# 1 s of a 4-drone head-on: nobody crosses, so the delays and the lane index are null.
/usr/bin/python3 "$src/scripts/run_report.py" "$tmp/g/runs/0000" > "$tmp/r.md" 2> "$tmp/r.err" &&
  grep -q "lane index at the crossings none; .*no delay (no drone crossed)" "$tmp/r.md" &&
  echo "ok: run_report on a run where no drone crossed" || { echo "FAIL: run_report"; cat "$tmp/r.md" "$tmp/r.err"; fail=1; }
refused "run_report of no run" "not a run directory" /usr/bin/python3 "$src/scripts/run_report.py" "$tmp/g"
# Damage the csv module itself stops at (a power loss's block of zero bytes inside a file that
# still ends whole) and damage inside one of two inputs: one line naming the damaged file, exit 2
# (a traceback, exit 1; or the other input named).
zeroed() {  # zeroed FILE: 200 kB of zero bytes after its header, its other lines kept
  { head -1 "$1"; head -c 200000 /dev/zero; echo; tail -n +2 "$1"; } > "$1.new" && mv "$1.new" "$1"
}
cp -r "$tmp/g/runs/0000" "$tmp/r_zero"; zeroed "$tmp/r_zero/timeseries.csv"
refused "run_report of a zeroed timeseries.csv" "r_zero/timeseries.csv: not a readable CSV: damaged" \
  /usr/bin/python3 "$src/scripts/run_report.py" "$tmp/r_zero"
cp -r "$tmp/g" "$tmp/g_zero"; zeroed "$tmp/g_zero/runs/0001/flow.csv"
refused "flow_report of a zeroed flow.csv" "g_zero/runs/0001/flow.csv: not a readable CSV: damaged" \
  /usr/bin/python3 "$src/scripts/flow_report.py" "$tmp/g_zero"
cp -r "$tmp/c_delay_s" "$tmp/c_bad"
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "min_distance_m") c = i } NR == 3 { $c = $c "x" } { print }' \
  "$tmp/c_delay_s/table.csv" > "$tmp/c_bad/table.csv"
refused "comm_report with the second sweep damaged" "c_bad/table.csv: line 3: min_distance_m is '.*x', not a number" \
  /usr/bin/python3 "$src/scripts/comm_report.py" "$tmp/c_loss" "$tmp/c_bad" "$tmp/c4.png"
cp -r "$tmp/c_loss" "$tmp/c_cfg"; printf 'solver: [\n' > "$tmp/c_cfg/runs/0000/config.yaml"
refused "comm_report with a damaged config.yaml" "c_cfg/runs/0000/config.yaml: damaged" \
  /usr/bin/python3 "$src/scripts/comm_report.py" "$tmp/c_cfg" "$tmp/c_delay_s" "$tmp/c5.png"
# (a picture whose directory cannot be made: a file is in its way)
refused "comm_report to a directory that cannot be made" "$tmp/c.png: File exists" \
  /usr/bin/python3 "$src/scripts/comm_report.py" "$tmp/c_loss" "$tmp/c_delay_s" "$tmp/c.png/c.png"
rc=0; /usr/bin/python3 "$src/scripts/flow_report.py" "$tmp/g" --dense nan > /dev/null 2> "$tmp/dense.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "expected a finite number >= 0, got 'nan'" "$tmp/dense.err" && echo "ok: flow_report --dense nan refused" ||
  { echo "FAIL: flow_report --dense nan: exit $rc"; cat "$tmp/dense.err"; fail=1; }
# A sweep of seeds alone: its table's header and separator have as many cells.
printf 'base: %s\nseeds: [1, 2]\nset:\n  scenario.drones: 4\n  sim.duration_s: 1\n' "$src/configs/headon.yaml" > "$tmp/seeds.yaml"
"$bin" sweep "$tmp/seeds.yaml" --out "$tmp/seeds" --jobs 2 > /dev/null 2>&1 || { echo "FAIL: the seeds sweep"; exit 1; }
/usr/bin/python3 "$src/scripts/sweep_report.py" "$tmp/seeds" min_distance_m > "$tmp/seeds.md" 2>&1 &&
  [ "$(head -1 "$tmp/seeds.md" | tr -cd '|' | wc -c)" -eq "$(sed -n 2p "$tmp/seeds.md" | tr -cd '|' | wc -c)" ] &&
  grep -q '^| 2 | ' "$tmp/seeds.md" && echo "ok: sweep_report of a sweep of seeds alone" ||
  { echo "FAIL: sweep_report of seeds alone"; cat "$tmp/seeds.md"; fail=1; }
exit $fail
