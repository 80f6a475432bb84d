#!/usr/bin/env bash
# A sweep runs every combination, in parallel, and writes one row per run in run order.
set -eu
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/sweep.yaml" <<YAML
base: $src/configs/oneonone.yaml
seeds: [1, 2]
set:
  sim.duration_s: 3
grid:
  game.proximity_gradient: [as_written, paper_tables]
vary:
  game.horizon_s: [2.5, 5]
YAML
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/s" --jobs 2 >/dev/null
rows=$(($(wc -l < "$tmp/s/table.csv") - 1))
[ "$rows" -eq 8 ] || { echo "FAIL: $rows rows, want 2 x 2 x 2 = 8"; cat "$tmp/s/table.csv"; exit 1; }
head -1 "$tmp/s/table.csv" | grep -q '^run,game.proximity_gradient,game.horizon_s,seed,complete,min_distance_m'
awk -F, 'NR>1 && $5 != "true" {exit 1}' "$tmp/s/table.csv"
# Same sweep serially: the same table (but the wall times).
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/t" --jobs 1 >/dev/null
diff <(cut -d, -f1-14 "$tmp/s/table.csv") <(cut -d, -f1-14 "$tmp/t/table.csv")
printf 'base: %s\nvary:\n  game.nokey: [1]\n' "$src/configs/oneonone.yaml" > "$tmp/bad.yaml"
set +e; "$bin" sweep "$tmp/bad.yaml" --out "$tmp/u" 2>"$tmp/err"; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "game.nokey" "$tmp/err" || { echo "FAIL: bad sweep exit $rc"; cat "$tmp/err"; exit 1; }
# The set: block is checked as the cases are: a nested section or a list names its line in
# the sweep file (it became "--set sim=" before).
printf 'base: %s\nset:\n  sim:\n    duration_s: 12\n' "$src/configs/oneonone.yaml" > "$tmp/bad_set.yaml"
printf 'base: %s\nset:\n  sim.duration_s: [1, 2]\n' "$src/configs/oneonone.yaml" > "$tmp/bad_set2.yaml"
for f in bad_set bad_set2; do
  set +e; "$bin" sweep "$tmp/$f.yaml" --check 2>"$tmp/err" >/dev/null; rc=$?; set -e
  want="$tmp/$f.yaml:3: set: unknown config key 'sim'"; [ "$f" = bad_set2 ] && want="$tmp/$f.yaml:3: set.sim.duration_s: expected a scalar"
  [ "$rc" -eq 2 ] && grep -qF "$want" "$tmp/err" || { echo "FAIL: $f: exit $rc"; cat "$tmp/err"; exit 1; }
done
# A value the run's config refuses is named where the sweep file writes it (file:line), not
# only as the --set it became.
printf 'base: %s\nvary:\n  game.beta0: [10,\n    .nan]\n' "$src/configs/oneonone.yaml" > "$tmp/bad_value.yaml"
set +e; "$bin" sweep "$tmp/bad_value.yaml" --check 2>"$tmp/err" >/dev/null; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -qF "$tmp/bad_value.yaml: run 1: $tmp/bad_value.yaml:4 (game.beta0=.nan): game.beta0: expected a number, got NaN" "$tmp/err" ||
  { echo "FAIL: a bad value's line: exit $rc"; cat "$tmp/err"; exit 1; }
# keep_runs takes a truth value as a config does: a quoted one (or y/n) is refused, not read.
for v in '"true"' 'y'; do
  printf 'base: %s\nkeep_runs: %s\n' "$src/configs/oneonone.yaml" "$v" > "$tmp/bad_keep.yaml"
  set +e; "$bin" sweep "$tmp/bad_keep.yaml" --check 2>"$tmp/err" >/dev/null; rc=$?; set -e
  want="got 'y'"; [ "$v" = 'y' ] || want="got the quoted text 'true' (write it without quotes)"
  [ "$rc" -eq 2 ] && grep -qF "$tmp/bad_keep.yaml:2: keep_runs: expected true or false (or on/off, yes/no), $want" "$tmp/err" ||
    { echo "FAIL: keep_runs: $v: exit $rc"; cat "$tmp/err"; exit 1; }
done
# --check lists the same runs as the table (number, seed, the swept values), runs none and
# claims no directory; a bad sweep exits 2 there too.
"$bin" sweep "$tmp/sweep.yaml" --check --out "$tmp/c" > "$tmp/list"
[ ! -e "$tmp/c" ] || { echo "FAIL: --check made its --out"; exit 1; }
head -1 "$tmp/list" | grep -q "8 runs; every run: sim.duration_s=3" || { echo "FAIL: --check header"; cat "$tmp/list"; exit 1; }
# (each line: the number, then key=value fields, found by name; exactly these three)
fields='{ delete v; for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
  if (NF != 4) { print "bad line: " $0; exit 1 }
  printf "%s,%s,%s,%s\n", $1, v["game.proximity_gradient"], v["game.horizon_s"], v["seed"] }'
listed=$(grep -v '^#' "$tmp/list" | awk "$fields")
tabled=$(tail -n +2 "$tmp/s/table.csv" | cut -d, -f1-4)
[ "$listed" = "$tabled" ] || { echo "FAIL: --check lists other runs than the table"; echo "$listed"; echo "$tabled"; exit 1; }
# With --out, whether the sweep could claim it, and nothing created or emptied.
sed -n 2p "$tmp/list" | grep -qx "# --out $tmp/c: new" || { echo "FAIL: --check's --out line"; cat "$tmp/list"; exit 1; }
set +e; "$bin" sweep "$tmp/sweep.yaml" --check --out "$tmp/s" > /dev/null 2>"$tmp/err"; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "holds an earlier sweep; \`dronegame sweep --resume\` continues it (the same sweep file and shard), --replace empties it first" "$tmp/err" ||
  { echo "FAIL: --check --out of an earlier sweep: exit $rc"; cat "$tmp/err"; exit 1; }
"$bin" sweep "$tmp/sweep.yaml" --check --out "$tmp/s" --replace | grep -qx "# --out $tmp/s: holds an earlier run, which --replace empties" &&
  [ -s "$tmp/s/table.csv" ] || { echo "FAIL: --check --out --replace"; exit 1; }
# With --shard K/N, that shard's runs: run i with i % N = K - 1.
"$bin" sweep "$tmp/sweep.yaml" --check --shard 2/3 > "$tmp/list2"
[ "$(tail -n +2 "$tmp/list2" | awk '{ print $1 }' | paste -sd,)" = "0001,0004,0007" ] ||
  { echo "FAIL: --check --shard 2/3 lists"; cat "$tmp/list2"; exit 1; }
set +e; "$bin" sweep "$tmp/bad.yaml" --check 2>"$tmp/err"; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "game.nokey" "$tmp/err" || { echo "FAIL: bad sweep --check exit $rc"; exit 1; }
echo "ok: 8 runs, parallel equals serial, bad key exits 2, --check lists the table's runs"
# A sweep above 10^5 runs is refused before its axes' values are each checked against the base
# (a vary axis of 120,000 values took 52 s to be refused).
{ echo "base: $src/configs/headon.yaml"; echo "vary:"; printf '  game.v0_mps: ['
  seq -f '1.%06g' 1 120000 | paste -sd, | tr -d '\n'; echo ']'; } > "$tmp/huge.yaml"
start=$SECONDS
set +e; "$bin" sweep "$tmp/huge.yaml" --check 2>"$tmp/err" >/dev/null; rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "the sweep has 120000 runs" "$tmp/err" && [ $((SECONDS - start)) -lt 15 ] ||
  { echo "FAIL: a sweep of 120000 runs: exit $rc after $((SECONDS - start)) s: $(cat "$tmp/err")"; exit 1; }
echo "ok: a sweep above 10^5 runs refused in $((SECONDS - start)) s"
