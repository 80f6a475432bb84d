#!/usr/bin/env bash
# Where one process of a distributed run spends its CPU: starts the run (default the main job,
# configs/headon.yaml: 100 planner processes), waits DELAY seconds, samples the process named
# ROLE (world, monitor or planner-P) with perf for SECONDS (call graphs by DWARF unwinding), and
# prints its top entries by inclusive and by self time once the run is over. The distributed
# profiles in docs/performance.md come from it.
#   bash bench/profile_distributed.sh                      # the world of the main job
#   ROLE=planner-50 bash bench/profile_distributed.sh
#   ROLE=world bash bench/profile_distributed.sh configs/headon.yaml --set scenario.drones=200 --set swarm.drones_per_process=50
# Environment: ROLE (default world), DELAY (default 9 s: after the startup), SECONDS_SAMPLED
# (default 5), BIN, OUT (default runs/bench/profile_distributed).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BIN:-build/bin/dronegame}
command -v perf >/dev/null || { echo "profile_distributed.sh: perf not found (apt-get install linux-perf)" >&2; exit 2; }
role=${ROLE:-world}
delay=${DELAY:-9}
seconds=${SECONDS_SAMPLED:-5}
out=${OUT:-runs/bench/profile_distributed}
config=${1:-configs/headon.yaml}
[ $# -gt 0 ] && shift
mkdir -p "$out"
case "$role" in
  world) pattern='dronegame-world ' ;;
  monitor) pattern='dronegame-monitor ' ;;
  planner-*) pattern="dronegame-planner .*--process ${role#planner-}\$" ;;
  *) echo "profile_distributed.sh: ROLE is world, monitor or planner-P, not '$role'" >&2; exit 2 ;;
esac
"$bin" run "$config" --out "$out/run" --replace "$@" > "$out/run.log" 2>&1 &
launcher=$!
trap 'kill "$launcher" 2>/dev/null || true' EXIT
sleep "$delay"
# (the run's own child: another run on the machine may have a process of the same name)
pid=$(pgrep -P "$launcher" -f -- "$pattern" | head -1 || true)
[ -n "$pid" ] || { echo "profile_distributed.sh: no $role process $delay s into the run" >&2; exit 3; }
perf record -q -F 499 --call-graph dwarf,16384 -p "$pid" -o "$out/perf.data" -- sleep "$seconds" 2>"$out/perf.log" ||
  { echo "profile_distributed.sh: perf failed sampling the $role (pid $pid; did the run end within $delay + $seconds s? a longer run: --set sim.duration_s=...): $(tail -1 "$out/perf.log")" >&2; exit 3; }
wait "$launcher" || { echo "profile_distributed.sh: the run failed (see $out/run.log)" >&2; exit 3; }
trap - EXIT
perf report -i "$out/perf.data" --children --sort symbol --stdio -g none 2>/dev/null > "$out/children.txt"
perf report -i "$out/perf.data" --no-children --sort dso,symbol --stdio -g none 2>/dev/null > "$out/self.txt"
echo "$role of: $bin run $config $*; $seconds s sampled from $delay s in; $(grep -m1 '^# Samples:' "$out/children.txt" | sed 's/^# //' || true)"
echo
echo "## inclusive time (top 40)"
grep '%' "$out/children.txt" | sed 's/  *$//' | cut -c1-150 | sed -n 1,40p
echo
echo "## self time (top 15)"
grep '%' "$out/self.txt" | sed 's/  *$//' | cut -c1-150 | sed -n 1,15p
