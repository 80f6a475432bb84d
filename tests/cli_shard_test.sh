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
# The merge copies every run's directory beside the table, as the unsharded sweep has them (a
# probe: the reports, which read the runs' summaries, could not be given a merged sweep).
[ "$(ls "$tmp/merged/runs" | wc -l)" -eq "$(ls "$tmp/all/runs" | wc -l)" ] &&
  cmp "$tmp/all/runs/0004/drones.csv" "$tmp/merged/runs/0004/drones.csv" &&
  [ -s "$tmp/merged/runs/0007/summary.json" ] &&
  echo "ok: the merge holds every run's directory" || { echo "FAIL: the merged run directories"; ls "$tmp/merged" "$tmp/merged/runs"; fail=1; }
# A run directory a shard no longer has: the rows merged, the gap said, exit 1.
cp -r "$tmp/s3" "$tmp/s3_gone" && rm -rf "$tmp/s3_gone/runs/0002"
out=$("$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3_gone" --out "$tmp/m_gone" 2>&1); rc=$?
[ "$rc" -eq 1 ] && grep -q "1 run directories are not in their shards (first: $tmp/s3_gone/runs/0002)" <<<"$out" &&
  [ "$(($(wc -l < "$tmp/m_gone/table.csv") - 1))" -eq "$(ls "$tmp/all/runs" | wc -l)" ] &&
  echo "ok: a run directory gone from its shard is said (exit 1)" || { echo "FAIL: a gone run directory: $rc $out"; fail=1; }
# Run 0004 (seed 1, orca) lives in shard 2 (4 % 3 = 1), with the unsharded run's files.
cmp "$tmp/all/runs/0004/timeseries.csv" "$tmp/s2/runs/0004/timeseries.csv" &&
  cmp "$tmp/all/runs/0004/drones.csv" "$tmp/s2/runs/0004/drones.csv" &&
  echo "ok: run 0004 in shard 2 as unsharded" || { echo "FAIL: run 0004"; fail=1; }
[ ! -e "$tmp/s1/runs/0004" ] || { echo "FAIL: run 0004 in shard 1 too"; fail=1; }
out=$("$bin" merge "$tmp/s1" "$tmp/s3" --out "$tmp/m2" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -qF "2 of the 3 shards (missing: 2/3)" <<<"$out" && echo "ok: a missing shard is refused, and named" || { echo "FAIL: missing shard: $rc $out"; fail=1; }
# A shard's table cut short (a shard killed while writing it, a partial copy): refused, the line
# named. So is a row of another shard's run, and a shard.json whose K is no shard of N.
cp -r "$tmp/s2" "$tmp/cut"
truncate -s -40 "$tmp/cut/table.csv"
out=$("$bin" merge "$tmp/s1" "$tmp/cut" "$tmp/s3" --out "$tmp/m5" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "cut/table.csv: does not end with a newline (a table cut short?)" <<<"$out" && [ ! -e "$tmp/m5/table.csv" ] &&
  echo "ok: a table cut short is refused" || { echo "FAIL: cut table: $rc $out"; fail=1; }
cp -r "$tmp/s2" "$tmp/short"
sed -i '2s/,[^,]*$//' "$tmp/short/table.csv"   # a row without its last field, the newline kept
out=$("$bin" merge "$tmp/s1" "$tmp/short" "$tmp/s3" --out "$tmp/m5b" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "short/table.csv:2: .* fields where the header has" <<<"$out" &&
  echo "ok: a row short of a field is refused at its line" || { echo "FAIL: short row: $rc $out"; fail=1; }
# An interrupted shard's table (a run marked complete = false): merged, and said, exit 1.
cp -r "$tmp/s2" "$tmp/partial"
col=$(head -1 "$tmp/partial/table.csv" | tr ',' '\n' | grep -nx complete | cut -d: -f1)
awk -F, -v OFS=, -v c="$col" 'NR == 2 { $c = "false" } { print }' "$tmp/s2/table.csv" > "$tmp/partial/table.csv"
out=$("$bin" merge "$tmp/s1" "$tmp/partial" "$tmp/s3" --out "$tmp/m5c" 2>&1); rc=$?
[ "$rc" -eq 1 ] && grep -q "merge: 1 runs did not complete (complete = false in the table), in $tmp/partial: resume that shard" <<<"$out" && [ -s "$tmp/m5c/table.csv" ] &&
  echo "ok: a shard's incomplete run is merged and said (exit 1)" || { echo "FAIL: incomplete shard: $rc $out"; fail=1; }
cp -r "$tmp/s2" "$tmp/foreign_row"
sed -n 2p "$tmp/s1/table.csv" >> "$tmp/foreign_row/table.csv"
out=$("$bin" merge "$tmp/s1" "$tmp/foreign_row" "$tmp/s3" --out "$tmp/m6" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "run 0000 is not one of shard 2/3's runs" <<<"$out" &&
  echo "ok: a row of another shard's run is refused" || { echo "FAIL: foreign row: $rc $out"; fail=1; }
for bad in '"k": 0' '"k": 7' '"k": "2"'; do
  cp -r "$tmp/s2" "$tmp/badk"
  sed -i "s/\"k\": 2/$bad/" "$tmp/badk/shard.json"
  out=$("$bin" merge "$tmp/s1" "$tmp/badk" "$tmp/s3" --out "$tmp/m7" 2>&1); rc=$?
  [ "$rc" -eq 2 ] && grep -q "badk/shard.json: " <<<"$out" && echo "ok: shard.json with $bad refused" || { echo "FAIL: shard.json $bad: $rc $out"; fail=1; }
  rm -rf "$tmp/badk"
done
out=$("$bin" merge "$tmp/s1" "$tmp/nowhere" "$tmp/s3" --out "$tmp/m8" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -qF "nowhere: no such directory" <<<"$out" && echo "ok: a missing shard directory is named" || { echo "FAIL: missing dir: $rc $out"; fail=1; }
out=$("$bin" merge "$tmp/s1" "$src/configs" "$tmp/s3" --out "$tmp/m9" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -qF "configs: no shard.json (not the output of dronegame sweep)" <<<"$out" && echo "ok: a directory that is no shard is named" || { echo "FAIL: no shard: $rc $out"; fail=1; }
out=$("$bin" merge "$tmp/s1" "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/m3" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "is there twice" <<<"$out" && echo "ok: a shard twice is refused" || { echo "FAIL: doubled shard: $rc $out"; fail=1; }
# A shard of another sweep (same axes, another base value) is refused; so is --out in a shard.
sed 's/sim.duration_s: 3/sim.duration_s: 2/' "$tmp/sweep.yaml" > "$tmp/other.yaml"
"$bin" sweep "$tmp/other.yaml" --out "$tmp/o2" --jobs 2 --shard 2/3 > /dev/null 2>&1
out=$("$bin" merge "$tmp/s1" "$tmp/o2" "$tmp/s3" --out "$tmp/m4" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "a shard of another sweep" <<<"$out" && echo "ok: a shard of another sweep is refused" || { echo "FAIL: other sweep: $rc $out"; fail=1; }
[ ! -e "$tmp/m4" ] && echo "ok: a refused merge creates no --out" || { echo "FAIL: a refused merge left $tmp/m4"; fail=1; }
# The same sweep file whose base config changed between two shards: other runs, refused (the
# shards named their sweep by the sweep file's text alone, and merged).
mkdir -p "$tmp/g"
cp "$src/configs/headon.yaml" "$tmp/g/base.yaml"
sed "s|base: .*|base: base.yaml|" "$tmp/sweep.yaml" > "$tmp/g/sweep.yaml"
"$bin" sweep "$tmp/g/sweep.yaml" --out "$tmp/g1" --shard 1/2 > /dev/null 2>&1
sed -i 's/^  beta0: .*/  beta0: 100/' "$tmp/g/base.yaml"
grep -q "beta0: 100" "$tmp/g/base.yaml" || { echo "FAIL: the base was not changed"; fail=1; }
"$bin" sweep "$tmp/g/sweep.yaml" --out "$tmp/g2" --shard 2/2 > /dev/null 2>&1
out=$("$bin" merge "$tmp/g1" "$tmp/g2" --out "$tmp/gm" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "their resolved configs, case names or keep_runs differ" <<<"$out" && echo "ok: shards of a changed base config are refused" ||
  { echo "FAIL: changed base: $rc $out"; fail=1; }
# A refused merge --replace keeps the table merged before (it emptied the directory first).
out=$("$bin" merge "$tmp/s1" "$tmp/o2" "$tmp/s3" --out "$tmp/merged" --replace 2>&1); rc=$?
[ "$rc" -eq 2 ] && cmp -s <(cut -d, -f"$keep" "$tmp/all/table.csv") <(cut -d, -f"$keep" "$tmp/merged/table.csv") &&
  echo "ok: a refused merge --replace keeps the earlier table" || { echo "FAIL: refused --replace: $rc $out; $(ls "$tmp/merged")"; fail=1; }
out=$("$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/s1" --replace 2>&1); rc=$?
[ "$rc" -eq 2 ] && [ -s "$tmp/s1/table.csv" ] && echo "ok: --out in a shard is refused, the shard kept" || { echo "FAIL: out in shard: $rc $out"; fail=1; }
# --out inside a shard: --replace emptied the shard's run 0003, then the copy of the shard into
# itself went on until a name was too long (exit 5).
before=$(find "$tmp/s1" -type f | sort | xargs md5sum | md5sum)
out=$("$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/s1/runs/0003" --replace 2>&1); rc=$?
out2=$("$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/s2/sub" 2>&1); rc2=$?
[ "$rc" -eq 2 ] && grep -q "is inside the shard $tmp/s1" <<<"$out" && [ "$(wc -l <<<"$out")" -eq 1 ] &&
  [ "$rc2" -eq 2 ] && [ ! -e "$tmp/s2/sub" ] &&
  [ "$before" = "$(find "$tmp/s1" -type f | sort | xargs md5sum | md5sum)" ] &&
  echo "ok: --out inside a shard is refused, the shard unchanged" || { echo "FAIL: out inside a shard: $rc $out / $rc2 $out2"; fail=1; }
# A shard with no table.csv (still running, or killed with SIGKILL): named as such.
cp -r "$tmp/s2" "$tmp/s2_killed" && rm "$tmp/s2_killed/table.csv"
out=$("$bin" merge "$tmp/s1" "$tmp/s2_killed" "$tmp/s3" --out "$tmp/m_killed" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "no table.csv: the shard is still running, or was killed (SIGKILL, a node lost): resume it (dronegame sweep ... --shard 2/3 --resume)" <<<"$out" && [ ! -e "$tmp/m_killed" ] &&
  echo "ok: a shard with no table is named running or killed" || { echo "FAIL: a shard with no table: $rc $out"; fail=1; }
# Shards whose runs are the same but a case renamed (the merged case column held both names),
# or keep_runs changed (half the runs without trajectories): other sweeps.
cat > "$tmp/cases.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  scenario.drones: 4
  sim.duration_s: 1
cases:
  small: {game.beta0: 10}
  large: {game.beta0: 100}
SWEEP
sed 's/  small:/  tiny:/' "$tmp/cases.yaml" > "$tmp/cases_renamed.yaml"
printf 'keep_runs: true\n' | cat "$tmp/cases.yaml" - > "$tmp/cases_kept.yaml"
"$bin" sweep "$tmp/cases.yaml" --out "$tmp/k1" --shard 1/2 > /dev/null 2>&1
"$bin" sweep "$tmp/cases_renamed.yaml" --out "$tmp/k2r" --shard 2/2 > /dev/null 2>&1
"$bin" sweep "$tmp/cases_kept.yaml" --out "$tmp/k2k" --shard 2/2 > /dev/null 2>&1
for other in k2r k2k; do
  out=$("$bin" merge "$tmp/k1" "$tmp/$other" --out "$tmp/km_$other" 2>&1); rc=$?
  [ "$rc" -eq 2 ] && grep -q "a shard of another sweep" <<<"$out" && [ ! -e "$tmp/km_$other" ] &&
    echo "ok: a shard with $other refused" || { echo "FAIL: $other merged: $rc $out"; fail=1; }
done
# A swept text holding a comma is one quoted field of table.csv: its shards merge.
cat > "$tmp/comma.yaml" <<SWEEP
base: $src/configs/headon.yaml
set:
  scenario.drones: 4
  sim.duration_s: 1
vary:
  comm.overrides: ["group=1: loss=0.3, delay_s=0.2", 'group=0: loss=0.1']
SWEEP
for k in 1 2; do "$bin" sweep "$tmp/comma.yaml" --out "$tmp/c$k" --shard $k/2 > /dev/null 2>&1 || { echo "FAIL: comma shard $k"; fail=1; }; done
out=$("$bin" merge "$tmp/c1" "$tmp/c2" --out "$tmp/cm" 2>&1) && grep -q '^0000,"group=1: loss=0.3, delay_s=0.2",' "$tmp/cm/table.csv" &&
  echo "ok: a swept text with a comma merges as one field" || { echo "FAIL: comma merge: $out"; fail=1; }
# Shards run from two checkouts (here: two working directories) with a relative
# swarm.dds_profile, which each holds absolute: its path is the host's, not the sweep's, and the
# shards merge (they had been refused as shards of different sweeps).
mkdir -p "$tmp/co1" "$tmp/co2"
ln -s "$src/configs" "$tmp/co1/configs"; ln -s "$src/configs" "$tmp/co2/configs"
printf 'base: %s/configs/headon.yaml\nset:\n  scenario.drones: 4\n  sim.duration_s: 1\n  swarm.dds_profile: configs/dds/loopback.xml\nseeds: [1, 2]\n' "$src" > "$tmp/hosts.yaml"
(cd "$tmp/co1" && "$bin" sweep "$tmp/hosts.yaml" --out "$tmp/h1" --shard 1/2 > "$tmp/h1.log" 2>&1) &&
  (cd "$tmp/co2" && "$bin" sweep "$tmp/hosts.yaml" --out "$tmp/h2" --shard 2/2 > "$tmp/h2.log" 2>&1) &&
  out=$("$bin" merge "$tmp/h1" "$tmp/h2" --out "$tmp/hm" 2>&1) &&
  echo "ok: shards from two working directories with a relative dds_profile merge" ||
  { echo "FAIL: shards from two working directories: $out"; cat "$tmp"/h[12].log; fail=1; }
# The merged directory is a sweep of one shard (shard.json 1/1): a run or a sweep with --replace
# into one of its runs is refused, as into any sweep's (it replaced the run, and table.csv no
# longer described runs/), and `sweep --resume` without --shard continues it.
grep -q '"k": 1, "n": 1, "runs": 8, .*"merged_from": 3' "$tmp/merged/shard.json" || { echo "FAIL: the merged shard.json"; cat "$tmp/merged/shard.json"; fail=1; }
cp -r "$tmp/merged" "$tmp/mcopy"
out=$("$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/mcopy/runs/0000" --replace 2>&1); rc=$?
out2=$("$bin" sweep "$tmp/sweep.yaml" --out "$tmp/mcopy/runs/0001" --replace 2>&1); rc2=$?
[ "$rc" -eq 2 ] && [ "$rc2" -eq 2 ] && grep -q "inside the sweep directory $tmp/mcopy" <<<"$out" &&
  grep -q "inside the sweep directory $tmp/mcopy" <<<"$out2" &&
  cmp -s "$tmp/merged/runs/0000/summary.json" "$tmp/mcopy/runs/0000/summary.json" &&
  cmp -s "$tmp/merged/runs/0001/summary.json" "$tmp/mcopy/runs/0001/summary.json" &&
  echo "ok: a run or sweep into a merged sweep's run is refused" || { echo "FAIL: into a merged run: $rc $out / $rc2 $out2"; fail=1; }
out=$("$bin" sweep "$tmp/sweep.yaml" --out "$tmp/mcopy" --resume 2>&1); rc=$?
[ "$rc" -eq 0 ] && [ "$(grep -c 'kept, it completed before' <<<"$out")" -eq 8 ] &&
  cmp -s <(cut -d, -f"$keep" "$tmp/all/table.csv") <(cut -d, -f"$keep" "$tmp/mcopy/table.csv") &&
  echo "ok: a merged sweep resumes as the unsharded sweep, every run kept" || { echo "FAIL: resume a merged sweep: $rc $out"; fail=1; }
# Shards of two builds (shard.json names the build): not merged into one table, nor resumed by
# another build (they were, and a table held two builds' figures under the same names).
cp -r "$tmp/s2" "$tmp/s2_other_build"
sed -i 's/"build": "[^"]*"/"build": "0.0.9 0123456789ab"/' "$tmp/s2_other_build/shard.json"
out=$("$bin" merge "$tmp/s1" "$tmp/s2_other_build" "$tmp/s3" --out "$tmp/m_builds" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "s2_other_build: made by dronegame 0.0.9 0123456789ab, $tmp/s1 by dronegame .*: a merged table holds one build's runs" <<<"$out" &&
  [ ! -e "$tmp/m_builds" ] && echo "ok: shards of two builds are not merged" || { echo "FAIL: two builds merged: $rc $out"; fail=1; }
out=$("$bin" sweep "$tmp/sweep.yaml" --out "$tmp/s2_other_build" --shard 2/3 --resume 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "its runs were made by dronegame 0.0.9 0123456789ab, this is dronegame .*resume it with that build" <<<"$out" &&
  ! grep -q "dronegame: sweep of" <<<"$out" && echo "ok: another build's shard is not resumed, and nothing is announced first" ||
  { echo "FAIL: another build resumed: $rc $out"; fail=1; }
# The same sweep split otherwise is named as such (it was "a shard of another sweep").
"$bin" sweep "$tmp/sweep.yaml" --out "$tmp/t1" --shard 1/2 > /dev/null 2>&1
out=$("$bin" merge "$tmp/s1" "$tmp/t1" --out "$tmp/m_split" 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "t1: shard 1/2 of the sweep $tmp/s1 is shard 1/3 of: the same sweep split otherwise" <<<"$out" &&
  echo "ok: shards of two splits are named so" || { echo "FAIL: two splits: $rc $out"; fail=1; }
out=$("$bin" sweep "$tmp/sweep.yaml" --out "$tmp/bad" --shard 4/3 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q -- "--shard expects K/N" <<<"$out" && echo "ok: --shard 4/3 refused" || { echo "FAIL: --shard 4/3: $rc"; fail=1; }
exit $fail
