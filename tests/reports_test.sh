#!/usr/bin/env bash
# The Table 1 and sensitivity reports (scripts/table1_report.py, sensitivity_report.py) at a small
# scale: the base point that each `vary` axis runs again counts once; a shard, another
# scenario's sweep, an incomplete or missing table are refused with exit 2 and one line; the
# sensitivity report names the scenario from the runs, not the directory, and prints the
# paper's value only at the paper's drone count.
set -u
bin=$1; src=$(cd "$2" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
refused() {  # refused WHAT PATTERN COMMAND...: exit 2 and a one-line error matching PATTERN
  local what=$1 pattern=$2; shift 2
  local rc=0
  "$@" > "$tmp/out" 2> "$tmp/err" || rc=$?
  if [ "$rc" -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "$pattern" "$tmp/err"; then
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
exit $fail
