#!/usr/bin/env bash
# Wall time of what researchers run after a simulation: `dronegame plot` on a 100-drone head-on
# run (configs/headon.yaml as shipped, 40 s simulated) and on a sweep directory (the demand sweep,
# configs/sweeps/demand.yaml: 15 runs), and `dronegame view` on the run. The issue asks for
# plot < 1 min. Runs what is missing first (the sweep 20-65 s, with the hour). Prints a Markdown table.
#   bash bench/outputs_time.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin/dronegame
out=${OUT:-runs/bench_outputs}
mkdir -p "$out"
[ -f "$out/headon100/summary.json" ] ||
  $bin run configs/headon.yaml --inprocess --out "$out/headon100" >/dev/null 2>&1
[ -f "$out/demand/table.csv" ] ||
  $bin sweep configs/sweeps/demand.yaml --out "$out/demand" --replace >/dev/null 2>&1
seconds() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null; t1=$(date +%s.%N); awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'; }
size() { du -sh "$1" | cut -f1; }
echo "| command | input | wall [s] | output |"
echo "| --- | --- | --- | --- |"
t=$(seconds $bin plot "$out/headon100")
printf '| dronegame plot | 100-drone head-on run (%s) | %.1f | %d PNGs |\n' "$(size "$out/headon100")" "$t" "$(ls "$out/headon100/plots" | wc -l)"
t=$(seconds $bin plot "$out/demand")
printf '| dronegame plot | demand sweep, %d runs | %.1f | %d PNGs |\n' "$(($(wc -l < "$out/demand/table.csv") - 1))" "$t" "$(ls "$out/demand/plots" | wc -l)"
t=$(seconds $bin view "$out/headon100")
printf '| dronegame view | 100-drone head-on run | %.1f | view.html %s |\n' "$t" "$(size "$out/headon100/view.html")"
