#!/usr/bin/env bash
# Instructions an in-process run executes, counted by callgrind (valgrind): repeatable to a few
# parts in a million, where wall times on this machine vary by 10-20% from one run to the next. For
# comparing two builds of a change that should not change the trajectories (byte-identical cuts).
#
#   bash bench/instructions.sh                  # 200 drones head-on, 6 s simulated, one thread
#   BEFORE=/tmp/old/build/bin/dronegame bash bench/instructions.sh   # and another build, same run
#   bash bench/instructions.sh configs/crossing.yaml --set scenario.drones=100 --set sim.duration_s=4
#                                               # a config and its settings (no defaults added)
#   BEFORE=build/bin/dronegame BEFORE_SET="solver.colouring=saturation" bash bench/instructions.sh
#                                               # one build, two settings (BIN_SET for the first)
# Prints each build's total and top functions, and whether the trajectories are the same. Paths
# (BIN, BEFORE, OUT, the config) are taken from the current directory.
# Needs valgrind (Debian valgrind). ~1 min per build at the default size.
set -euo pipefail
for tool in valgrind callgrind_annotate; do
  command -v "$tool" >/dev/null || { echo "instructions.sh: $tool not found (apt-get install valgrind)" >&2; exit 2; }
done
ab_repo=$(cd "$(dirname "$0")/.." && pwd)
source "$ab_repo/bench/ab_lib.sh"
ab_setup instructions.sh "$ab_repo/runs/bench/instructions" 0 \
  "$ab_repo/configs/headon.yaml" --set scenario.drones=200 --set sim.duration_s=6 -- "$@"
for q in "${!ab_builds[@]}"; do
  ab_command "$q"
  valgrind --tool=callgrind --callgrind-out-file="$ab_out/callgrind.$q" "${ab_cmd[@]}" \
    >"$ab_out/log.$q" 2>&1 || { echo "instructions.sh: ${ab_builds[$q]} failed, see $ab_out/log.$q" >&2; exit 1; }
  total=$(sed -n 's/^==[0-9]*== Collected : //p' "$ab_out/log.$q")
  echo "## $(ab_label "$q"): $total instructions"
  { callgrind_annotate "$ab_out/callgrind.$q" | grep -E '^ *[0-9,]+ \(' | sed -n 2,11p |
    sed -E 's/^( *[0-9,]+ \([ 0-9.]+%\)) +[^:]*:([^(]*).*/\1  \2/' | cut -c1-120; } || true
done
[ ${#ab_builds[@]} -eq 2 ] && ab_compare_trajectories
exit 0
