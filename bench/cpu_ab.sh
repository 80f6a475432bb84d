#!/usr/bin/env bash
# Two builds' CPU time on the same in-process run, alternated: on this machine wall and CPU times
# vary by 10-40% from one run to the next (a virtual machine's neighbours), and the minimum of a
# few alternated runs is the steadiest estimate of a build's CPU cost. One solver thread by
# default, so that the CPU time is the work itself. Also for cuts that change the trajectories, where
# bench/instructions.sh's count includes the different path the solve then takes.
#
#   BEFORE=/tmp/old/dronegame bash bench/cpu_ab.sh            # 200 drones head-on, 40 s, 6 each
#   N=4 BEFORE=... bash bench/cpu_ab.sh configs/crossing.yaml --set scenario.drones=100
#   BEFORE=build/bin/dronegame BEFORE_SET="solver.colouring=saturation" bash bench/cpu_ab.sh
#                             # one build, two settings: BIN_SET / BEFORE_SET add --set KEY=VALUE
#                             # (space separated) to one side only
#   THREADS=2 MEASURE=wall BEFORE=... bash bench/cpu_ab.sh   # wall seconds with two solver threads
#                             # (a cut of the threads' idle time: scheduling, serial parts)
# Prints each build's user CPU seconds (MEASURE=wall: wall seconds), sorted, and their minimum
# and median.
set -euo pipefail
ab_repo=$(cd "$(dirname "$0")/.." && pwd)
source "$ab_repo/bench/ab_lib.sh"
n=${N:-6}
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "cpu_ab.sh: N must be a positive integer (got '$n')" >&2; exit 2; }
ab_threads=${THREADS:-1}
[[ $ab_threads =~ ^[1-9][0-9]{0,2}$ ]] && [ "$ab_threads" -le 256 ] ||
  { echo "cpu_ab.sh: THREADS must be 1 .. 256, as solver.threads (got '$ab_threads')" >&2; exit 2; }
case ${MEASURE:-user} in
  user) TIMEFORMAT=%U; unit="user CPU" ;;  # bash's time: the user CPU seconds of the run
  wall) TIMEFORMAT=%R; unit="wall" ;;
  *) echo "cpu_ab.sh: MEASURE must be user or wall (got '$MEASURE')" >&2; exit 2 ;;
esac
ab_setup cpu_ab.sh "$ab_repo/runs/bench/cpu_ab" 1 "$ab_repo/configs/headon.yaml" --set scenario.drones=200 -- "$@"
declare -a times0 times1
for ((r = 0; r < n; r++)); do
  order="0 1"
  [ $((r % 2)) -eq 1 ] && order="1 0"  # ABBA: neither build always runs first (an even N balances it)
  for q in $order; do
    ab_command "$q"
    rc=0
    { time "${ab_cmd[@]}" >"$ab_out/log.$q" 2>&1; } 2>"$ab_out/time" || rc=$?
    [ $rc -eq 0 ] || { echo "cpu_ab.sh: ${ab_builds[$q]} failed, see $ab_out/log.$q" >&2; exit 1; }
    if [ "$q" -eq 0 ]; then times0+=("$(tail -1 "$ab_out/time")"); else times1+=("$(tail -1 "$ab_out/time")"); fi
  done
done
report() {
  local name=$1; shift
  local sorted
  sorted=$(printf '%s\n' "$@" | sort -n)
  echo "## $name, $unit, $ab_threads solver thread(s): $(echo $sorted) s; min $(echo "$sorted" | head -1) s, median $(echo "$sorted" |
    awk '{a[NR]=$1} END {print (NR % 2 ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2)}') s"
}
report "$(ab_label 0)" "${times0[@]}"
report "$(ab_label 1)" "${times1[@]}"
ab_compare_trajectories
