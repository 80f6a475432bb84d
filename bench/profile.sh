#!/usr/bin/env bash
# Where an in-process run spends its CPU: perf (linux-perf) samples a run, one solver thread so
# that the shares are of the work itself (no waiting), and prints the top entries by self time
# and by inclusive time. The profiles in docs/performance.md come from it.
#
#   bash bench/profile.sh                       # 200 drones head-on, 40 s simulated
#   bash bench/profile.sh configs/headon.yaml --set scenario.drones=1000 --set scenario.keep_density=true
#   BIN=/path/to/other/dronegame bash bench/profile.sh ...   # another build, same command
# Needs perf (Debian linux-perf) and kernel.perf_event_paranoid <= 2 (or root).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/bin/dronegame}
command -v perf >/dev/null || { echo "profile.sh: perf not found (apt-get install linux-perf)" >&2; exit 2; }
config=${1:-configs/headon.yaml}
[ $# -gt 0 ] && shift
[ $# -eq 0 ] && set -- --set scenario.drones=200
out=${OUT:-runs/bench/profile}
mkdir -p "$out"
data=$out/perf.data
perf record -q -F 499 --call-graph dwarf,16384 -o "$data" -- \
  "$bin" run "$config" --inprocess --out "$out/run" --replace --set solver.threads=1 "$@" >"$out/run.log" 2>&1
perf report -i "$data" --no-children --sort symbol --stdio -g none >"$out/self.txt" 2>/dev/null
perf report -i "$data" --children --sort symbol --stdio -g none >"$out/children.txt" 2>/dev/null
echo "## self time (top 20)"
grep '%' "$out/self.txt" | sed 's/  *$//' | cut -c1-140 | sed -n 1,20p
echo
echo "## inclusive time (top 30, our functions)"
grep '%' "$out/children.txt" | grep 'dronegame::' | grep -v '_Function_handler' | sed 's/  *$//' |
  cut -c1-140 | sed -n 1,30p
echo
/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print('run: %.1f s wall (one solver thread, under perf), %.0f us per drone-step' % (s['wall_time_s'], s['wall_us_per_drone_step']))" "$out/run/summary.json"
