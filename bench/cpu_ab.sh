#!/usr/bin/env bash
# Two builds' CPU time on the same in-process run, alternated: on this machine wall and CPU times
# vary by 10-40% from one run to the next (a virtual machine's neighbours), and the minimum of a
# few alternated runs is the steadiest estimate of a build's CPU cost. One solver thread, so that
# the CPU time is the work itself. Also for cuts that change the trajectories, where
# bench/instructions.sh's count includes the different path the solve then takes.
#
#   BEFORE=/tmp/old/dronegame bash bench/cpu_ab.sh            # 200 drones head-on, 40 s, 6 each
#   N=4 BEFORE=... bash bench/cpu_ab.sh configs/crossing.yaml --set scenario.drones=100
#   BEFORE=build/bin/dronegame BEFORE_SET="solver.colouring=saturation" bash bench/cpu_ab.sh
#                             # one build, two settings: BIN_SET / BEFORE_SET add --set KEY=VALUE
#                             # (space separated) to one side only
# Prints each build's user CPU seconds, sorted, and their minimum and median.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
[ -n "${BEFORE:-}" ] || { echo "cpu_ab.sh: set BEFORE to the other build's dronegame" >&2; exit 2; }
n=${N:-6}
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "cpu_ab.sh: N must be a positive integer (got '$n')" >&2; exit 2; }
if [ $# -eq 0 ]; then
  set -- "$repo/configs/headon.yaml" --set scenario.drones=200
fi
config=$(realpath -m "$1"); shift
[ -f "$config" ] || { echo "cpu_ab.sh: no config $config" >&2; exit 2; }
builds=("$(realpath -m "${BIN:-$repo/build/bin/dronegame}")" "$(realpath -m "$BEFORE")")
for b in "${builds[@]}"; do [ -x "$b" ] || { echo "cpu_ab.sh: no executable $b" >&2; exit 2; }; done
out=$(realpath -m "${OUT:-$repo/runs/bench/cpu_ab}")
mkdir -p "$out"
declare -a times0 times1 side0 side1
for kv in ${BIN_SET:-}; do side0+=(--set "$kv"); done
for kv in ${BEFORE_SET:-}; do side1+=(--set "$kv"); done
TIMEFORMAT=%U  # bash's time: the user CPU seconds of the run
for ((r = 0; r < n; r++)); do
  order="0 1"
  [ $((r % 2)) -eq 1 ] && order="1 0"  # ABBA: neither build always runs first
  for q in $order; do
    rc=0
    if [ $q -eq 0 ]; then side=("${side0[@]+"${side0[@]}"}"); else side=("${side1[@]+"${side1[@]}"}"); fi
    { time "${builds[$q]}" run "$config" --inprocess --out "$out/run.$q" --replace \
        --set solver.threads=1 "$@" "${side[@]+"${side[@]}"}" >"$out/log.$q" 2>&1; } 2>"$out/time" || rc=$?
    [ $rc -eq 0 ] || { echo "cpu_ab.sh: ${builds[$q]} failed, see $out/log.$q" >&2; exit 1; }
    if [ $q -eq 0 ]; then times0+=("$(tail -1 "$out/time")"); else times1+=("$(tail -1 "$out/time")"); fi
  done
done
report() {
  local name=$1; shift
  local sorted
  sorted=$(printf '%s\n' "$@" | sort -n)
  echo "## $name: $(echo $sorted) s; min $(echo "$sorted" | head -1) s, median $(echo "$sorted" |
    awk '{a[NR]=$1} END {print (NR % 2 ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2)}') s"
}
report "${builds[0]}${BIN_SET:+ ($BIN_SET)}" "${times0[@]}"
report "${builds[1]}${BEFORE_SET:+ ($BEFORE_SET)}" "${times1[@]}"
rc=0
cmp -s "$out/run.0/trajectories.csv" "$out/run.1/trajectories.csv" || rc=$?
case $rc in
  0) echo "trajectories: the same" ;;
  1) echo "trajectories: DIFFERENT" ;;
  *) echo "cpu_ab.sh: a run wrote no trajectories.csv (see $out/log.0, $out/log.1)" >&2; exit 1 ;;
esac
